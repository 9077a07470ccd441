"""Tests of fuzzytrack.controller.variable: terms and variables validate themselves."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.variable import Term, Variable


def test_term_evaluates_its_shape_and_stores_floats() -> None:
    term = Term("mid", "trimf", (0, 1, 3))
    assert term.params == (0.0, 1.0, 3.0)
    assert all(isinstance(p, float) for p in term.params)
    np.testing.assert_array_equal(term.membership([0.0, 0.5, 1.0, 2.0]), [0.0, 0.5, 1.0, 0.5])
    assert term.is_piecewise_linear
    assert term.knots() == ([0.0, 1.0, 3.0], [0.0, 1.0, 0.0])


def test_smooth_term_has_no_knots() -> None:
    term = Term("g", "gaussmf", (1.0, 0.0))
    assert not term.is_piecewise_linear
    with pytest.raises(FisError, match="term 'g': gaussmf is not piecewise linear"):
        term.knots()


@pytest.mark.parametrize(
    ("shape", "params", "reason"),
    [
        ("triangle", (0, 1, 2), "unknown membership function 'triangle'"),
        ("trimf", (0, 1), "trimf takes 3 parameters"),
        ("trimf", (2, 1, 0), "must be non-decreasing"),
    ],
)
def test_invalid_term_names_itself(shape: str, params: tuple, reason: str) -> None:
    with pytest.raises(FisError, match=rf"term 'bad'.*{reason}"):
        Term("bad", shape, params)


def _terms() -> tuple[Term, ...]:
    return (Term("lo", "trimf", (0, 0, 1)), Term("hi", "trimf", (0, 1, 1)))


@pytest.mark.parametrize(
    ("lo", "hi", "reason"),
    [
        (1.0, 1.0, "empty or inverted"),
        (2.0, 1.0, "empty or inverted"),
        (0.0, math.inf, "must be finite"),
        (math.nan, 1.0, "must be finite"),
    ],
)
def test_invalid_range(lo: float, hi: float, reason: str) -> None:
    with pytest.raises(FisError, match=rf"variable 'v': range .* {reason}"):
        Variable("v", lo, hi, _terms())


def test_variable_needs_unique_terms() -> None:
    with pytest.raises(FisError, match="has no terms"):
        Variable("v", 0, 1, ())
    with pytest.raises(FisError, match=r"duplicate term names \['lo'\]"):
        Variable("v", 0, 1, (*_terms(), Term("lo", "trimf", (0, 0.5, 1))))


def test_term_index_and_unknown_term() -> None:
    var = Variable("v", 0, 1, _terms())
    assert var.term_index("hi") == 1
    with pytest.raises(FisError, match=r"variable 'v' has no term 'mid' \(terms: lo, hi\)"):
        var.term_index("mid")
