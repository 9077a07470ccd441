"""Reference controllers to compare the fuzzy law with, on the same runs.

Each baseline has the interface of :class:`fuzzytrack.controller.tracking.TrackingController`
that the simulator uses: ``params`` (a :class:`~fuzzytrack.controller.tracking.TrackingParams`)
and ``command(d, phi) -> (V, Omega)`` after the same wheel-speed saturation.

:class:`ProportionalController`
    The reference law of the paper's Remark 3, ``Omega = k phi``, with the
    paper's velocity rule ``V = nu_R sat((d - d_s) / b)``: the law the fuzzy
    system is meant to approximate.
:class:`AicardiController`
    The polar-coordinate Lyapunov law of Aicardi, Casalino, Bicchi and
    Balestrino (1995), a classical kinematic pursuit law.

Sign convention.  With the angles of docs/design.md (theta and phi counter-clockwise,
``phi > 0`` = target on the left) the line-of-sight angle obeys (16),
``phi' = (V / d) sin(phi) - Omega + Omega_T``, so the stabilising proportional
law is ``Omega = +k phi``.  The paper's (19) writes ``Omega_F = -k phi``; that
sign goes with its (18), which flips the sign of ``Omega`` against (16).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from fuzzytrack.analysis.simulation.names import CONTROLLERS
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import (
    TrackingController,
    TrackingParams,
    apply_wheel_limit,
    sat,
    velocity_rule,
)
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def _gain(name: str, value: float) -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0.0):
        raise ConfigError(f"{name} = {value} must be a finite number > 0 [1/s]")
    return value


def divide_quietly(num: Array, den: Array) -> Array:
    """``num / den`` with IEEE ``inf`` or NaN where ``den == 0``, without a warning there.

    ``np.errstate`` is entered only when some ``den`` is zero: on a small batch it
    costs more than the division.
    """
    if np.count_nonzero(den) == den.size:
        return num / den
    with np.errstate(divide="ignore", invalid="ignore"):
        return num / den


def fitted_gain(controller: TrackingController, n_d: int = 41, n_phi: int = 73) -> float:
    """Least-squares gain ``k`` [1/s] of ``Omega_F(d, phi) ~ k phi`` over the input universe.

    The fit runs over an ``n_d x n_phi`` grid of the fuzzy system's distance
    universe and ``phi`` in ``[-pi, pi]``: ``k = sum(Omega_F phi) / sum(phi^2)``,
    the proportional law closest to the fuzzy surface (Remark 3).
    """
    d_lo, d_hi = controller.distance_range
    d, phi = np.meshgrid(
        np.linspace(d_lo, d_hi, n_d), np.linspace(-np.pi, np.pi, n_phi), indexing="ij"
    )
    omega = controller.omega(d, phi)
    fired = np.isfinite(omega)
    return float(np.sum(omega[fired] * phi[fired]) / np.sum(phi[fired] ** 2))


@dataclass(frozen=True)
class ProportionalController:
    """Remark 3's reference law ``Omega = k phi`` with the paper's velocity rule.

    ``V = nu_R sat((d - d_s) / b)`` (reverse allowed) and ``Omega = +k phi``
    (the sign that stabilises (16) under the convention of docs/design.md; the paper's
    (19) prints ``-k phi``), then the wheel-speed saturation of
    :func:`fuzzytrack.controller.tracking.saturate_wheels`.

    Parameters
    ----------
    params : TrackingParams
    k : float
        Steering gain [1/s], > 0; :func:`fitted_gain` matches it to a fuzzy surface.
    """

    params: TrackingParams
    k: float

    def __post_init__(self) -> None:
        _gain("proportional gain k", self.k)

    def command(self, d: ArrayLike, phi: ArrayLike) -> tuple[Array, Array]:
        """Commands ``(V, Omega)`` [m/s, rad/s]; ``d`` [m] and ``phi`` [rad] of one shape."""
        p = self.params
        V = velocity_rule(d, p.d_s, p.nu_R, p.b)
        Omega = self.k * np.asarray(phi, dtype=float)
        return apply_wheel_limit(V, Omega, p)


@dataclass(frozen=True)
class AicardiController:
    """Polar-coordinate pursuit law of Aicardi et al. (1995), set point ``d = d_s``.

    M. Aicardi, G. Casalino, A. Bicchi, A. Balestrino, "Closed loop steering of
    unicycle-like vehicles via Lyapunov techniques", IEEE Robotics & Automation
    Magazine 2(1):27-35, 1995.  Their law for the polar error ``(e, alpha)`` is
    ``u = gamma cos(alpha) e``, ``omega = k alpha + gamma cos(alpha) sin(alpha) / alpha
    (alpha + h theta)``.  Here there is no final orientation to reach (``h = 0``),
    the distance error is ``e = d - d_s`` and ``alpha = phi``:

        V     = nu_R sat(gamma (d - d_s) cos(phi) / nu_R),
        Omega = k phi + V sin(phi) / d,

    so that along (16) ``phi' = -k phi + Omega_T`` and, for a still target,
    ``d' = -V cos(phi)`` with ``W = e^2 / 2 + phi^2 / 2`` non-increasing
    (Aicardi's Lyapunov argument).  ``V sin(phi) / d`` is (16)'s own
    ``1/d`` singularity: the law is undefined on the target (``d = 0``),
    where the simulator reports the non-finite command.  With
    ``d_s = 0``, unsaturated ``V`` and ``h = 0`` this is Aicardi's law exactly.
    The robot may reverse (``cos(phi) < 0``) as in the original.

    Parameters
    ----------
    params : TrackingParams
    k : float
        Bearing gain [1/s], > 0.
    gamma : float, optional
        Distance gain [1/s], > 0; default ``nu_R / b``, the slope of the paper's
        velocity rule, so both laws ask the same speed for small errors.
    """

    params: TrackingParams
    k: float
    gamma: float | None = None

    def __post_init__(self) -> None:
        _gain("Aicardi gain k", self.k)
        if self.gamma is None:
            object.__setattr__(self, "gamma", self.params.nu_R / self.params.b)
        _gain("Aicardi gain gamma", self.gamma)

    def command(self, d: ArrayLike, phi: ArrayLike) -> tuple[Array, Array]:
        """Commands ``(V, Omega)`` [m/s, rad/s]; ``d`` [m] and ``phi`` [rad] of one shape."""
        p = self.params
        d = np.asarray(d, dtype=float)
        phi = np.asarray(phi, dtype=float)
        V = p.nu_R * sat(self.gamma * (d - p.d_s) * np.cos(phi) / p.nu_R)
        Omega = self.k * phi + divide_quietly(V * np.sin(phi), d)
        return apply_wheel_limit(V, Omega, p)


def make_controllers(
    fuzzy: TrackingController,
    names: tuple[str, ...] = CONTROLLERS,
    k: float | None = None,
    lookup: bool = False,
) -> dict:
    """The controllers ``names`` built around one fuzzy controller, for a comparison.

    Parameters
    ----------
    fuzzy : TrackingController
        The paper's controller; its ``params`` are shared by the baselines.
    names : tuple of str
        A selection of :data:`CONTROLLERS`.
    k : float, optional
        Gain of both baselines [1/s]; default :func:`fitted_gain` of ``fuzzy``.
    lookup : bool
        Replace the exact fuzzy engine by
        :class:`fuzzytrack.analysis.simulation.lookup.SampledSurface`.

    Returns
    -------
    dict
        ``name -> controller``, in the order of ``names``.

    Raises
    ------
    ConfigError
        If a name is unknown.
    """
    unknown = [n for n in names if n not in CONTROLLERS]
    if unknown:
        raise ConfigError(
            f"controller {unknown[0]!r} is unknown (choose from {', '.join(CONTROLLERS)})"
        )
    gain = fitted_gain(fuzzy) if k is None and set(names) - {"fuzzy"} else k
    built = {}
    for name in names:
        if name == "fuzzy":
            if lookup:
                from fuzzytrack.analysis.simulation.lookup import SampledSurface

                built[name] = SampledSurface.build(fuzzy)
            else:
                built[name] = fuzzy
        elif name == "proportional":
            built[name] = ProportionalController(fuzzy.params, gain)
        else:
            built[name] = AicardiController(fuzzy.params, gain)
    return built
