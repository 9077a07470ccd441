"""Tests of fuzzytrack.controller.norms: the T-norms and S-norms, binary and reduced."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.norms import (
    AGG_METHODS,
    AND_METHODS,
    IMP_METHODS,
    OR_METHODS,
    SNORMS,
    TNORMS,
    lookup,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

FORMULAS = {
    "min": lambda a, b: min(a, b),
    "prod": lambda a, b: a * b,
    "max": lambda a, b: max(a, b),
    "probor": lambda a, b: a + b - a * b,
    "sum": lambda a, b: a + b,
}

degrees = arrays(np.float64, (4, 3), elements=st.floats(0.0, 1.0))


def test_methods_offered() -> None:
    assert AND_METHODS == ("min", "prod")
    assert OR_METHODS == ("max", "probor")
    assert IMP_METHODS == ("min", "prod")
    assert AGG_METHODS == ("max", "sum", "probor")


@settings(max_examples=40, deadline=None)
@given(degrees)
def test_binary_and_reduce_match_the_formulas(a: np.ndarray) -> None:
    for name, norm in {**TNORMS, **SNORMS}.items():
        f = FORMULAS[name]
        np.testing.assert_allclose(
            norm(a[:, 0], a[:, 1]), [f(x, y) for x, y in zip(a[:, 0], a[:, 1], strict=True)]
        )
        folded = []
        for row in a:
            acc = row[0]
            for v in row[1:]:
                acc = f(acc, v)
            folded.append(acc)
        np.testing.assert_allclose(norm.reduce(a, axis=1), folded, rtol=1e-12, atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(degrees)
def test_identities_and_bounds(a: np.ndarray) -> None:
    """T-norms have identity 1, S-norms identity 0; min/prod/max/probor stay in [0, 1]."""
    x = a[:, 0]
    for norm in TNORMS.values():
        np.testing.assert_allclose(norm(x, np.ones_like(x)), x)
        assert np.all(norm(x, a[:, 1]) <= np.minimum(x, a[:, 1]) + 1e-15)
    for name, norm in SNORMS.items():
        np.testing.assert_allclose(norm(x, np.zeros_like(x)), x)
        assert np.all(norm(x, a[:, 1]) >= np.maximum(x, a[:, 1]) - 1e-15)
        if name != "sum":
            assert np.all(norm(x, a[:, 1]) <= 1.0 + 1e-15)


def test_sum_is_unbounded_as_matlab() -> None:
    assert SNORMS["sum"](np.array([0.75]), np.array([0.5]))[0] == 1.25


def test_lookup_rejects_unknown_or_misplaced() -> None:
    assert lookup(TNORMS, AND_METHODS, "prod", "AndMethod").name == "prod"
    with pytest.raises(
        FisError, match=r"AndMethod 'max' is not supported \(choose one of min, prod\)"
    ):
        lookup(TNORMS, AND_METHODS, "max", "AndMethod")
    with pytest.raises(FisError, match="OrMethod 'sum' is not supported"):
        lookup(SNORMS, OR_METHODS, "sum", "OrMethod")
