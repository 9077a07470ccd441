"""A sound enclosure of a Mamdani or Sugeno system's output over a box of inputs.

For a box ``[lo_1, hi_1] x ... x [lo_n, hi_n]`` of inputs, :func:`enclose_fis`
returns an interval that contains the centroid output at *every* point of the
box (in exact real arithmetic, then widened by :data:`ENGINE_PAD_RELATIVE` to
contain the engine's floating-point result too).  The steps, all with
outward-rounded interval arithmetic (:mod:`fuzzytrack.analysis.regions.interval`):

1. **Input memberships.**  A ``trimf``/``trapmf`` term is piecewise linear, so
   its range over ``[lo, hi]`` is the hull of its values at ``lo``, ``hi`` and
   at the knots inside (:func:`membership_range`).  Inputs are clipped to their
   universes first, as the engine clips them.
2. **Firing strengths.**  AND (min, prod), OR (max, probor), NOT and the rule
   weight are monotone, so interval strengths follow (:func:`firing_range`);
   under max aggregation, rules with one consequent merge into one *unit* with
   level ``alpha_j`` (the max of their strengths).
3. **Aggregate bounds.**  Implication (min, prod) is monotone in ``alpha``, so
   the aggregate ``A(y) = max_j imp(mu_j(y), alpha_j)`` at any point of the box
   lies between ``A_lo`` (all ``alpha`` at their lower bounds) and ``A_hi``
   (upper bounds).  :func:`aggregate_bounds` bounds these by piecewise-linear
   functions ``Al <= A_lo`` and ``Au >= A_hi`` on a partition of the output
   universe: on a cell where every ``mu_j`` is linear and no cut point of
   ``A_hi`` lies inside, ``A_hi`` is a maximum of linear functions, hence
   convex, hence below the chord of upper values at the cell's ends; cells
   enclosing a cut point (of width a few ulps) get the constant
   ``max_j alpha_hi_j``.  ``A_lo`` is above each ``min(mu_j, alpha_j)``
   (concave on the cell), hence above that term's chord of lower values.
   Crossing points of the implied sets are added to the partition (not
   needed for soundness, only for tightness).
4. **Extreme centroids** (Karnik-Mendel).  For any ``A`` with
   ``Al <= A <= Au`` and any ``k``,

   .. math::  \\int (y - k) A \\,dy \\ge -h(k), \\quad
              h(k) = \\int_{y<k} (k - y) A_u \\,dy - \\int_{y>k} (y - k) A_l \\,dy,

   so ``h(k) <= 0`` proves ``centroid(A) >= k``.  ``h`` is increasing
   (``h' = int_{y<k} Au + int_{y>k} Al >= 0``) and its root is the KM left
   centroid ``c_l`` (the minimum over switch points of the centroid of ``Au``
   left of the switch and ``Al`` right of it).  :func:`centroid_bounds`
   evaluates ``h`` exactly on the partition, finds the last breakpoint with
   ``h <= 0`` and, inside the next cell, the largest ``k`` at which the
   quadratic upper model ``h(P) + t D(P) + t^2 max(Au - Al) / 2`` is still
   ``<= 0``: a rigorous lower bound that equals the centroid when the box is
   a point.  The right centroid ``c_r`` is the mirror image.

Only the operators above are supported: :func:`check_enclosable` raises
:class:`UnsupportedSystemError` for anything else (other membership shapes,
sum/probor aggregation, another defuzzifier, negated consequents).

Sugeno systems
--------------
For a :class:`~fuzzytrack.controller.sugeno.Sugeno` system :func:`enclose_fis`
calls :func:`enclose_sugeno`: steps 1 and 2 as above give each rule's strength
``w_r`` in ``[wl_r, wh_r]``; each consequent ``z_r`` is enclosed over the
(clipped) box, a linear one as ``sum_i a_i [lo_i, hi_i] + c`` in outward-rounded
arithmetic, in ``[zl_r, zh_r]``.  ``wtsum`` is then the interval sum of
``w_r z_r``.  For ``wtaver``, ``sum w z / sum w`` is smallest with every ``z_r``
at ``zl_r`` and, over the box of strengths, at a Karnik-Mendel switch point:
with the rules sorted by ``zl``, the ``k`` smallest take ``wh`` and the others
``wl``.  :func:`weighted_average_range` evaluates every switch point (``R + 1``
of them) in interval arithmetic and keeps the smallest lower bound; the maximum
is the mirror image (``zh``, the largest ``z`` take ``wh``).  The range is exact
in real arithmetic; only the engine's own rounding is padded for.  Input terms
must be ``trimf``/``trapmf``; the output's terms (constant, linear) are all
supported.  ``always_fires`` is ``sum wl > 0``: a rule fires everywhere in the box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from itertools import combinations

import numpy as np
from fuzzytrack.analysis.regions.interval import (
    Interval,
    clip,
    cumsum,
    down,
    imax,
    imin,
    mul_nonneg,
    scale,
    up,
)
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import FuzzyTrackError
from fuzzytrack.controller.roles import Signal
from fuzzytrack.controller.rules import rule_matrices
from fuzzytrack.controller.sugeno import FuzzySystem, Sugeno
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term, Variable
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Widening of the enclosure, relative to the output range, covering the engine's
#: floating-point error (a few hundred ulps at most for the paper's system).
ENGINE_PAD_RELATIVE = 1e-9
SUPPORTED_SHAPES = ("trimf", "trapmf")


class UnsupportedSystemError(FuzzyTrackError, ValueError):
    """The fuzzy system uses an operator or shape the enclosure cannot bound."""


def check_enclosable(fis: FuzzySystem, output: int = 0) -> None:
    """Raise :class:`UnsupportedSystemError` unless output ``output`` can be enclosed.

    Supported: inputs and outputs of ``trimf``/``trapmf`` terms, AND min/prod,
    OR max/probor, NOT in antecedents, implication min/prod, max aggregation,
    centroid defuzzification, consequents without NOT.  A Sugeno system: inputs
    of ``trimf``/``trapmf`` terms and at least one rule concluding the output
    (its constant and linear consequents and both defuzzifiers are supported).

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The system.
    output : int
        Index of the output.

    Raises
    ------
    UnsupportedSystemError
        Naming the system and everything that cannot be enclosed.
    """
    if isinstance(fis, Sugeno):
        _check_sugeno(fis, output)
        return
    problems = []
    if fis.defuzz_method != "centroid":
        problems.append(f"DefuzzMethod {fis.defuzz_method!r} (only 'centroid')")
    if fis.agg_method != "max":
        problems.append(f"AggMethod {fis.agg_method!r} (only 'max')")
    for var in (*fis.inputs, fis.outputs[output]):
        for term in var.terms:
            if term.shape not in SUPPORTED_SHAPES:
                problems.append(
                    f"term {term.name!r} of {var.name!r} is {term.shape} "
                    f"(only {', '.join(SUPPORTED_SHAPES)})"
                )
    _, consequent, _, _ = rule_matrices(fis.rules)
    if (consequent[:, output] < 0).any():
        problems.append("a rule has a negated (NOT) consequent")
    if problems:
        raise UnsupportedSystemError(
            f"fuzzy system {fis.name!r} cannot be enclosed soundly: " + "; ".join(problems)
        )


# --- 1. input memberships --------------------------------------------------------------


def _ramps(x: Array, a: Array, b: Array, rising: bool) -> Interval:
    """Ramps of ``trimf``/``trapmf`` terms at points ``x``, as the engine writes them, enclosed.

    ``x`` is ``(N, 1)``, ``a`` and ``b`` ``(T,)`` (one ramp per term); the result is
    ``(N, T)``.  Rising: ``clip((x - a) / (b - a), 0, 1)``, the step ``x >= a`` when
    ``a == b``.  Falling: ``clip((b - x) / (b - a), 0, 1)``, the step ``x <= b`` when
    ``a == b``.
    """
    anchor = a if rising else b
    diff = x - anchor
    num = Interval(down(diff), up(diff))
    if not rising:
        num = -num
    step = b == a
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):  # steps: see below
        ramp = clip(num / Interval(down(b - a), up(b - a)), 0.0, 1.0)
    if not step.any():
        return ramp
    jump = ((x >= a) if rising else (x <= b)).astype(float)
    return Interval(np.where(step, jump, ramp.lo), np.where(step, jump, ramp.hi))


@cache
def _corners(terms: tuple[Term, ...]) -> tuple[Array, Array, Array, Array]:
    """The four corners ``a <= b <= c <= d`` of each term (a ``trimf`` has ``b == c``)."""
    four = [t.params if t.shape == "trapmf" else (*t.params[:2], *t.params[1:]) for t in terms]
    p = np.array(four, dtype=float)
    return p[:, 0], p[:, 1], p[:, 2], p[:, 3]


def _memberships_at(terms: tuple[Term, ...], x: Array) -> Interval:
    """Enclosures of the memberships of points ``x`` (N,) in trimf/trapmf terms, ``(N, T)``."""
    a, b, c, d = _corners(terms)
    return imin(_ramps(x[:, None], a, b, True), _ramps(x[:, None], c, d, False))


def membership_at(term: Term, x: Array) -> Interval:
    """Enclosure of the membership of points ``x`` (any shape) in a trimf/trapmf term."""
    x = np.asarray(x, dtype=float)
    out = _memberships_at((term,), x.ravel())
    return Interval(out.lo[:, 0].reshape(x.shape), out.hi[:, 0].reshape(x.shape))


@cache
def _knot_table(terms: tuple[Term, ...]) -> tuple[Array, Array, NDArray[np.int_]]:
    """Every term's knots ``(T, K)`` with their values and sides (-1 left, 1 right, 0 both).

    Missing knots (a term with fewer) are NaN, which no comparison admits.
    """
    size = max(len(t.knots()[0]) for t in terms)
    xk, yk = np.full((len(terms), size), np.nan), np.zeros((len(terms), size))
    side = np.zeros((len(terms), size), dtype=int)
    for j, term in enumerate(terms):
        xs, ys = term.knots()
        for k, (x, y) in enumerate(zip(xs, ys, strict=True)):
            xk[j, k], yk[j, k] = x, y
            if k + 1 < len(xs) and xs[k + 1] == x:
                side[j, k] = -1
            elif k > 0 and xs[k - 1] == x:
                side[j, k] = 1
    return xk, yk, side


def memberships_range(terms: tuple[Term, ...], lo: Array, hi: Array) -> Interval:
    """Ranges of trimf/trapmf memberships over the intervals ``[lo, hi]`` (``lo <= hi``).

    Each function is linear between its knots, so its range over an interval
    lies in the hull of its values at the ends and its one-sided limits at the
    knots inside.  A repeated knot is a step: the first of the pair is the
    limit from the left (approached only if ``lo < knot``), the second the
    limit from the right (only if ``knot < hi``).

    Parameters
    ----------
    terms : tuple of Term
        The terms (``trimf``/``trapmf``).
    lo, hi : ndarray, shape (N,)
        The intervals, in the unit of the terms.

    Returns
    -------
    Interval, shape (N, T)
        One column per term.
    """
    at_lo, at_hi = _memberships_at(terms, lo), _memberships_at(terms, hi)
    out_lo, out_hi = np.minimum(at_lo.lo, at_hi.lo), np.maximum(at_lo.hi, at_hi.hi)
    xk, yk, side = _knot_table(terms)
    lo2, hi2 = lo[:, None], hi[:, None]
    for k in range(xk.shape[1]):  # a few knots: element-wise, not a reduction over them
        x = xk[:, k]
        above = np.where(side[:, k] < 0, lo2 < x, lo2 <= x)
        below = np.where(side[:, k] > 0, x < hi2, x <= hi2)
        inside = above & below  # (N, T)
        out_lo = np.where(inside, np.minimum(out_lo, yk[:, k]), out_lo)
        out_hi = np.where(inside, np.maximum(out_hi, yk[:, k]), out_hi)
    return Interval(out_lo, out_hi)


def membership_range(term: Term, lo: Array, hi: Array) -> Interval:
    """Range of a trimf/trapmf membership over the intervals ``[lo, hi]`` (arrays, ``lo <= hi``).

    One term of :func:`memberships_range`.

    Parameters
    ----------
    term : Term
        A ``trimf``/``trapmf`` term.
    lo, hi : ndarray, shape (N,)
        The intervals.

    Returns
    -------
    Interval, shape (N,)
    """
    out = memberships_range((term,), np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
    return Interval(out.lo[:, 0], out.hi[:, 0])


# --- 2. firing strengths -----------------------------------------------------------------


def _probor(a: Interval, b: Interval) -> Interval:
    return 1.0 - (1.0 - a) * (1.0 - b)


def firing_range(fis: FuzzySystem, lo: Array, hi: Array) -> Interval:
    """Enclosures of every rule's firing strength over a batch of input boxes.

    Parameters
    ----------
    fis : Mamdani or Sugeno
    lo, hi : ndarray, shape (N, n_inputs)
        Box corners in the units of the input universes.

    Returns
    -------
    Interval, shape (N, n_rules)
    """
    antecedent, _, weight, is_or = rule_matrices(fis.rules)
    n_rules = len(fis.rules)
    conj = _Combined(n_rules, lo.shape[0], imin if fis.and_method == "min" else _product)
    disj = _Combined(n_rules, lo.shape[0], imax if fis.or_method == "max" else _probor)
    for i, var in enumerate(fis.inputs):
        a, b = np.clip(lo[:, i], var.lo, var.hi), np.clip(hi[:, i], var.lo, var.hi)
        ranges = memberships_range(var.terms, a, b)
        code = antecedent[:, i]
        mu = ranges[:, np.maximum(np.abs(code), 1) - 1]  # (N, R)
        degree = _where(code < 0, 1.0 - mu, mu)
        conj.add(degree, code != 0)
        disj.add(degree, code != 0)
    s = _where(is_or, disj.value, conj.value)
    weighted = weight != 1.0
    if weighted.any():
        s = _where(weighted, clip(s * weight, 0.0, 1.0), s)
    return s


def _product(a: Interval, b: Interval) -> Interval:
    return a * b


def _where(mask: NDArray[np.bool_], a: Interval, b: Interval) -> Interval:
    return Interval(np.where(mask, a.lo, b.lo), np.where(mask, a.hi, b.hi))


class _Combined:
    """The running combination, per rule, of the degrees of the inputs it names.

    ``add(degree, present)`` combines the next input's degrees ``(N, R)`` into the
    rules where it is ``present``; the first one a rule names is taken as it is.
    """

    def __init__(self, n_rules: int, n: int, combine) -> None:
        self.value = Interval(np.zeros((n, n_rules)), np.zeros((n, n_rules)))
        self.started = np.zeros(n_rules, dtype=bool)
        self.combine = combine

    def add(self, degree: Interval, present: NDArray[np.bool_]) -> None:
        both = present & self.started
        if both.any():
            joined = self.combine(self.value, degree)
            self.value = _where(both, joined, self.value)
        first = present & ~self.started
        self.value = _where(first, degree, self.value)
        self.started = self.started | present


def unit_levels(fis: Mamdani, firing: Interval, output: int = 0) -> tuple[list[int], Interval]:
    """Levels ``alpha_j`` of the implied sets: per consequent term, the max over its rules.

    Returns
    -------
    terms : list of int
        0-based output term of each unit, sorted.
    alpha : Interval, shape (N, n_units)
    """
    _, consequent, _, _ = rule_matrices(fis.rules)
    codes = consequent[:, output]
    terms = sorted({int(c) - 1 for c in codes if c > 0})
    lo = [firing.lo[:, codes == t + 1].max(axis=1) for t in terms]
    hi = [firing.hi[:, codes == t + 1].max(axis=1) for t in terms]
    return terms, Interval(np.stack(lo, axis=1), np.stack(hi, axis=1))


# --- 3. aggregate bounds -----------------------------------------------------------------


@dataclass(frozen=True, eq=False)  # compared and hashed by identity (they are cached)
class OutputPieces:
    """The output terms as linear pieces on the cells between all term knots.

    On cell ``c`` (``knots[c] <= y <= knots[c+1]``) unit ``j`` is
    ``value[c, j]`` if ``kind[c, j] == 0``, ``(y - anchor) / run`` if
    ``kind == 1`` (rising) and ``(anchor - y) / run`` if ``kind == -1``.  Column
    ``J`` (one past the last unit) is an identically-zero dummy.

    Attributes
    ----------
    knots : ndarray, shape (C + 1,)
        The output universe's ends and every term knot inside, sorted, unique.
    kind : ndarray of int, shape (C, J + 1)
    value, anchor : ndarray, shape (C, J + 1)
    run : Interval, shape (C, J + 1)
        Enclosure of the ramp's run ``b - a`` (1 for constant pieces).
    recip : Interval, shape (C, J + 1)
        Enclosure of ``1 / run`` (positive).
    units : ndarray of int, shape (C, J_max)
        Per cell, the units not identically zero on it, padded with ``J``.
    """

    knots: Array
    kind: NDArray[np.int_]
    value: Array
    anchor: Array
    run: Interval
    recip: Interval
    units: NDArray[np.int_]


def output_pieces(var: Variable, terms: list[int]) -> OutputPieces:
    """Tabulate the units' terms of output ``var`` as :class:`OutputPieces` (cached).

    Parameters
    ----------
    var : Variable
        The output variable.
    terms : list of int
        The 0-based terms of the units, sorted.

    Returns
    -------
    OutputPieces
        Shared between calls with the same arguments: read only.
    """
    return _output_pieces(var, tuple(terms))


@cache
def _output_pieces(var: Variable, terms: tuple[int, ...]) -> OutputPieces:
    knot_set = {var.lo, var.hi}
    for t in terms:
        knot_set.update(x for x in var.terms[t].knots()[0] if var.lo < x < var.hi)
    knots = np.array(sorted(knot_set))
    n_cells, n_units = knots.size - 1, len(terms)
    kind = np.zeros((n_cells, n_units + 1), dtype=int)
    value = np.zeros((n_cells, n_units + 1))
    anchor = np.zeros((n_cells, n_units + 1))
    run_lo = np.ones((n_cells, n_units + 1))
    run_hi = np.ones((n_cells, n_units + 1))
    for j, t in enumerate(terms):
        xs, ys = var.terms[t].knots()
        for c in range(n_cells):
            m = 0.5 * (knots[c] + knots[c + 1])
            if not xs[0] < m < xs[-1]:
                continue
            s = int(np.searchsorted(xs, m) - 1)
            if ys[s] == ys[s + 1]:
                value[c, j] = ys[s]
                continue
            kind[c, j] = 1 if ys[s + 1] > ys[s] else -1
            anchor[c, j] = xs[s] if kind[c, j] == 1 else xs[s + 1]
            run_lo[c, j], run_hi[c, j] = down(xs[s + 1] - xs[s]), up(xs[s + 1] - xs[s])
    active = [[j for j in range(n_units) if kind[c, j] or value[c, j]] for c in range(n_cells)]
    width = max(1, *(len(a) for a in active))
    units = np.full((n_cells, width), n_units, dtype=int)
    for c, a in enumerate(active):
        units[c, : len(a)] = a
    recip = Interval(down(1.0 / run_hi), up(1.0 / run_lo))
    return OutputPieces(knots, kind, value, anchor, Interval(run_lo, run_hi), recip, units)


def _piece_at(kind: NDArray, value: Array, anchor: Array, recip: Interval, y: Array) -> Interval:
    """Enclosure of pieces at points ``y`` (all arrays broadcast together), clipped to [0, 1]."""
    diff_lo, diff_hi = down(y - anchor), up(y - anchor)
    falling = kind < 0
    num_lo = np.where(falling, -diff_hi, diff_lo)
    num_hi = np.where(falling, -diff_lo, diff_hi)
    lo = down(num_lo * np.where(num_lo < 0, recip.hi, recip.lo))
    hi = up(num_hi * np.where(num_hi < 0, recip.lo, recip.hi))
    const = kind == 0
    return Interval(
        np.where(const, value, np.clip(lo, 0.0, 1.0)),
        np.where(const, value, np.clip(hi, 0.0, 1.0)),
    )


def _imp_upper(mu_hi: Array, alpha_hi: Array, imp: str) -> Array:
    return np.minimum(mu_hi, alpha_hi) if imp == "min" else up(mu_hi * alpha_hi)


def _imp_lower(mu_lo: Array, alpha_lo: Array, imp: str) -> Array:
    return np.minimum(mu_lo, alpha_lo) if imp == "min" else np.maximum(down(mu_lo * alpha_lo), 0)


def _cut_points(pieces: OutputPieces, alpha: Array) -> tuple[Array, Array]:
    """Enclosures ``[lo, hi]`` of the cut points ``mu_j(y) = alpha_j``, ``(N, n_ramps)``.

    One column per (cell, ramp) pair, for levels strictly between 0 and 1;
    clipped to the cell (a cut outside it collapses onto the cell's end).
    NaN where there is no cut.
    """
    cells, units = np.nonzero(pieces.kind)
    a = alpha[:, units]
    sign = pieces.kind[cells, units]
    anchor = pieces.anchor[cells, units]
    step_lo = down(a * pieces.run.lo[cells, units])
    step_hi = up(a * pieces.run.hi[cells, units])
    lo = np.where(sign > 0, down(anchor + step_lo), down(anchor - step_hi))
    hi = np.where(sign > 0, up(anchor + step_hi), up(anchor - step_lo))
    left, right = pieces.knots[cells], pieces.knots[cells + 1]
    cut = (a > 0.0) & (a < 1.0)
    return (
        np.where(cut, np.clip(lo, left, right), np.nan),
        np.where(cut, np.clip(hi, left, right), np.nan),
    )


@cache
def _pairs(pieces: OutputPieces) -> tuple[Array, ...]:
    """Every pair of units sharing a cell: the cell's ends, the units and their lines.

    Returns ``left, right`` (P,), the units ``i, j`` (P,) and the lines ``y -> s y + t``
    of their pieces on the cell, ``s_i, t_i, s_j, t_j`` (P,) (slope 0 and the value for a
    constant piece; the run's midpoint for a ramp).
    """
    n_units = pieces.kind.shape[1] - 1
    run_mid = 0.5 * (pieces.run.lo + pieces.run.hi)
    rows = []
    for c, row in enumerate(pieces.units):
        present = [u for u in row if u < n_units]
        for i, j in combinations(present, 2):
            lines = []
            for u in (i, j):
                k = pieces.kind[c, u]
                slope = k / run_mid[c, u] if k else 0.0
                lines += [slope, -slope * pieces.anchor[c, u] if k else pieces.value[c, u]]
            rows.append((pieces.knots[c], pieces.knots[c + 1], i, j, *lines))
    table = np.array(rows, dtype=float).reshape(-1, 8)
    return tuple(table[:, m] for m in range(8))


def _crossings(pieces: OutputPieces, alpha: Array, imp: str, fixed: bool = True) -> Array:
    """Approximate crossings of the implied sets of different units, ``(N, M)``.

    For tightness only: NaN where two lines do not cross inside the cell.  Under min
    implication each implied set is its piece's line and the level line ``alpha``
    (two levels never cross); the crossing of two ramps does not depend on the levels:
    ``fixed=False`` leaves it out (it is already among the crossings at the other
    levels).  Under product implication the lines are the pieces' scaled by ``alpha``.
    """
    left, right, i, j, s_i, t_i, s_j, t_j = _pairs(pieces)
    a_i, a_j = alpha[:, i.astype(int)], alpha[:, j.astype(int)]
    with np.errstate(divide="ignore", invalid="ignore"):
        if imp == "prod":
            cols = [(a_j * t_j - a_i * t_i) / (a_i * s_i - a_j * s_j)]
        else:
            cols = [(a_j - t_i) / (s_i - 0.0), (t_j - a_i) / (0.0 - s_j)]
            if fixed:
                cols.append(np.broadcast_to((t_j - t_i) / (s_i - s_j), a_i.shape))
    y = np.concatenate(cols, axis=1) if cols else np.empty((alpha.shape[0], 0))
    width = len(cols)
    lo, hi = np.tile(left, width), np.tile(right, width)
    return np.where((y > lo) & (y < hi), y, np.nan)


@dataclass(frozen=True)
class AggregateBounds:
    """Piecewise-linear bounds ``Al <= A_lo`` and ``Au >= A_hi`` of the aggregate.

    On cell ``k`` of row ``n`` (``y[n, k] <= y <= y[n, k+1]``) the bounds are
    linear from ``upper0``/``lower0`` at the left end to ``upper1``/``lower1``
    at the right end.

    Attributes
    ----------
    y : ndarray, shape (N, K)
        The partition of the output universe, sorted.
    upper0, upper1, lower0, lower1 : ndarray, shape (N, K - 1)
    """

    y: Array
    upper0: Array
    upper1: Array
    lower0: Array
    lower1: Array


def _support(pieces: OutputPieces, alpha_hi: Array) -> tuple[Array, Array]:
    """Per row, the hull ``[s0, s1]`` of the supports of the units that may fire, ``(N,)``.

    Outside it every implied set is zero, so ``A_hi = 0`` and both bounds are zero
    there: the moments and the centroid are those on the hull.  Rows where no unit
    may fire keep the whole universe.
    """
    n_units = pieces.kind.shape[1] - 1
    nonzero = (pieces.kind[:, :n_units] != 0) | (pieces.value[:, :n_units] != 0)  # (C, J)
    first = np.argmax(nonzero, axis=0)
    last = nonzero.shape[0] - np.argmax(nonzero[::-1], axis=0)
    left, right = pieces.knots[first], pieces.knots[last]
    active = (alpha_hi > 0.0) & nonzero.any(axis=0)
    none = ~active.any(axis=1)
    s0 = np.where(active, left, np.inf).min(axis=1)
    s1 = np.where(active, right, -np.inf).max(axis=1)
    return np.where(none, pieces.knots[0], s0), np.where(none, pieces.knots[-1], s1)


@dataclass(frozen=True)
class _Breakpoints:
    """The candidate breakpoints of each row before they are made a partition.

    ``points`` (N, M) holds the term knots, cut points and crossings inside the
    support ``[s0, s1]`` (N,), sorted, NaN after the last; ``count`` (N,) how many
    are finite; ``cut_lo``, ``cut_hi`` (N, n_cuts) the enclosures of the cut points
    of ``A_hi`` (empty for product implication).
    """

    points: Array
    count: NDArray[np.int_]
    s0: Array
    s1: Array
    cut_lo: Array
    cut_hi: Array

    def take(self, rows: NDArray[np.int_]) -> _Breakpoints:
        return _Breakpoints(
            self.points[rows], self.count[rows], self.s0[rows], self.s1[rows],
            self.cut_lo[rows], self.cut_hi[rows],
        )  # fmt: skip

    def partition(self) -> Array:
        """Sorted partitions of the supports, ``(N, K)``: ``K`` the most finite points."""
        k = int(self.count.max())
        y = self.points[:, :k]
        s0, s1 = self.s0[:, None], self.s1[:, None]
        return np.clip(np.where(np.isnan(y), s1, y), s0, s1)


def _breakpoints(pieces: OutputPieces, alpha: Interval, imp: str) -> _Breakpoints:
    """The knots, the cut points and the crossings of the implied sets, per row."""
    n = alpha.shape[0]
    if imp == "min":
        hi_cut_lo, hi_cut_hi = _cut_points(pieces, alpha.hi)
        lo_cut_lo, lo_cut_hi = _cut_points(pieces, alpha.lo)
        extra = [hi_cut_lo, hi_cut_hi, 0.5 * (lo_cut_lo + lo_cut_hi)]
    else:
        hi_cut_lo = hi_cut_hi = np.empty((n, 0))
        extra = []
    extra += [_crossings(pieces, alpha.hi, imp), _crossings(pieces, alpha.lo, imp, fixed=False)]
    s0, s1 = _support(pieces, alpha.hi)
    knots = np.broadcast_to(pieces.knots, (n, pieces.knots.size))
    points = np.concatenate([knots, *extra], axis=1)
    inside = (points >= s0[:, None]) & (points <= s1[:, None])  # False for NaN
    points = np.sort(np.where(inside, points, np.nan), axis=1)
    return _Breakpoints(points, inside.sum(axis=1), s0, s1, hi_cut_lo, hi_cut_hi)


def _row_groups(count: NDArray[np.int_], overhead: int = 1000) -> list[NDArray[np.int_]]:
    """Rows grouped by their number of breakpoints, so few are padded to a longer partition.

    The work on a group is about its rows times its longest partition, plus a fixed
    ``overhead`` (in the same units); the groups (runs of counts) minimise the sum.
    """
    values, inverse, sizes = np.unique(count, return_inverse=True, return_counts=True)
    total = np.concatenate([[0], np.cumsum(sizes)])
    best, cut = [0] + [math.inf] * values.size, [0] * (values.size + 1)
    for j in range(1, values.size + 1):
        for i in range(j):
            cost = best[i] + int(values[j - 1]) * int(total[j] - total[i]) + overhead
            if cost < best[j]:
                best[j], cut[j] = cost, i
    groups, j = [], values.size
    while j > 0:
        i = cut[j]
        groups.append(np.flatnonzero((inverse >= i) & (inverse < j)))
        j = i
    return groups


def aggregate_bounds(pieces: OutputPieces, alpha: Interval, imp: str) -> AggregateBounds:
    """Piecewise-linear bounds of the aggregate for unit levels ``alpha`` ``(N, J)``.

    See the module docstring, step 3, for why they are sound.  The partition of
    each row covers the hull of the supports of its units that may fire
    (:func:`_support`): the bounds are zero outside it.
    """
    return _bounds(pieces, alpha, imp, _breakpoints(pieces, alpha, imp))


def _bounds(
    pieces: OutputPieces, alpha: Interval, imp: str, points: _Breakpoints
) -> AggregateBounds:
    """:func:`aggregate_bounds` on the partition of ``points``."""
    n = alpha.shape[0]
    zero = np.zeros((n, 1))
    a_lo_all, a_hi_all = np.hstack([alpha.lo, zero]), np.hstack([alpha.hi, zero])
    hi_cut_lo, hi_cut_hi = points.cut_lo, points.cut_hi
    y = points.partition()
    y0, y1 = y[:, :-1], y[:, 1:]
    mid = 0.5 * (y0 + y1)
    cell = np.clip(np.searchsorted(pieces.knots, mid, side="right") - 1, 0, len(pieces.kind) - 1)
    units = pieces.units[cell]  # (N, K-1, J_max)
    # Per output cell, the pieces of its units (C, J_max), then per partition cell.
    per_cell = np.arange(pieces.units.shape[0])[:, None], pieces.units
    kind, value = pieces.kind[per_cell][cell], pieces.value[per_cell][cell]
    anchor = pieces.anchor[per_cell][cell]
    recip = Interval(pieces.recip.lo[per_cell][cell], pieces.recip.hi[per_cell][cell])
    mu0 = _piece_at(kind, value, anchor, recip, y0[..., None])
    mu1 = _piece_at(kind, value, anchor, recip, y1[..., None])
    rows = np.arange(n)[:, None, None]
    a_lo, a_hi = a_lo_all[rows, units], a_hi_all[rows, units]
    # Upper: convex maximum of linear pieces on regular cells, a constant on cut cells.
    # (The short last axes of units and cuts are walked element-wise, not reduced.)
    upper0 = _last_max(_imp_upper(mu0.hi, a_hi, imp))
    upper1 = _last_max(_imp_upper(mu1.hi, a_hi, imp))
    tiny = np.zeros(mid.shape, dtype=bool)
    for c in range(hi_cut_lo.shape[1]):
        tiny |= (hi_cut_lo[:, c, None] <= mid) & (mid <= hi_cut_hi[:, c, None])
    top = np.broadcast_to(alpha.hi.max(axis=1)[:, None], tiny.shape)
    upper0 = np.where(tiny, top, upper0)
    upper1 = np.where(tiny, top, upper1)
    # Lower: the chord of the single implied set with the largest lower chord (the
    # first of equals).
    l0 = _imp_lower(mu0.lo, a_lo, imp)
    l1 = _imp_lower(mu1.lo, a_lo, imp)
    lower0, lower1, best = l0[..., 0], l1[..., 0], l0[..., 0] + l1[..., 0]
    for j in range(1, l0.shape[-1]):
        total = l0[..., j] + l1[..., j]
        better = total > best
        best = np.where(better, total, best)
        lower0 = np.where(better, l0[..., j], lower0)
        lower1 = np.where(better, l1[..., j], lower1)
    return AggregateBounds(y, upper0, upper1, lower0, lower1)


def _last_max(x: Array) -> Array:
    """``x.max(axis=-1)`` for a short last axis."""
    out = x[..., 0]
    for j in range(1, x.shape[-1]):
        out = np.maximum(out, x[..., j])
    return out


# --- 4. extreme centroids ----------------------------------------------------------------

_SIXTH = Interval(down(1.0 / 6.0), up(1.0 / 6.0))


def _cell_moments(y0: Array, y1: Array, f0: Array, f1: Array) -> tuple[Interval, Interval]:
    """Exact ``int f`` and ``int y f`` of the linear ``f >= 0`` on ``[y0, y1]``, enclosed.

    ``int f = w (f0 + f1) / 2`` and ``int y f = y0 int f + w^2 (f0 + 2 f1) / 6``.
    """
    w = Interval(np.maximum(down(y1 - y0), 0.0), up(y1 - y0))
    half_sum = Interval(np.maximum(down(0.5 * down(f0 + f1)), 0.0), up(0.5 * up(f0 + f1)))
    m0 = mul_nonneg(w, half_sum)
    tail = Interval(np.maximum(down(f0 + 2.0 * f1), 0.0), up(f0 + 2.0 * f1))
    q = mul_nonneg(mul_nonneg(mul_nonneg(w, w), tail), _SIXTH)
    return m0, scale(y0, m0) + q


def _rev(x: Interval) -> Interval:
    return Interval(x.lo[:, ::-1], x.hi[:, ::-1])


def _pad_zero(x: Interval, where: str) -> Interval:
    z = np.zeros((x.shape[0], 1))
    if where == "left":
        return Interval(np.hstack([z, x.lo]), np.hstack([z, x.hi]))
    return Interval(np.hstack([x.lo, z]), np.hstack([x.hi, z]))


@dataclass(frozen=True)
class _Moments:
    """Cell moments of the bounds, enclosed: ``int Au``, ``int y Au``, ``int Al``, ``int y Al``,
    and the per-cell maximum of ``Au - Al``; all ``(N, K - 1)`` over the partition ``y``."""

    y: Array
    m0u: Interval
    m1u: Interval
    m0l: Interval
    m1l: Interval
    gap: Array

    def mirrored(self) -> _Moments:
        """The moments of ``A(-y)`` (exact: reversal and negation)."""
        return _Moments(
            -self.y[:, ::-1],
            _rev(self.m0u),
            -_rev(self.m1u),
            _rev(self.m0l),
            -_rev(self.m1l),
            self.gap[:, ::-1],
        )


def _moments(b: AggregateBounds) -> _Moments:
    y0, y1 = b.y[:, :-1], b.y[:, 1:]
    m0u, m1u = _cell_moments(y0, y1, b.upper0, b.upper1)
    m0l, m1l = _cell_moments(y0, y1, b.lower0, b.lower1)
    # Au - Al is linear on a cell: its maximum is at one end.
    gap = np.maximum(up(b.upper0 - b.lower0), up(b.upper1 - b.lower1))
    return _Moments(b.y, m0u, m1u, m0l, m1l, gap)


def _lower_bound(m: _Moments) -> tuple[Array, Array]:
    """Rigorous lower bound of the centroid from the cell moments (module docstring, step 4)."""
    y = m.y
    # Left sums over the cells before breakpoint i, right sums over the cells from i on.
    left0, left1 = _pad_zero(cumsum(m.m0u), "left"), _pad_zero(cumsum(m.m1u), "left")
    right0 = _pad_zero(_rev(cumsum(_rev(m.m0l))), "right")
    right1 = _pad_zero(_rev(cumsum(_rev(m.m1l))), "right")
    h = scale(y, left0) - left1 - right1 + scale(y, right0)
    dh_hi = up(left0.hi + right0.hi)
    n, k_last = y.shape[0], y.shape[1] - 1
    ok = h.hi <= 0.0
    has = ok.any(axis=1)
    i = np.where(has, k_last - np.argmax(ok[:, ::-1], axis=1), 0)
    rows = np.arange(n)
    lower = np.where(has, y[rows, i], y[:, 0])
    inner = has & (i < k_last)
    k = np.minimum(i, k_last - 1)
    c = np.maximum(-h.hi[rows, i], 0.0)
    bq = dh_hi[rows, i]
    aq = np.maximum(0.5 * m.gap[rows, k], 0.0)
    # Largest t >= 0 with aq t^2 + bq t - c <= 0: t = 2c / (bq + sqrt(bq^2 + 4 aq c)).
    disc = up(np.sqrt(up(up(bq * bq) + up(4.0 * up(aq * c)))))
    den = up(bq + disc)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(den > 0, down(down(2.0 * c) / den), np.inf)
    t = np.minimum(t, np.maximum(down(y[rows, k + 1] - y[rows, k]), 0.0))
    lower = np.where(inner, np.minimum(down(y[rows, i] + t), y[rows, k + 1]), lower)
    return np.maximum(lower, y[:, 0]), right0.lo[:, 0]


def centroid_bounds(b: AggregateBounds) -> tuple[Interval, Array]:
    """``[c_l, c_r]`` enclosing the centroid of every aggregate between the bounds.

    ``c_l`` is the rigorous lower bound of step 4 (module docstring); ``c_r``
    the same bound for the mirrored aggregate, negated.

    Returns
    -------
    centroid : Interval, shape (N,)
    area_lo : ndarray, shape (N,)
        Lower bound of ``int Al``: where it is positive, every aggregate between
        the bounds has a positive area (Lemma 1, condition 5).
    """
    m = _moments(b)
    lo, area = _lower_bound(m)
    neg_hi, _ = _lower_bound(m.mirrored())
    return Interval(lo, -neg_hi), area


# --- the whole system --------------------------------------------------------------------


@dataclass(frozen=True)
class Enclosure:
    """The enclosure of one output over a batch of boxes.

    Attributes
    ----------
    output : Interval, shape (N,)
        Contains the engine's output at every point of each box [output unit].
    always_fires : ndarray of bool, shape (N,)
        True where a rule is proven to fire at every point of the box (the
        centroid's denominator is positive there).  Where False, the engine may
        return its default (NaN) somewhere in the box, and ``output`` only
        covers the points where something fires.
    """

    output: Interval
    always_fires: NDArray[np.bool_]


def _boxes(fis: FuzzySystem, lo: ArrayLike, hi: ArrayLike) -> tuple[Array, Array]:
    """Box corners as ``(N, n_inputs)`` arrays, checked."""
    lo = np.atleast_2d(np.asarray(lo, dtype=float))
    hi = np.atleast_2d(np.asarray(hi, dtype=float))
    if lo.shape != hi.shape or lo.shape[1] != len(fis.inputs):
        raise ValueError(f"lo and hi must both have shape (N, {len(fis.inputs)})")
    if not (lo <= hi).all():
        raise ValueError("every box needs lo <= hi")
    return lo, hi


def enclose_fis(fis: FuzzySystem, lo: ArrayLike, hi: ArrayLike, output: int = 0) -> Enclosure:
    """Enclose output ``output`` of ``fis`` over the boxes ``[lo, hi]``.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        A system accepted by :func:`check_enclosable` (a Sugeno system goes to
        :func:`enclose_sugeno`).
    lo, hi : array_like, shape (N, n_inputs)
        Box corners, in the units of the input universes (clipped to them).
    output : int

    Returns
    -------
    Enclosure
    """
    if isinstance(fis, Sugeno):
        return enclose_sugeno(fis, lo, hi, output)
    check_enclosable(fis, output)
    lo, hi = _boxes(fis, lo, hi)
    var = fis.outputs[output]
    terms, alpha = unit_levels(fis, firing_range(fis, lo, hi), output)
    pieces = output_pieces(var, terms)
    points = _breakpoints(pieces, alpha, fis.imp_method)
    centroid = Interval(np.empty(lo.shape[0]), np.empty(lo.shape[0]))
    area = np.empty(lo.shape[0])
    for rows in _row_groups(points.count):
        part, area[rows] = centroid_bounds(
            _bounds(pieces, alpha[rows], fis.imp_method, points.take(rows))
        )
        centroid.lo[rows], centroid.hi[rows] = part.lo, part.hi
    pad = ENGINE_PAD_RELATIVE * (var.hi - var.lo)
    out = Interval(
        np.clip(down(centroid.lo - pad), var.lo, var.hi),
        np.clip(up(centroid.hi + pad), var.lo, var.hi),
    )
    return Enclosure(out, area > 0.0)


# --- Sugeno systems ------------------------------------------------------------------


def _check_sugeno(fis: Sugeno, output: int) -> None:
    problems = []
    for var in fis.inputs:
        for term in var.terms:
            if term.shape not in SUPPORTED_SHAPES:
                problems.append(
                    f"term {term.name!r} of {var.name!r} is {term.shape} "
                    f"(only {', '.join(SUPPORTED_SHAPES)})"
                )
    _, consequent, _, _ = rule_matrices(fis.rules)
    if not (consequent[:, output] != 0).any():
        problems.append(f"no rule concludes output {fis.outputs[output].name!r}")
    if problems:
        raise UnsupportedSystemError(
            f"Sugeno system {fis.name!r} cannot be enclosed soundly: " + "; ".join(problems)
        )


def consequent_range(fis: Sugeno, lo: Array, hi: Array, output: int = 0) -> Interval:
    """Enclosure of each rule's consequent ``z_r`` over a batch of input boxes.

    Parameters
    ----------
    fis : Sugeno
        The system.
    lo, hi : ndarray, shape (N, n_inputs)
        Box corners, clipped to the input universes as the engine clips inputs.
    output : int
        Index of the output.

    Returns
    -------
    Interval, shape (N, R_o)
        ``[zl_r, zh_r]`` for the ``R_o`` rules that conclude the output, in rule order.
    """
    box = [
        Interval(np.clip(lo[:, i], v.lo, v.hi), np.clip(hi[:, i], v.lo, v.hi))
        for i, v in enumerate(fis.inputs)
    ]
    codes = rule_matrices(fis.rules)[1][:, output]
    values = []
    for term in fis.outputs[output].terms:
        z = Interval.point(np.zeros(lo.shape[0]))
        for x, a in zip(box, term.coefficients, strict=False):
            z = z + x * a
        values.append(z + term.constant)
    chosen = [values[c - 1] for c in codes[codes != 0]]
    return Interval(
        np.stack([z.lo for z in chosen], axis=1), np.stack([z.hi for z in chosen], axis=1)
    )


def _least_average(wl: Array, wh: Array, z: Array) -> Array:
    """Lower bound of ``min sum w z / sum w`` over ``wl <= w <= wh`` (rows), ``z`` fixed.

    Karnik-Mendel: sorted by ``z``, the minimum is at a switch point ``k``: the
    ``k`` smallest ``z`` weighted by ``wh``, the others by ``wl``.  Every switch
    point is evaluated in interval arithmetic; switch points whose weights are all
    zero (no rule fires) are skipped.  ``inf`` where every switch point is skipped.
    """
    order = np.argsort(z, axis=1, kind="stable")
    z, wl, wh = (np.take_along_axis(a, order, axis=1) for a in (z, wl, wh))
    zero = np.zeros((z.shape[0], 1))

    def prefix(w: Array) -> tuple[Interval, Interval]:
        """Sums over the first k rules, k = 0 .. R: of ``w z`` and of ``w``."""
        moment = cumsum(Interval.point(w) * Interval.point(z), axis=1)
        weight = cumsum(Interval.point(w), axis=1)
        return tuple(
            Interval(np.hstack([zero, s.lo]), np.hstack([zero, s.hi])) for s in (moment, weight)
        )

    high_m, high_w = prefix(wh)
    low_m, low_w = prefix(wl)
    # Suffix sums of the wl terms: total minus prefix (enclosed).
    tail_m = Interval(low_m.lo[:, -1:], low_m.hi[:, -1:]) - low_m
    tail_w = Interval(low_w.lo[:, -1:], low_w.hi[:, -1:]) - low_w
    moment, weight = high_m + tail_m, high_w + tail_w
    # Switch point k has a positive weight unless every strength it takes is 0.
    count_high = np.hstack([zero, np.cumsum(wh > 0, axis=1)])
    count_low = np.hstack([zero, np.cumsum(wl > 0, axis=1)])
    positive = (count_high > 0) | (count_low < count_low[:, -1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        # The smallest moment / weight over the enclosures (weight > 0): the lower
        # moment over the largest weight if it is non-negative, else the smallest.
        den = np.where(moment.lo >= 0.0, weight.hi, weight.lo)
        ratio = np.where(den > 0.0, down(moment.lo / den), -np.inf)
    return np.where(positive, ratio, np.inf).min(axis=1)


def weighted_average_range(w: Interval, z: Interval) -> Interval:
    """The range of ``sum w z / sum w`` over ``w`` in ``[wl, wh]`` and ``z`` in ``[zl, zh]``.

    Parameters
    ----------
    w : Interval, shape (N, R)
        Rule strengths (non-negative).
    z : Interval, shape (N, R)
        Rule outputs.

    Returns
    -------
    Interval, shape (N,)
        Contains the weighted average at every ``w`` (with ``sum w > 0``) and ``z``
        of the intervals; exact up to outward rounding.  ``[inf, -inf]`` (empty)
        where no ``w`` in the box has ``sum w > 0``.
    """
    lo = _least_average(w.lo, w.hi, z.lo)
    hi = -_least_average(w.lo, w.hi, -z.hi)
    return Interval(lo, hi)


def enclose_sugeno(fis: Sugeno, lo: ArrayLike, hi: ArrayLike, output: int = 0) -> Enclosure:
    """Enclose output ``output`` of a Sugeno system over the boxes ``[lo, hi]``.

    Parameters
    ----------
    fis : Sugeno
        A system accepted by :func:`check_enclosable`.
    lo, hi : array_like, shape (N, n_inputs)
        Box corners, in the units of the input universes (clipped to them).
    output : int
        Index of the output.

    Returns
    -------
    Enclosure
        ``output`` contains the engine's output wherever a rule fires in the box
        (not clipped to the output's range: the engine does not clip it either);
        ``always_fires`` where ``sum wl > 0``.
    """
    check_enclosable(fis, output)
    lo, hi = _boxes(fis, lo, hi)
    codes = rule_matrices(fis.rules)[1][:, output]
    firing = firing_range(fis, lo, hi)[:, np.flatnonzero(codes != 0)]
    z = consequent_range(fis, lo, hi, output)
    if fis.defuzz_method == "wtsum":
        total = Interval(np.zeros(lo.shape[0]), np.zeros(lo.shape[0]))
        for r in range(z.shape[1]):
            total = total + firing[:, r] * z[:, r]
        value = total
    else:
        value = weighted_average_range(firing, z)
        # Where no rule can fire anywhere in the box the range is empty: any interval
        # is sound there; the hull of the consequents keeps it finite.
        empty = value.lo > value.hi
        value = Interval(
            np.where(empty, z.lo.min(axis=1), value.lo),
            np.where(empty, z.hi.max(axis=1), value.hi),
        )
    var = fis.outputs[output]
    scale_ = np.maximum(var.hi - var.lo, np.maximum(np.abs(z.lo), np.abs(z.hi)).max(axis=1))
    pad = ENGINE_PAD_RELATIVE * scale_
    out = Interval(down(value.lo - pad), up(value.hi + pad))
    return Enclosure(out, firing.lo.sum(axis=1) > 0.0)


def check_controller(controller: TrackingController) -> None:
    """Raise :class:`UnsupportedSystemError` unless the controller's outputs can be enclosed.

    Parameters
    ----------
    controller : TrackingController
        Its steering output, and its speed output if it has one, are checked by
        :func:`check_enclosable`.

    Returns
    -------
    None
    """
    w = controller.wiring
    check_enclosable(controller.fis, w.steer.index)
    if w.speed is not None:
        check_enclosable(controller.fis, w.speed.index)


def _to_fis(x: Interval, signal: Signal) -> Interval:
    """Boxes of an SI quantity in the fuzzy system's unit and sign (outward rounded).

    ``np.degrees`` rounds to nearest, so a degree box is widened by two ulps on each
    side (as the engine converts, its value lies inside); an exact unit (m, rad) is
    passed through.
    """
    factor = signal.per_si
    if factor == 1.0:
        return x
    if factor < 0:
        x, factor = -x, -factor
    scaled = Interval(factor * x.lo, factor * x.hi)
    return Interval(down(down(scaled.lo)), up(up(scaled.hi)))


def _to_si(y: Interval, signal: Signal, size: float) -> Interval:
    """An output's enclosure in SI: times ``sign * size`` (outward rounded)."""
    if size != 1.0:
        y = y * Interval(down(size), up(size))
    return -y if signal.sign < 0 else y


def _enclose_output(
    controller: TrackingController, d: Interval, phi: Interval, output: int
) -> Enclosure:
    """The raw enclosure of one output of the fuzzy system over the boxes ``(d, phi)``."""
    w = controller.wiring
    dist, bearing = _to_fis(d, w.distance), _to_fis(phi, w.bearing)
    lo = np.empty((d.lo.size, w.n_inputs))
    hi = np.empty((d.lo.size, w.n_inputs))
    lo[:, w.distance.index], hi[:, w.distance.index] = dist.lo, dist.hi
    lo[:, w.bearing.index], hi[:, w.bearing.index] = bearing.lo, bearing.hi
    for index, value in w.held:
        lo[:, index] = hi[:, index] = value
    return enclose_fis(controller.fis, lo, hi, output)


def enclose_velocity(controller: TrackingController, d: Interval, phi: Interval) -> Enclosure:
    """Enclosure of the linear velocity ``V`` [m/s] over boxes of ``(d, phi)``.

    The velocity rule ``nu_R sat((d - d_s) / b)`` is non-decreasing in ``d``, so its
    range over a box is that of its ends (outward rounded); a fuzzy speed output is
    enclosed by :func:`enclose_fis`.

    Parameters
    ----------
    controller : TrackingController
    d : Interval, shape (N,)
        Distance boxes [m].
    phi : Interval, shape (N,)
        Line-of-sight angle boxes [rad].

    Returns
    -------
    Enclosure
        ``output`` in m/s; ``always_fires`` True everywhere for the rule.
    """
    w, p = controller.wiring, controller.params
    if w.speed is None:
        ends = (d - p.d_s) / p.b
        ratio = Interval(np.clip(ends.lo, -1.0, 1.0), np.clip(ends.hi, -1.0, 1.0))
        return Enclosure(ratio * p.nu_R, np.ones(d.lo.shape, dtype=bool))
    enc = _enclose_output(controller, d, phi, w.speed.index)
    return Enclosure(_to_si(enc.output, w.speed, controller.speed_size), enc.always_fires)


def _itan(x: Interval) -> Interval:
    """``tan`` of angle boxes inside ``(-pi/2, pi/2)`` (increasing there), padded two ulps."""
    return Interval(down(down(np.tan(x.lo))), up(up(np.tan(x.hi))))


def enclose_omega(controller: TrackingController, d: Interval, phi: Interval) -> Enclosure:
    """Enclosure of the fuzzy angular velocity ``Omega_F`` [rad/s] over boxes of ``(d, phi)``.

    ``K_omega`` times the heading correction, the turn rate itself, or, for a
    bicycle, ``V tan(gamma) / L`` with ``V`` from :func:`enclose_velocity`, as
    :meth:`~fuzzytrack.controller.tracking.TrackingController.values` computes it.

    Parameters
    ----------
    controller : TrackingController
    d : Interval, shape (N,)
        Distance boxes [m].
    phi : Interval, shape (N,)
        Line-of-sight angle boxes [rad].

    Returns
    -------
    Enclosure
        ``output`` in rad/s (before wheel saturation); ``always_fires`` where every
        output used fires throughout the box.
    """
    w = controller.wiring
    enc = _enclose_output(controller, d, phi, w.steer.index)
    steer = _to_si(enc.output, w.steer, w.steer.size)
    if w.steer_kind == "heading":
        return Enclosure(steer * controller.params.K_omega, enc.always_fires)
    if w.steer_kind == "turn_rate":
        return enc if steer is enc.output else Enclosure(steer, enc.always_fires)
    speed = enclose_velocity(controller, d, phi)
    omega = speed.output * _itan(steer) / controller.wheelbase
    return Enclosure(omega, enc.always_fires & speed.always_fires)
