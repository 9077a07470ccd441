"""The numba-compiled loops of :mod:`fuzzytrack.controller.kernel` (imported only through it).

Each function runs over the rows of a batch and writes into arrays it is given.  The
arithmetic is that of the numpy path, operation by operation: the membership formulas of
:mod:`fuzzytrack.controller.membership`, the firing of
:func:`~fuzzytrack.controller.engine.fire_rules`, the planned segments of the engine's
exact path and :func:`~fuzzytrack.controller.defuzz.centroid_exact` (but for ``w * w * w``
and the skipped intervals that :mod:`fuzzytrack.controller.kernel` describes).

Compiled at the first call, with ``cache=True`` (the machine code kept in
``__pycache__``, or numba's user-wide cache when that is read-only); when no cache
folder can be written at all, compiled in every process instead.  ``error_model="numpy"``:
a division by zero gives inf or NaN, as in numpy, not an exception.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["centroids", "fire", "ramp_membership"]

Array = NDArray[np.float64]


def _jit(function):
    """``numba.njit`` with an on-disk cache, or without one where none can be written."""
    try:
        return numba.njit(cache=True, error_model="numpy")(function)
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return numba.njit(cache=False, error_model="numpy")(function)


@_jit
def ramp_membership(x: float, a: float, b: float, c: float, d: float) -> float:
    """Membership of ``x`` in ``min(rise a->b, fall c->d)``: trapmf, or trimf with b == c.

    :func:`fuzzytrack.controller.membership.trapmf` for one value, with the same
    operations (so the same result).

    Parameters
    ----------
    x : float
        The input value.
    a, b, c, d : float
        Left foot, left and right shoulders, right foot.

    Returns
    -------
    float
        The grade in [0, 1].
    """
    if b > a:
        if math.isfinite(b - a):
            up = (min(max(x, a), b) - a) / (b - a)
        else:  # a ramp wider than the largest float: halve every term
            up = (0.5 * min(max(x, a), b) - 0.5 * a) / (0.5 * b - 0.5 * a)
    else:
        up = 1.0 if x >= a else 0.0
    if d > c:
        if math.isfinite(d - c):
            down = (d - min(max(x, c), d)) / (d - c)
        else:
            down = 1.0 - (0.5 * min(max(x, c), d) - 0.5 * c) / (0.5 * d - 0.5 * c)
    else:
        down = 1.0 if x <= d else 0.0
    return min(up, down)


@_jit
def fire(
    x: Array,
    ramps: Array,
    term_start: NDArray[np.int64],
    antecedent: NDArray[np.int64],
    weight: Array,
    is_or: NDArray[np.bool_],
    and_prod: bool,
    or_probor: bool,
    firing: Array,
) -> None:
    """Firing strength of every rule, written into ``firing`` ``(N, n_rules)``.

    Parameters
    ----------
    x : ndarray, shape (N, n_inputs)
        Prepared inputs.
    ramps, term_start, antecedent, weight, is_or, and_prod, or_probor
        The fields of :class:`fuzzytrack.controller.kernel.KernelPlan`.
    firing : ndarray, shape (N, n_rules)
        Output: strengths after the weights, in [0, 1].

    Returns
    -------
    None
    """
    n, n_in = x.shape
    n_rules = antecedent.shape[0]
    mu = np.empty(ramps.shape[0])
    for row in range(n):
        for i in range(n_in):
            for t in range(term_start[i], term_start[i + 1]):
                mu[t] = ramp_membership(
                    x[row, i], ramps[t, 0], ramps[t, 1], ramps[t, 2], ramps[t, 3]
                )
        for r in range(n_rules):
            strength = 0.0
            for i in range(n_in):
                code = antecedent[r, i]
                if code == 0:  # "don't care": neutral for the rule's connective
                    degree = 0.0 if is_or[r] else 1.0
                else:
                    degree = mu[term_start[i] + abs(code) - 1]
                    if code < 0:
                        degree = 1.0 - degree
                if is_or[r] and or_probor:  # 1 - prod(1 - mu), as numpy's reduction
                    strength = (1.0 - degree) if i == 0 else strength * (1.0 - degree)
                elif i == 0:
                    strength = degree
                elif is_or[r]:
                    strength = max(strength, degree)
                elif and_prod:
                    strength = strength * degree
                else:
                    strength = min(strength, degree)
            if is_or[r] and or_probor:
                strength = 1.0 - strength
            firing[row, r] = strength * weight[r]


@_jit
def centroids(
    firing: Array,
    unit_start: NDArray[np.int64],
    unit_rules: NDArray[np.int64],
    static_pos: NDArray[np.int64],
    static_x: Array,
    kind: NDArray[np.int64],
    cu: NDArray[np.int64],
    cv: NDArray[np.int64],
    ym_u: Array,
    sl_u: Array,
    ym_v: Array,
    sl_v: Array,
    xc: Array,
    cand_lo: Array,
    cand_hi: Array,
    cand_start: NDArray[np.int64],
    cands: NDArray[np.int64],
    line_start: NDArray[np.int64],
    line_unit: NDArray[np.int64],
    line_ym: Array,
    line_sl: Array,
    seg_xc: Array,
    imp_prod: bool,
    agg_sum: bool,
    tiny: float,
    value: Array,
    area: Array,
    fired: NDArray[np.bool_],
) -> None:
    """Closed-form centroid of one output's piecewise-linear aggregate, row by row.

    Parameters
    ----------
    firing : ndarray, shape (N, n_rules)
        Rule strengths (:func:`fire`).  The remaining arrays are one output's, from
        :func:`fuzzytrack.controller.kernel._output_arrays`, in abscissae divided by
        ``2**exponent``:
    unit_start, unit_rules : ndarray of int
        Unit ``u`` cuts at the max of the strengths of rules
        ``unit_rules[unit_start[u]:unit_start[u + 1]]``.
    static_pos : ndarray of int, shape (n_intervals + 1,)
        Knot index of each static knot; interval ``i``'s segments are
        ``static_pos[i]:static_pos[i + 1]``.
    static_x : ndarray, shape (n_intervals + 1,)
        The static knots.
    kind : ndarray of int, shape (C,)
        Per candidate breakpoint: 0 where a line meets a cut level, 1 where two scaled
        lines cross.
    cu, cv : ndarray of int, shape (C,)
        The candidate's units (``cv`` for crossings only).
    ym_u, sl_u, ym_v, sl_v : ndarray, shape (C,)
        The candidate's lines ``ym + sl (x - xc)`` (``_v`` for crossings only).
    xc : ndarray, shape (C,)
        Centre of the candidate's static interval.
    cand_lo, cand_hi : ndarray, shape (C,)
        The candidate's static interval (it is clipped to it).
    cand_start, cands : ndarray of int
        Interval ``i``'s candidates are ``cands[cand_start[i]:cand_start[i + 1]]``.
    line_start, line_unit : ndarray of int
        Interval ``i``'s lines are ``line_start[i]:line_start[i + 1]``, of units
        ``line_unit``.
    line_ym, line_sl : ndarray
        Those lines, ``ym + sl (x - xc)`` about the centre of each segment's interval.
    seg_xc : ndarray, shape (M,)
        Centre of the static interval of each segment.
    imp_prod, agg_sum : bool
        Implication prod (else min), aggregation sum (else max).
    tiny : float
        The smallest normal float (the floor of a segment's half width in its slope).
    value, area : ndarray, shape (N,)
        Output: the centroid (NaN where the area is 0) and the aggregate's area, in
        the scaled abscissae.
    fired : ndarray of bool, shape (N,)
        Output: True where a unit's cut level is positive.

    Returns
    -------
    None
    """
    n = firing.shape[0]
    n_units = unit_start.size - 1
    n_intervals = static_pos.size - 1
    n_knots = static_pos[-1] + 1
    m = n_knots - 1
    alpha = np.empty(n_units)
    knots = np.empty(n_knots)
    buffer = np.empty(max(cands.size, 1))
    area_k = np.empty(m)
    moment_k = np.empty(m)
    half = m // 2
    for row in range(n):
        any_fired = False
        for u in range(n_units):
            a = firing[row, unit_rules[unit_start[u]]]
            for k in range(unit_start[u] + 1, unit_start[u + 1]):
                a = max(a, firing[row, unit_rules[k]])
            alpha[u] = a
            any_fired = any_fired or a > 0.0
        fired[row] = any_fired
        for i in range(n_intervals + 1):
            knots[static_pos[i]] = static_x[i]
        for i in range(n_intervals):
            live = False
            for j in range(line_start[i], line_start[i + 1]):
                live = live or alpha[line_unit[j]] > 0.0
            if not live:  # every implied set is 0 here: so is each segment's area and moment
                for s in range(static_pos[i], static_pos[i + 1]):
                    area_k[s] = 0.0
                    moment_k[s] = 0.0
                continue
            count = cand_start[i + 1] - cand_start[i]
            for j in range(count):
                c = cands[cand_start[i] + j]
                if kind[c] == 0:  # where a line meets a cut level
                    p = xc[c] + (alpha[cu[c]] - ym_u[c]) / sl_u[c]
                else:  # where two scaled lines cross
                    au, av = alpha[cu[c]], alpha[cv[c]]
                    num = av * ym_v[c] - au * ym_u[c]
                    den = au * sl_u[c] - av * sl_v[c]
                    t = num / den if den != 0.0 else 0.0
                    p = xc[c] + (t if math.isfinite(t) else 0.0)
                p = min(max(p, cand_lo[c]), cand_hi[c])
                k = j  # insertion sort of the interval's candidates
                while k > 0 and buffer[k - 1] > p:
                    buffer[k] = buffer[k - 1]
                    k -= 1
                buffer[k] = p
            for j in range(count):
                knots[static_pos[i] + 1 + j] = buffer[j]
            for s in range(static_pos[i], static_pos[i + 1]):
                x0, x1 = knots[s], knots[s + 1]
                xm = 0.5 * (x0 + x1)
                w = x1 - x0
                qw = 0.25 * w
                t = xm - seg_xc[s]
                t1, t3 = t - qw, t + qw
                f1 = f3 = 0.0
                for j in range(line_start[i], line_start[i + 1]):
                    a = alpha[line_unit[j]]
                    l1 = line_ym[j] + line_sl[j] * t1
                    l3 = line_ym[j] + line_sl[j] * t3
                    if imp_prod:
                        p1, p3 = l1 * a, l3 * a
                    else:
                        p1, p3 = min(l1, a), min(l3, a)
                    if j == line_start[i]:
                        f1, f3 = p1, p3
                    elif agg_sum:
                        f1, f3 = f1 + p1, f3 + p3
                    else:
                        f1, f3 = max(f1, p1), max(f3, p3)
                f1, f3 = max(f1, 0.0), max(f3, 0.0)
                slope = (f3 - f1) / max(0.5 * w, tiny)
                area_k[s] = w * (0.5 * (f1 + f3))
                moment_k[s] = xm * area_k[s] + slope * (w * w * w) / 12.0
        total_area = 0.0
        total_moment = 0.0
        for k in range(half):  # paired from both ends: a mirrored row sums to the negation
            total_area += area_k[k] + area_k[m - 1 - k]
            total_moment += moment_k[k] + moment_k[m - 1 - k]
        if m % 2:
            total_area += area_k[half]
            total_moment += moment_k[half]
        area[row] = total_area
        value[row] = total_moment / total_area
