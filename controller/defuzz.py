"""Defuzzifiers: centroid, bisector, mean/smallest/largest of maximum.

Two representations of an aggregated output set are supported, each batched
over ``N`` inference results:

* **piecewise linear (exact)**: the universe cut into ``M`` segments on each of
  which the aggregate is exactly linear, given by the left ends ``x0``, widths
  ``w``, right-limit values ``f0`` at ``x0`` and slopes ``s`` (all ``(N, M)``).
  Integrals are closed-form: no sampling of the output universe.
* **sampled**: values ``y`` (``(N, R)``) at ``R`` midpoints ``x`` of a uniform
  grid, as FuzzyLite samples (its ``resolution``).  Sums run left to right in
  the order FuzzyLite adds them, so results match FuzzyLite's to the last bits.

Each function returns ``(value, area)`` with shapes ``(N,)``; ``area == 0``
means nothing fired, and the caller decides what to return then.

The mean of maximum is FuzzyLite's: the midpoint of the smallest and largest
maximisers (MATLAB's ``mom`` averages all maximisers; the two differ only when
the maximum is reached on disjoint pieces).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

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
    """
    area_k = seg.areas()
    moment_k = seg.xm * area_k + seg.s * seg.w**3 / 12.0
    area = _mirror_sum(area_k)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = _mirror_sum(moment_k) / area
    return value, area


def bisector_exact(seg: Segments) -> tuple[Array, Array]:
    """The abscissa that splits the area in two equal halves (solved per segment)."""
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
    """Smallest abscissa at which the aggregate reaches its maximum."""
    small, _, area = _maxima_exact(seg)
    return small, area


def lom_exact(seg: Segments) -> tuple[Array, Array]:
    """Largest abscissa at which the aggregate reaches its maximum."""
    _, large, area = _maxima_exact(seg)
    return large, area


def mom_exact(seg: Segments) -> tuple[Array, Array]:
    """Midpoint of the smallest and largest maximisers (FuzzyLite's mean of maximum)."""
    small, large, area = _maxima_exact(seg)
    return (small + large) / 2.0, area


# --- sampled, FuzzyLite's midpoint rule ------------------------------------------------


def centroid_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Centroid on midpoint samples: ``sum(y x) / sum(y)``, summed left to right."""
    area = _total(y)
    with np.errstate(invalid="ignore", divide="ignore"):
        value = _total(y * x) / area
    return value, area


def bisector_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Bisector on midpoint samples: the first sample where the running area reaches half."""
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
    """Smallest sample at which the aggregate reaches its maximum."""
    small, _, area = _maxima_sampled(x, y)
    return small, area


def lom_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Largest sample at which the aggregate reaches its maximum."""
    _, large, area = _maxima_sampled(x, y)
    return large, area


def mom_sampled(x: Array, y: Array) -> tuple[Array, Array]:
    """Midpoint of the smallest and largest maximising samples."""
    small, large, area = _maxima_sampled(x, y)
    return (small + large) / 2.0, area


@dataclass(frozen=True)
class Defuzzifier:
    """A defuzzification method in its exact and sampled forms."""

    name: str
    exact: Callable[[Segments], tuple[Array, Array]]
    sampled: Callable[[Array, Array], tuple[Array, Array]]
    resolution: Callable[[Array, Array], tuple[Array, Array]]


DEFUZZIFIERS: dict[str, Defuzzifier] = {
    d.name: d
    for d in (
        Defuzzifier("centroid", centroid_exact, centroid_sampled, centroid_sampled),
        Defuzzifier("bisector", bisector_exact, bisector_sampled, bisector_sampled),
        Defuzzifier("mom", mom_exact, mom_sampled, mom_sampled),
        Defuzzifier("som", som_exact, som_sampled, som_sampled),
        Defuzzifier("lom", lom_exact, lom_sampled, lom_sampled),
    )
}
