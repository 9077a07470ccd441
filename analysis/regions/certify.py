"""Certified tier: interval branch-and-bound proving ``dV/dt < 0`` on boxes of ``(d, phi)``.

For each box of the domain (minus the excluded neighbourhood of the target
set, and ``d = 0``, which the domain never contains):

1. enclose the *actual* fuzzy turn rate ``Omega_F`` over the box
   (:func:`fuzzytrack.analysis.regions.enclosure.enclose_omega`: interval firing strengths and the
   Karnik-Mendel extreme centroids, outward rounded); a half of a box inherits its
   parent's enclosure (it contains the outputs on the half too): if that already
   decides step 3 the half is not enclosed again, else it keeps the intersection;
2. enclose the candidate's worst-case derivative (the controller's actual linear
   velocity: the velocity rule, or the enclosure of a fuzzy speed output by
   :func:`fuzzytrack.analysis.regions.enclosure.enclose_velocity`; the worst
   admissible target motion) with interval arithmetic
   (:meth:`fuzzytrack.analysis.regions.candidates.Candidate.vdot_range`);
3. if its upper bound is negative the box is **proven**; otherwise the exact
   engine evaluates the derivative at the box's centre, and a value ``>= 0``
   is a **counterexample** (a point, re-evaluated exactly, where the claim
   fails); a box whose whole enclosure is ``>= 0`` is not split further;
4. other boxes are bisected (along the side that is larger relative to the
   minimum widths) until they reach the minimum widths, where they are
   **undecided** if no counterexample was found.

Only boxes whose candidate levels meet the window ``refine_levels`` are split
(by default ``[0, cap]``, the cap of :func:`fuzzytrack.analysis.regions.levels.level_cap`:
sublevel sets above it leave the domain; a narrower window around estimated
levels saves work).  The others are **unrefined** unless proven or refuted at
their size.  The ROA level and ultimate bound follow from the levels covered
by every box that is not proven (:func:`fuzzytrack.analysis.regions.levels.level_gap`), so a
window never makes the result unsound, only possibly more conservative.

With ``levels_only`` (the certified tier's setting) a box is not refined, nor even
enclosed, when its proof or refutation cannot change those levels
(:func:`implied_levels`): its range lies inside the levels already covered by finished
boxes that are not proven, or at or above a level that bounds ``c*`` (a finished box
or a **witness**, a centre where the derivative is positive, above every level the
open boxes could still add to the run from the floor).  The levels are exactly those
of the full refinement; such boxes end **unrefined** (or counterexamples).

The certificate is rigorous for the controller's real-arithmetic output (the
enclosure also covers the engine's floating-point result) and the
continuous-time error dynamics (12), (16); it says nothing about wheel
saturation (see :mod:`fuzzytrack.analysis.regions.tiers`) or the sampled-data loop (20).

The decrease to prove is a parameter (:class:`Decrease`): by default
:data:`CONTINUOUS`, the worst-case ``dW/dt`` above; another loop, such as the one-period
map of :mod:`fuzzytrack.analysis.regions.sampled_data`, supplies its own enclosure over
boxes and its own evaluation at points, and the same branch and bound proves it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Protocol

import numpy as np
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.enclosure import enclose_omega, enclose_velocity
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.regions.levels import (
    Domain,
    Levels,
    covered_components,
    covered_run,
    exclusion_floor,
    level_cap,
    level_gap,
)
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import NDArray

Array = NDArray[np.float64]

PROVEN, COUNTEREXAMPLE, UNDECIDED, UNREFINED = "proven", "counterexample", "undecided", "unrefined"
STATUSES = (PROVEN, COUNTEREXAMPLE, UNDECIDED, UNREFINED)
#: Default minimum box widths (d [m], phi [rad]) (:meth:`RegionSettings.full`).
DEFAULT_MIN_WIDTH = RegionSettings.full().min_width
#: Default size of the initial boxes (d [m], phi [rad]).
DEFAULT_INITIAL_WIDTH = (0.25, math.pi / 32.0)
DEFAULT_MAX_BOXES = 3_000_000


@dataclass(frozen=True)
class Boxes:
    """A batch of boxes ``d x phi``.

    Attributes
    ----------
    d, phi : Interval, shape (N,)
        Ranges [m] and [rad].
    """

    d: Interval
    phi: Interval

    def __len__(self) -> int:
        return self.d.lo.size

    def centres(self) -> tuple[Array, Array]:
        return self.d.mid, self.phi.mid

    def take(self, mask: NDArray) -> Boxes:
        return Boxes(self.d[mask], self.phi[mask])

    def split(self, min_width: tuple[float, float]) -> Boxes:
        """Bisect every box along its side that is larger relative to ``min_width``."""
        wd = (self.d.hi - self.d.lo) / min_width[0]
        wp = (self.phi.hi - self.phi.lo) / min_width[1]
        along_d = wd >= wp
        dm, pm = self.centres()
        d_left = Interval(self.d.lo, np.where(along_d, dm, self.d.hi))
        d_right = Interval(np.where(along_d, dm, self.d.lo), self.d.hi)
        p_left = Interval(self.phi.lo, np.where(along_d, self.phi.hi, pm))
        p_right = Interval(np.where(along_d, self.phi.lo, pm), self.phi.hi)
        return Boxes(
            Interval(
                np.concatenate([d_left.lo, d_right.lo]), np.concatenate([d_left.hi, d_right.hi])
            ),
            Interval(
                np.concatenate([p_left.lo, p_right.lo]), np.concatenate([p_left.hi, p_right.hi])
            ),
        )

    def area(self) -> Array:
        return (self.d.hi - self.d.lo) * (self.phi.hi - self.phi.lo)

    def as_list(self) -> list[dict]:
        """``[{"d": [lo, hi], "phi": [lo, hi]}, ...]`` [m, rad]."""
        return [
            {"d": [float(a), float(b)], "phi": [float(c), float(e)]}
            for a, b, c, e in zip(self.d.lo, self.d.hi, self.phi.lo, self.phi.hi, strict=True)
        ]


def _grid(
    d_rng: tuple[float, float], p_rng: tuple[float, float], width: tuple[float, float]
) -> Boxes:
    nd = max(1, math.ceil((d_rng[1] - d_rng[0]) / width[0]))
    npp = max(1, math.ceil((p_rng[1] - p_rng[0]) / width[1]))
    de = np.linspace(d_rng[0], d_rng[1], nd + 1)
    pe = np.linspace(p_rng[0], p_rng[1], npp + 1)
    D0, P0 = np.meshgrid(de[:-1], pe[:-1], indexing="ij")
    D1, P1 = np.meshgrid(de[1:], pe[1:], indexing="ij")
    return Boxes(Interval(D0.ravel(), D1.ravel()), Interval(P0.ravel(), P1.ravel()))


def initial_boxes(domain: Domain, candidate: Candidate, width: tuple[float, float]) -> Boxes:
    """The domain minus the excluded box, as a grid of boxes of about ``width``.

    The complement of the excluded box is cut into (at most 8) rectangles, each
    gridded, so no box overlaps the exclusion.
    """
    excl = domain.excluded_box(candidate)
    if excl is None:
        return _grid(domain.d, domain.phi, width)
    (e_d0, e_d1), (e_p0, e_p1) = excl
    d_cuts = sorted({domain.d[0], e_d0, e_d1, domain.d[1]})
    p_cuts = sorted({domain.phi[0], e_p0, e_p1, domain.phi[1]})
    parts = []
    for d0, d1 in pairwise(d_cuts):
        for p0, p1 in pairwise(p_cuts):
            if d0 >= e_d0 and d1 <= e_d1 and p0 >= e_p0 and p1 <= e_p1:
                continue
            parts.append(_grid((d0, d1), (p0, p1), width))
    return Boxes(
        Interval(np.concatenate([b.d.lo for b in parts]), np.concatenate([b.d.hi for b in parts])),
        Interval(
            np.concatenate([b.phi.lo for b in parts]), np.concatenate([b.phi.hi for b in parts])
        ),
    )


@dataclass(frozen=True)
class Certificate:
    """The outcome of :func:`certify`.

    Attributes
    ----------
    candidate : Candidate
    domain : Domain
    boxes : Boxes
        The final boxes (they tile the domain minus the exclusion).
    status : ndarray of str, shape (N,)
        One of :data:`STATUSES` per box.
    vdot : Interval, shape (N,)
        Enclosure of the worst-case derivative on each box (of the decrease
        :func:`certify` was given).
    value : Interval, shape (N,)
        Range of the candidate on each box.
    point : ndarray, shape (N, 2)
        The point where the exact derivative was evaluated (NaN if it was not).
    point_vdot : ndarray, shape (N,)
        The exactly re-evaluated worst-case derivative there (:meth:`Decrease.at`; NaN
        if not evaluated).
    levels : Levels
        ROA level and ultimate bound certified by the proven boxes.
    stats : dict
        ``boxes_evaluated``, ``generations``, ``seconds``, ``truncated``, widths.
    """

    candidate: Candidate
    domain: Domain
    boxes: Boxes
    status: NDArray[np.str_]
    vdot: Interval
    value: Interval
    point: Array
    point_vdot: Array
    levels: Levels
    stats: dict = field(default_factory=dict)

    def mask(self, status: str) -> NDArray[np.bool_]:
        return self.status == status

    def counterexamples(self, limit: int | None = 20) -> list[dict]:
        """Points where the derivative is ``>= 0``, worst first (exactly re-evaluated).

        Returns
        -------
        list of dict
            ``{"d", "phi", "vdot", "value"}`` [m, rad, 1/s, -].
        """
        idx = np.flatnonzero(self.mask(COUNTEREXAMPLE))
        idx = idx[np.argsort(-self.point_vdot[idx], kind="stable")][:limit]
        return [
            {
                "d": float(self.point[i, 0]),
                "phi": float(self.point[i, 1]),
                "vdot": float(self.point_vdot[i]),
                "value": float(self.candidate.value(self.point[i, 0], self.point[i, 1])),
            }
            for i in idx
        ]

    def undecided_boxes(self) -> list[dict]:
        """The boxes neither proven nor refuted at the minimum widths."""
        return self.boxes.take(self.mask(UNDECIDED)).as_list()

    def area_fractions(self) -> dict[str, float]:
        """Share of the analysed area (domain minus exclusion) in each status."""
        area = self.boxes.area()
        total = float(area.sum())
        return {s: float(area[self.mask(s)].sum() / total) for s in STATUSES}


@dataclass(frozen=True)
class Outputs:
    """Enclosures of the controller's outputs over a batch of boxes.

    Attributes
    ----------
    omega : Interval, shape (N,)
        Contains ``Omega_F`` [rad/s] wherever the outputs fire in each box.
    velocity : Interval or None, shape (N,)
        Contains a fuzzy speed output ``V`` [m/s]; None: the velocity rule.
    fires : ndarray of bool, shape (N,)
        Where every output used is proven to fire throughout the box.
    """

    omega: Interval
    velocity: Interval | None
    fires: NDArray[np.bool_]

    def take(self, rows: NDArray) -> Outputs:
        """The enclosures of some boxes."""
        v = None if self.velocity is None else self.velocity[rows]
        return Outputs(self.omega[rows], v, self.fires[rows])

    def halves(self) -> Outputs:
        """The enclosures inherited by the two halves of each box (:meth:`Boxes.split`)."""
        return self.take(np.tile(np.arange(len(self.fires)), 2))

    def meet(self, other: Outputs) -> Outputs:
        """Both enclosures at once: their intersection (each contains the outputs)."""
        v = None if self.velocity is None else _meet(self.velocity, other.velocity)
        return Outputs(_meet(self.omega, other.omega), v, self.fires | other.fires)


def _meet(a: Interval, b: Interval) -> Interval:
    return Interval(np.maximum(a.lo, b.lo), np.minimum(a.hi, b.hi))


def enclose_outputs(controller: TrackingController, boxes: Boxes) -> Outputs:
    """Enclose ``Omega_F`` and, with a fuzzy speed output, ``V`` over the boxes.

    Parameters
    ----------
    controller : TrackingController
    boxes : Boxes

    Returns
    -------
    Outputs
    """
    enc = enclose_omega(controller, boxes.d, boxes.phi)
    if controller.uses_speed_rule:
        return Outputs(enc.output, None, enc.always_fires)
    speed = enclose_velocity(controller, boxes.d, boxes.phi)
    return Outputs(enc.output, speed.output, enc.always_fires & speed.always_fires)


def _vdot_range(candidate: Candidate, boxes: Boxes, outputs: Outputs) -> Interval:
    """The candidate's worst-case derivative over the boxes, with these output enclosures."""
    return candidate.vdot_range(boxes.d, boxes.phi, outputs.omega, velocity=outputs.velocity)


def vdot_enclosure(
    controller: TrackingController, candidate: Candidate, boxes: Boxes
) -> tuple[Interval, NDArray[np.bool_]]:
    """Enclosure of the worst-case derivative on each box, and where the outputs surely fire.

    Parameters
    ----------
    controller : TrackingController
        ``Omega_F`` and, with a fuzzy speed output, ``V`` are enclosed over the boxes.
    candidate : Candidate
    boxes : Boxes

    Returns
    -------
    vdot : Interval, shape (N,)
        Contains the worst-case derivative at every point of each box [1/s].
    fires : ndarray of bool, shape (N,)
        Where every output used is proven to fire throughout the box.
    """
    outputs = enclose_outputs(controller, boxes)
    return _vdot_range(candidate, boxes, outputs), outputs.fires


class Decrease(Protocol):
    """What :func:`certify` proves negative: a decrease of the candidate along the loop.

    ``enclose`` bounds it over boxes from the enclosures of the controller's outputs;
    ``at`` evaluates it at points (with the exact engine), where a value ``>= 0`` is
    a counterexample, so it must never exceed the decrease's true worst case there.
    """

    def enclose(
        self,
        controller: TrackingController,
        candidate: Candidate,
        boxes: Boxes,
        outputs: Outputs,
    ) -> Interval:
        """Enclosure of the worst-case decrease on each box, shape (N,)."""
        ...

    def at(self, controller: TrackingController, candidate: Candidate, d, phi) -> Array:
        """The worst-case decrease, or a lower bound of it, at points ``(d, phi)``."""
        ...


@dataclass(frozen=True)
class ContinuousDecrease:
    """The worst-case derivative ``dW/dt`` [1/s] along the error dynamics (12), (16)."""

    def enclose(
        self,
        controller: TrackingController,
        candidate: Candidate,
        boxes: Boxes,
        outputs: Outputs,
    ) -> Interval:
        """:meth:`Candidate.vdot_range` with the output enclosures (``controller`` unused)."""
        return _vdot_range(candidate, boxes, outputs)

    def at(self, controller: TrackingController, candidate: Candidate, d, phi) -> Array:
        """:func:`exact_vdot`."""
        return exact_vdot(controller, candidate, d, phi)


#: The default decrease of :func:`certify`: continuous time.
CONTINUOUS = ContinuousDecrease()


def _decide(
    controller: TrackingController,
    candidate: Candidate,
    boxes: Boxes,
    inherited: Outputs | None,
    which: NDArray[np.bool_],
    decrease: Decrease = CONTINUOUS,
) -> tuple[Interval, Outputs, NDArray[np.bool_]]:
    """The enclosure of ``decrease`` on the boxes ``which`` (``[-inf, inf]`` elsewhere).

    A box whose parent's output enclosures (``inherited``: they contain the outputs on
    the box too) already prove or refute it is not enclosed again; the others are, and
    keep the intersection with their parent's.

    Returns
    -------
    vdot : Interval, shape (N,)
    outputs : Outputs
        The enclosures used, for the halves to inherit (not firing outside ``which``).
    enclosed : ndarray of bool, shape (N,)
        The boxes whose outputs were enclosed afresh.
    """
    n = len(boxes)
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    fresh = which.copy()
    if inherited is not None and which.any():
        old = decrease.enclose(controller, candidate, boxes.take(which), inherited.take(which))
        done = ((old.hi < 0.0) & inherited.fires[which]) | (old.lo >= 0.0)
        lo[which], hi[which] = old.lo, old.hi
        fresh[np.flatnonzero(which)[done]] = False
    outputs = inherited
    if fresh.any():
        part = boxes.take(fresh)
        new = enclose_outputs(controller, part)
        if inherited is not None:
            new = new.meet(inherited.take(fresh))
        vd = decrease.enclose(controller, candidate, part, new)
        lo[fresh], hi[fresh] = vd.lo, vd.hi
        outputs = _scatter(outputs, new, fresh)
    if outputs is None:  # nothing enclosed, nothing inherited
        unknown = Interval(lo, hi)
        outputs = Outputs(unknown, None, np.zeros(n, dtype=bool))
    return Interval(lo, hi), outputs, fresh


def _scatter(base: Outputs | None, part: Outputs, rows: NDArray[np.bool_]) -> Outputs:
    """``base`` with the boxes ``rows`` replaced by ``part`` (unknown outputs if no base)."""
    n = rows.size

    def put(whole: Interval | None, some: Interval) -> Interval:
        lo = np.full(n, -np.inf) if whole is None else whole.lo.copy()
        hi = np.full(n, np.inf) if whole is None else whole.hi.copy()
        lo[rows], hi[rows] = some.lo, some.hi
        return Interval(lo, hi)

    fires = np.zeros(n, dtype=bool) if base is None else base.fires.copy()
    fires[rows] = part.fires
    velocity = None
    if part.velocity is not None:
        velocity = put(None if base is None else base.velocity, part.velocity)
    return Outputs(put(None if base is None else base.omega, part.omega), velocity, fires)


def _vdot_at(
    controller: TrackingController,
    candidate: Candidate,
    d: Array,
    phi: Array,
    which: NDArray,
    decrease: Decrease = CONTINUOUS,
) -> Array:
    """The decrease (:func:`exact_vdot` by default) at the points ``which``, NaN elsewhere."""
    out = np.full(d.shape, np.nan)
    if which.any():
        out[which] = decrease.at(controller, candidate, d[which], phi[which])
    return out


def exact_vdot(controller: TrackingController, candidate: Candidate, d, phi) -> Array:
    """The worst-case derivative at points with the exact engine's ``Omega_F`` and ``V``.

    Parameters
    ----------
    controller : TrackingController
    candidate : Candidate
    d, phi : array_like
        Points [m, rad], broadcast together, ``d > 0``.

    Returns
    -------
    ndarray
        The derivative [1/s] (NaN where no rule fires), of the broadcast shape.
    """
    if controller.uses_speed_rule:
        return candidate.vdot(d, phi, controller.omega(d, phi))
    values = controller.values(d, phi)
    return candidate.vdot(d, phi, values.omega, values.velocity)


#: A point is a witness (its level is covered whatever the boxes around it become) only
#: if its exactly evaluated derivative exceeds this [1/s]: far above the rounding of the
#: engine and of the derivative's formula, so the real derivative there is positive too.
WITNESS_MARGIN = 1e-6


@dataclass(frozen=True)
class Covered:
    """Levels of the candidate that stay covered whatever the open boxes turn out to be.

    Attributes
    ----------
    lo, hi : ndarray, shape (M,)
        The ranges of the finished boxes that are not proven.
    point_lo, point_hi : ndarray, shape (P,)
        Enclosures of the candidate at witnesses: points where the derivative is
        positive (more than :data:`WITNESS_MARGIN`), which no sound enclosure proves.
    """

    lo: Array
    hi: Array
    point_lo: Array
    point_hi: Array

    @classmethod
    def nothing(cls) -> Covered:
        """No level covered yet."""
        return cls(np.empty(0), np.empty(0), np.empty(0), np.empty(0))

    def add(self, boxes: Interval, points: Interval) -> Covered:
        """These levels and those of more finished ``boxes`` and witness ``points``."""
        return Covered(
            np.concatenate([self.lo, boxes.lo]),
            np.concatenate([self.hi, boxes.hi]),
            np.concatenate([self.point_lo, points.lo]),
            np.concatenate([self.point_hi, points.hi]),
        )


def open_run_top(
    covered: Covered, value: Interval, open_: NDArray[np.bool_], floor: float
) -> float:
    """The top ``b_A`` of the run of covered levels with every open box counted as covered.

    Parameters
    ----------
    covered : Covered
        The levels covered whatever the open boxes become.
    value : Interval, shape (N,)
        The candidate's range on this generation's boxes.
    open_ : ndarray of bool, shape (N,)
        The boxes still open.
    floor : float
        The exclusion floor.

    Returns
    -------
    float
        An upper bound of the final ``b*`` (:func:`implied_levels`).
    """
    top, _ = covered_run(
        np.concatenate([covered.lo, value.lo[open_]]),
        np.concatenate([covered.hi, value.hi[open_]]),
        floor,
    )
    return top


def implied_levels(
    covered: Covered, value: Interval, open_: NDArray[np.bool_], floor: float, cap: float
) -> NDArray[np.bool_]:
    """Open boxes whose proof or refutation cannot change the levels ``b*`` and ``c*``.

    The levels (:func:`fuzzytrack.analysis.regions.levels.level_gap`) are a function of
    the union of the levels covered by the boxes that end up not proven.  The
    ``covered`` ones stay covered whatever happens to the open boxes, so an open box
    whose range lies inside their union (with ``[0, floor]``) changes nothing, proven or
    not.  And the final run of covered levels from the floor reaches at most the top
    ``b_A`` of the run with every open box counted as covered: a covered box above
    ``b_A`` lies above the final run, so the final ``c*`` is at most its ``lo``; a
    witness above ``b_A`` bounds ``c*`` by its level (the final box holding it is not
    proven); and ``c*`` is at most the cap.  An open box whose levels start at or above
    that bound ``U`` adds nothing below ``c*``: it need not be refined either.

    Parameters
    ----------
    covered : Covered
        The levels covered by the finished boxes and the witnesses.
    value : Interval, shape (N,)
        The candidate's range on this generation's boxes.
    open_ : ndarray of bool, shape (N,)
        The boxes of this generation that would be split (neither proven nor finished).
    floor, cap : float
        The exclusion floor and the level cap.

    Returns
    -------
    ndarray of bool, shape (N,)
        True for the open boxes that need not be refined (False elsewhere).
    """
    starts, ends = covered_components(covered.lo, covered.hi, floor)
    k = np.searchsorted(starts, value.lo, side="right") - 1
    inside = (k >= 0) & (ends[np.maximum(k, 0)] >= value.hi)
    top_a = open_run_top(covered, value, open_, floor)
    bounds = np.concatenate(
        [[cap], covered.lo[covered.hi > top_a], covered.point_hi[covered.point_lo > top_a]]
    )
    return open_ & (inside | (value.lo >= bounds.min()))


def _check_widths(name: str, width: tuple[float, float]) -> tuple[float, float]:
    w = tuple(float(x) for x in width)
    if len(w) != 2 or not all(x > 0 and math.isfinite(x) for x in w):
        raise ConfigError(f"{name} must be two positive widths (d [m], phi [rad]), got {width}")
    return w  # type: ignore[return-value]


def max_generations(initial_width: tuple[float, float], min_width: tuple[float, float]) -> int:
    """The most generations :func:`certify` can take: bisections from one width to the other.

    Parameters
    ----------
    initial_width, min_width : (float, float)
        The initial boxes' widths and the smallest ones (d [m], phi [rad]).

    Returns
    -------
    int
        One generation of the initial boxes, plus the bisections of each side down to
        ``min_width`` (a box is not split once both sides are at most that).
    """
    pairs = zip(initial_width, min_width, strict=True)
    return 1 + sum(max(0, math.ceil(math.log2(start / end))) for start, end in pairs)


def certify(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    *,
    min_width: tuple[float, float] = DEFAULT_MIN_WIDTH,
    initial_width: tuple[float, float] = DEFAULT_INITIAL_WIDTH,
    refine_levels: tuple[float, float] | None = None,
    max_boxes: int = DEFAULT_MAX_BOXES,
    levels_only: bool = False,
    progress: Callable[[float, str], None] | None = None,
    decrease: Decrease = CONTINUOUS,
) -> Certificate:
    """Branch and bound over the domain: prove, refute or leave undecided every box.

    Parameters
    ----------
    controller : TrackingController
        The fuzzy controller (its system must pass
        :func:`fuzzytrack.analysis.regions.enclosure.check_enclosable`).
    candidate : Candidate
    domain : Domain
    min_width : (float, float)
        Boxes are not split below these widths (d [m], phi [rad]).
    initial_width : (float, float)
        Size of the initial grid of boxes.
    refine_levels : (float, float), optional
        Only boxes whose candidate levels meet this window are split (default:
        ``(0, cap)``; ``(0, math.inf)`` refines everywhere).
    max_boxes : int
        Budget of box evaluations; boxes left when it runs out are undecided
        (``stats["truncated"]`` says so).
    levels_only : bool
        Refine only what the levels need: boxes whose proof or refutation cannot
        change ``b*`` or ``c*`` (:func:`implied_levels`) are not split (they end
        **unrefined** unless proven or refuted at their size).  The levels are the
        same as without it; the statuses of the other boxes are not all decided.
    progress : callable, optional
        ``progress(fraction, message)`` after each generation of boxes: the generations
        done out of :func:`max_generations` (an estimate of the share of the work: a
        later generation may hold more boxes, and the last ones may not be needed), and
        the generation's counts; None: quiet.
    decrease : Decrease
        What is proven negative on each box: the continuous-time worst-case derivative
        (the default), or another loop's (e.g. one period of the sampled-data loop).

    Returns
    -------
    Certificate
        Its ``vdot`` and ``point_vdot`` are the enclosures and point values of
        ``decrease``.
    """
    min_width = _check_widths("min_width", min_width)
    initial_width = _check_widths("initial_width", initial_width)
    start = time.perf_counter()
    cap = level_cap(candidate, domain)
    window = (0.0, cap) if refine_levels is None else tuple(float(x) for x in refine_levels)
    frontier = initial_boxes(domain, candidate, initial_width)
    most = max_generations(initial_width, min_width)
    floor = exclusion_floor(candidate, domain)
    done: list[tuple] = []
    evaluated, enclosed, skipped, generation, truncated = 0, 0, 0, 0, False
    covered = Covered.nothing()
    inherited: Outputs | None = None
    while len(frontier):
        generation += 1
        n = len(frontier)
        val = candidate.value_range(frontier.d, frontier.phi)
        none = np.zeros(n, dtype=bool)
        # Boxes the levels cannot depend on are not even enclosed.
        skip = implied_levels(covered, val, ~none, floor, cap) if levels_only else none
        evaluated += n - int(skip.sum())
        skipped += int(skip.sum())
        vd, outputs, fresh = _decide(controller, candidate, frontier, inherited, ~skip, decrease)
        enclosed += int(fresh.sum())
        fires = outputs.fires & ~skip
        proven = (vd.hi < 0.0) & fires
        small = ((frontier.d.hi - frontier.d.lo) <= min_width[0]) & (
            (frontier.phi.hi - frontier.phi.lo) <= min_width[1]
        )
        refuted = vd.lo >= 0.0
        outside = (val.lo > window[1]) | (val.hi < window[0])
        settled = proven | small | outside | refuted | skip
        dc, pc = frontier.centres()
        checked = settled & ~proven
        pvdot = _vdot_at(controller, candidate, dc, pc, checked, decrease)
        points = Interval(np.empty(0), np.empty(0))
        implied = none
        if levels_only:
            now = covered.add(val[checked], points)
            # Witnesses among the open boxes whose levels reach above the open run.
            probe = ~settled & (val.hi > open_run_top(now, val, ~settled, floor))
            pvdot = np.where(
                probe, _vdot_at(controller, candidate, dc, pc, probe, decrease), pvdot
            )
            checked |= probe
            witness = probe & (pvdot > WITNESS_MARGIN)
            points = candidate.value_range(
                Interval.point(dc[witness]), Interval.point(pc[witness])
            )
            implied = skip | implied_levels(now.add(val[none], points), val, ~settled, floor, cap)
        irrelevant = outside | implied
        over_budget = evaluated >= max_boxes
        truncated |= over_budget and bool((~(proven | small | irrelevant | refuted)).any())
        stop = proven | small | irrelevant | refuted | over_budget
        check = stop & ~proven
        late = check & ~checked
        pvdot = np.where(late, _vdot_at(controller, candidate, dc, pc, late, decrease), pvdot)
        point = np.where(check[:, None], np.stack([dc, pc], axis=1), np.nan)
        pvdot = np.where(check, pvdot, np.nan)
        status = np.where(
            proven,
            PROVEN,
            np.where(pvdot >= 0.0, COUNTEREXAMPLE, np.where(irrelevant, UNREFINED, UNDECIDED)),
        )
        done.append(
            (frontier.take(stop), status[stop], vd[stop], val[stop], point[stop], pvdot[stop])
        )
        covered = covered.add(val[check], points)
        if progress is not None:
            progress(
                min(generation / most, 1.0),
                f"generation {generation}/{most}: {len(frontier)} boxes, "
                f"{int(proven.sum())} proven, {int((~stop).sum())} split",
            )
        inherited = outputs.take(~stop).halves()
        frontier = frontier.take(~stop).split(min_width)
    boxes = Boxes(
        Interval(
            np.concatenate([x[0].d.lo for x in done]), np.concatenate([x[0].d.hi for x in done])
        ),
        Interval(
            np.concatenate([x[0].phi.lo for x in done]),
            np.concatenate([x[0].phi.hi for x in done]),
        ),
    )
    status = np.concatenate([x[1] for x in done])
    vdot = Interval(
        np.concatenate([x[2].lo for x in done]), np.concatenate([x[2].hi for x in done])
    )
    value = Interval(
        np.concatenate([x[3].lo for x in done]), np.concatenate([x[3].hi for x in done])
    )
    point = np.concatenate([x[4] for x in done])
    pvdot = np.concatenate([x[5] for x in done])
    bad = status != PROVEN
    levels = level_gap(value.lo[bad], value.hi[bad], floor, cap)
    stats = {
        "boxes_evaluated": evaluated,
        "boxes_enclosed": enclosed,
        "boxes_skipped": skipped,
        "generations": generation,
        "seconds": time.perf_counter() - start,
        "truncated": truncated,
        "min_width": list(min_width),
        "initial_width": list(initial_width),
        "refine_levels": list(window),
    }
    return Certificate(candidate, domain, boxes, status, vdot, value, point, pvdot, levels, stats)
