"""The tracking law around the fuzzy system: Omega, V and the wheel speeds.

The fuzzy system maps the measured distance ``d`` [m] and line-of-sight angle
``phi`` (in the system's angle unit, degrees for the paper) to a steering
correction ``dtheta`` (same unit).  Around it:

* angular velocity  ``Omega = K_omega * dtheta``           [rad/s], dtheta in rad;
* linear velocity   ``V = nu_R * sat((d - d_s) / b)``      [m/s], reverse allowed,
  so the robot backs off when the target comes closer than the safe distance;
* wheel speeds by (1)-(2), with theta counter-clockwise (docs/design.md):
  ``V = r_w / 2 (omega_L + omega_R)`` and ``Omega = r_w / l (omega_R - omega_L)``.

  The paper's (2) prints ``Omega = r_w / l (omega_L - omega_R)``: with theta
  counter-clockwise that would turn the robot right when the left wheel is
  faster, which is backwards; the sign here is the one that matches (4)
  (the proofs module checks it).

Degrees appear only at the fuzzy system's boundary (:meth:`TrackingController.steering`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from fuzzytrack.controller.sugeno import FuzzySystem
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ANGLE_UNITS",
    "TrackingController",
    "TrackingParams",
    "apply_wheel_limit",
    "body_speeds",
    "broadcast_pair",
    "peak_wheel_speed",
    "sat",
    "saturate_wheels",
    "velocity_rule",
    "wheel_speeds",
]

Array = NDArray[np.float64]

ANGLE_UNITS = ("deg", "rad")


@dataclass(frozen=True)
class TrackingParams:
    """Parameters of the tracking law and the robot (all SI).

    Attributes
    ----------
    d_s : float
        Safe tracking distance [m].
    nu_R : float
        Robot's maximum linear speed [m/s].
    nu_T : float
        Bound on the target's speed [m/s], (7); used by scenarios and analysis.
    K_omega : float
        Steering gain [1/s]: ``Omega = K_omega * dtheta``.
    b : float
        Velocity band [m]: ``V = nu_R * sat((d - d_s) / b)``.
    T : float
        Sampling period of the discrete loop (20) [s].
    r_w : float
        Wheel radius [m].
    l : float
        Track width [m].
    wheel_speed_max : float
        Wheel angular-speed limit [rad/s]; ``inf`` disables saturation.
    """

    d_s: float = 2.0
    nu_R: float = 1.0
    nu_T: float = 0.5
    K_omega: float = 2.0
    b: float = 1.0
    T: float = 0.05
    r_w: float = 0.10
    l: float = 0.80
    wheel_speed_max: float = float("inf")


def broadcast_pair(a: ArrayLike, b: ArrayLike) -> tuple[Array, Array]:
    """Two inputs as float arrays of one shape, ``np.broadcast_arrays`` if they differ.

    Inputs of one shape (the simulator's case) are returned as they are:
    broadcasting them would cost more than a small batch's arithmetic.

    Parameters
    ----------
    a, b : array_like
        The inputs.

    Returns
    -------
    a, b : ndarray of float
        Both of the broadcast shape.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape == b.shape:
        return a, b
    a, b = np.broadcast_arrays(a, b)
    return a, b


def sat(u: ArrayLike) -> Array:
    """Unit saturation ``clip(u, -1, 1)``.

    Parameters
    ----------
    u : array_like
        Any shape.

    Returns
    -------
    ndarray
        ``u`` clipped to [-1, 1].
    """
    return np.asarray(u, dtype=float).clip(-1.0, 1.0)


def velocity_rule(d: ArrayLike, d_s: float, nu_R: float, b: float) -> Array:
    """Linear velocity ``V = nu_R * sat((d - d_s) / b)`` [m/s].

    Parameters
    ----------
    d : array_like
        Distance to the target [m].
    d_s, nu_R, b : float
        Safe distance [m], maximum speed [m/s], band [m].

    Returns
    -------
    ndarray
        ``V`` [m/s], of the shape of ``d``.
    """
    return nu_R * sat((np.asarray(d, dtype=float) - d_s) / b)


def wheel_speeds(V: ArrayLike, Omega: ArrayLike, r_w: float, l: float) -> tuple[Array, Array]:
    """Wheel angular speeds ``(omega_L, omega_R)`` [rad/s] from (1)-(2), theta CCW.

    Inverts ``V = r_w/2 (omega_L + omega_R)``, ``Omega = r_w/l (omega_R - omega_L)``:
    ``omega_L = (V - Omega l / 2) / r_w`` and ``omega_R = (V + Omega l / 2) / r_w``.

    Parameters
    ----------
    V, Omega : array_like
        Linear [m/s] and angular [rad/s] velocity, broadcast together.
    r_w, l : float
        Wheel radius and track width [m].

    Returns
    -------
    omega_L, omega_R : ndarray
        Left and right wheel angular speeds [rad/s].
    """
    V = np.asarray(V, dtype=float)
    turn = np.asarray(Omega, dtype=float) * l / 2.0  # ground speed of a wheel from Omega [m/s]
    return (V - turn) / r_w, (V + turn) / r_w


def peak_wheel_speed(V: ArrayLike, Omega: ArrayLike, r_w: float, l: float) -> Array:
    """Speed of the faster wheel, ``(|V| + |Omega| l / 2) / r_w`` [rad/s], from (1)-(2).

    This is ``max(|omega_L|, |omega_R|)`` of :func:`wheel_speeds` bit for bit
    whenever ``V`` is finite: rounding is monotone and symmetric in sign, so the
    larger of ``|V - Omega l / 2|`` and ``|V + Omega l / 2|`` rounds exactly like
    ``|V| + |Omega l / 2|``.  (Only for ``V`` and ``Omega`` both infinite is it
    ``inf`` where the two wheel speeds would give NaN.)

    Parameters
    ----------
    V : array_like
        Commanded linear velocity [m/s].
    Omega : array_like
        Commanded angular velocity [rad/s], broadcast against ``V``.
    r_w : float
        Wheel radius [m].
    l : float
        Track width [m].

    Returns
    -------
    ndarray
        The faster wheel's angular speed [rad/s], of the broadcast shape.
    """
    turn = np.asarray(Omega, dtype=float) * l / 2.0
    return (np.abs(V) + np.abs(turn)) / r_w


def body_speeds(
    omega_L: ArrayLike, omega_R: ArrayLike, r_w: float, l: float
) -> tuple[Array, Array]:
    """Body speeds ``(V, Omega)`` [m/s, rad/s] from wheel speeds, (1)-(2) with theta CCW.

    Parameters
    ----------
    omega_L, omega_R : array_like
        Left and right wheel angular speeds [rad/s], broadcast together.
    r_w, l : float
        Wheel radius and track width [m].

    Returns
    -------
    V : ndarray
        Linear velocity [m/s].
    Omega : ndarray
        Angular velocity [rad/s].
    """
    omega_L = np.asarray(omega_L, dtype=float)
    omega_R = np.asarray(omega_R, dtype=float)
    return r_w / 2.0 * (omega_L + omega_R), r_w / l * (omega_R - omega_L)


def saturate_wheels(
    V: ArrayLike, Omega: ArrayLike, r_w: float, l: float, wheel_speed_max: float
) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Limit both wheel speeds to ``wheel_speed_max``, keeping the path's curvature.

    When the faster wheel would exceed the limit, both wheel speeds are scaled by
    the same factor, so ``Omega / V`` (the curvature) is unchanged.

    Returns
    -------
    V, Omega : ndarray
        The commands after saturation.
    saturated : ndarray of bool
        Where the limit was active.

    Parameters
    ----------
    V, Omega : array_like
        Body speeds [m/s, rad/s], broadcast together.
    r_w : float
        Wheel radius [m].
    l : float
        Distance between the wheels [m].
    wheel_speed_max : float
        Largest wheel angular speed [rad/s].
    """
    V, Omega = broadcast_pair(V, Omega)
    peak = peak_wheel_speed(V, Omega, r_w, l)
    saturated = peak > wheel_speed_max
    scale = 1.0
    if np.count_nonzero(saturated):
        # There the limit is finite and below the peak, so the quotient is in [0, 1).
        scale = np.divide(wheel_speed_max, peak, out=np.ones(peak.shape), where=saturated)
    return V * scale, Omega * scale, saturated


def apply_wheel_limit(V: Array, Omega: Array, params: TrackingParams) -> tuple[Array, Array]:
    """A controller's commands ``(V, Omega)`` after :func:`saturate_wheels` with ``params``.

    For the ``command`` methods, which own the arrays ``V`` and ``Omega`` they
    computed: where no wheel saturates (the common case) they are returned as
    they are, without the copies :func:`saturate_wheels` makes.

    Parameters
    ----------
    V : ndarray
        Linear velocity [m/s].
    Omega : ndarray
        Angular velocity [rad/s], shape of ``V``.
    params : TrackingParams
        Wheel radius, track width and wheel speed limit.

    Returns
    -------
    V, Omega : ndarray
        The commands the wheels can follow [m/s, rad/s].
    """
    p = params
    limit_active = peak_wheel_speed(V, Omega, p.r_w, p.l) > p.wheel_speed_max
    if np.shape(V) == np.shape(Omega) and not np.count_nonzero(limit_active):
        return V, Omega
    V, Omega, _ = saturate_wheels(V, Omega, p.r_w, p.l, p.wheel_speed_max)
    return V, Omega


@dataclass(frozen=True)
class TrackingController:
    """The paper's controller: a fuzzy steering law and the distance rule for V.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        Two inputs (distance [m], angle [``angle_unit``]) and one output
        (steering correction [``angle_unit``]).
    params : TrackingParams
    angle_unit : {"deg", "rad"}
        Unit of the fuzzy system's angle input and steering output.
    """

    fis: FuzzySystem
    params: TrackingParams
    angle_unit: str = "deg"

    def steering(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """Fuzzy steering correction ``dtheta`` [rad] (NaN where no rule fires).

        Parameters
        ----------
        d, phi : array_like, same shape
            Distance [m] and line-of-sight angle [rad].
        """
        d, phi = broadcast_pair(d, phi)
        to_fis = np.degrees if self.angle_unit == "deg" else np.asarray
        x = np.stack([d.ravel(), to_fis(phi).ravel()], axis=1)
        out = self.fis.evaluate(x)[:, 0]
        from_fis = np.radians if self.angle_unit == "deg" else np.asarray
        return from_fis(out).reshape(d.shape)

    def omega(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """Fuzzy angular velocity ``Omega_F = K_omega * dtheta`` [rad/s], before saturation."""
        return self.params.K_omega * self.steering(d, phi)

    def velocity(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """Linear velocity from the distance rule [m/s] (independent of ``phi``)."""
        d, _ = broadcast_pair(d, phi)
        p = self.params
        return velocity_rule(d, p.d_s, p.nu_R, p.b)

    def command(self, d: ArrayLike, phi: ArrayLike) -> tuple[Array, Array]:
        """Commands ``(V, Omega)`` [m/s, rad/s] after wheel-speed saturation."""
        return apply_wheel_limit(self.velocity(d, phi), self.omega(d, phi), self.params)
