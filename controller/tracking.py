"""The tracking law around the fuzzy system: Omega, V and the wheel speeds.

The fuzzy system maps the measured distance ``d`` and line-of-sight angle
``phi`` to a steering command (and, optionally, a forward speed), each in its own
units; the wiring (:mod:`fuzzytrack.controller.roles`) converts to and from SI at
the system's boundary.  Around it:

* angular velocity ``Omega``: ``K_omega * dtheta`` [rad/s] for the paper's heading
  correction dtheta (in rad), the output itself for a turn-rate command, or
  ``V tan(gamma) / L`` for a car-like robot's wheel angle gamma;
* linear velocity ``V``: the fuzzy speed output if there is one, else the rule
  ``V = nu_R * sat((d - d_s) / b)`` [m/s], reverse allowed, so the robot backs off
  when the target comes closer than the safe distance;
* wheel speeds by (1)-(2), with theta counter-clockwise (docs/design.md):
  ``V = r_w / 2 (omega_L + omega_R)`` and ``Omega = r_w / l (omega_R - omega_L)``.

  The paper's (2) prints ``Omega = r_w / l (omega_L - omega_R)``: with theta
  counter-clockwise that would turn the robot right when the left wheel is
  faster, which is backwards; the sign here is the one that matches (4)
  (the proofs module checks it).

Units other than SI appear only at the fuzzy system's boundary
(:meth:`TrackingController.values`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.roles import Signal, Wiring, paper_wiring
from fuzzytrack.controller.sugeno import FuzzySystem
from fuzzytrack.controller.units import PLANTS
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ANGLE_UNITS",
    "LoopValues",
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
class LoopValues:
    """The controller's commands at ``N`` points, with where its rules fired.

    Attributes
    ----------
    omega : ndarray
        ``Omega_F`` [rad/s], before wheel saturation (NaN where no steering rule fired).
    velocity : ndarray
        ``V`` [m/s] (NaN where a fuzzy speed output has no rule firing).
    fired : ndarray of bool
        Where the steering output (and a fuzzy speed output) had a rule firing.
    area : ndarray
        The steering output's centroid denominator (area of the aggregated set;
        the sum of firing strengths for a Sugeno system).
    """

    omega: Array
    velocity: Array
    fired: NDArray[np.bool_]
    area: Array


@dataclass(frozen=True)
class TrackingController:
    """A fuzzy tracking controller: a fuzzy system wired into the tracking law.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The fuzzy system, its inputs and outputs in their own units.
    params : TrackingParams
    wiring : Wiring or str
        Which input is the distance and which the bearing, which output steers
        (and which sets the speed), with units and signs
        (:mod:`fuzzytrack.controller.roles`).  An angle unit (``"deg"``,
        ``"rad"``) stands for the paper's wiring in that unit.
    plant : {"unicycle", "bicycle"}
        The robot.  A unicycle (differential drive) turns at ``Omega``; a bicycle
        (car-like, reference point on the rear axle) steers a front wheel by
        ``gamma`` and turns at ``Omega = V tan(gamma) / L``.
    wheelbase : float
        ``L`` [m], the bicycle's distance between its axles (NaN for a unicycle).

    Notes
    -----
    Around the fuzzy system, everything is SI and follows the conventions of
    ``docs/design.md``: ``phi > 0`` when the target is on the robot's left, and
    ``Omega > 0`` turns left.  The steering command becomes ``Omega`` by its kind:
    ``K_omega * dtheta`` (heading correction, the paper's), the output itself
    (turn rate), or ``V tan(gamma) / L`` (wheel angle).  The forward speed is the
    fuzzy speed output when the wiring names one, else the velocity rule
    ``V = nu_R sat((d - d_s) / b)``.
    """

    fis: FuzzySystem
    params: TrackingParams
    wiring: Wiring | str = "deg"
    plant: str = "unicycle"
    wheelbase: float = math.nan

    def __post_init__(self) -> None:
        if isinstance(self.wiring, str):
            object.__setattr__(self, "wiring", paper_wiring(self.wiring))
        if self.plant not in PLANTS:
            raise ConfigError(f"plant {self.plant!r} is not one of {', '.join(PLANTS)}")
        if self.plant == "bicycle" and not (0.0 < self.wheelbase < math.inf):
            raise ConfigError(f"a bicycle needs a positive wheelbase L, got {self.wheelbase}")
        if (self.wiring.steer_kind == "wheel_angle") != (self.plant == "bicycle"):
            raise ConfigError(
                f"a {self.wiring.steer_kind.replace('_', ' ')} steering output does not fit "
                f"the {self.plant} plant (a bicycle steers by a wheel angle)"
            )
        if self.plant == "bicycle" and not self.steer_limit < math.pi / 2:
            raise ConfigError(
                f"a wheel angle must stay below 90 deg, but the steering output's range "
                f"reaches {math.degrees(self.steer_limit):.4g} deg"
            )

    @property
    def angle_unit(self) -> str:
        """Unit of the bearing input (``"deg"`` or ``"rad"``)."""
        return self.wiring.bearing.unit

    @property
    def uses_speed_rule(self) -> bool:
        """True when ``V`` is the velocity rule, False for a fuzzy speed output."""
        return self.wiring.speed is None

    @property
    def speed_size(self) -> float:
        """One unit of the fuzzy speed output [m/s] (``nu_R`` for the unit ``"nu_R"``)."""
        speed = self.wiring.speed
        return self.params.nu_R if speed.unit == "nu_R" else speed.size

    def values(self, d: ArrayLike, phi: ArrayLike) -> LoopValues:
        """The commands at ``(d, phi)`` [m, rad] (broadcast together), one fuzzy evaluation.

        Parameters
        ----------
        d, phi : array_like
            Distance [m] and line-of-sight angle [rad].

        Returns
        -------
        LoopValues
            Each of the broadcast shape.
        """
        d, phi = broadcast_pair(d, phi)
        w = self.wiring
        inference = self.fis.infer(w.fis_inputs(d, phi))
        steer = w.steer.to_si(inference.output[:, w.steer.index])
        fired = inference.fired[:, w.steer.index]
        if w.speed is None:
            p = self.params
            V = velocity_rule(d.ravel(), p.d_s, p.nu_R, p.b)
        else:
            V = self.speed_size * inference.output[:, w.speed.index]
            fired = fired & inference.fired[:, w.speed.index]
        omega = self._turn(steer, V)
        return LoopValues(
            omega.reshape(d.shape),
            V.reshape(d.shape),
            fired.reshape(d.shape),
            inference.area[:, w.steer.index].reshape(d.shape),
        )

    def _turn(self, steer: Array, V: Array) -> Array:
        """``Omega`` [rad/s] from the steering command in SI, by its kind."""
        kind = self.wiring.steer_kind
        if kind == "heading":
            return self.params.K_omega * steer
        if kind == "turn_rate":
            return steer
        return V * np.tan(steer) / self.wheelbase

    def steering(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """The steering command in SI [rad, or rad/s for a turn rate] (NaN where no rule fires).

        Parameters
        ----------
        d, phi : array_like, same shape
            Distance [m] and line-of-sight angle [rad].

        Returns
        -------
        ndarray
            Of the broadcast shape, sign as the loop's (positive turns left).
        """
        d, phi = broadcast_pair(d, phi)
        w = self.wiring
        out = self.fis.evaluate(w.fis_inputs(d, phi))[:, w.steer.index]
        return w.steer.to_si(out).reshape(d.shape)

    def omega(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """Fuzzy angular velocity ``Omega_F`` [rad/s], before saturation."""
        if self.wiring.steer_kind == "heading":
            return self.params.K_omega * self.steering(d, phi)
        return self.values(d, phi).omega

    def velocity(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """Linear velocity ``V`` [m/s]: the velocity rule, or the fuzzy speed output."""
        d, phi = broadcast_pair(d, phi)
        if self.wiring.speed is None:
            p = self.params
            return velocity_rule(d, p.d_s, p.nu_R, p.b)
        return self.values(d, phi).velocity

    def command(self, d: ArrayLike, phi: ArrayLike) -> tuple[Array, Array]:
        """Commands ``(V, Omega)`` [m/s, rad/s] after wheel-speed saturation."""
        if self.uses_speed_rule and self.wiring.steer_kind == "heading":
            V, Omega = self.velocity(d, phi), self.omega(d, phi)
        else:
            values = self.values(d, phi)
            V, Omega = values.velocity, values.omega
        return apply_wheel_limit(V, Omega, self.wheel_params)

    @property
    def wheel_params(self) -> TrackingParams:
        """The parameters the wheel limit sees: a bicycle's driven wheels share one speed.

        A bicycle has no differential steering, so its wheel speed is ``|V| / r_w``:
        the track width is taken as 0 (:func:`peak_wheel_speed`).
        """
        return self.params if self.plant == "unicycle" else replace(self.params, l=0.0)

    # -- ranges in SI ---------------------------------------------------------

    @property
    def distance_range(self) -> tuple[float, float]:
        """The distance input's universe [m]."""
        var, sig = self.fis.inputs[self.wiring.distance.index], self.wiring.distance
        return _si_range(var.lo, var.hi, sig)

    @property
    def steer_limit(self) -> float:
        """The largest ``|steering command|`` the output allows [rad or rad/s]: its
        universe, or for a Sugeno system the range of its consequents
        (:meth:`~fuzzytrack.controller.engine.Mamdani.output_bounds`)."""
        sig = self.wiring.steer
        return sig.size * max(abs(b) for b in self.fis.output_bounds(sig.index))

    @property
    def speed_limit(self) -> float:
        """The largest ``|V|`` [m/s]: ``nu_R`` for the rule, else the speed output's universe."""
        if self.wiring.speed is None:
            return self.params.nu_R
        bounds = self.fis.output_bounds(self.wiring.speed.index)
        return self.speed_size * max(abs(b) for b in bounds)

    @property
    def omega_limit(self) -> float:
        """A bound on ``|Omega_F|`` over every input [rad/s] (from the output universes)."""
        kind, top = self.wiring.steer_kind, self.steer_limit
        if kind == "heading":
            return self.params.K_omega * top
        if kind == "turn_rate":
            return top
        return self.speed_limit * math.tan(min(top, math.pi / 2)) / self.wheelbase

    @property
    def omega_span(self) -> float:
        """The width of ``Omega_F``'s possible range [rad/s], a scale for tolerances."""
        sig = self.wiring.steer
        lo, hi = self.fis.output_bounds(sig.index)
        width = sig.size * (hi - lo)
        kind = self.wiring.steer_kind
        if kind == "heading":
            return self.params.K_omega * width
        return width if kind == "turn_rate" else 2.0 * self.omega_limit


def _si_range(lo: float, hi: float, signal: Signal) -> tuple[float, float]:
    a, b = signal.to_si(lo), signal.to_si(hi)
    return float(min(a, b)), float(max(a, b))
