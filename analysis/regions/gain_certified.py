"""Certified gain check: ``k(d, phi) = Omega_F / phi >= k_lo`` on boxes, by branch and bound.

The gain is the one of the sampled check
(:func:`fuzzytrack.analysis.surface.gain.gain_grid`): ``Omega_F`` is the fuzzy angular
velocity [rad/s] of :meth:`~fuzzytrack.controller.tracking.TrackingController.values`
(for a heading output ``K_omega * dtheta``, ``dtheta`` the fuzzy correction in rad; the
command ``Omega`` is ``Omega_F`` before wheel saturation), ``phi`` the line-of-sight
angle [rad], and ``k`` [1/s].
:func:`~fuzzytrack.analysis.regions.enclosure.enclose_omega` encloses the same
``Omega_F``, converting units and signs as the engine does.

The sufficient condition
------------------------
``k >= k_lo`` at a point with ``phi != 0`` is ``Omega_F >= k_lo phi`` for ``phi > 0``
and ``Omega_F <= k_lo phi`` for ``phi < 0`` (dividing by a negative ``phi`` flips the
inequality).  With ``s = sign(phi)`` both read ``s Omega_F >= k_lo |phi|``.  On a box
``[d_lo, d_hi] x [phi_lo, phi_hi]`` on one side of 0, let ``[a, b]`` be the range of
``|phi|`` (``a = phi_lo, b = phi_hi`` for ``phi > 0``; ``a = -phi_hi, b = -phi_lo`` for
``phi < 0``) and ``[L, U]`` the enclosure of ``Omega_F``.  The lower bound of
``s Omega_F`` is ``L`` for ``s = 1`` and ``-U`` for ``s = -1``, and
``max_{a <= x <= b} k_lo x = max(k_lo a, k_lo b)`` (``k_lo b`` for ``k_lo >= 0``), so

    ``lower(s Omega_F) >= up(max(k_lo a, k_lo b))``  and a rule fires throughout

proves ``k >= k_lo`` at every point of the box (``up`` rounds the products outward;
the enclosure contains the engine's floating-point output, so the engine's own
``Omega_F >= k_lo phi`` holds too).  Where no rule fires ``k`` is undefined, as the
sampled check's ``-inf``: such a box is never proven.

The strip ``|phi| < phi_0`` is not covered: ``k`` is a ratio ``0 / 0`` at ``phi = 0``
and a box touching it would need ``Omega_F >= k_lo phi`` down to ``phi = 0``, where
the enclosure's padding (a relative ``1e-9`` of the output range) exceeds
``k_lo phi``.  Its limit ``k(d, 0)`` is the sampled check's
(:func:`fuzzytrack.analysis.surface.gain.zero_slope`).

The branch and bound
--------------------
The domain's rectangle (its ``d`` and ``phi`` ranges; the exclusion about a
candidate's minimum plays no part here) minus the strip is gridded into boxes of
about ``initial_width``.  Each generation encloses ``Omega_F`` over the open boxes
(numpy-vectorised, one batch per generation):

1. a box meeting the condition above is **proven**;
2. otherwise the exact engine evaluates ``k`` at its centre (and, once the box is at
   the minimum widths or the budget is spent, at its four corners too): a point with
   ``k < k_lo`` or where nothing fires is a **counterexample**, and the box is not
   split further;
3. a box at the minimum widths, or open when the budget of box enclosures is spent
   (it is checked after each generation, so the last one may take it over), is
   **undecided**; the others are bisected along the side that is larger relative to
   the minimum widths.

Every point outside the strip where ``k < k_lo`` lies in a counterexample or an
undecided box; the check is proven when every box is.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from fuzzytrack.analysis.regions.certify import (
    COUNTEREXAMPLE,
    DEFAULT_INITIAL_WIDTH,
    PROVEN,
    UNDECIDED,
    Boxes,
)
from fuzzytrack.analysis.regions.enclosure import check_controller, enclose_omega
from fuzzytrack.analysis.regions.interval import Interval, up
from fuzzytrack.analysis.regions.levels import Domain, default_domain
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import NDArray

__all__ = [
    "DEFAULT_GAIN_MAX_BOXES",
    "DEFAULT_GAIN_MIN_WIDTH",
    "DEFAULT_PHI_0",
    "GAIN_STATUSES",
    "GainCertificate",
    "certify_gain",
    "exact_gain",
    "gain_boxes",
    "proven_boxes",
]

Array = NDArray[np.float64]

#: Half-width of the strip ``|phi| < phi_0`` left out [rad] (about 0.06 deg).
DEFAULT_PHI_0 = 1e-3
#: Minimum box widths (d [m], phi [rad]).
DEFAULT_GAIN_MIN_WIDTH = (1.0 / 256.0, 1.0 / 1024.0)
#: Budget of box enclosures.
DEFAULT_GAIN_MAX_BOXES = 200_000
#: The statuses a box can end with.
GAIN_STATUSES = (PROVEN, COUNTEREXAMPLE, UNDECIDED)


@dataclass(frozen=True)
class GainCertificate:
    """The outcome of :func:`certify_gain`.

    Attributes
    ----------
    k_lo : float
        The gain bound checked [1/s].
    phi_0 : float
        Half-width of the strip ``|phi| < phi_0`` not covered [rad].
    domain : Domain
        Its ``d`` and ``phi`` ranges were checked.
    boxes : Boxes
        The final boxes; they tile the domain's rectangle minus the strip.
    status : ndarray of str, shape (N,)
        One of :data:`GAIN_STATUSES` per box.
    omega : Interval, shape (N,)
        Enclosure of ``Omega_F`` on each box [rad/s] (where a rule fires).
    point : ndarray, shape (N, 2)
        The point ``(d, phi)`` [m, rad] of least ``k - k_lo`` among those evaluated
        exactly in the box (NaN where none was: proven boxes).
    point_omega : ndarray, shape (N,)
        The exact engine's ``Omega_F`` there [rad/s] (NaN where nothing fires).
    stats : dict
        ``boxes_evaluated``, ``points_evaluated``, ``generations``, ``seconds``,
        ``truncated`` (the budget ran out with boxes open), the widths and the budget.
    """

    k_lo: float
    phi_0: float
    domain: Domain
    boxes: Boxes
    status: NDArray[np.str_]
    omega: Interval
    point: Array
    point_omega: Array
    stats: dict = field(default_factory=dict)

    @property
    def proven(self) -> bool:
        """``k >= k_lo`` holds at every point of the domain outside the strip."""
        return bool((self.status == PROVEN).all())

    @property
    def outcome(self) -> str:
        """``"proven"``, ``"counterexample"`` (one at least) or ``"undecided"``."""
        if self.proven:
            return PROVEN
        return COUNTEREXAMPLE if (self.status == COUNTEREXAMPLE).any() else UNDECIDED

    def mask(self, status: str) -> NDArray[np.bool_]:
        """The boxes of one status."""
        return self.status == status

    def counterexamples(self, limit: int | None = 20) -> list[dict]:
        """Points where ``k < k_lo`` or nothing fires, worst first (exact engine).

        Parameters
        ----------
        limit : int, optional
            At most this many (None: all).

        Returns
        -------
        list of dict
            ``{"d", "phi", "omega", "k", "box"}`` [m, rad, rad/s, 1/s, the box's
            ``{"d": [lo, hi], "phi": [lo, hi]}``]; ``omega`` and ``k`` NaN where
            nothing fires.
        """
        idx = np.flatnonzero(self.mask(COUNTEREXAMPLE))
        k = self.point_omega[idx] / self.point[idx, 1]
        idx = idx[np.argsort(np.where(np.isnan(k), -np.inf, k), kind="stable")][:limit]
        boxes = self.boxes.take(idx).as_list()
        return [
            {
                "d": float(self.point[i, 0]),
                "phi": float(self.point[i, 1]),
                "omega": float(self.point_omega[i]),
                "k": float(self.point_omega[i] / self.point[i, 1]),
                "box": box,
            }
            for i, box in zip(idx, boxes, strict=True)
        ]

    def undecided_boxes(self) -> list[dict]:
        """The boxes neither proven nor refuted: ``[{"d": [lo, hi], "phi": [lo, hi]}]``."""
        return self.boxes.take(self.mask(UNDECIDED)).as_list()

    def area_fractions(self) -> dict[str, float]:
        """Share of the checked area (the rectangle minus the strip) in each status."""
        area = self.boxes.area()
        total = float(area.sum())
        return {s: float(area[self.mask(s)].sum() / total) for s in GAIN_STATUSES}

    def uncovered(self) -> str:
        """The sentence naming what the certificate does not cover."""
        return (
            f"the strip |phi| < {self.phi_0:.3g} rad ({math.degrees(self.phi_0):.3g} deg) "
            "is not covered (k = Omega_F / phi is 0/0 at phi = 0)"
        )

    def failure(self) -> str | None:
        """One sentence saying why ``k >= k_lo`` is not proven (None when it is).

        Returns
        -------
        str or None
            The worst counterexample (exact engine) and how much of the checked area
            holds counterexamples, or the count of undecided boxes and why they are.
        """
        if self.proven:
            return None
        shares = self.area_fractions()
        where = f"outside |phi| < {self.phi_0:g} rad"
        if self.outcome == COUNTEREXAMPLE:
            worst = self.counterexamples(1)[0]
            at = f"d = {worst['d']:.4g} m, phi = {worst['phi']:.4g} rad"
            found = (
                f"no rule fires at {at}"
                if math.isnan(worst["k"])
                else f"k = {worst['k']:.3g} 1/s at {at} (exact engine)"
            )
            return (
                f"k >= k_lo = {self.k_lo:g} 1/s is refuted by the interval gain check {where}: "
                f"{found}; boxes holding such a point cover "
                f"{100 * shares[COUNTEREXAMPLE]:.3g} % of the area checked"
            )
        why = (
            f"the budget of {self.stats['max_boxes']} boxes ran out"
            if self.stats["truncated"]
            else "they reached the minimum widths"
        )
        return (
            f"k >= k_lo = {self.k_lo:g} 1/s is not proven by the interval gain check {where}: "
            f"{int(self.mask(UNDECIDED).sum())} boxes "
            f"({100 * shares[UNDECIDED]:.3g} % of the area checked) are undecided ({why})"
        )

    def as_dict(self, limit: int | None = 20) -> dict:
        """Strict JSON data: outcome, bounds, counts, counterexamples, undecided boxes.

        Parameters
        ----------
        limit : int, optional
            At most this many counterexamples and undecided boxes (None: all).

        Returns
        -------
        dict
            Non-finite numbers as strings.
        """
        undecided = self.undecided_boxes()
        return to_jsonable(
            {
                "k_lo": self.k_lo,
                "phi_0": self.phi_0,
                "domain": self.domain.as_dict(),
                "proven": self.proven,
                "outcome": self.outcome,
                "uncovered": self.uncovered(),
                "failure": self.failure(),
                "counts": {s: int(self.mask(s).sum()) for s in GAIN_STATUSES},
                "area_fractions": self.area_fractions(),
                "counterexamples": self.counterexamples(limit),
                "undecided_boxes": undecided if limit is None else undecided[:limit],
                "stats": dict(self.stats),
            }
        )


def gain_boxes(domain: Domain, phi_0: float, width: tuple[float, float]) -> Boxes:
    """The domain's rectangle minus the strip ``|phi| < phi_0``, as boxes of about ``width``.

    Parameters
    ----------
    domain : Domain
        Its ``d`` [m] and ``phi`` [rad] ranges.
    phi_0 : float
        Half-width of the strip [rad], > 0.
    width : (float, float)
        Box size (d [m], phi [rad]).

    Returns
    -------
    Boxes
        The part ``phi >= phi_0`` and the part ``phi <= -phi_0`` (those that are not
        empty), each gridded; no box meets the strip.

    Raises
    ------
    ConfigError
        If the domain's ``phi`` range lies inside the strip.
    """
    p_lo, p_hi = domain.phi
    sides = [(max(p_lo, phi_0), p_hi), (p_lo, min(p_hi, -phi_0))]
    parts = [_grid(domain.d, side, width) for side in sides if side[0] < side[1]]
    if not parts:
        raise ConfigError(
            f"the domain's angle range [{p_lo:g}, {p_hi:g}] rad lies inside the strip "
            f"|phi| < phi_0 = {phi_0:g} rad: nothing is left to check"
        )
    return Boxes(_joined([b.d for b in parts]), _joined([b.phi for b in parts]))


def _grid(
    d_rng: tuple[float, float], p_rng: tuple[float, float], width: tuple[float, float]
) -> Boxes:
    """A grid of boxes of at most ``width`` over the rectangle ``d_rng x p_rng``."""
    nd = max(1, math.ceil((d_rng[1] - d_rng[0]) / width[0]))
    npp = max(1, math.ceil((p_rng[1] - p_rng[0]) / width[1]))
    de, pe = np.linspace(*d_rng, nd + 1), np.linspace(*p_rng, npp + 1)
    D0, P0 = np.meshgrid(de[:-1], pe[:-1], indexing="ij")
    D1, P1 = np.meshgrid(de[1:], pe[1:], indexing="ij")
    return Boxes(Interval(D0.ravel(), D1.ravel()), Interval(P0.ravel(), P1.ravel()))


def proven_boxes(boxes: Boxes, omega: Interval, fires: NDArray[np.bool_], k_lo: float):
    """Where the sufficient condition (module docstring) proves ``k >= k_lo`` on a box.

    Parameters
    ----------
    boxes : Boxes, N boxes
        Each on one side of ``phi = 0`` (``phi_lo > 0`` or ``phi_hi < 0``).
    omega : Interval, shape (N,)
        Enclosure of ``Omega_F`` [rad/s] on each box.
    fires : ndarray of bool, shape (N,)
        Where a rule is proven to fire throughout the box.
    k_lo : float
        [1/s]

    Returns
    -------
    ndarray of bool, shape (N,)
    """
    left = boxes.phi.lo > 0.0  # s = +1: the target on the left
    a = np.where(left, boxes.phi.lo, -boxes.phi.hi)
    b = np.where(left, boxes.phi.hi, -boxes.phi.lo)
    need = up(np.maximum(k_lo * a, k_lo * b))
    lower = np.where(left, omega.lo, -omega.hi)
    return fires & (lower >= need)


def exact_gain(controller: TrackingController, d: Array, phi: Array) -> tuple[Array, Array]:
    """The exact engine's ``Omega_F`` [rad/s] and ``k = Omega_F / phi`` [1/s] at points.

    Parameters
    ----------
    controller : TrackingController
    d, phi : ndarray, shape (N,)
        Points [m, rad], ``phi != 0``.

    Returns
    -------
    omega, k : ndarray, shape (N,)
        NaN where no rule fires.
    """
    omega = controller.omega(d, phi)
    return omega, omega / phi


def _worst_point(
    controller: TrackingController, boxes: Boxes, corners: bool
) -> tuple[Array, Array]:
    """Per box, the exactly evaluated point of least ``k`` (NaN first): ``(N, 2)``, ``(N,)``.

    The centre, and with ``corners`` the four corners as well.
    """
    dc, pc = boxes.centres()
    ds, ps = [dc], [pc]
    if corners:
        for d_end in (boxes.d.lo, boxes.d.hi):
            for p_end in (boxes.phi.lo, boxes.phi.hi):
                ds.append(d_end)
                ps.append(p_end)
    d, phi = np.stack(ds), np.stack(ps)  # (P, N)
    omega, k = exact_gain(controller, d.ravel(), phi.ravel())
    omega, k = omega.reshape(d.shape), k.reshape(d.shape)
    pick = np.argmin(np.where(np.isnan(k), -np.inf, k), axis=0)
    cols = np.arange(d.shape[1])
    point = np.stack([d[pick, cols], phi[pick, cols]], axis=1)
    return point, omega[pick, cols]


def _joined(parts: list[Interval]) -> Interval:
    """The intervals of ``parts`` one after the other."""
    return Interval(np.concatenate([x.lo for x in parts]), np.concatenate([x.hi for x in parts]))


def _check_inputs(
    k_lo: float,
    phi_0: float,
    min_width: tuple[float, float],
    initial_width: tuple[float, float],
    max_boxes: int,
) -> None:
    """Raise :class:`ConfigError` naming the first argument of :func:`certify_gain` amiss."""
    if not math.isfinite(k_lo):
        raise ConfigError(f"k_lo must be a finite gain [1/s], got {k_lo!r}")
    if not (math.isfinite(phi_0) and 0.0 < phi_0 < math.pi):
        raise ConfigError(f"phi_0 must be a strip half-width in (0, pi) rad, got {phi_0!r}")
    for name, width in (("min_width", min_width), ("initial_width", initial_width)):
        if len(width) != 2 or not all(math.isfinite(w) and w > 0 for w in width):
            raise ConfigError(
                f"{name} must be two positive widths (d [m], phi [rad]), got {width}"
            )
    if not (isinstance(max_boxes, int | np.integer) and max_boxes > 0):
        raise ConfigError(f"max_boxes must be a positive integer, got {max_boxes!r}")


def certify_gain(
    controller: TrackingController,
    k_lo: float,
    domain: Domain | None = None,
    *,
    phi_0: float = DEFAULT_PHI_0,
    min_width: tuple[float, float] = DEFAULT_GAIN_MIN_WIDTH,
    initial_width: tuple[float, float] = DEFAULT_INITIAL_WIDTH,
    max_boxes: int = DEFAULT_GAIN_MAX_BOXES,
) -> GainCertificate:
    """Prove ``k(d, phi) >= k_lo`` outside the strip ``|phi| < phi_0``, or refute it.

    Parameters
    ----------
    controller : TrackingController
        Its system must pass :func:`~fuzzytrack.analysis.regions.enclosure.check_enclosable`.
    k_lo : float
        The least gain [1/s].
    domain : Domain, optional
        Its ``d`` [m] and ``phi`` [rad] ranges are checked (default
        :func:`~fuzzytrack.analysis.regions.levels.default_domain`).
    phi_0 : float
        Half-width of the strip about ``phi = 0`` left out [rad] (default
        :data:`DEFAULT_PHI_0`, 1e-3 rad).
    min_width : (float, float)
        Boxes are not split below these widths (d [m], phi [rad]).
    initial_width : (float, float)
        Size of the initial boxes (d [m], phi [rad]).
    max_boxes : int
        Budget of box enclosures, checked after each generation; boxes open when it
        runs out are undecided (``stats["truncated"]``).

    Returns
    -------
    GainCertificate

    Raises
    ------
    ConfigError
        A bound, width or budget out of range.
    UnsupportedSystemError
        The controller's system cannot be enclosed.
    """
    _check_inputs(k_lo, phi_0, min_width, initial_width, max_boxes)
    check_controller(controller)
    domain = default_domain(controller) if domain is None else domain
    start = time.perf_counter()
    frontier = gain_boxes(domain, phi_0, initial_width)
    done: list[tuple] = []
    evaluated, points, generation, truncated = 0, 0, 0, False
    while len(frontier):
        generation += 1
        evaluated += len(frontier)
        enc = enclose_omega(controller, frontier.d, frontier.phi)
        proven = proven_boxes(frontier, enc.output, enc.always_fires, k_lo)
        small = ((frontier.d.hi - frontier.d.lo) <= min_width[0]) & (
            (frontier.phi.hi - frontier.phi.lo) <= min_width[1]
        )
        last = ~proven & (small | (evaluated >= max_boxes))
        open_ = ~proven & ~last
        point = np.full((len(frontier), 2), np.nan)
        omega = np.full(len(frontier), np.nan)
        for rows, corners in ((open_, False), (last, True)):
            if rows.any():
                point[rows], omega[rows] = _worst_point(controller, frontier.take(rows), corners)
                points += int(rows.sum()) * (5 if corners else 1)
        refuted = ~proven & ~(omega / point[:, 1] >= k_lo)
        stop = proven | refuted | last
        truncated |= bool((last & ~small & ~refuted).any())
        status = np.where(proven, PROVEN, np.where(refuted, COUNTEREXAMPLE, UNDECIDED))
        done.append(
            (frontier.take(stop), status[stop], enc.output[stop], point[stop], omega[stop])
        )
        frontier = frontier.take(~stop).split(min_width)
    boxes = Boxes(_joined([x[0].d for x in done]), _joined([x[0].phi for x in done]))
    stats = {
        "boxes_evaluated": evaluated,
        "points_evaluated": points,
        "generations": generation,
        "seconds": time.perf_counter() - start,
        "truncated": truncated,
        "min_width": list(min_width),
        "initial_width": list(initial_width),
        "max_boxes": max_boxes,
    }
    return GainCertificate(
        float(k_lo), float(phi_0), domain, boxes, np.concatenate([x[1] for x in done]),
        _joined([x[2] for x in done]), np.concatenate([x[3] for x in done]),
        np.concatenate([x[4] for x in done]), stats,
    )  # fmt: skip
