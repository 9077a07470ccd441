"""The analysed domain and the sublevel sets of a candidate: ROA level and ultimate bound.

Every tier (sampled, optimised, certified) ends with the same question: given
the set ``B`` of points where the worst-case derivative is not known to be
negative (and the excluded neighbourhood of the target set), which levels
``b* < c*`` of the candidate ``W`` have ``dW/dt < 0`` on the whole annulus
``{b* < W < c*}`` of the domain?  Then (the standard argument, e.g. Khalil,
*Nonlinear Systems*, 3rd ed., Thm 4.18):

* for every ``c`` in ``[b*, c*)`` the sublevel set ``{W <= c}`` is forward
  invariant, as long as it lies inside the domain (``c*`` is capped by the
  least value of ``W`` on the domain's boundary, :func:`level_cap`);
* every solution starting in it enters ``{W <= b* + eps}`` for every
  ``eps > 0`` in finite time and stays there: ``b*`` is the *ultimate bound*,
  and ``c*`` the *region-of-attraction level* (a supremum).

:func:`level_gap` computes ``(b*, c*)`` from the levels covered by ``B``:
``b*`` is the top of the run of covered levels that starts at the bottom (the
target set), ``c*`` the next covered level (or the cap).  :func:`band` turns a
level into a guaranteed band on ``d`` and ``phi``.

The angle ``phi`` lives on a circle: ``phi = -pi`` and ``phi = pi`` are one
line of states, not a boundary.  ``W`` is continuous across it; where the
sublevel set reaches it, the derivative is checked on both sides (a solution
crossing the wrap decreases ``W`` if both one-sided derivatives are negative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Default half-widths of the excluded neighbourhood of the target set [m, rad].
DEFAULT_EXCLUSION = (0.05, 0.05)
#: Default lower end of the distance range, as a fraction of the safe distance.
DEFAULT_D_MIN_FRACTION = 0.1
#: A gap narrower than this, relative to its upper level, is no gap (rounding).
GAP_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Domain:
    """The rectangle of ``(d, phi)`` analysed, and the neighbourhood left out.

    Parameters
    ----------
    d : (float, float)
        Distance range [m], ``0 < d_lo < d_hi``: ``d = 0`` (collision, where the
        error dynamics (16) are singular) is always left out.
    phi : (float, float)
        Angle range [rad] inside ``[-pi, pi]``; the full circle by default.
    exclusion : (float, float)
        Half-widths ``(r_d, r_phi)`` [m, rad] of the box around the candidate's
        minimum that is left out (nothing is claimed there).
    """

    d: tuple[float, float]
    phi: tuple[float, float] = (-math.pi, math.pi)
    exclusion: tuple[float, float] = DEFAULT_EXCLUSION

    def __post_init__(self) -> None:
        d_lo, d_hi = (float(x) for x in self.d)
        p_lo, p_hi = (float(x) for x in self.phi)
        if not (0.0 < d_lo < d_hi and math.isfinite(d_hi)):
            raise ConfigError(
                f"distance range [{d_lo}, {d_hi}] must satisfy 0 < d_lo < d_hi "
                "(d = 0 is singular in (16) and is always excluded)"
            )
        if not (-math.pi <= p_lo < p_hi <= math.pi):
            raise ConfigError(f"angle range [{p_lo}, {p_hi}] must lie inside [-pi, pi]")
        r_d, r_p = (float(x) for x in self.exclusion)
        if not (r_d >= 0.0 and r_p >= 0.0):
            raise ConfigError(f"exclusion half-widths {self.exclusion} must be >= 0")
        object.__setattr__(self, "d", (d_lo, d_hi))
        object.__setattr__(self, "phi", (p_lo, p_hi))
        object.__setattr__(self, "exclusion", (r_d, r_p))

    @property
    def full_circle(self) -> bool:
        """True if ``phi`` covers the whole circle (no angle boundary)."""
        return self.phi == (-math.pi, math.pi)

    def excluded_box(self, candidate: Candidate) -> tuple[tuple[float, float], ...] | None:
        """The excluded box ``((d_lo, d_hi), (phi_lo, phi_hi))`` inside the domain, or None."""
        d0, p0 = candidate.minimum
        r_d, r_p = self.exclusion
        d_lo, d_hi = max(d0 - r_d, self.d[0]), min(d0 + r_d, self.d[1])
        p_lo, p_hi = max(p0 - r_p, self.phi[0]), min(p0 + r_p, self.phi[1])
        if d_lo >= d_hi or p_lo >= p_hi:
            return None
        return ((d_lo, d_hi), (p_lo, p_hi))

    def as_dict(self) -> dict:
        """Plain data for JSON."""
        return {"d": list(self.d), "phi": list(self.phi), "exclusion": list(self.exclusion)}


def default_domain(controller: TrackingController) -> Domain:
    """``d`` from ``0.1 d_s`` to the top of the fuzzy distance universe, all of ``phi``.

    Parameters
    ----------
    controller : TrackingController
        Its distance universe [m] and safe distance ``d_s``.

    Returns
    -------
    Domain
        The domain of the region analysis.

    Raises
    ------
    ConfigError
        If ``d_s`` is not inside the distance universe: the candidates are centred on
        ``(d_s, 0)``, so no region about it lies in the controller's domain.
    """
    d_lo, d_hi = domain_bounds(controller)
    d_s = controller.params.d_s
    if not d_s < d_hi:
        raise ConfigError(
            f"the safe distance d_s = {d_s:g} m is not inside the distance universe "
            f"(up to {d_hi:g} m): the regions are about (d_s, 0), outside the domain the "
            "fuzzy system covers; give tracking.d_s inside it"
        )
    return Domain((d_lo, d_hi))


def domain_bounds(controller: TrackingController) -> tuple[float, float]:
    """The distances of :func:`default_domain` [m]: ``0.1 d_s`` to the universe's top.

    Parameters
    ----------
    controller : TrackingController
        Its distance universe and safe distance.

    Returns
    -------
    tuple of float
        ``(d_lo, d_hi)``, unchecked (for size estimates made before the analysis).
    """
    return DEFAULT_D_MIN_FRACTION * controller.params.d_s, controller.distance_range[1]


def level_cap(candidate: Candidate, domain: Domain) -> float:
    """A lower bound of the least value of the candidate on the domain's boundary.

    The boundary is the edges ``d = d_lo`` and ``d = d_hi``, and the edges
    ``phi = phi_lo, phi_hi`` unless the domain covers the whole circle.  A
    sublevel set ``{W <= c}`` with ``c`` below the cap lies inside the domain.
    """
    (d_lo, d_hi), (p_lo, p_hi) = domain.d, domain.phi
    edges = [((d_lo, d_lo), (p_lo, p_hi)), ((d_hi, d_hi), (p_lo, p_hi))]
    if not domain.full_circle:
        edges += [((d_lo, d_hi), (p_lo, p_lo)), ((d_lo, d_hi), (p_hi, p_hi))]
    d_box = Interval(np.array([e[0][0] for e in edges]), np.array([e[0][1] for e in edges]))
    p_box = Interval(np.array([e[1][0] for e in edges]), np.array([e[1][1] for e in edges]))
    return float(candidate.value_range(d_box, p_box).lo.min())


def exclusion_floor(candidate: Candidate, domain: Domain) -> float:
    """An upper bound of the candidate on the excluded box (0 if nothing is excluded)."""
    box = domain.excluded_box(candidate)
    if box is None:
        return 0.0
    (d_lo, d_hi), (p_lo, p_hi) = box
    rng = candidate.value_range(Interval(d_lo, d_hi), Interval(p_lo, p_hi))
    return float(rng.hi)


@dataclass(frozen=True)
class Levels:
    """The result of :func:`level_gap` for one candidate.

    Attributes
    ----------
    ultimate_bound : float or None
        ``b*``; None if no annulus of decrease exists.
    roa_level : float or None
        ``c*`` (a supremum: every ``c < c*`` is certified by the tier).
    floor : float
        Levels ``<= floor`` are covered by the excluded neighbourhood.
    cap : float
        Sublevel sets below the cap lie inside the domain.
    """

    ultimate_bound: float | None
    roa_level: float | None
    floor: float
    cap: float

    @property
    def exists(self) -> bool:
        return self.ultimate_bound is not None


def covered_run(lo: ArrayLike, hi: ArrayLike, floor: float) -> tuple[float, float]:
    """The run of covered levels that starts at ``[0, floor]``, and the next covered level.

    Parameters
    ----------
    lo, hi : array_like, shape (M,)
        Levels ``[lo_i, hi_i]`` covered by each item (closed intervals).
    floor : float
        Levels ``[0, floor]`` count as covered.

    Returns
    -------
    top : float
        The top of the run: every level in ``[0, top]`` is covered (an item starting at
        ``top`` exactly continues the run).
    next : float
        The least ``lo_i`` above ``top`` (``inf`` if there is none).
    """
    lo, hi = np.asarray(lo, dtype=float).ravel(), np.asarray(hi, dtype=float).ravel()
    order = np.argsort(lo, kind="stable")
    lo, hi = lo[order], hi[order]
    # Top of the covered run before item i: the floor and every earlier item's upper end.
    reach = np.maximum.accumulate(np.concatenate([[float(floor)], hi]))
    starts_gap = np.flatnonzero(lo > reach[:-1])
    if starts_gap.size:
        i = int(starts_gap[0])
        return float(reach[i]), float(lo[i])
    return float(reach[-1]), math.inf


def covered_components(lo: ArrayLike, hi: ArrayLike, floor: float) -> tuple[Array, Array]:
    """The covered levels as disjoint closed intervals: ``[0, floor]`` and the items, merged.

    Parameters
    ----------
    lo, hi : array_like, shape (M,)
        Levels ``[lo_i, hi_i]`` covered by each item (closed intervals; two that touch
        merge, as in :func:`covered_run`).
    floor : float
        Levels ``[0, floor]`` count as covered.

    Returns
    -------
    starts, ends : ndarray, shape (K,)
        The components ``[starts[k], ends[k]]``, sorted and disjoint.
    """
    lo = np.concatenate([[0.0], np.asarray(lo, dtype=float).ravel()])
    hi = np.concatenate([[float(floor)], np.asarray(hi, dtype=float).ravel()])
    order = np.argsort(lo, kind="stable")
    lo, hi = lo[order], hi[order]
    reach = np.maximum.accumulate(hi)
    first = np.concatenate([[True], lo[1:] > reach[:-1]])
    starts = lo[first]
    ends = reach[np.concatenate([np.flatnonzero(first)[1:] - 1, [lo.size - 1]])]
    return starts, ends


def level_gap(lo: ArrayLike, hi: ArrayLike, floor: float, cap: float) -> Levels:
    """The first gap in the levels covered by the "bad" set, above the target set.

    Parameters
    ----------
    lo, hi : array_like, shape (M,)
        Levels ``[lo_i, hi_i]`` of the candidate covered by each bad item (a box
        where the derivative is not proven negative, or a point: ``lo = hi``).
    floor : float
        Levels ``[0, floor]`` count as covered (the excluded neighbourhood).
    cap : float
        Upper limit for the region-of-attraction level (:func:`level_cap`).

    Returns
    -------
    Levels
        ``b*`` = top of the covered run starting at ``[0, floor]``, ``c*`` = the
        next covered level, or ``cap``; no gap if ``b*`` reaches ``c*`` (to
        :data:`GAP_TOLERANCE`).
    """
    top, nxt = covered_run(lo, hi, floor)
    roa = min(nxt, float(cap))
    if top >= roa * (1.0 - GAP_TOLERANCE):
        return Levels(None, None, float(floor), float(cap))
    return Levels(top, roa, float(floor), float(cap))


def band(candidate: Candidate, level: float) -> dict:
    """Guaranteed ranges of ``d`` and ``phi`` on ``{W <= level}``.

    Returns
    -------
    dict
        ``{"d": [lo, hi], "phi": [-a, a], "distance_error": r}`` [m, rad, m]: for the
        corrected candidate ``|d - d_s| <= r = sqrt(2 level / lambda)`` and
        ``|phi| <= min(pi, sqrt(2 level))``; for the paper's ``d <= level / lambda``.
    """
    lam = candidate.lam
    a = min(math.pi, math.sqrt(2.0 * max(level, 0.0)))
    if candidate.name == "corrected":
        r = math.sqrt(2.0 * max(level, 0.0) / lam)
        d_s = candidate.params.d_s
        return {"d": [d_s - r, d_s + r], "phi": [-a, a], "distance_error": r}
    return {"d": [0.0, level / lam], "phi": [-a, a], "distance_error": None}


def sublevel_area(candidate: Candidate, level: float, domain: Domain, n: int = 401) -> float:
    """Area [m rad] of ``{W <= level}`` inside the domain (midpoint rule, ``n x n`` cells)."""
    (d_lo, d_hi), (p_lo, p_hi) = domain.d, domain.phi
    hd, hp = (d_hi - d_lo) / n, (p_hi - p_lo) / n
    dd = d_lo + hd * (np.arange(n) + 0.5)
    pp = p_lo + hp * (np.arange(n) + 0.5)
    D, P = np.meshgrid(dd, pp, indexing="ij")
    return float(np.count_nonzero(candidate.value(D, P) <= level) * hd * hp)
