"""The Mamdani inference engine, vectorised over a batch of inputs.

:class:`Mamdani` holds a validated system (variables, rules, operators) and
evaluates it for ``N`` input rows at once: ``(N, n_inputs)`` in,
``(N, n_outputs)`` out.  Inference follows MATLAB's ``evalfis`` for Mamdani
systems:

1. fuzzify: membership of each input in each term (``1 - mu`` for NOT);
2. fire: combine a rule's antecedent memberships with AND (min/prod) or OR
   (max/probor), multiply by the rule weight; a "don't care" input counts as
   1 under AND and 0 under OR;
3. imply: cut (min) or scale (prod) each consequent set by the firing strength;
4. aggregate the implied sets of each output (max/sum/probor);
5. defuzzify (centroid, bisector, mom, som, lom) over the output's range.

Defuzzification modes
---------------------
``exact`` (default)
    When every output term is ``trimf``/``trapmf`` and aggregation is max or sum,
    the aggregate is piecewise linear.  Its breakpoints (term knots, the points
    where a set is cut at its firing strength, and the crossings of overlapping
    sets) are computed per row, and the defuzzifier is evaluated in closed form:
    no sampling of the output universe.  Otherwise the aggregate is sampled at
    ``quadrature_points`` midpoints of the range (error O(h^2), h = range /
    quadrature_points).
``resolution=R``
    FuzzyLite's scheme: ``R`` midpoints of the range, summed left to right, and,
    as FuzzyLite's rule block does, rules whose firing strength is below
    FuzzyLite's machine epsilon (:data:`FUZZYLITE_EPSILON` = 1e-6) are not
    activated; results then match FuzzyLite's to rounding.

Inputs outside a variable's range
---------------------------------
``out_of_range="clip"`` (default, as MATLAB) clips each input to its range;
``"extrapolate"`` evaluates the membership functions at the raw value (as
FuzzyLite does); ``"error"`` raises :class:`~controller.errors.InputError`.
NaN or infinite inputs always raise :class:`~controller.errors.InputError`.

No rule fired
-------------
If no rule contributes to an output (its aggregate has zero area), the output
is the variable's ``default`` (NaN unless configured, FuzzyLite's behaviour);
:meth:`Mamdani.infer` also returns the mask of such rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controller.defuzz import DEFUZZIFIERS, Segments
from controller.errors import FisError, InputError
from controller.norms import (
    AGG_METHODS,
    AND_METHODS,
    IMP_METHODS,
    OR_METHODS,
    SNORMS,
    TNORMS,
    lookup,
)
from controller.rules import Rule, check_rules, rule_matrices
from controller.variable import Variable

Array = NDArray[np.float64]

OUT_OF_RANGE_POLICIES = ("clip", "extrapolate", "error")
#: FuzzyLite's ``fuzzylite::macheps``: strengths below it do not activate a rule there.
FUZZYLITE_EPSILON = 1e-6
#: Default number of midpoints for shapes that cannot be integrated exactly.
DEFAULT_QUADRATURE_POINTS = 4096


@dataclass(frozen=True)
class Inference:
    """The result of :meth:`Mamdani.infer` for ``N`` input rows.

    Attributes
    ----------
    output : ndarray, shape (N, n_outputs)
        Defuzzified outputs; the output's default (NaN) where nothing fired.
    firing : ndarray, shape (N, n_rules)
        Firing strength of each rule (after the weight).
    fired : ndarray of bool, shape (N, n_outputs)
        True where at least one rule contributed to that output.
    area : ndarray, shape (N, n_outputs)
        Area of the aggregated output set (the centroid's denominator).
    """

    output: Array
    firing: Array
    fired: NDArray[np.bool_]
    area: Array


@dataclass(frozen=True)
class _Unit:
    """One implied set of an output: a term (possibly negated) cut by a firing strength."""

    term: int
    negated: bool
    rules: tuple[int, ...]


@dataclass(frozen=True)
class Mamdani:
    """A Mamdani fuzzy inference system.

    Parameters
    ----------
    inputs, outputs : tuple of Variable
        The input and output variables, in order.
    rules : tuple of Rule
        Rules in MATLAB encoding (see :class:`controller.rules.Rule`).
    and_method : {"min", "prod"}
    or_method : {"max", "probor"}
    imp_method : {"min", "prod"}
    agg_method : {"max", "sum", "probor"}
    defuzz_method : {"centroid", "bisector", "mom", "som", "lom"}
    name : str
        System name.
    defaults : tuple of float, optional
        Output value when no rule fires, one per output (default NaN).

    Raises
    ------
    FisError
        If an operator is unknown or a rule does not fit the variables.
    """

    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    rules: tuple[Rule, ...]
    and_method: str = "min"
    or_method: str = "max"
    imp_method: str = "min"
    agg_method: str = "max"
    defuzz_method: str = "centroid"
    name: str = "fis"
    defaults: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        for attr in ("inputs", "outputs", "rules", "defaults"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        if not self.inputs:
            raise FisError("the system has no inputs")
        if not self.outputs:
            raise FisError("the system has no outputs")
        if not self.rules:
            raise FisError("the system has no rules")
        lookup(TNORMS, AND_METHODS, self.and_method, "AndMethod")
        lookup(SNORMS, OR_METHODS, self.or_method, "OrMethod")
        lookup(TNORMS, IMP_METHODS, self.imp_method, "ImpMethod")
        lookup(SNORMS, AGG_METHODS, self.agg_method, "AggMethod")
        if self.defuzz_method not in DEFUZZIFIERS:
            raise FisError(
                f"DefuzzMethod {self.defuzz_method!r} is not supported "
                f"(choose one of {', '.join(DEFUZZIFIERS)})"
            )
        if not self.defaults:
            object.__setattr__(self, "defaults", (math.nan,) * len(self.outputs))
        # One NaN object, so that systems compare equal after a round trip.
        object.__setattr__(
            self, "defaults", tuple(math.nan if math.isnan(v) else float(v) for v in self.defaults)
        )
        if len(self.defaults) != len(self.outputs):
            raise FisError(
                f"{len(self.defaults)} default values given for {len(self.outputs)} outputs"
            )
        check_rules(self.rules, self.inputs, self.outputs)

    # --- public API ------------------------------------------------------------------

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.outputs)

    def is_exact(self, output: int = 0) -> bool:
        """True if ``output`` is defuzzified in closed form (piecewise-linear aggregate)."""
        return self.agg_method in ("max", "sum") and all(
            t.is_piecewise_linear for t in self.outputs[output].terms
        )

    def evaluate(
        self,
        x: ArrayLike,
        *,
        resolution: int | None = None,
        quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
        out_of_range: str = "clip",
    ) -> Array:
        """Evaluate the system on a batch of inputs.

        Parameters
        ----------
        x : array_like, shape (N, n_inputs)
            Input rows, in the units of the input universes.
        resolution : int, optional
            Sample each output universe at this many midpoints, as FuzzyLite does.
            Default: exact (see the module docstring).
        quadrature_points : int
            Midpoints used for outputs that cannot be integrated exactly.
        out_of_range : {"clip", "extrapolate", "error"}
            Policy for inputs outside their range.

        Returns
        -------
        ndarray, shape (N, n_outputs)
        """
        return self.infer(
            x,
            resolution=resolution,
            quadrature_points=quadrature_points,
            out_of_range=out_of_range,
        ).output

    def infer(
        self,
        x: ArrayLike,
        *,
        resolution: int | None = None,
        quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
        out_of_range: str = "clip",
    ) -> Inference:
        """Evaluate and return the details (firing strengths, which rows fired).

        Parameters are those of :meth:`evaluate`.
        """
        xs = self._prepare(x, out_of_range)
        for name, value in (("resolution", resolution), ("quadrature_points", quadrature_points)):
            if value is not None and (not isinstance(value, int | np.integer) or value < 1):
                raise InputError(f"{name} must be a positive integer, got {value!r}")
        firing = self.firing(xs)
        if resolution is not None:
            firing = np.where(firing < FUZZYLITE_EPSILON, 0.0, firing)
        n = xs.shape[0]
        outputs = np.empty((n, len(self.outputs)))
        fired = np.empty((n, len(self.outputs)), dtype=bool)
        areas = np.empty((n, len(self.outputs)))
        for o in range(len(self.outputs)):
            units, alpha = self._units(o, firing)
            fired[:, o] = (alpha > 0).any(axis=1) if alpha.size else False
            value, area = self._defuzzify(o, units, alpha, resolution, quadrature_points)
            no_output = ~(area > 0) | ~np.isfinite(value)
            outputs[:, o] = np.where(no_output, self.defaults[o], value)
            areas[:, o] = area
        return Inference(outputs, firing, fired, areas)

    def firing(self, x: Array) -> Array:
        """Firing strength of every rule, ``(N, n_rules)``, for prepared inputs ``x``."""
        antecedent, _, weight, is_or = rule_matrices(self.rules)
        and_norm = TNORMS[self.and_method]
        or_norm = SNORMS[self.or_method]
        n, r = x.shape[0], len(self.rules)
        degrees = np.empty((n, r, len(self.inputs)))
        for i, var in enumerate(self.inputs):
            mu = np.stack([t.membership(x[:, i]) for t in var.terms], axis=1)
            codes = antecedent[:, i]
            picked = mu[:, np.maximum(np.abs(codes) - 1, 0)]
            picked = np.where(codes < 0, 1.0 - picked, picked)
            dont_care = np.where(is_or, 0.0, 1.0)
            degrees[:, :, i] = np.where(codes == 0, dont_care, picked)
        strength = np.where(
            is_or, or_norm.reduce(degrees, axis=2), and_norm.reduce(degrees, axis=2)
        )
        return strength * weight

    # --- internals ---------------------------------------------------------------------

    def _prepare(self, x: ArrayLike, out_of_range: str) -> Array:
        try:
            xs = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InputError(f"inputs must be numeric, got {type(x).__name__}: {exc}") from None
        if xs.ndim != 2 or xs.shape[1] != len(self.inputs):
            raise InputError(
                f"inputs must have shape (N, {len(self.inputs)}) for inputs "
                f"{list(self.input_names)}, got shape {xs.shape}"
            )
        bad = ~np.isfinite(xs)
        if bad.any():
            row, col = np.argwhere(bad)[0]
            raise InputError(
                f"input {self.inputs[col].name!r} is {xs[row, col]} at row {row}: "
                "inputs must be finite"
            )
        if out_of_range not in OUT_OF_RANGE_POLICIES:
            raise InputError(
                f"out_of_range must be one of {OUT_OF_RANGE_POLICIES}, got {out_of_range!r}"
            )
        lo = np.array([v.lo for v in self.inputs])
        hi = np.array([v.hi for v in self.inputs])
        if out_of_range == "error":
            outside = (xs < lo) | (xs > hi)
            if outside.any():
                row, col = np.argwhere(outside)[0]
                var = self.inputs[col]
                raise InputError(
                    f"input {var.name!r} = {xs[row, col]} at row {row} is outside its range "
                    f"[{var.lo}, {var.hi}]"
                )
        if out_of_range == "clip":
            xs = np.clip(xs, lo, hi)
        return xs

    def _units(self, o: int, firing: Array) -> tuple[list[_Unit], Array]:
        """The implied sets of output ``o`` and their cut levels ``(N, n_units)``.

        Under max aggregation, rules with the same consequent term merge into one
        unit (max of their strengths): ``max_r imp(mu, a_r) = imp(mu, max_r a_r)``
        for both min and prod implication.
        """
        _, consequent, _, _ = rule_matrices(self.rules)
        codes = consequent[:, o]
        units: list[_Unit] = []
        if self.agg_method == "max":
            keys = sorted({(abs(c) - 1, c < 0) for c in codes if c != 0})
            for term, negated in keys:
                rules = tuple(
                    int(r) for r in np.flatnonzero((np.abs(codes) - 1 == term) & ((codes < 0) == negated) & (codes != 0))
                )
                units.append(_Unit(term, negated, rules))
            alpha = np.stack([firing[:, list(u.rules)].max(axis=1) for u in units], axis=1)
        else:
            for r in np.flatnonzero(codes != 0):
                units.append(_Unit(abs(int(codes[r])) - 1, bool(codes[r] < 0), (int(r),)))
            alpha = firing[:, [u.rules[0] for u in units]]
        return units, alpha

    def _implied(self, o: int, unit: _Unit, x: Array, alpha: Array) -> Array:
        """Implied membership of one unit at points ``x`` (``alpha`` broadcast to ``x``)."""
        mu = self.outputs[o].terms[unit.term].membership(x)
        if unit.negated:
            mu = 1.0 - mu
        return TNORMS[self.imp_method](mu, alpha)

    def _aggregate(self, o: int, units: list[_Unit], x: Array, alpha: Array) -> Array:
        """Aggregated output set of output ``o`` at points ``x`` of shape ``(N, ...)``."""
        extra = (1,) * (x.ndim - 1)
        snorm = SNORMS[self.agg_method]
        total = np.zeros(x.shape)
        for k, unit in enumerate(units):
            total = snorm(total, self._implied(o, unit, x, alpha[:, k].reshape(-1, *extra)))
        return total

    def _defuzzify(
        self,
        o: int,
        units: list[_Unit],
        alpha: Array,
        resolution: int | None,
        quadrature_points: int,
    ) -> tuple[Array, Array]:
        var = self.outputs[o]
        defuzzifier = DEFUZZIFIERS[self.defuzz_method]
        n = alpha.shape[0]
        if resolution is None and self.is_exact(o):
            segments = self._segments(o, units, alpha)
            return defuzzifier.exact(segments)
        points = resolution if resolution is not None else quadrature_points
        dx = (var.hi - var.lo) / points
        grid = var.lo + (np.arange(points) + 0.5) * dx
        y = self._aggregate(o, units, np.broadcast_to(grid, (n, points)), alpha)
        value, area = defuzzifier.sampled(grid, y)
        return value, area * dx

    # --- exact piecewise-linear integration --------------------------------------------

    def _unit_knots(self, o: int, unit: _Unit, alpha: Array) -> Array:
        """Breakpoints of one implied set, ``(N, K)``: term knots and, for min, cut points.

        A segment the cut level does not cross contributes the centre of the
        universe as a placeholder knot (harmless, and mirror-symmetric).
        """
        var = self.outputs[o]
        xs, ys = var.terms[unit.term].knots()
        xs_a, ys_a = np.asarray(xs), np.asarray(ys)
        if unit.negated:
            ys_a = 1.0 - ys_a
        n = alpha.shape[0]
        knots = [np.broadcast_to(xs_a, (n, xs_a.size))]
        if self.imp_method == "min":
            y0, y1 = ys_a[:-1], ys_a[1:]
            x0, x1 = xs_a[:-1], xs_a[1:]
            a = alpha[:, None]
            sloped = y1 != y0
            inside = sloped & (a > np.minimum(y0, y1)) & (a < np.maximum(y0, y1))
            with np.errstate(invalid="ignore", divide="ignore"):
                cut = (x0 * (y1 - a) + x1 * (a - y0)) / np.where(sloped, y1 - y0, 1.0)
            knots.append(np.where(inside, cut, 0.5 * (var.lo + var.hi)))
        return np.concatenate(knots, axis=1)

    def _supports_overlap(self, o: int, u: _Unit, v: _Unit) -> bool:
        def support(unit: _Unit) -> tuple[float, float]:
            if unit.negated:
                return (-np.inf, np.inf)
            xs, _ = self.outputs[o].terms[unit.term].knots()
            return (xs[0], xs[-1])

        (a0, a1), (b0, b1) = support(u), support(v)
        return a0 < b1 and b0 < a1

    def _segments(self, o: int, units: list[_Unit], alpha: Array) -> Segments:
        """Cut the range of output ``o`` into segments on which the aggregate is linear."""
        var = self.outputs[o]
        n = alpha.shape[0]
        unit_knots = [self._unit_knots(o, u, alpha[:, k]) for k, u in enumerate(units)]
        knots = [np.full((n, 1), var.lo), np.full((n, 1), var.hi), *unit_knots]
        if self.agg_method == "max":
            for i, j in combinations(range(len(units)), 2):
                if not self._supports_overlap(o, units[i], units[j]):
                    continue
                pair = np.sort(np.concatenate([unit_knots[i], unit_knots[j]], axis=1), axis=1)
                line = _lines(
                    pair,
                    lambda x, i=i, j=j: self._implied(o, units[i], x, alpha[:, i, None])
                    - self._implied(o, units[j], x, alpha[:, j, None]),
                )
                knots.append(_crossings(line, 0.5 * (var.lo + var.hi)))
        allknots = np.sort(np.clip(np.concatenate(knots, axis=1), var.lo, var.hi), axis=1)
        return _lines(allknots, lambda x: self._aggregate(o, units, x, alpha))


def _lines(knots: Array, f) -> Segments:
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


def _crossings(diff: Segments, placeholder: float) -> Array:
    """Zeros of a piecewise-linear difference inside its segments, ``(N, M)``.

    Written as the intersection of the line through the quarter points with
    zero, in a form that is exactly mirror-symmetric; segments without a sign
    change give ``placeholder``.
    """
    xa = diff.xm - 0.25 * diff.w
    xb = diff.xm + 0.25 * diff.w
    qa = diff.fm - 0.25 * diff.s * diff.w
    qb = diff.fm + 0.25 * diff.s * diff.w
    crosses = (diff.f0 * diff.f1 < 0) & (diff.w > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        root = (xa * qb - xb * qa) / (qb - qa)
    return np.where(crosses, root, placeholder)
