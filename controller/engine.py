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
    FuzzyLite 6's scheme: ``R`` midpoints of the range, and, as FuzzyLite's rule
    block does, rules whose firing strength is below FuzzyLite's machine epsilon
    (:data:`FUZZYLITE_EPSILON` = 1e-6) are not activated.  Each defuzzifier runs
    FuzzyLite's own algorithm on the samples, comparisons within 1e-6 included
    (see :mod:`fuzzytrack.controller.defuzz`): the centroid sums left to right; the bisector
    grows the area from both ends and averages the last two samples taken; the
    mean of maximum is the middle of the *first* maximal plateau (exact mode takes
    the middle of the smallest and largest maximisers: the two differ when the
    maximum is reached on disjoint pieces).  Results match the C++ ``fuzzylite``
    tool's to rounding.  ``R`` (and ``quadrature_points``) is at most
    :data:`MAX_RESOLUTION` = 1e6; rows are sampled in blocks of at most
    :data:`SAMPLE_BLOCK` values, so memory stays bounded.

Compiled kernel
---------------
``kernel="auto"`` runs the exact centroid of a system whose outputs are
``trimf``/``trapmf`` in the numba kernel of :mod:`fuzzytrack.controller.kernel` when
numba is installed, with the same results to rounding; ``kernel="numpy"`` is this
module's path, the reference, and :meth:`Mamdani.kernel_for` says which one runs. The
default, ``kernel=None``, is :func:`fuzzytrack.controller.kernel.default_kernel`: the
environment variable ``FUZZYTRACK_KERNEL``, else a
:func:`~fuzzytrack.controller.kernel.use_kernel` block's choice, else numpy (the
kernel's first call in a process costs a second or two).

Numerical range
---------------
Universes so large that ``x * x`` overflows (``[-1e308, 1e308]``) or so small that
slopes do (``[0, 1e-310]``) are defuzzified in units of a power of two
(:func:`geometry_exponent`): an exact rescaling, so no overflow and the same result
as with an unbounded exponent.  A consequent set that could never be defuzzified
(no area inside the output range, or zero at every default quadrature point, such
as a gaussmf with sigma 1e-200) is refused when the system is built
(:class:`~fuzzytrack.controller.errors.FisError`); a row where rules fired but the sampled set
has no area (a set narrower than the ``resolution`` step) raises
:class:`~fuzzytrack.controller.errors.InputError`.  NaN therefore always means "no rule fired".

Inputs outside a variable's range
---------------------------------
``out_of_range="clip"`` (default, as MATLAB) clips each input to its range;
``"extrapolate"`` evaluates the membership functions at the raw value (as
FuzzyLite does); ``"error"`` raises :class:`~fuzzytrack.controller.errors.InputError`.
NaN or infinite inputs always raise :class:`~fuzzytrack.controller.errors.InputError`.

No rule fired
-------------
If no rule contributes to an output (its aggregate has zero area), the output
is the variable's ``default`` (NaN unless configured, FuzzyLite's behaviour);
:meth:`Mamdani.infer` also returns the mask of such rows.

Sugeno systems
--------------
Zero- and first-order Sugeno systems (constant and linear consequents,
``wtaver``/``wtsum``) are evaluated by :class:`fuzzytrack.controller.sugeno.Sugeno`,
which has this class's interface (``evaluate``, ``infer`` returning an
:class:`Inference` whose ``area`` is the sum of the firing strengths) and shares
its input handling (:func:`prepare_inputs`) and rule firing (:func:`fire_rules`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from itertools import combinations, pairwise
from typing import Any

import numpy as np
from fuzzytrack.controller.defuzz import DEFUZZIFIERS, Segments
from fuzzytrack.controller.errors import FisError, InputError
from fuzzytrack.controller.kernel import KernelPlan, build_plan, choose_kernel, run_plan
from fuzzytrack.controller.norms import (
    AGG_METHODS,
    AND_METHODS,
    IMP_METHODS,
    OR_METHODS,
    SNORMS,
    TNORMS,
    lookup,
)
from fuzzytrack.controller.rules import Rule, check_rules, rule_matrices
from fuzzytrack.controller.variable import Variable
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DEFAULT_QUADRATURE_POINTS",
    "FUZZYLITE_EPSILON",
    "MAX_RESOLUTION",
    "Inference",
    "Mamdani",
    "check_row",
    "check_sampling",
    "check_system",
    "fire_rules",
    "prepare_inputs",
]

Array = NDArray[np.float64]

OUT_OF_RANGE_POLICIES = ("clip", "extrapolate", "error")
#: FuzzyLite's ``fuzzylite::macheps``: strengths below it do not activate a rule there.
FUZZYLITE_EPSILON = 1e-6
#: Default number of midpoints for shapes that cannot be integrated exactly.
DEFAULT_QUADRATURE_POINTS = 4096
#: Largest ``resolution`` (and ``quadrature_points``): midpoints per output range.
MAX_RESOLUTION = 1_000_000
#: Samples (rows x midpoints) evaluated at once by the sampled path: rows go in blocks of
#: at most this many samples, so memory stays bounded (a few arrays of 8 MiB).
SAMPLE_BLOCK = 1 << 20


@dataclass(frozen=True)
class Inference:
    """The result of :meth:`Mamdani.infer` (or ``Sugeno.infer``) for ``N`` input rows.

    Attributes
    ----------
    output : ndarray, shape (N, n_outputs)
        Defuzzified outputs; the output's default (NaN) where nothing fired.
    firing : ndarray, shape (N, n_rules)
        Firing strength of each rule (after the weight).
    fired : ndarray of bool, shape (N, n_outputs)
        True where at least one rule contributed to that output.
    area : ndarray, shape (N, n_outputs)
        Area of the aggregated output set (the centroid's denominator); for a
        Sugeno system the sum of the firing strengths of the rules that conclude
        the output (the weighted average's denominator).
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
        Rules in MATLAB encoding (see :class:`fuzzytrack.controller.rules.Rule`).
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
        If an operator is unknown, a rule does not fit the variables, or a rule
        concludes a set that could never be defuzzified (no area in the range).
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
        check_system(self, tuple(DEFUZZIFIERS), "")
        check_rules(self.rules, self.inputs, self.outputs)
        for o, var in enumerate(self.outputs):
            for unit in self._unit_layout[o]:
                _check_output_term(var, unit.term, unit.negated)

    # --- public API ------------------------------------------------------------------

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.outputs)

    def output_bounds(self, output: int = 0) -> tuple[float, float]:
        """An interval holding every value output ``output`` takes where a rule fires.

        A defuzzified value lies in the output's range, so this is ``(lo, hi)`` (widened
        to a finite ``default``, the value where nothing fires, if it lies outside).

        Parameters
        ----------
        output : int
            Index of the output.

        Returns
        -------
        tuple of float
            ``(lower, upper)`` in the output's units.
        """
        var, default = self.outputs[output], self.defaults[output]
        if math.isnan(default):
            return var.lo, var.hi
        return min(var.lo, default), max(var.hi, default)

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
        kernel: str | None = None,
    ) -> Array:
        """Evaluate the system on a batch of inputs, or on one input row.

        As MATLAB's ``evalfis``: a batch of rows gives one row of outputs each, and
        one row (a 1-D array of ``n_inputs`` values) gives its outputs as a 1-D array.

        Parameters
        ----------
        x : array_like, shape (N, n_inputs) or (n_inputs,)
            Input rows, or one input row, in the units of the input universes.
        resolution : int, optional
            Sample each output universe at this many midpoints (at most
            :data:`MAX_RESOLUTION`) and defuzzify with FuzzyLite 6's algorithms.
            Default: exact (see the module docstring).
        quadrature_points : int
            Midpoints used for outputs that cannot be integrated exactly (at most
            :data:`MAX_RESOLUTION`).
        out_of_range : {"clip", "extrapolate", "error"}
            Policy for inputs outside their range.
        kernel : {"auto", "numpy", "compiled"}, optional
            Which implementation evaluates (:meth:`kernel_for` says which runs):
            ``"numpy"`` the reference; ``"compiled"`` the numba kernel of
            :mod:`fuzzytrack.controller.kernel` (exact centroid of trimf/trapmf outputs);
            ``"auto"`` the kernel when numba is installed and it supports the system
            and mode, else numpy.  Both give the same values (to rounding).  Default:
            :func:`fuzzytrack.controller.kernel.default_kernel`.

        Returns
        -------
        ndarray, shape (N, n_outputs) or (n_outputs,)
            The crisp outputs, in the units of the output universes; one row of them
            for one input row.

        Raises
        ------
        InputError
            Bad inputs or sampling parameters, rules fired on a set that has no
            area at the samples (never a silent NaN), or ``kernel="compiled"`` where
            the kernel cannot run (the message says why).
        """
        one_row = check_row(x, self.inputs)
        out = self.infer(
            np.atleast_2d(x) if one_row else x,
            resolution=resolution,
            quadrature_points=quadrature_points,
            out_of_range=out_of_range,
            kernel=kernel,
        ).output
        return out[0] if one_row else out

    def infer(
        self,
        x: ArrayLike,
        *,
        resolution: int | None = None,
        quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
        out_of_range: str = "clip",
        kernel: str | None = None,
    ) -> Inference:
        """Evaluate and return the details (firing strengths, which rows fired).

        Parameters are those of :meth:`evaluate`.
        """
        xs = self._prepare(x, out_of_range)
        check_sampling(resolution, quadrature_points)
        if self.kernel_for(kernel, resolution) == "compiled":
            firing, parts = run_plan(self._kernel_plan, xs, self.firing)
        else:
            firing, parts = self._numpy_parts(xs, resolution, quadrature_points)
        n = xs.shape[0]
        outputs = np.empty((n, len(self.outputs)))
        fired = np.empty((n, len(self.outputs)), dtype=bool)
        areas = np.empty((n, len(self.outputs)))
        for o, (value, area, positive, fired_o) in enumerate(parts):
            fired[:, o] = fired_o
            no_output = ~positive | ~np.isfinite(value)
            var = self.outputs[o]
            sampling = (
                f"resolution {resolution}"
                if resolution is not None
                else "exact integration"
                if self.is_exact(o)
                else f"{quadrature_points} quadrature points"
            )
            _check_fired_rows(var, fired[:, o] & no_output, sampling)
            # A defuzzified value lies in the range; clipping only removes rounding
            # (an endpoint computed as xm + w/2 can land one ulp outside).
            value = np.minimum(np.maximum(value, var.lo), var.hi)
            outputs[:, o] = np.where(no_output, self.defaults[o], value)
            areas[:, o] = area
        return Inference(outputs, firing, fired, areas)

    def kernel_for(self, kernel: str | None = None, resolution: int | None = None) -> str:
        """The implementation :meth:`evaluate` runs with these arguments.

        Parameters
        ----------
        kernel : {"auto", "numpy", "compiled"}, optional
            As for :meth:`evaluate`.
        resolution : int, optional
            As for :meth:`evaluate` (the compiled kernel is exact only).

        Returns
        -------
        str
            ``"compiled"`` (the numba kernel) or ``"numpy"`` (the reference).

        Raises
        ------
        InputError
            An unknown ``kernel`` (or ``FUZZYTRACK_KERNEL``), or ``"compiled"`` without
            numba or for a system or mode the kernel does not support.
        """
        return choose_kernel(self, kernel, resolution)

    def _numpy_parts(
        self, xs: Array, resolution: int | None, quadrature_points: int
    ) -> tuple[Array, list[tuple[Array, Array, NDArray[np.bool_], NDArray[np.bool_]]]]:
        """Firing strengths and, per output, ``(value, area, area > 0, fired)`` by numpy."""
        firing = self.firing(xs)
        if resolution is not None:
            firing = np.where(firing < FUZZYLITE_EPSILON, 0.0, firing)
        parts = []
        for o in range(len(self.outputs)):
            units, alpha = self._units(o, firing)
            fired = (alpha > 0).any(axis=1) if alpha.size else np.zeros(len(xs), dtype=bool)
            value, area, positive = self._defuzzify(o, units, alpha, resolution, quadrature_points)
            parts.append((value, area, positive, fired))
        return firing, parts

    @cached_property
    def _kernel_plan(self) -> KernelPlan:
        """The compiled kernel's flat arrays of this system (built at its first use)."""
        return build_plan(self)

    def firing(self, x: Array) -> Array:
        """Firing strength of every rule, ``(N, n_rules)``, for prepared inputs ``x``."""
        return fire_rules(self.inputs, self._rule_arrays, self.and_method, self.or_method, x)

    @cached_property
    def _rule_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:func:`~fuzzytrack.controller.rules.rule_matrices` of the rules, computed once."""
        return rule_matrices(self.rules)

    @cached_property
    def _exact_plans(self) -> tuple[_ExactPlan | None, ...]:
        """The static layout of the exact aggregate of each output (None if not exact)."""
        no_firing = np.zeros((1, len(self.rules)))
        return tuple(
            _exact_plan(
                var,
                self._units(o, no_firing)[0],
                self.imp_method,
                self.agg_method,
                self._exponents[o],
            )
            if self.is_exact(o)
            else None
            for o, var in enumerate(self.outputs)
        )

    @cached_property
    def _exponents(self) -> tuple[int, ...]:
        """:func:`geometry_exponent` of each output universe."""
        return tuple(geometry_exponent(v.lo, v.hi) for v in self.outputs)

    # --- internals ---------------------------------------------------------------------

    def _prepare(self, x: ArrayLike, out_of_range: str) -> Array:
        return prepare_inputs(self.inputs, x, out_of_range)

    @cached_property
    def _unit_layout(self) -> tuple[tuple[_Unit, ...], ...]:
        """The implied sets of each output; static, they depend on the rules only.

        Under max aggregation, rules with the same consequent term merge into one
        unit (max of their strengths): ``max_r imp(mu, a_r) = imp(mu, max_r a_r)``
        for both min and prod implication.  Otherwise each rule is its own unit.
        """
        consequent = self._rule_arrays[1]
        layout = []
        for o in range(len(self.outputs)):
            codes = consequent[:, o]
            if self.agg_method == "max":
                keys = sorted({(abs(int(c)) - 1, bool(c < 0)) for c in codes if c != 0})
                units = tuple(
                    _Unit(term, negated, tuple(int(r) for r in np.flatnonzero(
                        (codes != 0) & (np.abs(codes) - 1 == term) & ((codes < 0) == negated)
                    )))
                    for term, negated in keys
                )  # fmt: skip
            else:
                units = tuple(
                    _Unit(abs(int(codes[r])) - 1, bool(codes[r] < 0), (int(r),))
                    for r in np.flatnonzero(codes != 0)
                )
            layout.append(units)
        return tuple(layout)

    def _units(self, o: int, firing: Array) -> tuple[list[_Unit], Array]:
        """The implied sets of output ``o`` and their cut levels ``(N, n_units)``."""
        units = list(self._unit_layout[o])
        if not units:  # no rule speaks about this output: nothing fires for it
            return units, np.zeros((firing.shape[0], 0))
        if self.agg_method == "max":
            alpha = np.stack([firing[:, list(u.rules)].max(axis=1) for u in units], axis=1)
        else:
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
    ) -> tuple[Array, Array, NDArray[np.bool_]]:
        """Defuzzified values, areas and ``area > 0`` (decided before rescaling to the
        output's units, where a tiny range's area can underflow), each ``(N,)``."""
        var = self.outputs[o]
        defuzzifier = DEFUZZIFIERS[self.defuzz_method]
        e = self._exponents[o]
        if resolution is None and self.is_exact(o):
            plan = self._exact_plans[o]
            value, area = _planned_defuzzify(
                plan, alpha, self.imp_method, self.agg_method, defuzzifier.exact
            )
            if e == 0:
                return value, area, area > 0
            return np.ldexp(value, e), np.ldexp(area, e), area > 0
        points = resolution if resolution is not None else quadrature_points
        lo, hi = math.ldexp(var.lo, -e), math.ldexp(var.hi, -e)
        dx = (hi - lo) / points
        grid = lo + (np.arange(points) + 0.5) * dx  # in units of 2**e
        x = np.ldexp(grid, e) if e else grid
        n = alpha.shape[0]
        value, area = np.empty(n), np.empty(n)
        step = max(1, SAMPLE_BLOCK // points)
        for start in range(0, n, step):
            rows = slice(start, start + step)
            y = self._aggregate(
                o, units, np.broadcast_to(x, (alpha[rows].shape[0], points)), alpha[rows]
            )
            if resolution is None:
                value[rows], area[rows] = defuzzifier.sampled(grid, y)
            else:
                value[rows], area[rows] = defuzzifier.resolution(grid, y, lo, hi)
        return np.ldexp(value, e), np.ldexp(area * dx, e), area > 0


# --- shared by the Mamdani and Sugeno engines --------------------------------------------


def check_system(system: Any, defuzz_methods: tuple[str, ...], kind: str) -> None:
    """The checks every fuzzy system's construction shares (Mamdani and Sugeno).

    Makes the sequences of the frozen dataclass ``system`` tuples, refuses an empty
    system, an unknown operator or defuzzifier, and a ``defaults`` of the wrong
    length; fills the defaults with NaN (one NaN object, so that systems compare
    equal after a round trip).

    Parameters
    ----------
    system : Mamdani or Sugeno
        The system being built.
    defuzz_methods : tuple of str
        The defuzzifiers its kind accepts.
    kind : str
        ``" for a Sugeno system"`` or ``""``, for the error message.

    Returns
    -------
    None

    Raises
    ------
    FisError
        Naming what is wrong.
    """
    for attr in ("inputs", "outputs", "rules", "defaults"):
        object.__setattr__(system, attr, tuple(getattr(system, attr)))
    for part in ("inputs", "outputs", "rules"):
        if not getattr(system, part):
            raise FisError(f"the system has no {part}")
    lookup(TNORMS, AND_METHODS, system.and_method, "AndMethod")
    lookup(SNORMS, OR_METHODS, system.or_method, "OrMethod")
    lookup(TNORMS, IMP_METHODS, system.imp_method, "ImpMethod")
    lookup(SNORMS, AGG_METHODS, system.agg_method, "AggMethod")
    if system.defuzz_method not in defuzz_methods:
        raise FisError(
            f"DefuzzMethod {system.defuzz_method!r} is not supported{kind} "
            f"(choose one of {', '.join(defuzz_methods)})"
        )
    defaults = system.defaults or (math.nan,) * len(system.outputs)
    object.__setattr__(
        system, "defaults", tuple(math.nan if math.isnan(v) else float(v) for v in defaults)
    )
    if len(system.defaults) != len(system.outputs):
        raise FisError(
            f"{len(system.defaults)} default values given for {len(system.outputs)} outputs"
        )


def check_row(x: ArrayLike, inputs: tuple[Variable, ...]) -> bool:
    """True if ``x`` is one input row (1-D) rather than a batch; a 1-D ``x`` of the
    wrong length raises :class:`~fuzzytrack.controller.errors.InputError`.

    Parameters
    ----------
    x : array_like
        What :meth:`Mamdani.evaluate` was given.
    inputs : tuple of Variable
        The system's inputs.

    Returns
    -------
    bool
        Whether ``x`` is one row.
    """
    one_row = np.ndim(x) == 1
    if one_row and np.shape(x)[0] != len(inputs):
        raise InputError(
            f"one input row must hold {len(inputs)} values, for the inputs "
            f"{[v.name for v in inputs]}; got {np.shape(x)[0]} (a batch has shape "
            f"(N, {len(inputs)}))"
        )
    return one_row


def check_sampling(resolution: int | None, quadrature_points: int | None) -> None:
    """Raise :class:`~fuzzytrack.controller.errors.InputError` unless both sampling
    parameters are None or positive integers of at most :data:`MAX_RESOLUTION`.

    Parameters
    ----------
    resolution, quadrature_points : int or None
        The parameters of :meth:`Mamdani.evaluate`.
    """
    for name, value in (("resolution", resolution), ("quadrature_points", quadrature_points)):
        if value is not None and (not isinstance(value, int | np.integer) or value < 1):
            raise InputError(f"{name} must be a positive integer, got {value!r}")
        if value is not None and value > MAX_RESOLUTION:
            raise InputError(
                f"{name} must be at most {MAX_RESOLUTION} midpoints per output range, got {value}"
            )


def prepare_inputs(inputs: tuple[Variable, ...], x: ArrayLike, out_of_range: str) -> Array:
    """Inputs as a float array ``(N, n_inputs)``, checked and handled by ``out_of_range``.

    Parameters
    ----------
    inputs : tuple of Variable
        The system's inputs.
    x : array_like, shape (N, n_inputs)
        Input rows.
    out_of_range : {"clip", "extrapolate", "error"}
        Policy for inputs outside their range (see the module docstring).

    Returns
    -------
    ndarray, shape (N, n_inputs)
        The inputs, clipped to their ranges under ``"clip"``.

    Raises
    ------
    InputError
        Non-numeric, wrongly shaped or non-finite inputs, an unknown policy, or
        (``"error"``) an input outside its range.
    """
    try:
        xs = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"inputs must be numeric, got {type(x).__name__}: {exc}") from None
    if xs.ndim != 2 or xs.shape[1] != len(inputs):
        raise InputError(
            f"inputs must have shape (N, {len(inputs)}) for inputs "
            f"{[v.name for v in inputs]}, got shape {xs.shape}"
        )
    bad = ~np.isfinite(xs)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError(
            f"input {inputs[col].name!r} is {xs[row, col]} at row {row}: inputs must be finite"
        )
    if out_of_range not in OUT_OF_RANGE_POLICIES:
        raise InputError(
            f"out_of_range must be one of {OUT_OF_RANGE_POLICIES}, got {out_of_range!r}"
        )
    lo = np.array([v.lo for v in inputs])
    hi = np.array([v.hi for v in inputs])
    if out_of_range == "error":
        outside = (xs < lo) | (xs > hi)
        if outside.any():
            row, col = np.argwhere(outside)[0]
            var = inputs[col]
            raise InputError(
                f"input {var.name!r} = {xs[row, col]} at row {row} is outside its range "
                f"[{var.lo}, {var.hi}]"
            )
    if out_of_range == "clip":
        xs = np.clip(xs, lo, hi)
    return xs


def fire_rules(
    inputs: tuple[Variable, ...],
    rule_arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    and_method: str,
    or_method: str,
    x: Array,
) -> Array:
    """Firing strength of every rule for prepared inputs (step 2 of the module docstring).

    Parameters
    ----------
    inputs : tuple of Variable
        The system's inputs.
    rule_arrays : tuple of ndarray
        :func:`~fuzzytrack.controller.rules.rule_matrices` of the rules.
    and_method, or_method : str
        The AND and OR operators (``"min"``/``"prod"``, ``"max"``/``"probor"``).
    x : ndarray, shape (N, n_inputs)
        Inputs, as :func:`prepare_inputs` returns them.

    Returns
    -------
    ndarray, shape (N, n_rules)
        Firing strengths, after the rule weights, in [0, 1].
    """
    antecedent, _, weight, is_or = rule_arrays
    # degrees[i, :, r]: membership of input i in rule r's term (1 - mu for NOT; for
    # "don't care" 1 under AND, 0 under OR).  The norms then reduce the leading axis:
    # the same operations in the same order as over a trailing axis, but numpy is
    # much faster at it than at reducing a short last axis.
    degrees = np.empty((len(inputs), x.shape[0], antecedent.shape[0]))
    for i, var in enumerate(inputs):
        mu = np.stack([t.membership(x[:, i]) for t in var.terms], axis=1)
        codes = antecedent[:, i]
        degrees[i] = mu[:, np.maximum(np.abs(codes) - 1, 0)]
        negated = codes < 0
        if negated.any():
            degrees[i][:, negated] = 1.0 - degrees[i][:, negated]
        dont_care = codes == 0
        if dont_care.any():
            degrees[i][:, dont_care] = np.where(is_or[dont_care], 0.0, 1.0)
    if not is_or.any():
        strength = TNORMS[and_method].reduce(degrees, axis=0)
    elif is_or.all():
        strength = SNORMS[or_method].reduce(degrees, axis=0)
    else:
        strength = np.where(
            is_or,
            SNORMS[or_method].reduce(degrees, axis=0),
            TNORMS[and_method].reduce(degrees, axis=0),
        )
    return strength * weight


def geometry_exponent(lo: float, hi: float) -> int:
    """Power of two ``e`` in which to defuzzify the universe ``[lo, hi]``.

    Defuzzification works on abscissae divided by ``2**e``, then multiplies the
    result by ``2**e``: exact in binary floating point, so the result is the one
    an unbounded exponent range would give.  ``e`` is 0 (no change at all) for
    ordinary universes, and brings the larger end to ``[0.5, 1)`` when the
    universe is so large that ``x * x`` may overflow (1e308) or so small that
    slopes may overflow (1e-300).
    """
    big = max(abs(lo), abs(hi))
    if _SAFE_LOW <= hi - lo and big <= _SAFE_HIGH:
        return 0
    return math.frexp(big)[1]


_SAFE_LOW, _SAFE_HIGH = 2.0**-400, 2.0**400


def _check_output_term(var: Variable, term: int, negated: bool) -> None:
    """Raise :class:`FisError` if a consequent set of ``var`` could never be defuzzified.

    A piecewise-linear set must have area inside the range (not a zero-width
    triangle, not outside the range); any other shape must be non-zero at some
    of the default quadrature points (a gaussmf with sigma 1e-200 is not).
    """
    t = var.terms[term]
    what = f"output {var.name!r}: term {t.name!r} ({t.shape} {list(t.params)})"
    if negated:
        what += " negated"
    if t.is_piecewise_linear:
        e = geometry_exponent(var.lo, var.hi)
        lo, hi = math.ldexp(var.lo, -e), math.ldexp(var.hi, -e)
        xs, ys = _scaled_knots(*t.knots(), var.lo, var.hi, e)
        cuts = sorted({lo, hi} | {x for x in xs if lo < x < hi})
        if not any(max(_line_on(xs, ys, negated, a, b)) > 0.0 for a, b in pairwise(cuts)):
            raise FisError(
                f"{what} has no area inside the range [{var.lo:g}, {var.hi:g}]: "
                "a rule concluding it could never be defuzzified"
            )
        return
    e = geometry_exponent(var.lo, var.hi)
    lo, hi = math.ldexp(var.lo, -e), math.ldexp(var.hi, -e)
    n = DEFAULT_QUADRATURE_POINTS
    grid = np.ldexp(lo + (np.arange(n) + 0.5) * ((hi - lo) / n), e)
    mu = t.membership(grid)
    if negated:
        mu = 1.0 - mu
    if not (mu > 0.0).any():
        raise FisError(
            f"{what} is zero at all {n} quadrature points of the range "
            f"[{var.lo:g}, {var.hi:g}]: it is narrower than the step "
            f"{(hi - lo) / n * 2.0**e:g} and could not be defuzzified; widen it"
        )


def _check_fired_rows(var: Variable, bad: NDArray[np.bool_], sampling: str) -> None:
    """Raise for the first row where rules fired but the output came out undefined.

    NaN means "no rule fired"; an output set that fired but has no area at the
    samples (a set narrower than the sampling step) must not pass for that.
    ``sampling`` names the integration (``"resolution 200"``) for the message.
    """
    if not bad.any():
        return
    row = int(np.argmax(bad))
    raise InputError(
        f"output {var.name!r}, row {row}: rules fired but the aggregated set has no area "
        f"by {sampling} over the range [{var.lo:g}, {var.hi:g}] (an output term is "
        "narrower than the sampling step): raise the resolution or widen the term"
    )


# --- exact piecewise-linear integration, planned once per system --------------------
#
# The generic path above finds breakpoints by evaluating every unit everywhere.
# The planned path below uses what is static: the output range is cut once at
# *static knots* (every term knot and, for max-min inference, every crossing of
# two term lines), so that on each static interval every unit is one line
# ``L(x) = ym + sl (x - xc)``.  Per row, the only extra breakpoints are then
# known in closed form on each interval:
#
# * min implication: where a line meets its own cut level (``L_u = a_u``) and,
#   for max aggregation, where the lower of two lines meets the upper one's
#   cut level (``L_v = a_u`` when ``L_u >= L_v`` on the interval; ``L_u = a_v``
#   can never be where the maximum switches then);
# * prod implication with max aggregation: where two scaled lines cross.
#
# Every formula is written around the interval centre ``xc`` so that a mirrored
# system gives exactly negated knots, and the segments then feed the same
# mirror-symmetric defuzzifiers (see controller/defuzz.py).


@dataclass(frozen=True)
class _ExactPlan:
    """Static layout of the exact aggregate of one output (see the comment above).

    ``K`` is the most units any static interval holds (``slot_*`` are padded with
    zero lines), ``C`` the number of per-row candidate breakpoints and ``M`` the
    number of segments.  Past :data:`PLAN_BLOCK` entries the ``(K, M)`` layout is
    replaced by per-interval lines (``interval_slots``), evaluated in bounded blocks.
    """

    n_knots: int
    static_pos: NDArray[np.intp]  # (S,) column of each static knot in the knot array
    static_x: Array  # (S,)
    level_unit: NDArray[np.intp]  # (C1,) level (cut) candidates: alpha column of the level
    level_ym: Array  # (C1,) the line that meets the level, and its interval
    level_sl: Array
    level_xc: Array
    pair_u: NDArray[np.intp]  # (C2,) prod: crossings of a_u L_u and a_v L_v
    pair_v: NDArray[np.intp]
    pair_ym_u: Array
    pair_sl_u: Array
    pair_ym_v: Array
    pair_sl_v: Array
    pair_xc: Array
    cand_lo: Array  # (C,) interval of each candidate (level candidates first)
    cand_hi: Array
    groups: tuple[tuple[NDArray[np.intp], NDArray[np.intp]], ...]  # (columns, positions)
    slot_unit: NDArray[np.intp]  # (K, M)
    slot_ym: Array  # (K, M)
    slot_sl: Array  # (K, M)
    seg_xc: Array  # (M,) centre of the static interval of each segment
    # When K x M would exceed PLAN_BLOCK (e.g. 10,000 rules under sum aggregation), the
    # slot_* arrays are empty and each static interval keeps its own lines instead:
    # (first segment, number of segments, units, ym, sl).
    interval_slots: tuple[tuple[int, int, NDArray[np.intp], Array, Array], ...] | None = None


def _line_on(xs: list[float], ys: list[float], negated: bool, x0: float, x1: float):
    """Values ``(y0, y1)`` at the ends of ``[x0, x1]`` of the piecewise-linear term
    ``(xs, ys)`` (0 outside its support), from inside the interval, which lies in
    one piece.  Interpolation is written so that a mirrored term gives the same
    values at the mirrored points."""
    y0 = y1 = 0.0
    for k in range(len(xs) - 1):
        a, b = xs[k], xs[k + 1]
        if a < b and a <= x0 and x1 <= b:
            ya, yb = ys[k], ys[k + 1]
            y0 = (ya * (b - x0) + yb * (x0 - a)) / (b - a)
            y1 = (ya * (b - x1) + yb * (x1 - a)) / (b - a)
            break
    if negated:
        y0, y1 = 1.0 - y0, 1.0 - y1
    return y0, y1


def _scaled_knots(
    xs: list[float], ys: list[float], lo: float, hi: float, exponent: int
) -> tuple[list[float], list[float]]:
    """Knots ``(xs, ys)`` of a piecewise-linear term in units of ``2**exponent``.

    With ``exponent`` 0 the knots are returned as they are.  Otherwise the term is
    first restricted to ``[lo, hi]`` (its knots inside, and its one-sided values at
    ``lo`` and ``hi``): knots far outside a tiny range would overflow when scaled.
    """
    if exponent == 0:
        return xs, ys
    inside = [(x, y) for x, y in zip(xs, ys, strict=True) if lo < x < hi]
    xr = [lo, *(x for x, _ in inside), hi]
    yr = [_one_sided(xs, ys, lo, True), *(y for _, y in inside), _one_sided(xs, ys, hi, False)]
    return [math.ldexp(x, -exponent) for x in xr], yr


def _one_sided(xs: list[float], ys: list[float], p: float, right: bool) -> float:
    """Value of the piecewise-linear ``(xs, ys)`` just right (or left) of ``p`` (0 outside)."""
    for k in range(len(xs) - 1):
        a, b = xs[k], xs[k + 1]
        if a < b and (a <= p < b if right else a < p <= b):
            if math.isfinite(b - a) and math.isfinite(p - a):
                t = (p - a) / (b - a)
            else:  # a ramp wider than the largest float: halve every term
                t = (0.5 * p - 0.5 * a) / (0.5 * b - 0.5 * a)
            return ys[k] + (ys[k + 1] - ys[k]) * t
    return 0.0


def _centred(x0: float, x1: float, y0: float, y1: float) -> tuple[float, float, float]:
    """``(ym, sl, xc)`` of the line through ``(x0, y0)`` and ``(x1, y1)``."""
    return 0.5 * (y0 + y1), (y1 - y0) / (x1 - x0), 0.5 * (x0 + x1)


def _exact_plan(
    var: Variable, units: list[_Unit], imp_method: str, agg_method: str, exponent: int = 0
) -> _ExactPlan:
    """Build the :class:`_ExactPlan` of an output ``var`` with ``units`` (piecewise linear),
    in abscissae divided by ``2**exponent`` (see :func:`geometry_exponent`)."""
    lo, hi = math.ldexp(var.lo, -exponent), math.ldexp(var.hi, -exponent)
    shapes = []
    for u in units:
        xs, ys = _scaled_knots(*var.terms[u.term].knots(), var.lo, var.hi, exponent)
        shapes.append((xs, ys, u.negated))
    static = {lo, hi} | {x for xs, _, _ in shapes for x in xs if lo < x < hi}
    knots = sorted(static)

    def lines(x0: float, x1: float) -> list[tuple[int, float, float]]:
        """Units non-zero on [x0, x1]: (unit, y0, y1)."""
        out = []
        for k, (xs, ys, neg) in enumerate(shapes):
            y0, y1 = _line_on(xs, ys, neg, x0, x1)
            if y0 != 0.0 or y1 != 0.0:
                out.append((k, y0, y1))
        return out

    if imp_method == "min" and agg_method == "max":
        crossings = set()
        for x0, x1 in pairwise(knots):
            active = lines(x0, x1)
            for (_, u0, u1), (_, v0, v1) in combinations(active, 2):
                if (u0 - v0) * (u1 - v1) < 0:
                    ym_u, sl_u, xc = _centred(x0, x1, u0, u1)
                    ym_v, sl_v, _ = _centred(x0, x1, v0, v1)
                    root = xc + (ym_v - ym_u) / (sl_u - sl_v)
                    if x0 < root < x1:
                        crossings.add(root)
        knots = sorted(static | crossings)

    level: list[tuple[int, float, float, float, float, float]] = []  # unit, ym, sl, xc, lo, hi
    pair: list[tuple[int, int, float, float, float, float, float, float, float]] = []
    per_interval: list[tuple[list[int], list[int]]] = []  # candidate indices (level, pair)
    slots: list[list[tuple[int, float, float]]] = []
    for x0, x1 in pairwise(knots):
        active = lines(x0, x1)
        cl, cp = [], []
        centred = [(k, *_centred(x0, x1, y0, y1), y0, y1) for k, y0, y1 in active]
        if imp_method == "min":
            for k, ym, sl, xc, _, _ in centred:
                if sl != 0.0:
                    cl.append(len(level))
                    level.append((k, ym, sl, xc, x0, x1))
            if agg_method == "max":
                for (ku, ymu, slu, xc, u0, u1), (kv, ymv, slv, _, v0, v1) in combinations(
                    centred, 2
                ):
                    e0, e1 = u0 - v0, u1 - v1
                    if e0 >= 0.0 and e1 >= 0.0:
                        pairs = [(kv, ymv, slv, ku)]  # L_v meets a_u
                    elif e0 <= 0.0 and e1 <= 0.0:
                        pairs = [(ku, ymu, slu, kv)]
                    else:  # only by rounding: keep both
                        pairs = [(kv, ymv, slv, ku), (ku, ymu, slu, kv)]
                    for _, ym, sl, k_level in pairs:
                        if sl != 0.0:
                            cl.append(len(level))
                            level.append((k_level, ym, sl, xc, x0, x1))
        elif agg_method == "max":
            for (ku, ymu, slu, xc, _, _), (kv, ymv, slv, _, _, _) in combinations(centred, 2):
                if slu != 0.0 or slv != 0.0:
                    cp.append(len(pair))
                    pair.append((ku, kv, ymu, slu, ymv, slv, xc, x0, x1))
        per_interval.append((cl, cp))
        slots.append([(k, ym, sl) for k, ym, sl, _, _, _ in centred])

    def arr(rows, i, dtype=float):
        return np.array([r[i] for r in rows], dtype=dtype)

    n_level = len(level)
    # Knot array layout: each interval's left end, then its candidates (sorted per row).
    static_pos, by_count = [], {}
    pos = 0
    seg_xc = []
    for i, (cl, cp) in enumerate(per_interval):
        static_pos.append(pos)
        cols = cl + [n_level + c for c in cp]
        if cols:
            by_count.setdefault(len(cols), ([], []))
            by_count[len(cols)][0].append(cols)
            by_count[len(cols)][1].append(list(range(pos + 1, pos + 1 + len(cols))))
        seg_xc += [0.5 * (knots[i] + knots[i + 1])] * (len(cols) + 1)
        pos += 1 + len(cols)
    static_pos.append(pos)
    n_knots = pos + 1

    k_max = max((len(s) for s in slots), default=0)
    m = n_knots - 1
    dense = k_max * m <= PLAN_BLOCK
    slot_unit = np.zeros((k_max if dense else 0, m), dtype=np.intp)
    slot_ym = np.zeros(slot_unit.shape)
    slot_sl = np.zeros(slot_unit.shape)
    interval_slots = []
    col = 0
    for (cl, cp), s in zip(per_interval, slots, strict=True):
        width = len(cl) + len(cp) + 1
        if dense:
            for j, (k, ym, sl) in enumerate(s):
                slot_unit[j, col : col + width] = k
                slot_ym[j, col : col + width] = ym
                slot_sl[j, col : col + width] = sl
        elif s:
            interval_slots.append((col, width, arr(s, 0, np.intp), arr(s, 1), arr(s, 2)))
        col += width

    return _ExactPlan(
        n_knots=n_knots,
        static_pos=np.array(static_pos, dtype=np.intp),
        static_x=np.array(knots, dtype=float),
        level_unit=arr(level, 0, np.intp),
        level_ym=arr(level, 1),
        level_sl=arr(level, 2),
        level_xc=arr(level, 3),
        pair_u=arr(pair, 0, np.intp),
        pair_v=arr(pair, 1, np.intp),
        pair_ym_u=arr(pair, 2),
        pair_sl_u=arr(pair, 3),
        pair_ym_v=arr(pair, 4),
        pair_sl_v=arr(pair, 5),
        pair_xc=arr(pair, 6),
        cand_lo=np.concatenate([arr(level, 4), arr(pair, 7)]),
        cand_hi=np.concatenate([arr(level, 5), arr(pair, 8)]),
        groups=tuple(
            (np.array(cols, dtype=np.intp), np.array(p, dtype=np.intp))
            for cols, p in by_count.values()
        ),
        slot_unit=slot_unit,
        slot_ym=slot_ym,
        slot_sl=slot_sl,
        seg_xc=np.array(seg_xc, dtype=float),
        interval_slots=None if dense else tuple(interval_slots),
    )


def _sort_columns(cols: list[Array]) -> list[Array]:
    """Sort ``(N, G)`` arrays element-wise across the list (a small sorting network)."""
    c = list(cols)
    if len(c) > 4:
        return list(np.moveaxis(np.sort(np.stack(c, axis=-1), axis=-1), -1, 0))
    network = {
        2: [(0, 1)],
        3: [(0, 1), (1, 2), (0, 1)],
        4: [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)],
    }
    for i, j in network.get(len(c), []):
        c[i], c[j] = np.minimum(c[i], c[j]), np.maximum(c[i], c[j])
    return c


def _planned_segments(
    plan: _ExactPlan, alpha: Array, imp_method: str, agg_method: str
) -> Segments:
    """Segments of the aggregate for cut levels ``alpha`` ``(N, n_units)`` (see the plan)."""
    n = alpha.shape[0]
    knots = np.empty((n, plan.n_knots))
    knots[:, plan.static_pos] = plan.static_x
    cands = []
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        if plan.level_unit.size:
            a = alpha[:, plan.level_unit]
            cands.append(plan.level_xc + (a - plan.level_ym) / plan.level_sl)
        if plan.pair_u.size:
            au, av = alpha[:, plan.pair_u], alpha[:, plan.pair_v]
            num = av * plan.pair_ym_v - au * plan.pair_ym_u
            den = au * plan.pair_sl_u - av * plan.pair_sl_v
            t = np.where(den != 0.0, num / den, 0.0)
            cands.append(plan.pair_xc + np.where(np.isfinite(t), t, 0.0))
    if cands:
        c = cands[0] if len(cands) == 1 else np.concatenate(cands, axis=1)
        c = np.minimum(np.maximum(c, plan.cand_lo), plan.cand_hi)
        for cols, positions in plan.groups:
            ordered = _sort_columns([c[:, cols[:, k]] for k in range(cols.shape[1])])
            for k, column in enumerate(ordered):
                knots[:, positions[:, k]] = column
    x0, x1 = knots[:, :-1], knots[:, 1:]
    xm = 0.5 * (x0 + x1)
    w = x1 - x0
    qw = 0.25 * w
    t = xm - plan.seg_xc
    t1, t3 = t - qw, t + qw  # quarter points, relative to the interval centre
    f1 = f3 = None
    if plan.interval_slots is not None:
        f1, f3 = _interval_aggregate(plan, alpha, t1, t3, imp_method, agg_method)
    for j in range(plan.slot_unit.shape[0]):
        a = alpha[:, plan.slot_unit[j]]
        ym, sl = plan.slot_ym[j], plan.slot_sl[j]
        l1, l3 = ym + sl * t1, ym + sl * t3
        if imp_method == "min":
            p1, p3 = np.minimum(l1, a), np.minimum(l3, a)
        else:
            p1, p3 = l1 * a, l3 * a
        if f1 is None:
            f1, f3 = p1, p3
        elif agg_method == "max":
            f1, f3 = np.maximum(f1, p1), np.maximum(f3, p3)
        else:
            f1, f3 = f1 + p1, f3 + p3
    if f1 is None:  # no rule speaks about this output
        f1 = f3 = np.zeros_like(w)
    f1, f3 = np.maximum(f1, 0.0), np.maximum(f3, 0.0)
    # f1 == f3 exactly on a zero-width segment, so its slope comes out 0.
    s = (f3 - f1) / np.maximum(0.5 * w, _TINY)
    return Segments(xm=xm, w=w, fm=0.5 * (f1 + f3), s=s)


def _interval_aggregate(
    plan: _ExactPlan, alpha: Array, t1: Array, t3: Array, imp_method: str, agg_method: str
) -> tuple[Array, Array]:
    """The aggregate at the quarter points ``t1``, ``t3`` ``(N, M)`` from the plan's
    per-interval lines, in blocks of at most :data:`SAMPLE_BLOCK` values (memory bound)."""
    f1, f3 = np.zeros_like(t1), np.zeros_like(t3)
    n = alpha.shape[0]
    for col, width, unit, ym, sl in plan.interval_slots:
        cols = slice(col, col + width)
        step = max(1, SAMPLE_BLOCK // max(n * width, 1))
        for k in range(0, unit.size, step):
            part = slice(k, k + step)
            a = alpha[:, unit[part]].T[:, :, None]  # (units, N, 1)
            ym_k, sl_k = ym[part, None, None], sl[part, None, None]
            for f, t in ((f1, t1), (f3, t3)):
                line = ym_k + sl_k * t[None, :, cols]
                p = np.minimum(line, a) if imp_method == "min" else line * a
                if agg_method == "max":
                    f[:, cols] = np.maximum(f[:, cols], p.max(axis=0))
                else:
                    f[:, cols] += p.sum(axis=0)
    return f1, f3


#: Entries (units x segments) of a dense exact plan; larger plans keep lines per interval.
PLAN_BLOCK = 1 << 22
#: Rows per block of the planned path: small blocks stay in the CPU cache.
_EXACT_BLOCK = 256
_TINY = float(np.finfo(float).tiny)


def _planned_defuzzify(
    plan: _ExactPlan,
    alpha: Array,
    imp_method: str,
    agg_method: str,
    exact: Callable[[Segments], tuple[Array, Array]],
) -> tuple[Array, Array]:
    """``exact(segments)`` for cut levels ``alpha``, in blocks of rows (rows are independent)."""
    n = alpha.shape[0]
    if n <= _EXACT_BLOCK:
        return exact(_planned_segments(plan, alpha, imp_method, agg_method))
    value, area = np.empty(n), np.empty(n)
    for start in range(0, n, _EXACT_BLOCK):
        rows = slice(start, start + _EXACT_BLOCK)
        value[rows], area[rows] = exact(
            _planned_segments(plan, alpha[rows], imp_method, agg_method)
        )
    return value, area
