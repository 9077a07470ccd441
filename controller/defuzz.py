"""Defuzzifiers: centroid, bisector, mean/smallest/largest of maximum.

Two representations of an aggregated output set are supported, each batched
over ``N`` inference results:

* **piecewise linear (exact)**: the universe cut into ``M`` segments on each of
  which the aggregate is exactly linear, given by the left ends ``x0``, widths
  ``w``, right-limit values ``f0`` at ``x0`` and slopes ``s`` (all ``(N, M)``).
  Integrals are closed-form: no sampling of the output universe.
* **sampled**: values ``y`` (``(N, R)``) at ``R`` midpoints ``x`` of a uniform
  grid.  The ``*_sampled`` functions approximate the exact definitions (the
  quadrature of shapes that cannot be integrated exactly); the ``*_fuzzylite``
  functions are FuzzyLite 6's algorithms, tolerance of 1e-6 included, for the
  ``resolution`` mode.  Sums run left to right in the order FuzzyLite adds them,
  so results match FuzzyLite's to the last bits.

Each function returns ``(value, area)`` with shapes ``(N,)``; ``area == 0``
means nothing fired, and the caller decides what to return then.

The exact (and quadrature) mean of maximum is the midpoint of the smallest and
largest maximisers (MATLAB's ``mom`` averages all maximisers); FuzzyLite's is the
middle of the first maximal plateau.  The three differ only when the maximum is
reached on disjoint pieces.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DEFUZZIFIERS",
    "Defuzzifier",
    "Segments",
    "bisector_exact",
    "bisector_fuzzylite",
    "bisector_sampled",
    "centroid_exact",
    "centroid_fuzzylite",
    "centroid_sampled",
    "lom_exact",
    "lom_fuzzylite",
    "lom_sampled",
    "mom_exact",
    "mom_fuzzylite",
    "mom_sampled",
    "som_exact",
    "som_fuzzylite",
    "som_sampled",
]

Array = NDArray[np.float64]

#: Relative tolerance for "equal to the maximum" in mom/som/lom.
MAX_TOLERANCE = 1e-12


@dataclass(frozen=True)
class Segments:
    """An aggregate that is linear on each segment, batched: every field ``(N, M)``.

    On segment ``k`` of row ``n`` the aggregate is
    ``f(x) = fm[n, k] + s[n, k] * (x - xm[n, k])`` for ``|x - xm| < w / 2``.
    The midpoint form makes every formula below mirror-symmetric in floating
    point: a mirrored aggregate gives the exactly negated centroid.

    Attributes
    ----------
    xm : ndarray, shape (N, M)
        Midpoint of each segment (output units).
    w : ndarray, shape (N, M)
        Width of each segment (output units).
    fm : ndarray, shape (N, M)
        Value of the aggregate at the midpoint (a grade in [0, 1]).
    s : ndarray, shape (N, M)
        Slope of the aggregate on the segment [1 / output unit].
    """

    xm: Array
    w: Array
    fm: Array
    s: Array

    @property
    def x0(self) -> Array:
        """Left end of each segment."""
        return self.xm - 0.5 * self.w

    @property
    def x1(self) -> Array:
        """Right end of each segment (``xm + w / 2``: the mirror image of :attr:`x0`)."""
        return self.xm + 0.5 * self.w

    @property
    def f0(self) -> Array:
        """Right-limit value at the left end of each segment."""
        return self.fm - 0.5 * self.s * self.w

    @property
    def f1(self) -> Array:
        """Left-limit value at the right end of each segment."""
        return self.fm + 0.5 * self.s * self.w

    def areas(self) -> Array:
        """Area under each segment, ``(N, M)``."""
        return self.w * self.fm


def _total(values: Array) -> Array:
    """Sum over the last axis strictly left to right (FuzzyLite's order)."""
    return np.cumsum(values, axis=-1)[..., -1]


def _mirror_sum(values: Array) -> Array:
    """Sum over the last axis pairing the k-th value from each end first.

    A row whose values are reversed and negated sums to exactly the negated
    total, which keeps the centroid of a mirrored aggregate exactly mirrored.
    """
    m = values.shape[-1]
    half = m // 2
    pairs = values[..., :half] + values[..., ::-1][..., :half]
    total = _total(pairs) if half else np.zeros(values.shape[:-1])
    if m % 2:
        total = total + values[..., half]
    return total


# --- exact, on piecewise-linear segments -------------------------------------------------


def centroid_exact(seg: Segments) -> tuple[Array, Array]:
    """Centroid ``int x f dx / int f dx``, closed form per linear segment.

    On a segment, ``int f = w fm`` and ``int x f = xm w fm + s w^3 / 12``.

    Parameters
    ----------
    seg : Segments
        The aggregates, ``(N, M)`` segments each.

    Returns
    -------
    value : ndarray, shape (N,)
        The centroid, exact (nan where nothing fired).
    area : ndarray, shape (N,)
        Area under each aggregate; 0 where nothing fired.
    """
    area_k = seg.areas()
    moment_k = seg.xm * area_k + seg.s * seg.w**3 / 12.0
    area = _mirror_sum(area_k)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = _mirror_sum(moment_k) / area
    return value, area


def bisector_exact(seg: Segments) -> tuple[Array, Array]:
    """The abscissa that splits the area in two equal halves (solved per segment).

    Parameters
    ----------
    seg : Segments
        The aggregates, ``(N, M)`` segments each.

    Returns
    -------
    value : ndarray, shape (N,)
        The bisector, exact (nan where nothing fired).
    area : ndarray, shape (N,)
        Area under each aggregate; 0 where nothing fired.
    """
    area_k = seg.areas()
    cum = np.cumsum(area_k, axis=-1)
    area = cum[:, -1]
    half = area / 2.0
    k = np.minimum((cum < half[:, None]).sum(axis=-1), area_k.shape[1] - 1)
    rows = np.arange(area_k.shape[0])
    before = np.where(k > 0, cum[rows, np.maximum(k - 1, 0)], 0.0)
    rem = half - before
    f0, s, x0, w = seg.f0[rows, k], seg.s[rows, k], seg.x0[rows, k], seg.w[rows, k]
    # Solve f0 t + s t^2 / 2 = rem for t in [0, w].
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = np.sqrt(np.maximum(f0**2 + 2.0 * s * rem, 0.0))
        t_quad = 2.0 * rem / (f0 + disc)
    t = np.where(rem > 0, np.clip(np.nan_to_num(t_quad, nan=0.0), 0.0, w), 0.0)
    return x0 + t, area


def _maxima_exact(seg: Segments) -> tuple[Array, Array, Array]:
    f0, f1 = seg.f0, seg.f1
    fmax = np.maximum(f0.max(axis=-1), f1.max(axis=-1))
    tol = MAX_TOLERANCE * np.maximum(fmax, 1.0)
    at0 = (f0 >= (fmax - tol)[:, None]) & (seg.w > 0)
    at1 = (f1 >= (fmax - tol)[:, None]) & (seg.w > 0)
    x1 = seg.x1
    small = np.minimum(
        np.where(at0, seg.x0, np.inf).min(axis=-1), np.where(at1, x1, np.inf).min(axis=-1)
    )
    large = np.maximum(
        np.where(at1, x1, -np.inf).max(axis=-1), np.where(at0, seg.x0, -np.inf).max(axis=-1)
    )
    return small, large, seg.areas().sum(axis=-1)


def som_exact(seg: Segments) -> tuple[Array, Array]:
    """Smallest abscissa at which the aggregate reaches its maximum.

    Parameters
    ----------
    seg : Segments
        The aggregates, ``(N, M)`` segments each.

    Returns
    -------
    value : ndarray, shape (N,)
        The smallest of maximum, exact (nan where nothing fired).
    area : ndarray, shape (N,)
        Area under each aggregate; 0 where nothing fired.
    """
    small, _, area = _maxima_exact(seg)
    return small, area


def lom_exact(seg: Segments) -> tuple[Array, Array]:
    """Largest abscissa at which the aggregate reaches its maximum.

    Parameters
    ----------
    seg : Segments
        The aggregates, ``(N, M)`` segments each.

    Returns
    -------
    value : ndarray, shape (N,)
        The largest of maximum, exact (nan where nothing fired).
    area : ndarray, shape (N,)
        Area under each aggregate; 0 where nothing fired.
    """
    _, large, area = _maxima_exact(seg)
    return large, area


def mom_exact(seg: Segments) -> tuple[Array, Array]:
    """Midpoint of the smallest and largest maximisers (not FuzzyLite's first plateau).

    Parameters
    ----------
    seg : Segments
        The aggregates, ``(N, M)`` segments each.

    Returns
    -------
    value : ndarray, shape (N,)
        The mean of maximum, exact (nan where nothing fired).
    area : ndarray, shape (N,)
        Area under each aggregate; 0 where nothing fired.
    """
    small, large, area = _maxima_exact(seg)
    return (small + large) / 2.0, area


# --- sampled, FuzzyLite's midpoint rule ------------------------------------------------


def centroid_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Centroid on midpoint samples: ``sum(y x) / sum(y)``, summed left to right.

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.

    Returns
    -------
    value : ndarray, shape (N,)
        The centroid, on the samples (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    area = _total(y)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = _total(y * x) / area
    return value, area


def bisector_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Bisector on midpoint samples: the first sample where the running area reaches half.

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.

    Returns
    -------
    value : ndarray, shape (N,)
        The bisector, on the samples (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    cum = np.cumsum(y, axis=-1)
    area = cum[:, -1]
    k = np.minimum((cum < (area / 2.0)[:, None]).sum(axis=-1), y.shape[1] - 1)
    return x[k], area


def _maxima_sampled(x: Array, y: Array) -> tuple[Array, Array, Array]:
    ymax = y.max(axis=-1)
    at = y >= (ymax - MAX_TOLERANCE * np.maximum(ymax, 1.0))[:, None]
    small = np.where(at, x, np.inf).min(axis=-1)
    large = np.where(at, x, -np.inf).max(axis=-1)
    return small, large, _total(y)


def som_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Smallest sample at which the aggregate reaches its maximum.

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.

    Returns
    -------
    value : ndarray, shape (N,)
        The smallest of maximum, on the samples (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    small, _, area = _maxima_sampled(x, y)
    return small, area


def lom_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Largest sample at which the aggregate reaches its maximum.

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.

    Returns
    -------
    value : ndarray, shape (N,)
        The largest of maximum, on the samples (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    _, large, area = _maxima_sampled(x, y)
    return large, area


def mom_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Midpoint of the smallest and largest maximising samples.

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.

    Returns
    -------
    value : ndarray, shape (N,)
        The mean of maximum, on the samples (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    small, large, area = _maxima_sampled(x, y)
    return (small + large) / 2.0, area


# --- resolution mode: FuzzyLite 6's algorithms on the same midpoints ----------------------
#
# FuzzyLite scans the R midpoints once, comparing with a tolerance (its ``macheps``,
# 1e-6): values closer than that are equal.  The functions below give the scan's
# result without a Python loop over the samples (see each docstring).  Each takes the
# midpoints ``x`` (R,), the samples ``y`` (N, R) and the ends ``lo``, ``hi`` of the range.

#: FuzzyLite's ``fuzzylite::macheps``: values closer than this compare equal there.
FL_MACHEPS = 1e-6


def _fl_eq(a: Array, b: Array) -> NDArray[np.bool_]:
    """FuzzyLite's ``Op::isEq``: equal, or closer than :data:`FL_MACHEPS`."""
    return (a == b) | (np.abs(a - b) < FL_MACHEPS)


def _fl_gt(a: Array, b: Array) -> NDArray[np.bool_]:
    """FuzzyLite's ``Op::isGt``: greater and not equal within the tolerance."""
    return ~_fl_eq(a, b) & (a > b)


def _fl_lt(a: Array, b: Array) -> NDArray[np.bool_]:
    """FuzzyLite's ``Op::isLt``: smaller and not equal within the tolerance."""
    return ~_fl_eq(a, b) & (a < b)


def _first_true(
    predicate: Callable[[NDArray[np.intp]], NDArray[np.bool_]], shape: tuple[int, ...], n: int
) -> NDArray[np.intp]:
    """Smallest ``k`` in ``[0, n]`` with ``predicate(k)`` true, element-wise (``n`` if none).

    ``predicate`` maps an index array of ``shape`` to booleans and must be monotone
    in ``k`` (false, then true); a bisection, about ``log2(n)`` calls.
    """
    lo = np.zeros(shape, dtype=np.intp)
    hi = np.full(shape, n, dtype=np.intp)
    while True:
        open_ = lo < hi
        if not open_.any():
            return lo
        mid = (lo + hi) // 2
        ok = predicate(np.minimum(mid, n - 1)) & open_
        hi = np.where(ok, mid, hi)
        lo = np.where(open_ & ~ok, mid + 1, lo)


def _last_rise(y: Array) -> NDArray[np.intp]:
    """Index where FuzzyLite's scan ``if isGt(y, ymax): ymax = y`` (from ymax = -1) last
    raised ``ymax``, per row of ``y`` ``(N, R)``.

    A raise happens only at a new running maximum ``m``; the next one is the first
    sample of the running maximum ``cummax(y)`` that exceeds ``y`` there by the
    tolerance (a bisection, as ``cummax`` is sorted).  Following these links from
    the first sample, by repeated squaring, gives the last raise.
    """
    n, r = y.shape
    cm = np.maximum.accumulate(y, axis=1)
    rows = np.arange(n)[:, None]
    nxt = _first_true(lambda k: _fl_gt(cm[rows, k], y), (n, r), r)
    link = np.where(nxt < r, nxt, np.arange(r))  # the last raise links to itself
    for _ in range(max(r - 1, 1).bit_length()):
        link = np.take_along_axis(link, link, axis=1)
    return link[:, 0]


def centroid_fuzzylite(x: Array, y: Array, lo: float, hi: float) -> tuple[Array, Array]:
    """FuzzyLite's Centroid: ``sum(y x) / sum(y)``, left to right (:func:`centroid_sampled`).

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.
    lo, hi : float
        Ends of the output universe (FuzzyLite's signature; not every method uses them).

    Returns
    -------
    value : ndarray, shape (N,)
        The centroid, as FuzzyLite computes it (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    return centroid_sampled(x, y)


def som_fuzzylite(x: Array, y: Array, lo: float, hi: float) -> tuple[Array, Array]:
    """FuzzyLite's SmallestOfMaximum: the sample where the running maximum last rose by
    more than the tolerance (see :func:`_last_rise`).

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.
    lo, hi : float
        Ends of the output universe (FuzzyLite's signature; not every method uses them).

    Returns
    -------
    value : ndarray, shape (N,)
        The smallest of maximum, as FuzzyLite computes it (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    return x[_last_rise(y)], _total(y)


def lom_fuzzylite(x: Array, y: Array, lo: float, hi: float) -> tuple[Array, Array]:
    """FuzzyLite's LargestOfMaximum: a left-to-right scan ``if isGE(y, ymax): ymax = y``.

    ``ymax`` may drift down through values equal within the tolerance; the scan
    ends at the first sample that every later sample is below by the tolerance
    (the chain of updates cannot jump over that sample, and stops there).

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.
    lo, hi : float
        Ends of the output universe (FuzzyLite's signature; not every method uses them).

    Returns
    -------
    value : ndarray, shape (N,)
        The largest of maximum, as FuzzyLite computes it (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    later = np.full_like(y, -np.inf)
    later[:, :-1] = np.maximum.accumulate(y[:, ::-1], axis=1)[:, ::-1][:, 1:]
    return x[np.argmax(_fl_lt(later, y), axis=1)], _total(y)


def mom_fuzzylite(x: Array, y: Array, lo: float, hi: float) -> tuple[Array, Array]:
    """FuzzyLite's MeanOfMaximum: the middle of the *first* plateau of the maximum.

    The plateau starts where the running maximum last rose (as in
    :func:`som_fuzzylite`) and runs while the samples stay equal to it within the
    tolerance.  (MATLAB and the exact mode average the smallest and largest
    maximisers instead; the two differ when the maximum is reached on disjoint pieces.)

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.
    lo, hi : float
        Ends of the output universe (FuzzyLite's signature; not every method uses them).

    Returns
    -------
    value : ndarray, shape (N,)
        The mean of maximum, as FuzzyLite computes it (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    r = y.shape[1]
    rows = np.arange(y.shape[0])
    start = _last_rise(y)
    top = y[rows, start]
    below = _fl_lt(y, top[:, None]) & (np.arange(r) > start[:, None])
    end = np.where(below.any(axis=1), np.argmax(below, axis=1) - 1, r - 1)
    return 0.5 * (x[end] + x[start]), _total(y)


def bisector_fuzzylite(x: Array, y: Array, lo: float, hi: float) -> tuple[Array, Array]:
    """FuzzyLite's Bisector: areas grown from both ends, then an inverse weighted average.

    FuzzyLite takes R samples, each from the left while ``isLE(left area, right
    area)`` and from the right otherwise, and returns
    ``(A_l x_r + A_r x_l) / (A_l + A_r)`` with ``x_l``, ``x_r`` the last samples taken.
    This is a merge of the two running sums: the ``i``-th left sample is taken
    after the right samples ``j`` with ``not isLE(L_i, R_j)``, a prefix of them.

    Parameters
    ----------
    x : ndarray, shape (R,)
        Midpoints of the uniform grid of the output universe.
    y : ndarray, shape (N, R)
        The aggregates at ``x``.
    lo, hi : float
        Ends of the output universe (FuzzyLite's signature; not every method uses them).

    Returns
    -------
    value : ndarray, shape (N,)
        The bisector, as FuzzyLite computes it (nan where nothing fired).
    area : ndarray, shape (N,)
        Sum of the samples; 0 where nothing fired.
    """
    n, r = y.shape
    zeros = np.zeros((n, 1))
    left_sums = np.concatenate([zeros, np.cumsum(y, axis=1)], axis=1)  # L_0 .. L_R
    right_sums = np.concatenate([zeros, np.cumsum(y[:, ::-1], axis=1)], axis=1)
    rows = np.arange(n)[:, None]
    before = _first_true(
        lambda j: ~_fl_gt(left_sums[:, :r], right_sums[rows, j]), (n, r), r
    )  # right samples taken before the i-th left one
    n_left = ((np.arange(r) + before) < r).sum(axis=1)
    n_right = r - n_left
    rows = np.arange(n)
    area_l, area_r = left_sums[rows, n_left], right_sums[rows, n_right]
    x_l = np.where(n_left > 0, x[np.maximum(n_left - 1, 0)], lo)
    x_r = np.where(n_right > 0, x[r - np.maximum(n_right, 1)], hi)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = (area_l * x_r + area_r * x_l) / (area_l + area_r)
    return value, _total(y)


@dataclass(frozen=True)
class Defuzzifier:
    """A defuzzification method in its exact and sampled forms.

    Attributes
    ----------
    name : str
        MATLAB's name of the method (``"centroid"``, ``"bisector"``, ...).
    exact : callable
        ``exact(seg) -> (value, area)`` on piecewise-linear aggregates.
    sampled : callable
        ``sampled(x, y) -> (value, area)`` on midpoint samples.
    resolution : callable
        ``resolution(x, y, lo, hi) -> (value, area)``: FuzzyLite's algorithm on samples.
    """

    name: str
    exact: Callable[[Segments], tuple[Array, Array]]
    sampled: Callable[[Array, Array], tuple[Array, Array]]
    resolution: Callable[[Array, Array, float, float], tuple[Array, Array]]


DEFUZZIFIERS: dict[str, Defuzzifier] = {
    d.name: d
    for d in (
        Defuzzifier("centroid", centroid_exact, centroid_sampled, centroid_fuzzylite),
        Defuzzifier("bisector", bisector_exact, bisector_sampled, bisector_fuzzylite),
        Defuzzifier("mom", mom_exact, mom_sampled, mom_fuzzylite),
        Defuzzifier("som", som_exact, som_sampled, som_fuzzylite),
        Defuzzifier("lom", lom_exact, lom_sampled, lom_fuzzylite),
    )
}
