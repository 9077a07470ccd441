"""Tests of the engine's planned exact path (the fast one :meth:`Mamdani.evaluate` uses).

The planned path (:func:`fuzzytrack.controller.engine._planned_segments`) must give the
aggregate of the generic reference path (:func:`engine_reference.generic_segments`, which
evaluates every unit at every candidate knot), keep the paper controller
exactly antisymmetric, and not depend on how the rows are split into blocks.
"""

from __future__ import annotations

import numpy as np
import pytest
from engine_reference import generic_segments
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.defuzz import DEFUZZIFIERS
from fuzzytrack.controller.engine import _EXACT_BLOCK, Mamdani
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term, Variable


def reference(fis: Mamdani, x: np.ndarray, method: str) -> tuple[np.ndarray, np.ndarray]:
    """(value, area) of output 0 by the generic path."""
    firing = fis.firing(fis._prepare(x, "clip"))
    units, alpha = fis._units(0, firing)
    return DEFUZZIFIERS[method].exact(generic_segments(fis, 0, units, alpha))


def random_system(rng: np.random.Generator, imp: str, agg: str) -> Mamdani:
    """Random trimf/trapmf outputs: shoulders, spikes, shared knots, terms past the range."""
    lo = float(rng.uniform(-10, 10))
    hi = lo + float(rng.uniform(0.5, 10))
    terms = []
    for k in range(int(rng.integers(1, 6))):
        shape = "trimf" if rng.random() < 0.5 else "trapmf"
        p = np.sort(rng.uniform(lo - 2, hi + 2, 3 if shape == "trimf" else 4))
        if rng.random() < 0.2:
            p[1] = p[0]
        if rng.random() < 0.2:
            p[-1] = p[-2]
        if rng.random() < 0.3:
            p = np.round(p)
        terms.append(Term(f"t{k}", shape, tuple(p)))
    out = Variable("y", lo, hi, tuple(terms))
    x = Variable(
        "x",
        0,
        1,
        tuple(Term(f"i{k}", "trimf", tuple(np.sort(rng.uniform(-0.5, 1.5, 3)))) for k in range(4)),
    )
    rules = []
    for _ in range(int(rng.integers(1, 7))):
        a = int(rng.integers(1, 5)) * (1 if rng.random() < 0.8 else -1)
        c = int(rng.integers(1, len(terms) + 1)) * (1 if rng.random() < 0.85 else -1)
        weight = 1.0 if rng.random() < 0.5 else float(rng.random())
        rules.append(Rule((a,), (c,), weight=weight))
    try:
        return Mamdani((x,), (out,), tuple(rules), imp_method=imp, agg_method=agg)
    except FisError:  # a consequent with no area in the range: refused, draw another
        return random_system(rng, imp, agg)


@pytest.mark.parametrize("agg", ["max", "sum"])
@pytest.mark.parametrize("imp", ["min", "prod"])
@pytest.mark.parametrize("method", ["centroid", "bisector"])
def test_planned_path_equals_the_generic_path(imp, agg, method):
    rng = np.random.default_rng(2024)
    compared = 0
    for _ in range(60):
        base = random_system(rng, imp, agg)
        fis = Mamdani(base.inputs, base.outputs, base.rules, imp_method=imp, agg_method=agg,
                      defuzz_method=method)  # fmt: skip
        x = rng.uniform(0, 1, (200, 1))
        value, area = reference(fis, x, method)
        inference = fis.infer(x)
        span = fis.outputs[0].hi - fis.outputs[0].lo
        np.testing.assert_allclose(inference.area[:, 0], area, rtol=1e-12, atol=1e-13 * span)
        fired = area > 1e-9 * span
        got = inference.output[fired, 0]
        assert np.max(np.abs(got - value[fired]), initial=0.0) <= 1e-12 * span
        compared += int(fired.sum())
    assert compared > 3000


def test_paper_controller_unchanged_against_the_generic_path():
    fis = default_config().fis
    rng = np.random.default_rng(5)
    x = np.column_stack([rng.uniform(0, 20, 20000), rng.uniform(-180, 180, 20000)])
    value, _ = reference(fis, x, "centroid")
    assert np.max(np.abs(fis.evaluate(x)[:, 0] - value)) <= 1e-12 * 90


def test_paper_controller_is_bitwise_antisymmetric_over_1e5_points():
    fis = default_config().fis
    rng = np.random.default_rng(7)
    n = 100_000
    x = np.column_stack([rng.uniform(0, 20, n), rng.uniform(-180, 180, n)])
    x[:2000, 1] = rng.integers(-36, 37, 2000) * 5.0  # on the term knots
    x[2000:4000, 0] = rng.choice([0.0, 0.5, 2.0, 3.5, 20.0], 2000)
    y = fis.evaluate(x)[:, 0]
    mirrored = fis.evaluate(x * [1.0, -1.0])[:, 0]
    assert np.isfinite(y).all()
    np.testing.assert_array_equal(mirrored, -y)
    assert np.abs(y).max() > 20  # not vacuous: the surface reaches well into vr/vl


def test_blocks_do_not_change_the_results():
    fis = default_config().fis
    rng = np.random.default_rng(11)
    n = 3 * _EXACT_BLOCK + 17
    x = np.column_stack([rng.uniform(0, 20, n), rng.uniform(-180, 180, n)])
    batch = fis.evaluate(x)
    one_by_one = np.concatenate([fis.evaluate(x[i : i + 1]) for i in range(0, n, 37)])
    np.testing.assert_array_equal(batch[::37], one_by_one)


def test_output_without_rules_has_no_area():
    x = Variable("x", 0, 1, (Term("a", "trimf", (0, 0, 1)),))
    y = Variable("y", 0, 1, (Term("b", "trimf", (0, 1, 1)),))
    z = Variable("z", 0, 1, (Term("c", "trimf", (0, 0.5, 1)),))
    fis = Mamdani((x,), (y, z), (Rule((1,), (1, 0)),))
    out = fis.infer(np.array([[0.2], [0.7]]))
    assert np.isfinite(out.output[:, 0]).all()
    assert np.isnan(out.output[:, 1]).all() and (out.area[:, 1] == 0).all()
