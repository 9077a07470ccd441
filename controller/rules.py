"""Fuzzy rules in MATLAB's encoding (FuzzyLite's ``Rule`` and ``RuleBlock``).

A rule is stored as MATLAB stores it in a ``.fis`` file: for each input the
1-based index of a term, ``0`` for "don't care", a negative index for "NOT";
the same for each output; a weight in [0, 1]; and the connective (AND or OR).
:func:`rule_from_names` builds one from labels, which is how the paper's
Table 1 is written.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.textfile import excerpt
from fuzzytrack.controller.variable import Variable

__all__ = [
    "Rule",
    "check_rules",
    "rule_from_names",
    "rule_matrices",
]


@dataclass(frozen=True)
class Rule:
    """One rule ``IF x1 is A1 AND ... THEN y1 is B1, ...``.

    Parameters
    ----------
    antecedent : tuple of int
        One entry per input: 1-based term index, 0 = don't care, -k = NOT term k.
    consequent : tuple of int
        One entry per output, same encoding (0 = the rule says nothing about it).
    weight : float
        Rule weight in [0, 1]; the firing strength is multiplied by it.
    connective : {"and", "or"}
        How the antecedent's memberships combine.
    """

    antecedent: tuple[int, ...]
    consequent: tuple[int, ...]
    weight: float = 1.0
    connective: str = "and"

    def __post_init__(self) -> None:
        object.__setattr__(self, "antecedent", tuple(int(a) for a in self.antecedent))
        object.__setattr__(self, "consequent", tuple(int(c) for c in self.consequent))
        object.__setattr__(self, "weight", float(self.weight))
        if not (0.0 <= self.weight <= 1.0):
            raise FisError(f"rule weight {self.weight} must lie in [0, 1]")
        if self.connective not in ("and", "or"):
            raise FisError(f"rule connective {excerpt(self.connective)} must be 'and' or 'or'")
        if all(a == 0 for a in self.antecedent):
            raise FisError("rule has no antecedent (every input is 'don't care')")
        if all(c == 0 for c in self.consequent):
            raise FisError("rule has no consequent (every output is 'don't care')")


def check_rules(
    rules: Sequence[Rule],
    inputs: Sequence[Variable],
    outputs: Sequence[Variable],
    start: int = 1,
) -> None:
    """Check that every rule fits the variables (counts and term indices).

    Parameters
    ----------
    rules : sequence of Rule
    inputs, outputs : sequence of Variable
    start : int
        Number of the first rule in error messages.

    Raises
    ------
    FisError
        Naming the rule (1-based) and what does not fit.
    """
    for number, rule in enumerate(rules, start=start):
        for kind, idx, variables in (
            ("input", rule.antecedent, inputs),
            ("output", rule.consequent, outputs),
        ):
            if len(idx) != len(variables):
                raise FisError(
                    f"rule {number}: has {len(idx)} {kind} entries, "
                    f"the system has {len(variables)} {kind}s"
                )
            for k, (i, var) in enumerate(zip(idx, variables, strict=True), start=1):
                if abs(i) > len(var.terms):
                    raise FisError(
                        f"rule {number}: {kind} {k} ({excerpt(var.name)}) names term {abs(i)}, "
                        f"but it has only {len(var.terms)} terms"
                    )


def rule_from_names(
    when: Mapping[str, str],
    then: Mapping[str, str],
    inputs: Sequence[Variable],
    outputs: Sequence[Variable],
    weight: float = 1.0,
    connective: str = "and",
) -> Rule:
    """Build a :class:`Rule` from labels, e.g. ``when={"d": "near", "phi": "rb"}``.

    A label prefixed with ``"not "`` is negated; an input not named is "don't care".

    Parameters
    ----------
    when : mapping of str to str
        Input name -> term name of the antecedent (inputs left out do not matter).
    then : mapping of str to str
        Output name -> term name of the consequent.
    inputs : sequence of Variable
        The system's inputs.
    outputs : sequence of Variable
        The system's outputs.
    weight : float, optional
        Rule weight in [0, 1].
    connective : str, optional
        ``"and"`` or ``"or"``.

    Returns
    -------
    Rule
        The rule, with 1-based term indices as in ``.fis`` files.

    Raises
    ------
    FisError
        If a variable or term name is unknown.
    """

    def encode(spec: Mapping[str, str], variables: Sequence[Variable]) -> tuple[int, ...]:
        known = {v.name: v for v in variables}
        unknown = sorted(set(spec) - set(known))
        if unknown:
            raise FisError(
                f"rule names unknown variable(s) {excerpt(str(unknown), quote=False)} "
                f"(known: {excerpt(str(sorted(known)), quote=False)})"
            )
        codes = []
        for var in variables:
            label = spec.get(var.name)
            if label is None:
                codes.append(0)
                continue
            negate = label.startswith("not ")
            index = var.term_index(label[4:] if negate else label) + 1
            codes.append(-index if negate else index)
        return tuple(codes)

    return Rule(encode(when, inputs), encode(then, outputs), weight, connective)


def rule_matrices(rules: Sequence[Rule]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stack the rules as arrays for vectorised inference.

    Returns
    -------
    antecedent : ndarray of int, shape (R, n_inputs)
    consequent : ndarray of int, shape (R, n_outputs)
    weight : ndarray of float, shape (R,)
    is_or : ndarray of bool, shape (R,)

    Parameters
    ----------
    rules : sequence of Rule
        The rules, all over the same inputs and outputs.
    """
    antecedent = np.array([r.antecedent for r in rules], dtype=int)
    consequent = np.array([r.consequent for r in rules], dtype=int)
    weight = np.array([r.weight for r in rules], dtype=float)
    is_or = np.array([r.connective == "or" for r in rules], dtype=bool)
    return antecedent, consequent, weight, is_or
