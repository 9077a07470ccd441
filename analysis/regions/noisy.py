"""The certified tier with bounded measurement errors: the controller sees a noisy ``(d, phi)``.

The robot measures ``d_m = max(d + e_d, 0)`` and ``phi_m = wrap(phi + e_phi)`` (wrapped
into ``(-pi, pi]``), as :class:`fuzzytrack.analysis.simulation.sensing.NoiseModel` applies
its noise, with errors bounded by a relative and an absolute part
(:class:`MeasurementError`),

    |e_d|   <= f_d   |d|   + a_d,
    |e_phi| <= f_phi |phi| + a_phi,

the paper's distance-dependent noise of scenario 3 being ``f_d = f_phi = f`` (uniform
noise of amplitude ``f``), ``a = 0``.  The controller computes ``Omega_F`` and ``V`` at
the measurement, the dynamics (12), (16) move the *true* state, so along a trajectory

    dW/dt = dW/dt (d, phi; Omega_F(d_m, phi_m), V(d_m, phi_m), w),

with ``w`` the target's velocity.  Let ``M(d, phi)`` be the set of admissible
measurements at ``(d, phi)``.  If on a region ``A`` of true states

    sup { dW/dt (d, phi; Omega_F(m), V(m), w) : m in M(d, phi), w admissible } < 0,    (N)

then ``W`` decreases along every trajectory in ``A`` whatever the errors (any signal with
values in ``M``) and the target's motion: the levels ``b* < c*`` of
:func:`fuzzytrack.analysis.regions.levels.level_gap` over the boxes where (N) is not
proven give an ultimate bound ``{W <= b*}`` and a region of attraction ``{W < c*}`` of the
noisy loop, an ISS-style statement with the error bound as the input's size.

**The enclosure** (:class:`NoisyDecrease`).  For a box ``B = [d] x [phi]`` the set
``M(B)`` of all measurements of its points lies in a box ``[d_m] x [phi_m]``
(:meth:`MeasurementError.measured_distance`, :meth:`MeasurementError.measured_angle`):
``d + f d u`` is monotone in ``d`` for fixed ``u``, so
``[d_m] = [max(min(d_lo (1 - f), d_hi (1 - f)) - a, 0), d_hi (1 + f) + a]``;
``phi - f |phi|`` is concave and ``phi + f |phi|`` convex, so their extremes over
``[phi]`` are at its ends, and the raw range ``[L, H]`` of ``phi + e_phi`` is wrapped into
one or two pieces of ``[-pi, pi]`` (the whole circle if ``H - L >= 2 pi``), all outward
rounded.  ``Omega_F`` and ``V`` (the velocity rule at ``[d_m]``, or the fuzzy speed
output) are enclosed over that box (:func:`fuzzytrack.analysis.regions.enclosure.enclose_omega`
and :func:`~fuzzytrack.analysis.regions.enclosure.enclose_velocity`, which clip the inputs
to their universes as the engine clips them; the hull over the pieces), and the decrease
of the loop (the continuous ``dW/dt`` of
:class:`fuzzytrack.analysis.regions.certify.ContinuousDecrease`, or any other
:class:`~fuzzytrack.analysis.regions.certify.Decrease` taking output enclosures, such as
one period of the sampled loop,
:class:`fuzzytrack.analysis.regions.sampled_data.SampledLoop`) is enclosed with the true
box in the dynamics and these output enclosures.  It contains the left side of (N) at every
point of ``B``, so a negative upper bound proves (N) on ``B``; a box is proven only where
every output surely fires over the measured box.  With a zero bound ``M(B) = B`` and the
enclosures :func:`~fuzzytrack.analysis.regions.certify.certify` passes (over ``B``, met
with the parent box's) are used as they are: the certificate is exactly the noise-free one.

At points the decrease is evaluated at the extreme and zero errors
(:func:`extreme_measurements`, exact engine, the largest value): admissible, so a value
``>= 0`` is a real counterexample of (N).  For a decrease other than the continuous one
the noise-free measurement is used (the inner decrease's own point values).

:func:`certify_sampled_noisy` does the same for the sampled-data loop (20): the decrease
over a period and the jump bound of its theorem, both over every measurement.

:func:`noise_curve` runs the certificate over a range of amplitudes and reports the
certified bands against them (:class:`NoiseCurve`) and the amplitude from which the band
no longer keeps ``d`` above a minimum distance.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from fuzzytrack.analysis import palette
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import (
    CONTINUOUS,
    PROVEN,
    Boxes,
    Certificate,
    ContinuousDecrease,
    Decrease,
    Outputs,
    certify,
)
from fuzzytrack.analysis.regions.enclosure import Enclosure, enclose_omega, enclose_velocity
from fuzzytrack.analysis.regions.interval import Interval, down, hull, up
from fuzzytrack.analysis.regions.levels import Domain, Levels, band
from fuzzytrack.analysis.regions.sampled_data import SampledCertificate, SampledLoop, jump_bound
from fuzzytrack.analysis.simulation.sensing import wrap_angle
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

TWO_PI = 2.0 * math.pi
#: Widening [rad] of an angle range shifted by a multiple of ``2 pi`` (covers the
#: rounding of ``2 pi k`` and of the shift, for ``|k|`` up to about ``10^3``).
SHIFT_PAD = 1e-12
#: Widening of a measured distance range, relative to the box's largest distance: holds the
#: simulator's floating-point ``max(d + f d u, 0)`` too (a few ulps of ``d``).
DISTANCE_PAD_RELATIVE = 8.0 * np.finfo(float).eps
#: Widening [rad] of a measured angle range: holds the simulator's floating-point
#: ``wrap(phi + f |phi| u)`` too (its wrap rounds to about an ulp of ``pi``).
ANGLE_PAD = 8.0 * np.finfo(float).eps * math.pi
#: The relative amplitudes of the default curve (fractions of ``d`` and ``|phi|``).
DEFAULT_FRACTIONS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.5)


def _check_amplitude(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ConfigError(f"measurement error {name} = {value} must be a finite number >= 0")
    return value


@dataclass(frozen=True)
class MeasurementError:
    """A bound on the measurement errors: ``|e| <= relative |value| + absolute``.

    Parameters
    ----------
    relative_d : float
        Fraction of the true ``d`` (0.5 = 50 %) [-].
    relative_phi : float
        Fraction of the true ``|phi|`` [-].
    absolute_d : float
        Absolute part on ``d`` [m].
    absolute_phi : float
        Absolute part on ``phi`` [rad].
    """

    relative_d: float = 0.0
    relative_phi: float = 0.0
    absolute_d: float = 0.0
    absolute_phi: float = 0.0

    def __post_init__(self) -> None:
        for name in ("relative_d", "relative_phi", "absolute_d", "absolute_phi"):
            object.__setattr__(self, name, _check_amplitude(name, getattr(self, name)))

    @classmethod
    def relative(cls, fraction: float) -> MeasurementError:
        """The paper's law: the same fraction of ``d`` and ``|phi|`` (uniform ``NoiseModel``)."""
        return cls(relative_d=fraction, relative_phi=fraction)

    @classmethod
    def absolute(cls, d: float, phi: float) -> MeasurementError:
        """``|e_d| <= d`` [m] and ``|e_phi| <= phi`` [rad]."""
        return cls(absolute_d=d, absolute_phi=phi)

    def scaled(self, factor: float) -> MeasurementError:
        """Every part times ``factor >= 0``."""
        factor = _check_amplitude("scale", factor)
        return MeasurementError(
            self.relative_d * factor,
            self.relative_phi * factor,
            self.absolute_d * factor,
            self.absolute_phi * factor,
        )

    @property
    def d_is_zero(self) -> bool:
        return self.relative_d == 0.0 and self.absolute_d == 0.0

    @property
    def phi_is_zero(self) -> bool:
        return self.relative_phi == 0.0 and self.absolute_phi == 0.0

    @property
    def is_zero(self) -> bool:
        return self.d_is_zero and self.phi_is_zero

    def bound_d(self, d: ArrayLike) -> Array:
        """The largest ``|e_d|`` at true distances ``d`` [m] (rounded, not an enclosure)."""
        return self.relative_d * np.abs(np.asarray(d, dtype=float)) + self.absolute_d

    def bound_phi(self, phi: ArrayLike) -> Array:
        """The largest ``|e_phi|`` at true angles ``phi`` [rad] (rounded, not an enclosure)."""
        return self.relative_phi * np.abs(np.asarray(phi, dtype=float)) + self.absolute_phi

    def measured_distance(self, d: Interval) -> Interval:
        """A box containing every measured ``d_m = max(d + e_d, 0)`` over boxes of ``d``.

        Parameters
        ----------
        d : Interval, shape (N,)
            True distances [m], ``d.lo >= 0``.

        Returns
        -------
        Interval, shape (N,)
            ``[max(min(lo (1 - f), hi (1 - f)) - a, 0), hi (1 + f) + a]`` outward rounded
            and widened by :data:`DISTANCE_PAD_RELATIVE` [m]; ``d`` itself for a zero bound.
        """
        if self.d_is_zero:
            return d
        f, a = self.relative_d, self.absolute_d
        pad = DISTANCE_PAD_RELATIVE * np.abs(d.hi)
        low = np.minimum(down(d.lo * (1.0 - f)), down(d.hi * (1.0 - f)))
        return Interval(np.maximum(down(low - a) - pad, 0.0), up(up(d.hi * (1.0 + f)) + a) + pad)

    def measured_angle(self, phi: Interval) -> tuple[Interval, Interval, NDArray[np.bool_]]:
        """Boxes containing every measured ``phi_m = wrap(phi + e_phi)`` over boxes of ``phi``.

        Parameters
        ----------
        phi : Interval, shape (N,)
            True angles [rad].

        Returns
        -------
        main : Interval, shape (N,)
            The piece of the wrapped range holding its start [rad], inside ``[-pi, pi]``
            (the raw range is widened by :data:`ANGLE_PAD`); ``phi`` itself for a zero
            bound.
        extra : Interval, shape (N,)
            The piece past ``pi``, wrapped to ``[-pi, ...]`` (meaningful where ``wraps``).
        wraps : ndarray of bool, shape (N,)
            Where the range needs the second piece.
        """
        n = phi.lo.size
        if self.phi_is_zero:
            return phi, phi, np.zeros(n, dtype=bool)
        f, a = self.relative_phi, self.absolute_phi

        def spread(x: Array, sign: float) -> Array:
            return x + sign * f * np.abs(x)

        lo = down(np.minimum(down(spread(phi.lo, -1.0)), down(spread(phi.hi, -1.0))) - a)
        hi = up(np.maximum(up(spread(phi.lo, 1.0)), up(spread(phi.hi, 1.0))) + a)
        lo, hi = lo - ANGLE_PAD, hi + ANGLE_PAD
        inside = (lo >= -math.pi) & (lo <= math.pi)
        k = np.where(inside, 0.0, np.floor((math.pi - lo) / TWO_PI))
        pad = np.where(k == 0.0, 0.0, SHIFT_PAD)
        start = np.clip(lo + TWO_PI * k - pad, -math.pi, math.pi)
        end = hi + TWO_PI * k + pad
        circle = up(hi - lo) >= TWO_PI
        wraps = (end > math.pi) & ~circle
        main = Interval(
            np.where(circle, -math.pi, start), np.where(circle, math.pi, np.minimum(end, math.pi))
        )
        tail = np.minimum(end - TWO_PI + SHIFT_PAD, math.pi)
        extra = Interval(np.full(n, -math.pi), np.where(wraps, tail, -math.pi))
        return main, extra, wraps


def _over_pieces(
    enclose: Callable[[TrackingController, Interval, Interval], Enclosure],
    controller: TrackingController,
    d: Interval,
    main: Interval,
    extra: Interval,
    wraps: NDArray[np.bool_],
) -> Enclosure:
    """``enclose`` over ``d x main``, and its hull with ``d x extra`` where ``wraps``."""
    enc = enclose(controller, d, main)
    if not wraps.any():
        return enc
    more = enclose(controller, d[wraps], extra[wraps])
    out = Interval(enc.output.lo.copy(), enc.output.hi.copy())
    joined = hull(enc.output[wraps], more.output)
    out.lo[wraps], out.hi[wraps] = joined.lo, joined.hi
    fires = enc.always_fires.copy()
    fires[wraps] &= more.always_fires
    return Enclosure(out, fires)


def measured_outputs(
    controller: TrackingController, error: MeasurementError, boxes: Boxes
) -> Outputs:
    """Enclosures of the controller's outputs over every admissible measurement of the boxes.

    Parameters
    ----------
    controller : TrackingController
    error : MeasurementError
    boxes : Boxes
        True states.

    Returns
    -------
    Outputs
        ``omega`` contains ``Omega_F(d_m, phi_m)`` [rad/s] and ``velocity`` ``V(d_m, phi_m)``
        [m/s] for every point of each box and every admissible error (``velocity`` None
        for the velocity rule without distance error: the rule at the true ``d``);
        ``fires`` where every output used surely fires over the measured box.
    """
    d = error.measured_distance(boxes.d)
    main, extra, wraps = error.measured_angle(boxes.phi)
    omega = _over_pieces(enclose_omega, controller, d, main, extra, wraps)
    if controller.uses_speed_rule and error.d_is_zero:
        return Outputs(omega.output, None, omega.always_fires)
    speed = _over_pieces(enclose_velocity, controller, d, main, extra, wraps)
    return Outputs(omega.output, speed.output, omega.always_fires & speed.always_fires)


def extreme_measurements(
    error: MeasurementError, d: ArrayLike, phi: ArrayLike
) -> tuple[Array, Array]:
    """The measurements at the extreme and zero errors ``e = u * bound``, ``u in {-1, 0, 1}``.

    Parameters
    ----------
    error : MeasurementError
    d, phi : array_like
        True points [m, rad], broadcast together, shape ``S``.

    Returns
    -------
    d_m, phi_m : ndarray, shape S + (9,)
        ``max(d + u_d bound_d, 0)`` and ``wrap(phi + u_phi bound_phi)`` for the nine
        pairs ``(u_d, u_phi)`` [m, rad].
    """
    d, phi = np.broadcast_arrays(np.asarray(d, dtype=float), np.asarray(phi, dtype=float))
    u_d, u_phi = (x.ravel() for x in np.meshgrid([-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]))
    d_m = np.maximum(d[..., None] + u_d * error.bound_d(d)[..., None], 0.0)
    phi_m = wrap_angle(phi[..., None] + u_phi * error.bound_phi(phi)[..., None])
    return d_m, phi_m


def noisy_vdot(controller: TrackingController, candidate: Candidate, d, phi, d_m, phi_m) -> Array:
    """The worst-case ``dW/dt`` at true points with the controller at measured ones.

    Parameters
    ----------
    controller : TrackingController
    candidate : Candidate
    d, phi : array_like
        True points [m, rad], ``d > 0``.
    d_m, phi_m : array_like
        What the controller measures there [m, rad]; all four broadcast together.

    Returns
    -------
    ndarray
        The derivative [1/s] over the admissible target velocities (NaN where no rule
        fires), of the broadcast shape.
    """
    d, phi, d_m, phi_m = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (d, phi, d_m, phi_m))
    )
    values = controller.values(d_m, phi_m)
    return candidate.vdot(d, phi, values.omega, values.velocity)


@dataclass(frozen=True)
class _Memo:
    """The output enclosures of the last boxes enclosed (by lower-left corner)."""

    controller: TrackingController
    boxes: Boxes
    outputs: Outputs
    order: NDArray[np.int_]
    keys: NDArray[np.complex128]


def _corners(boxes: Boxes) -> NDArray[np.complex128]:
    key = np.empty(len(boxes), dtype=np.complex128)
    key.real, key.imag = boxes.d.lo, boxes.phi.lo
    return key


def _remember(controller: TrackingController, boxes: Boxes, outputs: Outputs) -> _Memo:
    keys = _corners(boxes)
    order = np.argsort(keys, kind="stable")
    return _Memo(controller, boxes, outputs, order, keys[order])


def _recall(memo: _Memo, boxes: Boxes) -> NDArray[np.int_]:
    """Row of each box in the memo (its four bounds equal), -1 where it is not there."""
    if len(memo.keys) == 0 or len(boxes) == 0:
        return np.full(len(boxes), -1)
    pos = np.minimum(np.searchsorted(memo.keys, _corners(boxes)), len(memo.keys) - 1)
    row = memo.order[pos]
    old = memo.boxes
    same = (
        (old.d.lo[row] == boxes.d.lo)
        & (old.d.hi[row] == boxes.d.hi)
        & (old.phi.lo[row] == boxes.phi.lo)
        & (old.phi.hi[row] == boxes.phi.hi)
    )
    return np.where(same, row, -1)


def _combine(n: int, parts: list[tuple[NDArray[np.bool_], Outputs]]) -> Outputs:
    """Outputs of ``n`` boxes from parts covering disjoint rows."""
    lo, hi = np.empty(n), np.empty(n)
    fires = np.zeros(n, dtype=bool)
    with_speed = parts[0][1].velocity is not None
    v_lo, v_hi = np.empty(n), np.empty(n)
    for rows, out in parts:
        lo[rows], hi[rows], fires[rows] = out.omega.lo, out.omega.hi, out.fires
        if with_speed:
            v_lo[rows], v_hi[rows] = out.velocity.lo, out.velocity.hi
    velocity = Interval(v_lo, v_hi) if with_speed else None
    return Outputs(Interval(lo, hi), velocity, fires)


@dataclass(frozen=True)
class NoisyDecrease:
    """A decrease of the loop proven for every admissible measurement (module docstring).

    Parameters
    ----------
    error : MeasurementError
        The bound on the measurement errors.
    inner : Decrease
        The loop's decrease given output enclosures: the continuous ``dW/dt`` (default)
        or, e.g., one period of the sampled loop.
    """

    error: MeasurementError
    inner: Decrease = CONTINUOUS
    _memo: list = field(default_factory=list, init=False, repr=False, compare=False)

    def outputs(self, controller: TrackingController, boxes: Boxes) -> Outputs:
        """:func:`measured_outputs`, reusing those of the boxes enclosed by the last call.

        :func:`fuzzytrack.analysis.regions.certify.certify` asks twice for the boxes its
        parents' enclosures do not decide; the second time they are recalled.
        """
        n = len(boxes)
        hit = np.full(n, -1)
        memo = self._memo[0] if self._memo else None
        if memo is not None and memo.controller is controller:
            hit = _recall(memo, boxes)
        miss = hit < 0
        parts = []
        if miss.any():
            parts.append((miss, measured_outputs(controller, self.error, boxes.take(miss))))
        if not miss.all():
            parts.append((~miss, memo.outputs.take(hit[~miss])))
        out = _combine(n, parts)
        self._memo[:] = [_remember(controller, boxes, out)]
        return out

    def enclose(
        self,
        controller: TrackingController,
        candidate: Candidate,
        boxes: Boxes,
        outputs: Outputs,
    ) -> Interval:
        """Enclosure of the left side of (N) on each box, shape (N,) (``+inf`` if not firing).

        ``outputs`` (over the true boxes) are used only for a zero bound.
        """
        if self.error.is_zero:
            return self.inner.enclose(controller, candidate, boxes, outputs)
        if len(boxes) == 0:
            return Interval(np.empty(0), np.empty(0))
        seen = self.outputs(controller, boxes)
        out = self.inner.enclose(controller, candidate, boxes, seen)
        return Interval(out.lo, np.where(seen.fires, out.hi, np.inf))

    def at(self, controller: TrackingController, candidate: Candidate, d, phi) -> Array:
        """The largest decrease over :func:`extreme_measurements` at points (a lower bound).

        With the noise-free value (the inner decrease's) among them, so it is never below it.

        The inner decrease's own point values for a zero bound or a decrease other than
        the continuous one.
        """
        if self.error.is_zero or not isinstance(self.inner, ContinuousDecrease):
            return self.inner.at(controller, candidate, d, phi)
        d, phi = np.broadcast_arrays(np.asarray(d, dtype=float), np.asarray(phi, dtype=float))
        d_m, phi_m = extreme_measurements(self.error, d, phi)
        values = noisy_vdot(controller, candidate, d[..., None], phi[..., None], d_m, phi_m)
        plain = self.inner.at(controller, candidate, d, phi)
        return np.fmax(plain, np.fmax.reduce(values, axis=-1))


def certify_noisy(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    error: MeasurementError,
    *,
    inner: Decrease = CONTINUOUS,
    **certify_options,
) -> Certificate:
    """:func:`fuzzytrack.analysis.regions.certify.certify` of (N) under ``error``.

    Parameters
    ----------
    controller : TrackingController
    candidate : Candidate
    domain : Domain
    error : MeasurementError
    inner : Decrease
        The loop's decrease (continuous time by default).
    **certify_options
        Passed on (``min_width``, ``levels_only``, ...).

    Returns
    -------
    Certificate
        Its levels bound the noisy loop (module docstring).
    """
    if not isinstance(error, MeasurementError):
        raise ConfigError(f"error must be a MeasurementError, got {type(error).__name__}")
    return certify(
        controller, candidate, domain, decrease=NoisyDecrease(error, inner), **certify_options
    )


def certify_sampled_noisy(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    error: MeasurementError,
    T: float,
    *,
    wheel_limit: bool = True,
    **certify_options,
) -> SampledCertificate:
    """The sampled-data certificate (20) of period ``T`` with bounded measurement errors.

    The theorem of :mod:`fuzzytrack.analysis.regions.sampled_data` with the commands held
    over a period computed from a measurement in ``M(d, phi)`` at its start: the branch and
    bound proves ``sup Delta W <= -delta_B`` over every measurement and displacement
    (:class:`NoisyDecrease` around :class:`~fuzzytrack.analysis.regions.sampled_data.SampledLoop`),
    and the jump bound ``c_bar`` encloses ``W + Delta W`` over ``{W <= b*}`` with the same
    measured enclosures, so both statements of the theorem hold for every error sequence.

    Parameters
    ----------
    controller : TrackingController
    candidate : Candidate
    domain : Domain
    error : MeasurementError
    T : float
        Sampling period [s], > 0.
    wheel_limit : bool
        Apply the controller's wheel-speed limit (as the simulator does).
    **certify_options
        Passed to :func:`fuzzytrack.analysis.regions.certify.certify` (``levels_only``
        is True unless given).

    Returns
    -------
    SampledCertificate
        Its ``stats["seconds"]`` covers both steps [s].
    """
    start = time.perf_counter()
    decrease = NoisyDecrease(error, SampledLoop(T, wheel_limit))
    options = {"levels_only": True, **certify_options}
    cert = certify_noisy(controller, candidate, domain, error, inner=decrease.inner, **options)
    levels, jump, least = cert.levels, None, None
    if levels.exists:
        width = tuple(cert.stats["min_width"])
        jump = jump_bound(
            controller, candidate, domain, cert, decrease, levels.ultimate_bound, width
        )
        meets = (cert.value.hi > levels.ultimate_bound) & (cert.value.lo < levels.roa_level)
        proven = cert.mask(PROVEN) & meets
        least = float(-cert.vdot.hi[proven].max()) if proven.any() else None
    stats = {**cert.stats, "seconds": time.perf_counter() - start}
    return SampledCertificate(cert, decrease.inner.T, wheel_limit, jump, least, stats)


@dataclass(frozen=True)
class NoisePoint:
    """The certificate at one amplitude of :func:`noise_curve`.

    Attributes
    ----------
    amplitude : float
        The scale of the unit error [-].
    error : MeasurementError
    lam : float
        lambda of the candidate whose levels are reported [1/m^2].
    levels : Levels
        ``b*`` and ``c*`` (``ultimate_bound`` None: no certificate).
    proven_fraction : float
        Share of the analysed area proven.
    seconds : float
        Time of the branch and bound(s) at this amplitude [s].
    """

    amplitude: float
    error: MeasurementError
    lam: float
    levels: Levels
    proven_fraction: float
    seconds: float

    def band(self, candidate: Candidate) -> dict | None:
        """:func:`fuzzytrack.analysis.regions.levels.band` of ``b*`` (None: no certificate)."""
        if not self.levels.exists:
            return None
        return band(candidate.with_lam(self.lam), self.levels.ultimate_bound)

    def region(self, candidate: Candidate) -> dict | None:
        """:func:`~fuzzytrack.analysis.regions.levels.band` of ``c*`` (None: no certificate)."""
        if not self.levels.exists:
            return None
        return band(candidate.with_lam(self.lam), self.levels.roa_level)


@dataclass(frozen=True)
class NoiseCurve:
    """The certified band against the measurement-error amplitude (:func:`noise_curve`).

    Attributes
    ----------
    candidate : Candidate
        The candidate (its lambda is the first tried at each amplitude).
    unit : MeasurementError
        The error at amplitude 1.
    points : tuple of NoisePoint
        In increasing amplitude.
    d_min : float or None
        The minimum distance the band must keep [m].
    sampled : dict or None
        A sampled noise gain curve to draw beside
        (:func:`fuzzytrack.analysis.regions.tiers.noise_gain_curve`).
    """

    candidate: Candidate
    unit: MeasurementError
    points: tuple[NoisePoint, ...]
    d_min: float | None = None
    sampled: dict | None = None

    def keeps_distance(self, point: NoisePoint, d_min: float) -> bool:
        """Whether the point is certified with ``d_s - r >= d_min`` (``r`` its distance band)."""
        b = point.band(self.candidate)
        return b is not None and b["d"][0] >= d_min

    def limit_amplitude(self, d_min: float | None = None) -> float | None:
        """The smallest amplitude whose band does not keep ``d >= d_min`` [m], or None.

        Parameters
        ----------
        d_min : float, optional
            Default :attr:`d_min`.

        Returns
        -------
        float or None
            The first amplitude with no certificate or ``d_s - r < d_min``; None if every
            amplitude of the curve keeps the distance.
        """
        d_min = self.d_min if d_min is None else _check_d_min(d_min)
        if d_min is None:
            raise ConfigError("d_min: give the minimum distance [m] the band must keep")
        for point in self.points:
            if not self.keeps_distance(point, d_min):
                return point.amplitude
        return None

    def to_dict(self) -> dict[str, Any]:
        """The curve as JSON-ready lists, one entry per amplitude.

        Returns
        -------
        dict
            ``unit`` (the error at amplitude 1), ``amplitude``, ``lambda``,
            ``ultimate_bound``, ``roa_level``, ``distance_band`` [m], ``phi_band`` [rad],
            ``d_lower`` [m] (``d_s - r``), ``region_distance`` [m] (the band of ``c*``),
            ``proven_fraction``, ``seconds``, ``d_min`` and ``limit_amplitude``.
        """
        rows: dict[str, list] = {
            key: []
            for key in (
                "amplitude", "lambda", "ultimate_bound", "roa_level", "distance_band",
                "phi_band", "d_lower", "region_distance", "proven_fraction", "seconds",
            )
        }  # fmt: skip
        for p in self.points:
            b, r = p.band(self.candidate), p.region(self.candidate)
            rows["amplitude"].append(p.amplitude)
            rows["lambda"].append(p.lam)
            rows["ultimate_bound"].append(p.levels.ultimate_bound)
            rows["roa_level"].append(p.levels.roa_level)
            rows["distance_band"].append(None if b is None else b["distance_error"])
            rows["phi_band"].append(None if b is None else b["phi"][1])
            rows["d_lower"].append(None if b is None else b["d"][0])
            rows["region_distance"].append(None if r is None else r["distance_error"])
            rows["proven_fraction"].append(p.proven_fraction)
            rows["seconds"].append(p.seconds)
        limit = None if self.d_min is None else self.limit_amplitude()
        return {
            "tier": "certified",
            "candidate": self.candidate.label,
            "disturbance": self.candidate.disturbance,
            "unit": {
                "relative_d": self.unit.relative_d,
                "relative_phi": self.unit.relative_phi,
                "absolute_d": self.unit.absolute_d,
                "absolute_phi": self.unit.absolute_phi,
            },
            **rows,
            "d_min": self.d_min,
            "limit_amplitude": limit,
        }

    def plot(self) -> Figure:
        """The certified distance band against the amplitude (and the sampled one, if given).

        Returns
        -------
        Figure
            ``r`` [m] against the amplitude; amplitudes without a certificate are crosses
            at zero; ``d_s - d_min`` as a horizontal line when ``d_min`` is set.
        """
        data = self.to_dict()
        xs = np.array(data["amplitude"])
        r = np.array([np.nan if v is None else v for v in data["distance_band"]])
        fig = Figure(figsize=(7.0, 4.2))
        ax = fig.subplots()
        ax.plot(xs, r, "o-", color=palette.NEUTRAL, label="certified band |d - d_s| <= r")
        none = np.isnan(r)
        if none.any():
            ax.plot(xs[none], np.zeros(none.sum()), "x", color=palette.FAILING,
                    label="no certificate")  # fmt: skip
        if self.sampled is not None and "fraction" in self.sampled:
            sr = [np.nan if v is None else v for v in self.sampled["distance_band"]]
            ax.plot(self.sampled["fraction"], sr, "s--", color=palette.NEUTRAL_LIGHT,
                    label="sampled gain curve (grid, not a proof)")  # fmt: skip
        if self.d_min is not None:
            top = self.candidate.params.d_s - self.d_min
            ax.axhline(top, color=palette.LIMIT, ls=":", label=f"d_s - d_min = {top:.3g} m")
        ax.set_xlabel(f"error amplitude (x {_unit_label(self.unit)})")
        ax.set_ylabel("guaranteed distance band r [m]")
        ax.set_title(f"Certified band under bounded measurement errors ({data['disturbance']})")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
        return fig


def _unit_label(unit: MeasurementError) -> str:
    parts = []
    if unit.relative_d or unit.relative_phi:
        parts.append(f"{unit.relative_d:g} |d|, {unit.relative_phi:g} |phi|")
    if unit.absolute_d or unit.absolute_phi:
        parts.append(f"{unit.absolute_d:g} m, {unit.absolute_phi:g} rad")
    return " + ".join(parts) or "0"


def _check_d_min(d_min: float | None) -> float | None:
    if d_min is None:
        return None
    value = float(d_min)
    if not (math.isfinite(value) and value >= 0.0):
        raise ConfigError(f"d_min = {d_min} must be a finite distance >= 0 [m]")
    return value


def _best(points: list[NoisePoint], candidate: Candidate) -> NoisePoint:
    """The point with the smallest distance band (the first if none is certified)."""
    certified = [p for p in points if p.levels.exists]
    if not certified:
        return points[0]
    return min(certified, key=lambda p: p.band(candidate)["distance_error"])


def noise_curve(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    amplitudes: Sequence[float] = DEFAULT_FRACTIONS,
    *,
    unit: MeasurementError | None = None,
    lambdas: Sequence[float] = (),
    d_min: float | None = None,
    sampled: dict | None = None,
    inner: Decrease = CONTINUOUS,
    **certify_options,
) -> NoiseCurve:
    """The certificate of (N) at ``unit.scaled(a)`` for each amplitude ``a``.

    Parameters
    ----------
    controller : TrackingController
    candidate : Candidate
        Its lambda (e.g. the continuous certified tier's) is tried at every amplitude.
    domain : Domain
    amplitudes : sequence of float
        Finite, ``>= 0``; sorted on output.
    unit : MeasurementError, optional
        The error at amplitude 1; default the paper's relative law
        (``MeasurementError.relative(1.0)``: the amplitude is the fraction).
    lambdas : sequence of float
        More lambdas [1/m^2] tried at each amplitude; the one with the smallest band is
        reported.
    d_min : float, optional
        A minimum distance [m] for :meth:`NoiseCurve.limit_amplitude`.
    sampled : dict, optional
        A sampled noise gain curve to draw beside.
    inner : Decrease
        The loop's decrease (continuous time by default).
    **certify_options
        Passed to :func:`fuzzytrack.analysis.regions.certify.certify`; ``levels_only``
        is True unless given (as in the certified tier).

    Returns
    -------
    NoiseCurve
    """
    unit = MeasurementError.relative(1.0) if unit is None else unit
    if not isinstance(unit, MeasurementError):
        raise ConfigError(f"unit must be a MeasurementError, got {type(unit).__name__}")
    scales = sorted(_check_amplitude("amplitude", a) for a in amplitudes)
    if not scales:
        raise ConfigError("amplitudes: give at least one amplitude")
    d_min = _check_d_min(d_min)
    options = {"levels_only": True, **certify_options}
    lams = [candidate.lam] + [float(x) for x in lambdas if float(x) != candidate.lam]
    points = []
    for scale in scales:
        error = unit.scaled(scale)
        tried = []
        for lam in lams:
            start = time.perf_counter()
            cert = certify_noisy(
                controller, candidate.with_lam(lam), domain, error, inner=inner, **options
            )
            proven = cert.area_fractions()[PROVEN]
            tried.append(
                NoisePoint(scale, error, lam, cert.levels, proven, time.perf_counter() - start)
            )
        best = _best(tried, candidate)
        points.append(replace(best, seconds=sum(p.seconds for p in tried)))
    return NoiseCurve(candidate, unit, tuple(points), d_min, sampled)
