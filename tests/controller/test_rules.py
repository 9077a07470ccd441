"""Tests of fuzzytrack.controller.rules: MATLAB's rule encoding, validation, building from
labels."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.rules import Rule, check_rules, rule_from_names, rule_matrices
from fuzzytrack.controller.variable import Term, Variable


def _vars() -> tuple[tuple[Variable, ...], tuple[Variable, ...]]:
    a = Variable("a", 0, 1, (Term("lo", "trimf", (0, 0, 1)), Term("hi", "trimf", (0, 1, 1))))
    b = Variable("b", 0, 1, (Term("x", "trimf", (0, 0, 1)), Term("y", "trimf", (0, 0.5, 1)),
                              Term("z", "trimf", (0, 1, 1))))  # fmt: skip
    out = Variable("u", 0, 1, (Term("p", "trimf", (0, 0, 1)), Term("q", "trimf", (0, 1, 1))))
    return (a, b), (out,)


def test_rule_stores_matlab_encoding() -> None:
    rule = Rule((1, -2), (2,), 0.5, "or")
    assert rule.antecedent == (1, -2)
    assert rule.consequent == (2,)
    assert rule.weight == 0.5
    assert rule.connective == "or"


@pytest.mark.parametrize(
    ("kwargs", "reason"),
    [
        ({"weight": 1.5}, r"rule weight 1.5 must lie in \[0, 1\]"),
        ({"weight": -0.1}, r"must lie in \[0, 1\]"),
        ({"connective": "xor"}, "must be 'and' or 'or'"),
        ({"antecedent": (0, 0)}, "no antecedent"),
        ({"consequent": (0,)}, "no consequent"),
    ],
)
def test_invalid_rule(kwargs: dict, reason: str) -> None:
    args = {"antecedent": (1, 1), "consequent": (1,), **kwargs}
    with pytest.raises(FisError, match=reason):
        Rule(**args)


def test_check_rules_names_the_rule_and_the_term() -> None:
    inputs, outputs = _vars()
    check_rules([Rule((1, 3), (2,)), Rule((-2, 0), (-1,))], inputs, outputs)
    with pytest.raises(FisError, match=r"rule 2: input 2 \('b'\) names term 4, .* only 3 terms"):
        check_rules([Rule((1, 1), (1,)), Rule((1, -4), (1,))], inputs, outputs)
    with pytest.raises(FisError, match=r"rule 7: output 1 \('u'\) names term 3"):
        check_rules([Rule((1, 1), (3,))], inputs, outputs, start=7)
    with pytest.raises(FisError, match="rule 1: has 1 input entries, the system has 2 inputs"):
        check_rules([Rule((1,), (1,))], inputs, outputs)


def test_rule_from_names_encodes_negation_and_dont_care() -> None:
    inputs, outputs = _vars()
    rule = rule_from_names({"b": "not z"}, {"u": "q"}, inputs, outputs, 0.25, "or")
    assert rule == Rule((0, -3), (2,), 0.25, "or")
    rule = rule_from_names({"a": "hi", "b": "x"}, {"u": "not p"}, inputs, outputs)
    assert rule == Rule((2, 1), (-1,), 1.0, "and")


def test_rule_from_names_unknown_names() -> None:
    inputs, outputs = _vars()
    with pytest.raises(FisError, match=r"unknown variable\(s\) \['c'\]"):
        rule_from_names({"c": "lo"}, {"u": "p"}, inputs, outputs)
    with pytest.raises(FisError, match="variable 'a' has no term 'mid'"):
        rule_from_names({"a": "mid"}, {"u": "p"}, inputs, outputs)


def test_rule_matrices() -> None:
    ante, cons, weight, is_or = rule_matrices(
        [Rule((1, -2), (2,), 0.5), Rule((0, 3), (-1,), 1, "or")]
    )
    np.testing.assert_array_equal(ante, [[1, -2], [0, 3]])
    np.testing.assert_array_equal(cons, [[2], [-1]])
    np.testing.assert_array_equal(weight, [0.5, 1.0])
    np.testing.assert_array_equal(is_or, [False, True])
