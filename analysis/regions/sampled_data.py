"""The sampled-data loop (20): its one-period map and a certificate of its region.

The robot runs the Euler step (20) with period ``T``: the controller reads the true
``(d, phi)`` of (11) at the start of a period, its commands ``(V, Omega)`` (after the
wheel-speed limit of (1)-(2), as :meth:`TrackingController.command` applies it) are held
over the period, and the robot moves ``V T`` along its heading ``theta(k)`` and then turns
by ``Omega T``.  Over the same period the target moves by a displacement ``w``.

**The one-period map.**  In the line-of-sight frame at the start of the period (first
axis from the robot to the target, second axis to its left, so that the target is at
``(d, 0)`` and the robot's heading is ``(cos phi, -sin phi)``, docs/design.md), the
target's position relative to the robot after the period is ``(d + u_par, u_perp)`` with
the relative displacement

    u_par  = w_par  - V T cos(phi),
    u_perp = w_perp + V T sin(phi).

Hence, with ``d+ = sqrt((d + u_par)^2 + u_perp^2)``, the increments of (11) are

    Delta d   = d+ - d = (2 d u_par + u_par^2 + u_perp^2) / (d+ + d),
    Delta phi = atan2(u_perp, d + u_par) - Omega T,

(the line of sight turns by the angle of ``(d + u_par, u_perp)``, the heading by
``Omega T`` of (20)), and ``phi+ = wrap(phi + Delta phi)`` (:func:`one_period`).  Written
as increments, nothing cancels when ``T`` is small.  For ``W = phi^2/2 + lambda (d -
d_s)^2/2`` the change over the period is, exactly,

    Delta W = phi Delta phi + Delta phi^2 / 2 + lambda ((d - d_s) Delta d + Delta d^2 / 2)

(``phi Delta phi + Delta phi^2/2 + lambda Delta d`` for the paper's ``V_L``), with the
wrapped increment ``wrap(phi + Delta phi) - phi``; the unwrapped one gives an upper
bound, since ``|wrap(x)| <= |x|``.

**Admissible target motion.**  ``"disc"``: ``|w| <= nu_T T`` (every target of speed at
most ``nu_T``, (7)); ``"box"``: ``|w_par|, |w_perp| <= nu_T T`` in the line-of-sight
frame of the period's start (a superset of the disc, as the continuous box model is of
its disc).

**The certificate** (:func:`certify_sampled`).  The branch and bound of
:func:`fuzzytrack.analysis.regions.certify.certify` proves, with :class:`SampledLoop` as
its decrease, ``Delta W <= -delta_B < 0`` on boxes ``B`` of ``(d, phi)`` for every
admissible ``w`` (outward-rounded interval arithmetic: ``Omega_F`` and ``V`` enclosed over
the box, the wheel limit applied to the enclosures, the disc covered by the bounding boxes
of :data:`DEFAULT_SECTORS` sectors), and the levels ``b* < c*`` follow from the boxes not
proven as in continuous time (:func:`fuzzytrack.analysis.regions.levels.level_gap`).  In
discrete time a point of ``{W <= b*}`` can jump above ``b*`` in one period:
:func:`jump_bound` encloses ``W + Delta W`` over ``{W <= b*}`` (the boxes meeting it and
the excluded neighbourhood, bisected down to the minimum widths where it matters) to get
``c_bar``.

*Theorem.*  Let ``m = max(b*, c_bar) < c*`` and ``delta = min_B delta_B > 0`` over the
proven boxes meeting the annulus ``{b* < W < c*}``.  For the loop (20) with period ``T``,
noise-free measurements, the controller's real-arithmetic commands (with the wheel limit
if ``wheel_limit``) and any sequence of admissible target displacements:

1. for every ``c`` in ``[m, c*)`` the set ``{W <= c}`` (inside the domain, as ``c* <=``
   the level cap) is forward invariant: from ``W <= b*`` the next value is at most
   ``c_bar <= c``, from ``b* < W <= c`` it is smaller than ``W``;
2. every trajectory starting in ``{W < c*}`` has ``W <= b*`` after at most
   ``ceil((W(0) - b*) / delta)`` periods (``W`` drops by at least ``delta`` per period in
   the annulus), and ``W <= m`` from then on (by 1. with ``c = m``).

So ``{W < c*}`` is a region of attraction of the sampled loop, and ``{W <= m}`` its
ultimate bound; :meth:`SampledCertificate.band` turns ``m`` into a band on ``d`` and
``phi``.  Nothing is claimed when ``m >= c*`` or no annulus is proven
(:attr:`SampledCertificate.exists` is False).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import (
    DEFAULT_INITIAL_WIDTH,
    DEFAULT_MAX_BOXES,
    DEFAULT_MIN_WIDTH,
    PROVEN,
    Boxes,
    Certificate,
    Outputs,
    certify,
    enclose_outputs,
)
from fuzzytrack.analysis.regions.interval import (
    Interval,
    clip,
    down,
    iabs,
    iatan2,
    icos,
    isin,
    isqrt,
    sqr,
    up,
)
from fuzzytrack.analysis.regions.levels import GAP_TOLERANCE, Domain, band
from fuzzytrack.analysis.simulation.sensing import wrap_angle
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController, TrackingParams
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DEFAULT_BOUNDARY_POINTS",
    "DEFAULT_SECTORS",
    "ENCLOSE_CHUNK",
    "JumpBound",
    "SampledCertificate",
    "SampledLoop",
    "boundary_displacements",
    "certify_sampled",
    "check_period",
    "delta_w",
    "delta_w_range",
    "displacement_boxes",
    "increments",
    "jump_bound",
    "limited_commands",
    "one_period",
]

Array = NDArray[np.float64]

#: Sectors whose bounding boxes cover the disc of target displacements.
DEFAULT_SECTORS = 64
#: Displacements on the boundary of the admissible set tried at a point (counterexamples).
DEFAULT_BOUNDARY_POINTS = 64
#: Elements (boxes x displacement boxes) enclosed at once by :meth:`SampledLoop.enclose`.
ENCLOSE_CHUNK = 1 << 18


def check_period(T: float) -> float:
    """``T`` as a float if it is a positive, finite sampling period.

    Parameters
    ----------
    T : float
        Sampling period [s].

    Returns
    -------
    float
        ``T`` [s].

    Raises
    ------
    ConfigError
        If ``T`` is not a number, not finite or not positive.
    """
    try:
        value = float(T)
    except (TypeError, ValueError):
        raise ConfigError(f"sampling period T must be a number [s], got {T!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ConfigError(f"sampling period T = {value} s must be positive and finite")
    return value


# --- the exact map (points) ----------------------------------------------------------------


def increments(
    d: ArrayLike,
    phi: ArrayLike,
    V: ArrayLike,
    Omega: ArrayLike,
    w_par: ArrayLike,
    w_perp: ArrayLike,
    T: float,
) -> tuple[Array, Array]:
    """The increments ``(Delta d, Delta phi)`` of one period of (20) (module docstring).

    Parameters
    ----------
    d, phi : array_like
        Distance [m] (> 0) and line-of-sight angle [rad] at the period's start.
    V, Omega : array_like
        The applied commands [m/s, rad/s], held over the period.
    w_par, w_perp : array_like
        The target's displacement over the period along and across (to the left of)
        the line of sight [m].
    T : float
        Sampling period [s].

    Returns
    -------
    delta_d, delta_phi : ndarray
        [m, rad], of the broadcast shape; ``Delta phi`` unwrapped (``phi + Delta phi``
        may leave ``(-pi, pi]``).
    """
    d, phi = np.asarray(d, dtype=float), np.asarray(phi, dtype=float)
    step = np.asarray(V, dtype=float) * T
    u_par = np.asarray(w_par, dtype=float) - step * np.cos(phi)
    u_perp = np.asarray(w_perp, dtype=float) + step * np.sin(phi)
    ahead = d + u_par
    d_next = np.hypot(ahead, u_perp)
    delta_d = (2.0 * d * u_par + u_par * u_par + u_perp * u_perp) / (d_next + d)
    delta_phi = np.arctan2(u_perp, ahead) - np.asarray(Omega, dtype=float) * T
    return delta_d, delta_phi


def one_period(
    d: ArrayLike,
    phi: ArrayLike,
    V: ArrayLike,
    Omega: ArrayLike,
    w_par: ArrayLike,
    w_perp: ArrayLike,
    T: float,
) -> tuple[Array, Array]:
    """``(d, phi)`` of (11) after one period of (20): ``(d + Delta d, wrap(phi + Delta phi))``.

    Parameters
    ----------
    d, phi : array_like
        Distance [m] (> 0) and line-of-sight angle [rad] at the period's start.
    V, Omega : array_like
        The applied commands [m/s, rad/s], held over the period.
    w_par, w_perp : array_like
        The target's displacement along and across the line of sight [m].
    T : float
        Sampling period [s].

    Returns
    -------
    d_next, phi_next : ndarray
        [m, rad], ``phi_next`` in ``(-pi, pi]``.
    """
    delta_d, delta_phi = increments(d, phi, V, Omega, w_par, w_perp, T)
    return np.asarray(d, dtype=float) + delta_d, wrap_angle(np.asarray(phi) + delta_phi)


def delta_w(
    candidate: Candidate, d: ArrayLike, phi: ArrayLike, delta_d: ArrayLike, delta_phi: ArrayLike
) -> Array:
    """The candidate's change over a period from the increments (module docstring).

    Parameters
    ----------
    candidate : Candidate
    d, phi : array_like
        The state at the period's start [m, rad].
    delta_d, delta_phi : array_like
        Its increments [m, rad] (pass the wrapped ``wrap(phi + Delta phi) - phi`` for
        the exact change, the unwrapped one for an upper bound).

    Returns
    -------
    ndarray
        ``W(d + Delta d, phi + Delta phi) - W(d, phi)`` [-], of the broadcast shape.
    """
    phi, dp, dd = (np.asarray(x, dtype=float) for x in (phi, delta_phi, delta_d))
    turn = phi * dp + 0.5 * dp * dp
    if candidate.name == "corrected":
        e = np.asarray(d, dtype=float) - candidate.params.d_s
        return turn + candidate.lam * (e * dd + 0.5 * dd * dd)
    return turn + candidate.lam * dd


def boundary_displacements(
    model: str, radius: float, n: int = DEFAULT_BOUNDARY_POINTS
) -> tuple[Array, Array]:
    """Admissible displacements on the boundary of the set, and no displacement.

    Parameters
    ----------
    model : {"box", "disc"}
    radius : float
        ``nu_T T`` [m].
    n : int
        Points on the boundary, a relative ``2^-48`` inside it (the box's corners are
        among them when ``n % 8 == 0``).

    Returns
    -------
    w_par, w_perp : ndarray, shape (n + 1,)
        [m], the last one ``(0, 0)``.
    """
    angle = 2.0 * np.pi * np.arange(n) / n
    c, s = np.cos(angle), np.sin(angle)
    if model == "box":  # the square's boundary along the same rays
        scale_ = 1.0 / np.maximum(np.abs(c), np.abs(s))
        c, s = np.clip(c * scale_, -1.0, 1.0), np.clip(s * scale_, -1.0, 1.0)
    inner = radius * (1.0 - 2.0**-48)  # just inside, so that rounding never leaves the set
    return np.append(inner * c, 0.0), np.append(inner * s, 0.0)


# --- enclosures (boxes) --------------------------------------------------------------------


def displacement_boxes(model: str, radius: float, sectors: int) -> tuple[Interval, Interval]:
    """Boxes of ``(w_par, w_perp)`` whose union contains every admissible displacement.

    Parameters
    ----------
    model : {"box", "disc"}
    radius : float
        ``nu_T T`` [m].
    sectors : int
        The disc is covered by the bounding boxes of this many equal sectors.

    Returns
    -------
    w_par, w_perp : Interval, shape (K,)
        [m]; ``K = 1`` for the box model.
    """
    r = Interval(np.zeros(1), np.full(1, up(radius)))
    if model == "box":
        side = Interval(-r.hi, r.hi)
        return side, side
    edges = 2.0 * np.pi * np.arange(sectors + 1) / sectors
    arc = Interval(edges[:-1], edges[1:])
    return r * icos(arc), r * isin(arc)


def _factor(den: Interval, c: Interval) -> Interval:
    """The range of ``min(1, c / den)`` for ``den >= 0`` (1 where ``den`` is 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(den.hi > 0.0, np.minimum(1.0, down(c.lo / den.hi)), 1.0)
        hi = np.where(den.lo > 0.0, np.minimum(1.0, up(c.hi / den.lo)), 1.0)
    return Interval(lo, hi)


def _limited(x: Interval, y: Interval, c: Interval) -> Interval:
    """The range of ``x min(1, c / (|x| + y))`` over boxes, ``y >= 0``.

    The function increases with ``x``; with ``y`` it decreases where ``x >= 0`` and
    increases where ``x <= 0``: its extremes are at two corners of the box.
    """
    x_hi, x_lo = Interval.point(x.hi), Interval.point(x.lo)
    y_for_hi = np.where(x.hi >= 0.0, y.lo, y.hi)
    y_for_lo = np.where(x.lo >= 0.0, y.hi, y.lo)
    hi = x_hi * _factor(iabs(x_hi) + y_for_hi, c)
    lo = x_lo * _factor(iabs(x_lo) + y_for_lo, c)
    return Interval(lo.lo, hi.hi)


def limited_commands(
    V: Interval, Omega: Interval, params: TrackingParams
) -> tuple[Interval, Interval]:
    """Enclosures of the commands after the wheel limit, from enclosures before it.

    The limit of :func:`fuzzytrack.controller.tracking.saturate_wheels`: both wheel
    speeds of (1)-(2) scaled by ``s = min(1, omega_max r_w / (|V| + |Omega| l / 2))``, so
    ``V' = V s`` and ``Omega' = Omega s``.  Each is monotone in each argument on the
    pieces of constant sign (:func:`_limited`), so the enclosure is the range of the
    box's corners, outward rounded.

    Parameters
    ----------
    V, Omega : Interval, shape (N,)
        The commands before the limit [m/s, rad/s].
    params : TrackingParams
        ``r_w``, ``l`` and ``wheel_speed_max`` (``inf``: no limit).

    Returns
    -------
    V, Omega : Interval, shape (N,)
        The commands the wheels follow [m/s, rad/s].
    """
    limit = params.wheel_speed_max
    if not math.isfinite(limit):
        return V, Omega
    c = Interval(down(limit * params.r_w), up(limit * params.r_w))
    half = 0.5 * params.l
    turn = Omega * half  # a wheel's ground speed from the turn [m/s]
    v_out = _limited(V, iabs(turn), c)
    if half > 0.0:
        return v_out, _limited(turn, iabs(V), c) / half
    return v_out, Omega * _factor(iabs(V), c)


def delta_w_range(
    candidate: Candidate,
    d: Interval,
    phi: Interval,
    V: Interval,
    Omega: Interval,
    w_par: Interval,
    w_perp: Interval,
    T: float,
) -> Interval:
    """Enclosure of ``Delta W`` over boxes of state, commands and displacement.

    The natural interval extension of the module docstring's increments, outward
    rounded; the unwrapped ``Delta phi`` (an upper bound).  Where ``d + u_par`` may be
    ``<= 0`` (the robot may reach or pass the target, where ``phi+`` is undefined) the
    upper bound is ``inf``.

    Parameters
    ----------
    candidate : Candidate
    d, phi : Interval, shape (N,)
        The state [m, rad].
    V, Omega : Interval, shape (N,)
        The applied commands [m/s, rad/s].
    w_par, w_perp : Interval
        The target's displacement [m], broadcast against the state.
    T : float
        Sampling period [s].

    Returns
    -------
    Interval, shape (N,)
        Contains ``Delta W`` [-] at every point of the boxes.
    """
    step = V * T
    u_par = w_par - step * icos(phi)
    u_perp = w_perp + step * isin(phi)
    ahead = d + u_par
    d_next = isqrt(sqr(ahead) + sqr(u_perp))
    dd = (2.0 * d * u_par + sqr(u_par) + sqr(u_perp)) / (d_next + d)
    dp = iatan2(u_perp, ahead) - Omega * T
    turn = phi * dp + 0.5 * sqr(dp)
    if candidate.name == "corrected":
        e = d - candidate.params.d_s
        out = turn + candidate.lam * (e * dd + 0.5 * sqr(dd))
    else:
        out = turn + candidate.lam * dd
    return Interval(out.lo, np.where(ahead.lo > 0.0, out.hi, np.inf))


@dataclass(frozen=True)
class SampledLoop:
    """One period of the loop (20) as the decrease :func:`certify` proves negative.

    Parameters
    ----------
    T : float
        Sampling period [s].
    wheel_limit : bool
        Apply the controller's wheel-speed limit as the simulator does (else the
        commands as the controller computes them, for a robot without a limit).
    sectors : int
        Sectors covering the disc of displacements (:func:`displacement_boxes`).
    boundary_points : int
        Displacements tried at a point (:func:`boundary_displacements`).
    """

    T: float
    wheel_limit: bool = True
    sectors: int = DEFAULT_SECTORS
    boundary_points: int = DEFAULT_BOUNDARY_POINTS

    def __post_init__(self) -> None:
        object.__setattr__(self, "T", check_period(self.T))
        for name in ("sectors", "boundary_points"):
            value = getattr(self, name)
            if not (isinstance(value, int | np.integer) and value >= 1):
                raise ConfigError(f"{name} must be a positive integer, got {value!r}")

    def radius(self, candidate: Candidate) -> float:
        """The largest target displacement per period, ``nu_T T`` [m]."""
        return candidate.params.nu_T * self.T

    def commands(
        self, controller: TrackingController, candidate: Candidate, boxes: Boxes, outputs: Outputs
    ) -> tuple[Interval, Interval]:
        """Enclosures of the applied ``(V, Omega)`` over the boxes [m/s, rad/s]."""
        p = candidate.params
        if outputs.velocity is None:
            V = clip((boxes.d - p.d_s) / p.b, -1.0, 1.0) * p.nu_R
        else:
            V = outputs.velocity
        if not self.wheel_limit:
            return V, outputs.omega
        return limited_commands(V, outputs.omega, controller.wheel_params)

    def enclose(
        self,
        controller: TrackingController,
        candidate: Candidate,
        boxes: Boxes,
        outputs: Outputs,
    ) -> Interval:
        """Enclosure of ``sup_w Delta W`` on each box (over every admissible ``w``), shape (N,).

        The boxes against the displacement boxes as one ``(N, K)`` array, in chunks of
        at most :data:`ENCLOSE_CHUNK` elements.
        """
        V, Omega = self.commands(controller, candidate, boxes, outputs)
        w_par, w_perp = displacement_boxes(
            candidate.disturbance, self.radius(candidate), self.sectors
        )
        lo, hi = np.empty(len(boxes)), np.empty(len(boxes))
        rows = max(1, ENCLOSE_CHUNK // w_par.lo.size)
        for start in range(0, len(boxes), rows):
            cut = slice(start, start + rows)
            d, phi, v, omega = (x[cut][:, None] for x in (boxes.d, boxes.phi, V, Omega))
            part = delta_w_range(candidate, d, phi, v, omega, w_par, w_perp, self.T)
            lo[cut], hi[cut] = part.lo.max(axis=1), part.hi.max(axis=1)
        return Interval(lo, hi)

    def at(self, controller: TrackingController, candidate: Candidate, d, phi) -> Array:
        """The largest exact ``Delta W`` over :func:`boundary_displacements` at points.

        A lower bound of ``sup_w Delta W``: a value ``>= 0`` is a real counterexample.
        The commands are the engine's (after the wheel limit if ``wheel_limit``).
        """
        d, phi = np.broadcast_arrays(np.asarray(d, dtype=float), np.asarray(phi, dtype=float))
        if self.wheel_limit:
            V, Omega = controller.command(d, phi)
        else:
            V, Omega = controller.velocity(d, phi), controller.omega(d, phi)
        w_par, w_perp = boundary_displacements(
            candidate.disturbance, self.radius(candidate), self.boundary_points
        )
        col = (np.asarray(x, dtype=float)[..., None] for x in (d, phi, V, Omega))
        d_, phi_, V_, Omega_ = col
        dd, dp = increments(d_, phi_, V_, Omega_, w_par, w_perp, self.T)
        wrapped = wrap_angle(phi_ + dp) - phi_
        return delta_w(candidate, d_, phi_, dd, wrapped).max(axis=-1)


# --- the certificate -------------------------------------------------------------------------


def _excluded(domain: Domain, candidate: Candidate) -> Boxes:
    """The excluded neighbourhood as a batch of at most one box."""
    box = domain.excluded_box(candidate)
    if box is None:
        return Boxes(Interval(np.empty(0), np.empty(0)), Interval(np.empty(0), np.empty(0)))
    (d_lo, d_hi), (p_lo, p_hi) = box
    return Boxes(
        Interval(np.array([d_lo]), np.array([d_hi])), Interval(np.array([p_lo]), np.array([p_hi]))
    )


def _join(a: Boxes, b: Boxes) -> Boxes:
    return Boxes(
        Interval(np.concatenate([a.d.lo, b.d.lo]), np.concatenate([a.d.hi, b.d.hi])),
        Interval(np.concatenate([a.phi.lo, b.phi.lo]), np.concatenate([a.phi.hi, b.phi.hi])),
    )


@dataclass(frozen=True)
class JumpBound:
    """An upper bound ``c_bar`` of ``W`` one period after any point of ``{W <= level}``.

    Attributes
    ----------
    level : float
        The sublevel ``b*`` [-].
    bound : float
        ``c_bar``: ``W(x+) <= bound`` for every ``x`` with ``W(x) <= level`` and every
        admissible displacement (``inf`` if not bounded: a box where the outputs may not
        fire, or where the robot may reach the target).
    boxes : int
        Boxes enclosed.
    """

    level: float
    bound: float
    boxes: int


def jump_bound(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    cert: Certificate,
    loop: SampledLoop,
    level: float,
    min_width: tuple[float, float],
) -> JumpBound:
    """Enclose ``W + Delta W`` over ``{W <= level}`` (module docstring).

    The boxes of ``cert`` that meet ``{W <= level}``, and the excluded neighbourhood,
    are enclosed; a box whose bound exceeds ``level`` is bisected (its halves that
    leave ``{W <= level}`` dropped) until it reaches ``min_width``.

    Parameters
    ----------
    controller : TrackingController
    candidate : Candidate
    domain : Domain
    cert : Certificate
        The branch and bound of ``loop``: its boxes tile the domain minus the exclusion.
    loop : SampledLoop
    level : float
        ``b*`` [-].
    min_width : (float, float)
        Smallest boxes (d [m], phi [rad]).

    Returns
    -------
    JumpBound
    """
    frontier = _join(cert.boxes.take(cert.value.lo <= level), _excluded(domain, candidate))
    bound, count = -math.inf, 0
    while len(frontier):
        value = candidate.value_range(frontier.d, frontier.phi)
        frontier = frontier.take(value.lo <= level)
        value = value[value.lo <= level]
        if not len(frontier):
            break
        outputs = enclose_outputs(controller, frontier)
        count += len(frontier)
        after = value + loop.enclose(controller, candidate, frontier, outputs)
        top = np.where(outputs.fires, after.hi, np.inf)
        small = ((frontier.d.hi - frontier.d.lo) <= min_width[0]) & (
            (frontier.phi.hi - frontier.phi.lo) <= min_width[1]
        )
        done = (top <= level) | small
        if done.any():
            bound = max(bound, float(top[done].max()))
        frontier = frontier.take(~done).split(min_width)
    return JumpBound(float(level), bound, count)


@dataclass(frozen=True)
class SampledCertificate:
    """The outcome of :func:`certify_sampled` (the theorem of the module docstring).

    Attributes
    ----------
    certificate : Certificate
        The branch and bound of ``Delta W`` (its ``vdot`` are enclosures of
        ``sup_w Delta W`` per box [-], its levels ``b*`` and ``c*``).
    T : float
        Sampling period [s].
    wheel_limit : bool
        Whether the wheel-speed limit was applied.
    jump : JumpBound or None
        ``c_bar`` over ``{W <= b*}``; None without an annulus.
    least_decrease : float or None
        ``delta``: ``Delta W <= -delta`` on the annulus ``{b* < W < c*}`` [-].
    stats : dict
        ``seconds`` [s] and the branch and bound's statistics.
    """

    certificate: Certificate
    T: float
    wheel_limit: bool
    jump: JumpBound | None
    least_decrease: float | None
    stats: dict = field(default_factory=dict)

    @property
    def candidate(self) -> Candidate:
        return self.certificate.candidate

    @property
    def roa_level(self) -> float | None:
        """``c*`` [-] if the certificate exists."""
        return self.certificate.levels.roa_level if self.exists else None

    @property
    def ultimate_bound(self) -> float | None:
        """``m = max(b*, c_bar)`` [-] if the certificate exists."""
        if not self.exists:
            return None
        return max(self.certificate.levels.ultimate_bound, self.jump.bound)

    @property
    def exists(self) -> bool:
        """True if an annulus is proven and ``max(b*, c_bar) < c*``."""
        levels = self.certificate.levels
        if not levels.exists or self.jump is None or self.least_decrease is None:
            return False
        top = max(levels.ultimate_bound, self.jump.bound)
        return top < levels.roa_level * (1.0 - GAP_TOLERANCE)

    def band(self) -> dict | None:
        """:func:`fuzzytrack.analysis.regions.levels.band` of the ultimate bound, or None."""
        m = self.ultimate_bound
        return None if m is None else band(self.candidate, m)

    def roa_band(self) -> dict | None:
        """:func:`fuzzytrack.analysis.regions.levels.band` of ``c*``, or None."""
        c = self.roa_level
        return None if c is None else band(self.candidate, c)


def _least_decrease(cert: Certificate) -> float | None:
    """``delta`` over the proven boxes meeting the annulus (None without an annulus)."""
    levels = cert.levels
    if not levels.exists:
        return None
    meets = (cert.value.hi > levels.ultimate_bound) & (cert.value.lo < levels.roa_level)
    proven = cert.mask(PROVEN) & meets
    if not proven.any():
        return None
    return float(-cert.vdot.hi[proven].max())


def certify_sampled(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    T: float,
    *,
    wheel_limit: bool = True,
    sectors: int = DEFAULT_SECTORS,
    min_width: tuple[float, float] = DEFAULT_MIN_WIDTH,
    initial_width: tuple[float, float] = DEFAULT_INITIAL_WIDTH,
    refine_levels: tuple[float, float] | None = None,
    max_boxes: int = DEFAULT_MAX_BOXES,
    levels_only: bool = True,
    progress: Callable[[float, str], None] | None = None,
) -> SampledCertificate:
    """Certify the region of the sampled-data loop (20) with period ``T``.

    Parameters
    ----------
    controller : TrackingController
        The fuzzy controller (enclosable, as for :func:`certify`).
    candidate : Candidate
        The candidate, its weight, and the admissible target motion
        (``candidate.disturbance``, ``params.nu_T``).
    domain : Domain
    T : float
        Sampling period [s], > 0.
    wheel_limit : bool
        Apply the controller's wheel-speed limit (as the simulator does).
    sectors : int
        Sectors covering the disc of displacements.
    min_width, initial_width, refine_levels, max_boxes, levels_only, progress
        As for :func:`fuzzytrack.analysis.regions.certify.certify` (``levels_only``
        is on by default: only the levels are wanted).

    Returns
    -------
    SampledCertificate

    Raises
    ------
    ConfigError
        ``T`` not positive and finite, bad widths or sectors.
    """
    start = time.perf_counter()
    loop = SampledLoop(T, wheel_limit, sectors)
    cert = certify(
        controller, candidate, domain, min_width=min_width, initial_width=initial_width,
        refine_levels=refine_levels, max_boxes=max_boxes, levels_only=levels_only,
        progress=progress, decrease=loop,
    )  # fmt: skip
    levels = cert.levels
    jump = None
    if levels.exists:
        jump = jump_bound(
            controller, candidate, domain, cert, loop, levels.ultimate_bound,
            tuple(cert.stats["min_width"]),
        )  # fmt: skip
    stats = {**cert.stats, "seconds": time.perf_counter() - start}
    return SampledCertificate(cert, loop.T, wheel_limit, jump, _least_decrease(cert), stats)
