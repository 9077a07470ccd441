"""A generic reference for the engine's exact aggregate (tests only).

The engine (:func:`fuzzytrack.controller.engine._planned_segments`) cuts the output range at
a precomputed plan; this reference finds the same piecewise-linear aggregate the
slow, general way: every implied set evaluated at every candidate knot (term
knots, cut points, pairwise crossings).  The tests compare the two.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from fuzzytrack.controller.defuzz import Segments
from fuzzytrack.controller.engine import Mamdani, _Unit

Array = np.ndarray


def unit_knots(fis: Mamdani, o: int, unit: _Unit, alpha: Array) -> Array:
    """Breakpoints of one implied set, ``(N, K)``: term knots and, for min, cut points.

    A segment the cut level does not cross contributes the centre of the
    universe as a placeholder knot (harmless, and mirror-symmetric).
    """
    var = fis.outputs[o]
    xs, ys = var.terms[unit.term].knots()
    xs_a, ys_a = np.asarray(xs), np.asarray(ys)
    if unit.negated:
        ys_a = 1.0 - ys_a
    n = alpha.shape[0]
    knots = [np.broadcast_to(xs_a, (n, xs_a.size))]
    if fis.imp_method == "min":
        y0, y1 = ys_a[:-1], ys_a[1:]
        x0, x1 = xs_a[:-1], xs_a[1:]
        a = alpha[:, None]
        sloped = y1 != y0
        inside = sloped & (a > np.minimum(y0, y1)) & (a < np.maximum(y0, y1))
        with np.errstate(invalid="ignore", divide="ignore"):
            cut = (x0 * (y1 - a) + x1 * (a - y0)) / np.where(sloped, y1 - y0, 1.0)
        knots.append(np.where(inside, cut, 0.5 * (var.lo + var.hi)))
    return np.concatenate(knots, axis=1)


def supports_overlap(fis: Mamdani, o: int, u: _Unit, v: _Unit) -> bool:
    """Whether the supports of two implied sets overlap (a negated set covers everything)."""

    def support(unit: _Unit) -> tuple[float, float]:
        if unit.negated:
            return (-np.inf, np.inf)
        xs, _ = fis.outputs[o].terms[unit.term].knots()
        return (xs[0], xs[-1])

    (a0, a1), (b0, b1) = support(u), support(v)
    return a0 < b1 and b0 < a1


def generic_segments(fis: Mamdani, o: int, units: list[_Unit], alpha: Array) -> Segments:
    """Cut the range of output ``o`` into segments on which the aggregate is linear."""
    var = fis.outputs[o]
    n = alpha.shape[0]
    knots_u = [unit_knots(fis, o, u, alpha[:, k]) for k, u in enumerate(units)]
    knots = [np.full((n, 1), var.lo), np.full((n, 1), var.hi), *knots_u]
    if fis.agg_method == "max":
        for i, j in combinations(range(len(units)), 2):
            if not supports_overlap(fis, o, units[i], units[j]):
                continue
            pair = np.sort(np.concatenate([knots_u[i], knots_u[j]], axis=1), axis=1)
            line = lines(
                pair,
                lambda x, i=i, j=j: (
                    fis._implied(o, units[i], x, alpha[:, i, None])
                    - fis._implied(o, units[j], x, alpha[:, j, None])
                ),
            )
            knots.append(crossings(line, 0.5 * (var.lo + var.hi)))
    allknots = np.sort(np.clip(np.concatenate(knots, axis=1), var.lo, var.hi), axis=1)
    return lines(allknots, lambda x: fis._aggregate(o, units, x, alpha))


def lines(knots: Array, f) -> Segments:
    """Segments between consecutive ``knots`` (``(N, K)``) of a function linear on each.

    ``f`` is evaluated at the quarter points ``xm -+ w/4`` of each segment only,
    so jumps at the knots (shoulder terms with a == b) do not matter.
    """
    x0, x1 = knots[:, :-1], knots[:, 1:]
    xm = 0.5 * (x0 + x1)
    w = x1 - x0
    q1 = f(xm - 0.25 * w)
    q3 = f(xm + 0.25 * w)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(w > 0, (q3 - q1) / (0.5 * w), 0.0)
    return Segments(xm=xm, w=w, fm=0.5 * (q1 + q3), s=s)


def crossings(diff: Segments, placeholder: float) -> Array:
    """Zeros of a piecewise-linear difference inside its segments; ``placeholder`` elsewhere."""
    xa = diff.xm - 0.25 * diff.w
    xb = diff.xm + 0.25 * diff.w
    qa = diff.fm - 0.25 * diff.s * diff.w
    qb = diff.fm + 0.25 * diff.s * diff.w
    crosses = (diff.f0 * diff.f1 < 0) & (diff.w > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        root = (xa * qb - xb * qa) / (qb - qa)
    return np.where(crosses, root, placeholder)
