"""Target motions r(t) of (7): position and velocity at any times, speed bounded.

Every target is a small frozen object with

* ``position(t)`` and ``velocity(t)``: ``t`` [s] of any shape, results of shape
  ``t.shape + (2,)`` in [m] and [m/s];
* ``max_speed``: a bound on ``|r'(t)|`` [m/s] (the ``nu_T`` of (7)).

The paper's scenarios use :class:`Circle` (scenario 1), :func:`sudden_turns`
(scenario 2, a path that breaks the non-holonomic constraint) and
:class:`Spiral` (scenario 3); :class:`Stationary` is the set-point case, and
:class:`Polyline` and :class:`FunctionTarget` take a user's waypoints or
callable.  A speed parameter is the target's speed; scenarios set it to
``nu_T``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from fuzzytrack.controller.errors import ConfigError
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def _positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    value = float(value)
    ok = value >= 0.0 if allow_zero else value > 0.0
    if not (np.isfinite(value) and ok):
        need = "a finite number >= 0" if allow_zero else "a finite number > 0"
        raise ConfigError(f"target {name} = {value} must be {need}")
    return value


def _point(name: str, value: ArrayLike) -> Array:
    p = np.asarray(value, dtype=float)
    if p.shape != (2,) or not np.isfinite(p).all():
        raise ConfigError(f"target {name} must be two finite numbers (x, y) [m], got {value!r}")
    return p


def _times(t: ArrayLike) -> Array:
    return np.asarray(t, dtype=float)


def _polar(angle: Array) -> Array:
    """Unit vectors ``[cos, sin]`` with a trailing axis of 2."""
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


@dataclass(frozen=True)
class Stationary:
    """A target at rest at ``point`` [m]."""

    point: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        _point("point", self.point)

    @property
    def max_speed(self) -> float:
        return 0.0

    def position(self, t: ArrayLike) -> Array:
        return np.broadcast_to(np.asarray(self.point, float), (*_times(t).shape, 2)).copy()

    def velocity(self, t: ArrayLike) -> Array:
        return np.zeros((*_times(t).shape, 2))


@dataclass(frozen=True)
class Circle:
    """Uniform motion on a circle (scenario 1).

    ``r(t) = c + R [cos(a(t)), sin(a(t))]`` with ``a(t) = phase + s * speed / R * t``
    and ``s = +1`` counter-clockwise, ``-1`` clockwise.

    Parameters
    ----------
    center : (float, float)
        Centre ``c`` [m].
    radius : float
        ``R`` [m], > 0.
    speed : float
        Speed along the circle [m/s], >= 0.
    phase : float
        Polar angle of the start point [rad].
    clockwise : bool
        Direction of travel.
    """

    center: tuple[float, float] = (0.0, 0.0)
    radius: float = 5.0
    speed: float = 0.5
    phase: float = 0.0
    clockwise: bool = False

    def __post_init__(self) -> None:
        _point("center", self.center)
        _positive("radius", self.radius)
        _positive("speed", self.speed, allow_zero=True)

    @property
    def max_speed(self) -> float:
        return float(self.speed)

    def _angle(self, t: Array) -> Array:
        rate = (-1.0 if self.clockwise else 1.0) * self.speed / self.radius
        return self.phase + rate * t

    def position(self, t: ArrayLike) -> Array:
        return np.asarray(self.center, float) + self.radius * _polar(self._angle(_times(t)))

    def velocity(self, t: ArrayLike) -> Array:
        sign = -1.0 if self.clockwise else 1.0
        return sign * self.speed * _polar(self._angle(_times(t)) + np.pi / 2.0)


@dataclass(frozen=True)
class Spiral:
    """An expanding spiral at constant speed (scenario 3).

    The radius grows linearly, ``rho(t) = r0 + c t``, and the polar angle turns
    at the rate that keeps the speed exactly ``v``:
    ``a'(t) = sqrt(v^2 - c^2) / rho(t)``, so
    ``a(t) = phase + s sqrt(v^2 - c^2) / c * ln(rho(t) / r0)``
    (a logarithmic spiral, ``s = +1`` counter-clockwise) and
    ``r'(t) = c e_rho + rho a' e_a`` has norm ``v``.

    Parameters
    ----------
    center : (float, float)
        Centre [m].
    r0 : float
        Initial radius [m], > 0.
    radial_speed : float
        ``c`` [m/s], ``0 < c < speed``.
    speed : float
        ``v`` [m/s].
    phase : float
        Initial polar angle [rad].
    clockwise : bool
        Direction of travel.
    """

    center: tuple[float, float] = (0.0, 0.0)
    r0: float = 2.0
    radial_speed: float = 0.05
    speed: float = 0.5
    phase: float = 0.0
    clockwise: bool = False

    def __post_init__(self) -> None:
        _point("center", self.center)
        _positive("r0", self.r0)
        _positive("radial_speed", self.radial_speed)
        _positive("speed", self.speed)
        if not self.radial_speed < self.speed:
            raise ConfigError(
                f"target radial_speed = {self.radial_speed} must be below speed = "
                f"{self.speed}: the spiral's speed is fixed, its radial part cannot exceed it"
            )

    @property
    def max_speed(self) -> float:
        return float(self.speed)

    def _polar_state(self, t: Array) -> tuple[Array, Array, float]:
        c = self.radial_speed
        tangential = np.sqrt(self.speed**2 - c**2)
        rho = self.r0 + c * t
        sign = -1.0 if self.clockwise else 1.0
        angle = self.phase + sign * tangential / c * np.log(rho / self.r0)
        return rho, angle, sign * tangential

    def position(self, t: ArrayLike) -> Array:
        rho, angle, _ = self._polar_state(_times(t))
        return np.asarray(self.center, float) + rho[..., None] * _polar(angle)

    def velocity(self, t: ArrayLike) -> Array:
        _, angle, tangential = self._polar_state(_times(t))
        return self.radial_speed * _polar(angle) + tangential * _polar(angle + np.pi / 2.0)


@dataclass(frozen=True)
class Polyline:
    """Waypoints visited in order along straight segments at constant speed.

    The target leaves ``points[0]`` at ``t = 0``, reaches each next point in
    turn, and stays at the last one.  The heading jumps at every waypoint,
    which breaks the non-holonomic constraint (the paper's scenario 2).

    Parameters
    ----------
    points : sequence of (x, y)
        At least two waypoints [m]; consecutive points must differ.
    speed : float
        Speed along the segments [m/s], > 0.
    """

    points: tuple[tuple[float, float], ...]
    speed: float = 0.5

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or not np.isfinite(pts).all():
            raise ConfigError(
                f"target points must be at least two finite (x, y) pairs [m], got {self.points!r}"
            )
        if (np.linalg.norm(np.diff(pts, axis=0), axis=1) == 0.0).any():
            raise ConfigError("target points: two consecutive waypoints are equal")
        object.__setattr__(self, "points", tuple(map(tuple, pts.tolist())))
        _positive("speed", self.speed)

    @property
    def max_speed(self) -> float:
        return float(self.speed)

    @property
    def arrival_times(self) -> Array:
        """Time [s] at which each waypoint is reached, shape ``(M,)``."""
        lengths = np.linalg.norm(np.diff(np.asarray(self.points), axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(lengths) / self.speed])

    def _segment(self, t: Array) -> tuple[Array, Array, Array]:
        pts = np.asarray(self.points)
        arrive = self.arrival_times
        k = np.clip(np.searchsorted(arrive, t, side="right") - 1, 0, len(pts) - 2)
        delta = np.diff(pts, axis=0)
        unit = delta / np.linalg.norm(delta, axis=1, keepdims=True)
        moving = (t >= 0.0) & (t < arrive[-1])
        return k, unit, moving

    def position(self, t: ArrayLike) -> Array:
        t = _times(t)
        k, unit, _ = self._segment(t)
        travelled = np.clip(t, 0.0, self.arrival_times[-1]) - self.arrival_times[k]
        return np.asarray(self.points)[k] + (self.speed * travelled)[..., None] * unit[k]

    def velocity(self, t: ArrayLike) -> Array:
        k, unit, moving = self._segment(_times(t))
        return np.where(moving[..., None], self.speed * unit[k], 0.0)


def sudden_turns(
    start: tuple[float, float],
    headings: Sequence[float],
    segment_time: float,
    speed: float,
) -> Polyline:
    """Straight segments of equal duration whose headings jump (scenario 2).

    Parameters
    ----------
    start : (float, float)
        Start point [m].
    headings : sequence of float
        Heading of each segment [rad], CCW from the x axis.
    segment_time : float
        Duration of each segment [s], > 0.
    speed : float
        Target speed [m/s], > 0.

    Returns
    -------
    Polyline
        Reaches its last point after ``len(headings) * segment_time`` seconds.
    """
    _positive("segment_time", segment_time)
    _positive("speed", speed)
    if len(headings) == 0:
        raise ConfigError("sudden_turns needs at least one heading")
    steps = speed * segment_time * _polar(np.asarray(headings, dtype=float))
    points = np.vstack([_point("start", start), _point("start", start) + np.cumsum(steps, 0)])
    return Polyline(tuple(map(tuple, points.tolist())), speed)


@dataclass(frozen=True)
class FunctionTarget:
    """A user-supplied motion ``position_fn(t) -> (..., 2)``.

    Parameters
    ----------
    position_fn : callable
        Vectorised: takes times [s] of any shape, returns ``t.shape + (2,)`` [m].
    max_speed : float
        The speed bound the user asserts [m/s]; the simulator measures the
        actual speed on its time grid and warns when it exceeds ``nu_T``.
    velocity_fn : callable, optional
        Same signature, [m/s]; default: central differences of ``position_fn``
        with step ``dt``.
    dt : float
        Difference step [s].
    """

    position_fn: Callable[[Array], ArrayLike]
    max_speed: float
    velocity_fn: Callable[[Array], ArrayLike] | None = None
    dt: float = 1e-5

    def __post_init__(self) -> None:
        _positive("max_speed", self.max_speed, allow_zero=True)
        _positive("dt", self.dt)

    def position(self, t: ArrayLike) -> Array:
        t = _times(t)
        p = np.asarray(self.position_fn(t), dtype=float)
        if p.shape != (*t.shape, 2):
            raise ConfigError(
                f"target position_fn returned shape {p.shape} for times of shape {t.shape}; "
                f"expected {(*t.shape, 2)}"
            )
        return p

    def velocity(self, t: ArrayLike) -> Array:
        t = _times(t)
        if self.velocity_fn is not None:
            return np.asarray(self.velocity_fn(t), dtype=float).reshape(*t.shape, 2)
        return (self.position(t + self.dt) - self.position(t - self.dt)) / (2.0 * self.dt)


#: Any of the target motions above.
Target = Stationary | Circle | Spiral | Polyline | FunctionTarget


def observed_max_speed(target: Target, t: ArrayLike) -> float:
    """The largest ``|r'(t)|`` [m/s] over the times ``t`` (checks a user's bound)."""
    return float(np.max(np.linalg.norm(target.velocity(t), axis=-1), initial=0.0))
