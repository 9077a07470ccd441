"""The Takagi-Sugeno-Kang (Sugeno) inference engine, vectorised over a batch of inputs.

:class:`Sugeno` holds a zero- or first-order Sugeno system as MATLAB's Fuzzy
Logic Toolbox defines it and evaluates it for ``N`` input rows at once, with the
interface of :class:`~fuzzytrack.controller.engine.Mamdani`:

1. fuzzify and fire exactly as the Mamdani engine does
   (:func:`~fuzzytrack.controller.engine.fire_rules`): AND min/prod, OR
   max/probor, NOT (``1 - mu``), "don't care", the rule weight;
2. each rule's consequent is a :class:`Consequent` of the output: a
   ``constant`` ``[c]`` (``z = c``, zero order) or a ``linear``
   ``[a_1 ... a_n c]`` (``z = a_1 x_1 + ... + a_n x_n + c``, first order;
   MATLAB's order: the coefficients of the inputs, then the constant), evaluated
   at the inputs as the engine sees them (clipped under ``out_of_range="clip"``);
3. defuzzify over the rules that conclude the output, with strengths ``w_r``:
   ``wtaver`` ``sum w_r z_r / sum w_r`` or ``wtsum`` ``sum w_r z_r``.

As in MATLAB's ``evalfis``, ``ImpMethod`` and ``AggMethod`` play no part in a
Sugeno system: they are kept (``prod``/``sum``, as MATLAB writes them, by
default) only so that a ``.fis`` file reads back as it was written.  The output
is *not* clipped to the output's ``Range`` (MATLAB and FuzzyLite do not clip it
either): a linear consequent can leave it.  A negated consequent has no meaning
(a consequent is a function, not a set) and is refused.

:attr:`~fuzzytrack.controller.engine.Inference.area` holds ``sum w_r`` over the
rules that conclude each output: the weighted average's denominator.

No rule fired
-------------
Where no rule concluding an output fires (``sum w_r = 0``), the output is the
variable's ``default`` (NaN unless configured) and ``fired`` is False, for
``wtaver`` (0 / 0) and for ``wtsum`` alike: the sum over no rules would be 0,
but a zero that nothing produced must not pass for a computed output.  FuzzyLite
returns NaN there too.

``resolution``
--------------
Nothing is sampled, so ``resolution`` and ``quadrature_points`` change no
number; they are accepted (and checked) so that the two engines take the same
arguments.  ``resolution=R`` selects FuzzyLite's scheme as it does for Mamdani
systems: rules weaker than :data:`~fuzzytrack.controller.engine.FUZZYLITE_EPSILON`
are not activated, and the results match the C++ ``fuzzylite`` tool's to
rounding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TypeAlias

import numpy as np
from fuzzytrack.controller.engine import (
    DEFAULT_QUADRATURE_POINTS,
    FUZZYLITE_EPSILON,
    Inference,
    Mamdani,
    check_row,
    check_sampling,
    check_system,
    fire_rules,
    prepare_inputs,
)
from fuzzytrack.controller.errors import FisError, InputError
from fuzzytrack.controller.rules import Rule, check_rules, rule_matrices
from fuzzytrack.controller.textfile import excerpt
from fuzzytrack.controller.variable import Variable
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "CONSEQUENT_SHAPES",
    "SUGENO_DEFUZZ_METHODS",
    "Consequent",
    "FuzzySystem",
    "Sugeno",
    "SugenoOutput",
    "check_consequent",
]

Array = NDArray[np.float64]

#: MATLAB's Sugeno output functions.
CONSEQUENT_SHAPES = ("constant", "linear")
#: MATLAB's Sugeno defuzzification methods: weighted average and weighted sum.
SUGENO_DEFUZZ_METHODS = ("wtaver", "wtsum")


@dataclass(frozen=True)
class Consequent:
    """A Sugeno output function: ``constant`` ``[c]`` or ``linear`` ``[a_1 ... a_n c]``.

    Parameters
    ----------
    name : str
        The label.
    shape : {"constant", "linear"}
        MATLAB's name of the function.
    params : tuple of float
        ``(c,)`` for a constant; for a linear function of ``n`` inputs the ``n``
        coefficients of the inputs, then the constant (MATLAB's order), in output
        units per input unit (and output units for ``c``).  The number of
        coefficients is checked against the system (:class:`Sugeno`).

    Raises
    ------
    FisError
        An unknown shape, a constant without exactly one parameter, a linear
        function without a constant, or a parameter that is not finite.
    """

    name: str
    shape: str
    params: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", tuple(float(p) for p in self.params))
        what = f"term {excerpt(self.name)}"
        if self.shape not in CONSEQUENT_SHAPES:
            raise FisError(
                f"{what}: {excerpt(self.shape)} is not a Sugeno output function "
                f"(choose one of {', '.join(CONSEQUENT_SHAPES)})"
            )
        if self.shape == "constant" and len(self.params) != 1:
            raise FisError(
                f"{what}: a constant output function takes one parameter [c], "
                f"got {len(self.params)}"
            )
        if self.shape == "linear" and not self.params:
            raise FisError(
                f"{what}: a linear output function takes the coefficients of the inputs "
                "and a constant [a_1 ... a_n c], got none"
            )
        if not all(math.isfinite(p) for p in self.params):
            raise FisError(f"{what}: parameters {list(self.params)} must be finite")

    @property
    def coefficients(self) -> tuple[float, ...]:
        """The coefficients of the inputs (none for a constant)."""
        return self.params[:-1]

    @property
    def constant(self) -> float:
        """The constant term ``c``."""
        return self.params[-1]

    def value(self, x: Array) -> Array:
        """The function at the input rows ``x`` ``(N, n_inputs)``: ``(N,)`` output values.

        The sum runs over the inputs in order, then adds the constant (as FuzzyLite's
        ``Linear`` does, so the two agree to the last bit).
        """
        total = np.zeros(x.shape[0])
        for i, a in enumerate(self.coefficients):
            total = total + a * x[:, i]
        return total + self.constant


@dataclass(frozen=True)
class SugenoOutput(Variable):
    """An output of a Sugeno system: a name, MATLAB's ``Range`` and its :class:`Consequent` terms.

    Parameters
    ----------
    name : str
        Variable name.
    lo, hi : float
        MATLAB's ``Range`` of the output, ``lo < hi``, finite.
    terms : tuple of Consequent
        At least one output function; names must be unique.

    Notes
    -----
    The range ``[lo, hi]`` is kept as the file gives it (MATLAB writes one); the
    engine does not clip its output to it.  Validation is that of
    :class:`~fuzzytrack.controller.variable.Variable` (finite ``lo < hi``, at least
    one term, unique names), and every term must be a :class:`Consequent`.
    """

    terms: tuple[Consequent, ...]

    def __post_init__(self) -> None:
        super().__post_init__()
        for term in self.terms:
            if not isinstance(term, Consequent):
                raise FisError(
                    f"output {excerpt(self.name)}: term {excerpt(str(term.name))} is a "
                    "membership function; a Sugeno output's terms are constant or linear"
                )


@dataclass(frozen=True)
class Sugeno:
    """A zero- or first-order Takagi-Sugeno-Kang fuzzy inference system.

    Parameters
    ----------
    inputs : tuple of Variable
        The input variables, in order.
    outputs : tuple of SugenoOutput
        The outputs, whose terms are constant or linear functions of the inputs.
    rules : tuple of Rule
        Rules in MATLAB encoding; consequents may not be negated.
    and_method : {"min", "prod"}
    or_method : {"max", "probor"}
    imp_method : {"min", "prod"}
        Kept for the ``.fis`` file only (MATLAB ignores it for Sugeno systems).
    agg_method : {"max", "sum", "probor"}
        Kept for the ``.fis`` file only (MATLAB ignores it for Sugeno systems).
    defuzz_method : {"wtaver", "wtsum"}
        Weighted average or weighted sum of the rule outputs.
    name : str
        System name.
    defaults : tuple of float, optional
        Output value when no rule fires, one per output (default NaN).

    Raises
    ------
    FisError
        An unknown operator, a rule that does not fit the variables, a negated
        consequent, or a linear term whose coefficients do not match the inputs.
    """

    inputs: tuple[Variable, ...]
    outputs: tuple[SugenoOutput, ...]
    rules: tuple[Rule, ...]
    and_method: str = "prod"
    or_method: str = "probor"
    imp_method: str = "prod"
    agg_method: str = "sum"
    defuzz_method: str = "wtaver"
    name: str = "fis"
    defaults: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        check_system(self, tuple(SUGENO_DEFUZZ_METHODS), " for a Sugeno system")
        for var in self.outputs:
            if not isinstance(var, SugenoOutput):
                raise FisError(
                    f"output {excerpt(var.name)} is not a SugenoOutput: a Sugeno system's "
                    "outputs have constant or linear terms"
                )
            for term in var.terms:
                check_consequent(term, len(self.inputs), var.name)
        check_rules(self.rules, self.inputs, self.outputs)
        for number, rule in enumerate(self.rules, start=1):
            for var, code in zip(self.outputs, rule.consequent, strict=True):
                if code < 0:
                    raise FisError(
                        f"rule {number}: the consequent of output {excerpt(var.name)} is "
                        f"negated ('not {var.terms[-code - 1].name}'), which has no meaning "
                        "in a Sugeno system (a consequent is a function, not a set)"
                    )

    # --- public API ------------------------------------------------------------------

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.outputs)

    @property
    def order(self) -> int:
        """0 if every consequent is a constant (or a linear one with zero coefficients), else 1."""
        return int(any(any(t.coefficients) for var in self.outputs for t in var.terms))

    def output_bounds(self, output: int = 0) -> tuple[float, float]:
        """An interval holding every value output ``output`` takes, inputs clipped to
        their ranges (``out_of_range="clip"``, the default).

        Not the output's ``Range``, which a linear consequent can leave: each rule's
        consequent ranges over ``[zl_r, zh_r]`` on the box of input ranges; a weighted
        average lies in ``[min zl_r, max zh_r]``, a weighted sum (strengths in
        [0, 1]) in ``[sum min(zl_r, 0), sum max(zh_r, 0)]``.  Widened by a relative
        1e-12 for rounding, and to a finite ``default``.

        Parameters
        ----------
        output : int
            Index of the output.

        Returns
        -------
        tuple of float
            ``(lower, upper)`` in the output's units.
        """
        codes = self._rule_arrays[1][:, output]
        terms = self.outputs[output].terms
        zl, zh = [], []
        for code in codes[codes != 0]:
            term = terms[code - 1]
            low = high = term.constant
            for a, var in zip(term.coefficients, self.inputs, strict=False):
                low += min(a * var.lo, a * var.hi)
                high += max(a * var.lo, a * var.hi)
            zl.append(low)
            zh.append(high)
        if self.defuzz_method == "wtaver":
            lo, hi = min(zl), max(zh)
        else:
            lo, hi = sum(min(z, 0.0) for z in zl), sum(max(z, 0.0) for z in zh)
        margin = 1e-12 * max(abs(lo), abs(hi), self.outputs[output].hi - self.outputs[output].lo)
        lo, hi = lo - margin, hi + margin
        default = self.defaults[output]
        if math.isnan(default):
            return lo, hi
        return min(lo, default), max(hi, default)

    def is_exact(self, output: int = 0) -> bool:
        """Always True: a Sugeno output is computed in closed form (nothing is sampled)."""
        return True

    def evaluate(
        self,
        x: ArrayLike,
        *,
        resolution: int | None = None,
        quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
        out_of_range: str = "clip",
    ) -> Array:
        """Evaluate the system on a batch of inputs, or on one input row.

        Parameters
        ----------
        x : array_like, shape (N, n_inputs) or (n_inputs,)
            Input rows, or one input row, in the units of the input universes.
        resolution : int, optional
            FuzzyLite's scheme: rules weaker than ``FUZZYLITE_EPSILON`` are not
            activated (the value itself samples nothing; see the module docstring).
        quadrature_points : int
            Accepted for the Mamdani engine's interface; unused.
        out_of_range : {"clip", "extrapolate", "error"}
            Policy for inputs outside their range (linear consequents see the
            clipped value under ``"clip"``).

        Returns
        -------
        ndarray, shape (N, n_outputs) or (n_outputs,)
            The outputs; the output's default (NaN) where no rule fired.

        Raises
        ------
        InputError
            Bad inputs or parameters, or an output that overflows.
        """
        one_row = check_row(x, self.inputs)
        out = self.infer(
            np.atleast_2d(x) if one_row else x,
            resolution=resolution,
            quadrature_points=quadrature_points,
            out_of_range=out_of_range,
        ).output
        return out[0] if one_row else out

    def infer(
        self,
        x: ArrayLike,
        *,
        resolution: int | None = None,
        quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
        out_of_range: str = "clip",
    ) -> Inference:
        """Evaluate and return the details; ``area`` is ``sum w_r`` (the denominator).

        Parameters
        ----------
        x : array_like, shape (N, n_inputs)
            Input rows.
        resolution, quadrature_points, out_of_range
            As for :meth:`evaluate`.

        Returns
        -------
        Inference
            Outputs, firing strengths, which outputs fired, and ``sum w_r`` per output.
        """
        xs = prepare_inputs(self.inputs, x, out_of_range)
        check_sampling(resolution, quadrature_points)
        firing = self.firing(xs)
        if resolution is not None:
            firing = np.where(firing < FUZZYLITE_EPSILON, 0.0, firing)
        n = xs.shape[0]
        outputs = np.empty((n, len(self.outputs)))
        fired = np.empty((n, len(self.outputs)), dtype=bool)
        totals = np.empty((n, len(self.outputs)))
        for o, var in enumerate(self.outputs):
            rows, z = self.rule_outputs(o, xs)
            w = firing[:, rows]
            total = w.sum(axis=1)
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                moment = (w * z).sum(axis=1)
                value = moment / total if self.defuzz_method == "wtaver" else moment
            fired[:, o] = total > 0.0
            bad = fired[:, o] & ~np.isfinite(value)
            if bad.any():
                row = int(np.argmax(bad))
                raise InputError(
                    f"output {var.name!r}, row {row}: the weighted {self.defuzz_method} "
                    "of the rule outputs overflows (a consequent's coefficients are too large)"
                )
            outputs[:, o] = np.where(fired[:, o], value, self.defaults[o])
            totals[:, o] = total
        return Inference(outputs, firing, fired, totals)

    def firing(self, x: Array) -> Array:
        """Firing strength of every rule, ``(N, n_rules)``, for prepared inputs ``x``."""
        return fire_rules(self.inputs, self._rule_arrays, self.and_method, self.or_method, x)

    def rule_outputs(self, output: int, x: Array) -> tuple[NDArray[np.intp], Array]:
        """The rules that conclude ``output`` and their consequents' values at ``x``.

        Parameters
        ----------
        output : int
            Index of the output.
        x : ndarray, shape (N, n_inputs)
            Prepared inputs.

        Returns
        -------
        rules : ndarray of int, shape (R_o,)
            0-based indices of the rules with a consequent for this output.
        z : ndarray, shape (N, R_o)
            Each such rule's consequent evaluated at each row.
        """
        codes = self._rule_arrays[1][:, output]
        rules = np.flatnonzero(codes != 0)
        terms = self.outputs[output].terms
        values = np.stack([t.value(x) for t in terms], axis=1)
        return rules, values[:, codes[rules] - 1]

    @cached_property
    def _rule_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:func:`~fuzzytrack.controller.rules.rule_matrices` of the rules, computed once."""
        return rule_matrices(self.rules)


def check_consequent(term: Consequent, n_inputs: int, output: str) -> None:
    """Raise :class:`FisError` unless a linear ``term`` has ``n_inputs + 1`` parameters.

    Parameters
    ----------
    term : Consequent
        The output function.
    n_inputs : int
        The system's number of inputs.
    output : str
        The output's name, for the message.
    """
    if term.shape == "linear" and len(term.params) != n_inputs + 1:
        raise FisError(
            f"output {excerpt(output)}: linear term {excerpt(term.name)} has "
            f"{len(term.params)} parameters; a system of {n_inputs} inputs needs "
            f"{n_inputs + 1} (a coefficient per input, then the constant: "
            f"[a_1 ... a_{n_inputs} c])"
        )


#: Any fuzzy system fuzzytrack evaluates (annotations of code that takes either kind).
FuzzySystem: TypeAlias = Mamdani | Sugeno
