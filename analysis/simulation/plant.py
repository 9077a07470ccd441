"""The robot: unicycle kinematics (4) and its discrete-time maps.

A batch of ``N`` robots is an array ``state`` of shape ``(N, 3)`` holding
``[x, y, theta]`` per row: position [m] and heading [rad], counter-clockwise
from the x axis (docs/design.md).  Commands ``V`` [m/s] and ``Omega`` [rad/s] have
shape ``(N,)`` and are held constant over one sampling period ``T`` [s]
(zero-order hold, as a sampled controller applies them).

* :func:`euler_step` is the paper's forward-Euler map (20), term by term;
* :func:`rk4_step` integrates (4) over the same period with the classical
  fourth-order Runge-Kutta scheme, to show how much the discretisation (20)
  itself changes a closed-loop result.

The heading is not wrapped: (20) adds ``Omega * T`` to it, and every consumer
(the sensing model (11)) wraps angles itself.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from fuzzytrack.controller.errors import ConfigError, InputError
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Integration schemes of :func:`step`, by name.
INTEGRATORS = ("euler", "rk4")


def as_states(state: ArrayLike, name: str = "state") -> Array:
    """A batch of robot states as a float array of shape ``(N, 3)``.

    A single state ``[x, y, theta]`` becomes a batch of one.

    Raises
    ------
    InputError
        If the shape is not ``(3,)`` or ``(N, 3)`` or a value is not finite.
    """
    try:
        s = np.array(state, dtype=float, ndmin=2)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric [x, y, theta] rows: {exc}") from None
    if s.ndim != 2 or s.shape[1] != 3:
        raise InputError(f"{name} must have shape (3,) or (N, 3), got {np.shape(state)}")
    if not np.isfinite(s).all():
        row = int(np.argwhere(~np.isfinite(s))[0, 0])
        raise InputError(f"{name} row {row} is not finite: {s[row].tolist()}")
    return s


def unicycle_rhs(state: Array, V: Array, Omega: Array) -> Array:
    """Right-hand side of the unicycle kinematics (4)-(5).

    Parameters
    ----------
    state : ndarray, shape (N, 3)
        ``[x, y, theta]`` per robot [m, m, rad].
    V, Omega : ndarray, shape (N,)
        Linear [m/s] and angular [rad/s] velocity.

    Returns
    -------
    ndarray, shape (N, 3)
        ``[V cos(theta), V sin(theta), Omega]``.
    """
    theta = state[:, 2]
    rate = np.empty(state.shape)
    rate[:, 0] = V * np.cos(theta)
    rate[:, 1] = V * np.sin(theta)
    rate[:, 2] = Omega
    return rate


def euler_step(state: Array, V: Array, Omega: Array, T: float, out: Array | None = None) -> Array:
    """One step of the paper's forward-Euler map (20).

    ``x(k+1) = x(k) + V(k) cos(theta(k)) T``,
    ``y(k+1) = y(k) + V(k) sin(theta(k)) T``,
    ``theta(k+1) = theta(k) + Omega(k) T``.

    Parameters
    ----------
    state : ndarray, shape (N, 3)
    V, Omega : ndarray, shape (N,)
    T : float
        Sampling period [s].
    out : ndarray, shape (N, 3), optional
        Where to write the new states (not ``state`` itself); default a new array.

    Returns
    -------
    ndarray, shape (N, 3)
        ``out`` if given.
    """
    x, y, theta = state[:, 0], state[:, 1], state[:, 2]
    new = np.empty(state.shape) if out is None else out
    np.add(x, V * np.cos(theta) * T, out=new[:, 0])
    np.add(y, V * np.sin(theta) * T, out=new[:, 1])
    np.add(theta, Omega * T, out=new[:, 2])
    return new


def rk4_step(state: Array, V: Array, Omega: Array, T: float, out: Array | None = None) -> Array:
    """One classical Runge-Kutta step of (4) with ``V``, ``Omega`` held over ``[0, T]``.

    Parameters and return value are those of :func:`euler_step`.  The local
    error is O(T^5) against the exact arc of constant curvature, against
    O(T^2) for (20).
    """
    k1 = unicycle_rhs(state, V, Omega)
    k2 = unicycle_rhs(state + 0.5 * T * k1, V, Omega)
    k3 = unicycle_rhs(state + 0.5 * T * k2, V, Omega)
    k4 = unicycle_rhs(state + T * k3, V, Omega)
    return np.add(state, (T / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4), out=out)


class Step(Protocol):
    """The signature of :func:`euler_step` and :func:`rk4_step`."""

    def __call__(
        self, state: Array, V: Array, Omega: Array, T: float, out: Array | None = None
    ) -> Array: ...


_STEPS: dict[str, Step] = {
    "euler": euler_step,
    "rk4": rk4_step,
}


def stepper(method: str) -> Step:
    """The one-step map called ``method`` (one of :data:`INTEGRATORS`).

    Raises
    ------
    ConfigError
        If ``method`` is unknown.
    """
    try:
        return _STEPS[method]
    except KeyError:
        raise ConfigError(
            f"integrator {method!r} is unknown (choose one of {', '.join(INTEGRATORS)})"
        ) from None
