"""Tests of fuzzytrack.controller.engine: Mamdani inference, exact and sampled defuzzification.

Expected values come from three independent places:

* hand computations (a clipped triangle, two equal peaks, a shoulder, a negated set);
* the brute-force reference of :mod:`fuzzy_reference` (MATLAB's formulas, rule by
  rule, the output universe sampled at ``DENSE`` midpoints);
* the same reference sampled at the engine's own sampling points, where the two
  must agree to rounding.

Tolerance against the dense reference (stated once, used everywhere): with
``h = span / DENSE`` the midpoint rule is exact on cells where the aggregate is
linear and errs by at most ``|slope change| h^2 / 8`` on a cell holding a kink,
so the centroid error is bounded by :func:`fuzzy_reference.centroid_error_bound`
(about ``1e-9 span`` here), computed per row from the reference samples.  For
bisector, maxima and quadrature the bounds are derived beside each check.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import warnings

import numpy as np
import pytest
from fuzzy_reference import (
    area_error_bound,
    centroid_error_bound,
    clip_inputs,
    midpoints,
    read_fld,
    ref_aggregate,
    ref_defuzz,
    ref_firing,
    shared_dir,
    slope_variation,
    systems,
)
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import DEFAULT_QUADRATURE_POINTS, FUZZYLITE_EPSILON, Mamdani
from fuzzytrack.controller.errors import FisError, InputError
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term, Variable
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

#: Midpoints of the dense reference.
DENSE = 200_000

# --- a small system with every feature ---------------------------------------------------

X1 = Variable(
    "x1",
    0.0,
    10.0,
    (
        Term("A1", "gaussmf", (2.0, 0.0)),
        Term("A2", "trimf", (2.0, 5.0, 8.0)),
        Term("A3", "trapmf", (6.0, 9.0, 10.0, 12.0)),
    ),
)
X2 = Variable(
    "x2",
    -1.0,
    1.0,
    (Term("B1", "trapmf", (-2.0, -1.0, -0.5, 0.2)), Term("B2", "gbellmf", (0.4, 2.0, 0.3))),
)
Y1 = Variable(
    "y1",
    0.0,
    1.0,
    (
        Term("C1", "trimf", (-0.2, 0.1, 0.45)),
        Term("C2", "trapmf", (0.2, 0.4, 0.6, 0.85)),
        Term("C3", "trimf", (0.55, 0.9, 1.3)),
    ),
)
Y2 = Variable(
    "y2",
    -5.0,
    5.0,
    (
        Term("D1", "trapmf", (-7.0, -6.0, -3.0, 0.0)),
        Term("D2", "trimf", (-2.0, 0.5, 3.0)),
        Term("D3", "trimf", (1.0, 4.0, 6.0)),
    ),
)
RULES = (
    Rule((1, 1), (1, 3)),  # x1 A1 and x2 B1 -> C1, D3
    Rule((2, 2), (2, 0), 0.7, "or"),  # OR, weight, says nothing about y2
    Rule((-3, 0), (0, 2)),  # NOT A3, don't care under AND
    Rule((3, 0), (3, -1), 0.9, "or"),  # don't care under OR, negated consequent
    Rule((0, -2), (-2, 1), 0.5),  # NOT B2, negated consequent
    Rule((2, 2), (2, 2)),  # same consequent as rule 2 on y1 (merged under max)
)


def system(**methods: str) -> Mamdani:
    return Mamdani((X1, X2), (Y1, Y2), RULES, **methods)


def sample_inputs(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = np.stack([rng.uniform(-1, 11, n), rng.uniform(-1.2, 1.2, n)], axis=1)
    corners = np.array([[0.0, -1.0], [10.0, 1.0], [5.0, 0.3], [9.0, -0.5], [7.0, 0.2]])
    return np.concatenate([corners, x])


def one_term_system(
    out_range: tuple[float, float], term: Term, imp: str, defuzz: str, agg: str = "max"
) -> Mamdani:
    """x in [0, 2] with trimf(0, 1, 2): at x the rule fires with strength x (x <= 1)."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable("y", *out_range, (term,))
    return Mamdani(
        (x,), (y,), (Rule((1,), (1,)),), imp_method=imp, agg_method=agg, defuzz_method=defuzz
    )


# --- firing: AND / OR / weights / NOT / don't care ---------------------------------------


@pytest.mark.parametrize(
    ("and_method", "or_method"), list(itertools.product(("min", "prod"), ("max", "probor")))
)
def test_firing_matches_reference(and_method: str, or_method: str) -> None:
    fis = system(and_method=and_method, or_method=or_method)
    x = sample_inputs(200, seed=1)
    got = fis.infer(x).firing
    np.testing.assert_allclose(got, ref_firing(fis, clip_inputs(fis, x)), rtol=0, atol=1e-14)


def test_firing_by_hand() -> None:
    """x1 = 5 (A2 = 1, A1 = e^-25/8, A3 = 0), x2 = 0.3 (B2 = 1, B1 = (0.2-0.3)... = 0)."""
    fis = system(and_method="prod", or_method="probor")
    a1 = math.exp(-25 / 8)
    firing = fis.infer([[5.0, 0.3]]).firing[0]
    b1 = 0.0  # trapmf(-2, -1, -0.5, 0.2) at 0.3
    expected = [a1 * b1, 0.7 * (1 + 1 - 1), 1.0 - 0.0, 0.9 * (0.0 + 0.0), 0.5 * (1 - 1.0), 1.0]
    np.testing.assert_allclose(firing, expected, atol=1e-15)


# --- defuzzification against the dense reference ----------------------------------------

COMBOS = list(itertools.product(("min", "prod"), ("max", "sum", "probor")))


@pytest.mark.parametrize(("imp", "agg"), COMBOS)
def test_outputs_match_dense_reference(imp: str, agg: str) -> None:
    """Every defuzzifier, both outputs, against the dense reference (tolerances: module doc)."""
    and_method, or_method = {
        "max": ("min", "max"),
        "sum": ("prod", "probor"),
        "probor": ("min", "probor"),
    }[agg]
    base = system(imp_method=imp, agg_method=agg, and_method=and_method, or_method=or_method)
    x = sample_inputs(5, seed=COMBOS.index((imp, agg)))
    firing = ref_firing(base, clip_inputs(base, x))
    for o, var in enumerate(base.outputs):
        span = var.hi - var.lo
        h = span / DENSE
        grid = midpoints(var.lo, var.hi, DENSE)
        y = ref_aggregate(base, o, firing, grid)
        fired = y.sum(axis=1) > 0
        assert fired.sum() >= 8
        tv = slope_variation(y[fired], h)
        exact = base.is_exact(o)
        assert exact == (agg != "probor")
        quad = midpoints(var.lo, var.hi, DEFAULT_QUADRATURE_POINTS)
        yq = ref_aggregate(base, o, firing, quad)
        out = {}
        for method in ("centroid", "bisector", "mom", "som", "lom"):
            fis = Mamdani(
                base.inputs, base.outputs, base.rules, and_method, or_method, imp, agg, method
            )
            out[method] = got = fis.evaluate(x)[:, o]
            np.testing.assert_array_equal(np.isnan(got), ~fired)
            g, yy = got[fired], y[fired]
            if not exact:
                # Quadrature is the documented midpoint rule: equal to the reference on its grid.
                np.testing.assert_allclose(
                    g, ref_defuzz(method, quad, yq)[fired], atol=1e-12 * span
                )
            if method == "centroid":
                tol = centroid_error_bound(yy, h, span, tv)
                if not exact:
                    hq = span / quad.size
                    tol = tol + centroid_error_bound(
                        yq[fired], hq, span, slope_variation(yq[fired], hq)
                    )
                assert np.all(np.abs(g - ref_defuzz(method, grid, yy)) <= tol)
                assert tol.max() < (1e-8 if exact else 1e-3) * span
            elif method == "bisector" and exact:
                # The area left of the bisector is half the total, up to the reference's
                # error: 2 E_A for the two integrals plus h * max(f) for the partial cell.
                left = np.where(grid[None, :] < g[:, None], yy, 0.0).sum(axis=1) * h
                half = yy.sum(axis=1) * h / 2
                tol = 2 * area_error_bound(tv, h) + h * yy.max(axis=1) + 1e-12 * span
                assert np.all(np.abs(left - half) <= tol)
            elif method in ("som", "lom") and exact:
                _check_extreme_maximiser(base, o, firing[fired], grid, yy, g, method, h)
        # FuzzyLite's mean of maximum: the midpoint of the smallest and largest maximisers.
        np.testing.assert_allclose(out["mom"], (out["som"] + out["lom"]) / 2, atol=1e-12 * span)


def _check_extreme_maximiser(fis, o, firing, grid, y, got, method, h) -> None:
    """``got`` is a maximiser, and no sample beyond it (past one cell) reaches the maximum.

    "Reaches" is the engine's documented tolerance, ``1e-12 max(f*, 1)``.
    (1) the aggregate at ``got`` is at least every dense sample, as the true maximum is;
    (2) every sample more than ``h`` to the left (som) / right (lom) of ``got`` lies
    below ``f(got)`` by more than that tolerance.  A maximiser hidden between two
    samples would show in (1); a smaller/larger maximiser than ``got`` in (2).
    """
    at = np.array(
        [
            ref_aggregate(fis, o, firing[i : i + 1], np.array([got[i]]))[0, 0]
            for i in range(len(got))
        ]
    )
    tol = 1e-12 * np.maximum(at, 1.0)
    assert np.all(at >= y.max(axis=1) - tol)
    if method == "som":
        beyond = grid[None, :] < (got - h)[:, None]
    else:
        beyond = grid[None, :] > (got + h)[:, None]
    assert not np.any(beyond & (y >= (at - tol)[:, None]))


@pytest.mark.parametrize(("imp", "agg"), COMBOS)
@pytest.mark.parametrize("method", ["centroid", "bisector", "mom", "som", "lom"])
def test_resolution_mode_is_fuzzylites_midpoint_rule(imp: str, agg: str, method: str) -> None:
    """resolution=R: R midpoints, and strengths below FuzzyLite's epsilon do not activate."""
    fis = Mamdani((X1, X2), (Y1, Y2), RULES, imp_method=imp, agg_method=agg, defuzz_method=method)
    x = np.concatenate([sample_inputs(20, seed=7), [[0.0, 0.21], [6.0 + 1e-7, 1.0]]])
    firing = ref_firing(fis, clip_inputs(fis, x))
    firing = np.where(firing < FUZZYLITE_EPSILON, 0.0, firing)
    got = fis.evaluate(x, resolution=200)
    for o, var in enumerate(fis.outputs):
        grid = midpoints(var.lo, var.hi, 200)
        y = ref_aggregate(fis, o, firing, grid)
        expected = np.where(
            y.sum(axis=1) > 0,
            [fuzzylite_scan(method, grid, row, var.lo, var.hi) for row in y],
            np.nan,
        )
        np.testing.assert_allclose(got[:, o], expected, atol=1e-12 * (var.hi - var.lo))


def fuzzylite_scan(method: str, x: np.ndarray, y: np.ndarray, lo: float, hi: float) -> float:
    """FuzzyLite 6's defuzzifiers as it runs them: one loop over the samples ``y`` at the
    midpoints ``x``, comparing with its tolerance (``Op::isEq``: closer than 1e-6)."""

    def eq(a: float, b: float) -> bool:
        return a == b or abs(a - b) < 1e-6

    if method == "centroid":
        return float(sum(v * p for v, p in zip(y, x, strict=True)) / sum(y))
    if method == "bisector":  # area grown from both ends, the smaller side first
        left = right = 0
        area_l = area_r = 0.0
        x_l, x_r = lo, hi
        for _ in range(len(y)):
            if eq(area_l, area_r) or area_l < area_r:
                x_l, area_l, left = x[left], area_l + y[left], left + 1
            else:
                x_r, area_r, right = x[-1 - right], area_r + y[-1 - right], right + 1
        return (area_l * x_r + area_r * x_l) / (area_l + area_r)
    ymax, best, first, last, plateau = -1.0, lo, lo, hi, False
    for p, v in zip(x, y, strict=True):
        greater = not eq(v, ymax) and v > ymax
        if method == "lom":
            if eq(v, ymax) or v > ymax:
                ymax, best = v, p
        elif greater:
            ymax, best, first, last, plateau = v, p, p, p, True
        elif plateau and eq(v, ymax):
            last = p
        elif v < ymax:  # not equal within the tolerance either
            plateau = False
    return {"som": best, "lom": best, "mom": 0.5 * (last + first)}[method]


# --- exact means exact: analytic values, no dependence on any sampling parameter -----------


@pytest.mark.parametrize(
    ("imp", "expected"),
    [
        # trimf(0, 1, 3) cut at 1/2: see tests/test_defuzz.py for the hand computation.
        ("min", {"centroid": 25 / 18, "bisector": 11 / 8, "som": 0.5, "lom": 2.0, "mom": 1.25}),
        # scaled by 1/2: centroid (0 + 1 + 3) / 3, bisector where (3 - x)^2 / 8 = 3 / 8.
        (
            "prod",
            {"centroid": 4 / 3, "bisector": 3 - math.sqrt(3), "som": 1.0, "lom": 1.0, "mom": 1.0},
        ),
    ],
)
def test_single_triangle_is_exact(imp: str, expected: dict[str, float]) -> None:
    for method, value in expected.items():
        fis = one_term_system((-1.0, 4.0), Term("T", "trimf", (0.0, 1.0, 3.0)), imp, method)
        outs = [fis.evaluate([[0.5]], quadrature_points=q)[0, 0] for q in (1, 7, 4096, 10**6)]
        # Rounding only (a few ulps); sampling would err by ~1e-7 even at 4096 points.
        assert outs[0] == pytest.approx(value, abs=2e-15), (method, outs[0], value)
        assert len(set(outs)) == 1, "exact results must not depend on quadrature_points"
        sampled = fis.evaluate([[0.5]], resolution=200)[0, 0]
        assert abs(sampled - value) < 0.05  # the sampled mode is close, but it samples
    assert fis.is_exact()


def test_two_equal_peaks_by_hand() -> None:
    """Two rules fire equally (0.8) on separated triangles: ties resolved by definition."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable(
        "y", 0.0, 6.0, (Term("P", "trimf", (0.0, 1.0, 2.0)), Term("Q", "trimf", (4.0, 5.0, 6.0)))
    )
    rules = (Rule((1,), (1,)), Rule((1,), (2,)))
    expected = {
        "prod": {"som": 1.0, "lom": 5.0, "mom": 3.0, "centroid": 3.0, "bisector": 2.0},
        "min": {"som": 0.8, "lom": 5.2, "mom": 3.0, "centroid": 3.0, "bisector": 2.0},
    }
    for imp, values in expected.items():
        for method, value in values.items():
            fis = Mamdani((x,), (y,), rules, imp_method=imp, defuzz_method=method)
            got = fis.evaluate([[0.8]])[0, 0]
            if method == "bisector":
                # Every point of the empty gap [2, 4] halves the area; which one comes out
                # is decided by rounding of the two equal halves, and a rounding error dA
                # of the half-area moves the root of the quadratic by sqrt(2 dA / slope).
                assert 2.0 - 1e-7 <= got <= 4.0 + 1e-7, imp
            else:
                assert got == pytest.approx(value, abs=1e-14), (imp, method)


def test_vertical_flank_inside_the_range() -> None:
    """trapmf(1, 1, 3, 4) on [0, 5] cut at 1/2: rectangle [1, 3.5] + triangle [3.5, 4]."""
    term = Term("S", "trapmf", (1.0, 1.0, 3.0, 4.0))
    centroid = (1.25 * 2.25 + 0.125 * (3.5 + 0.5 / 3)) / 1.375
    for method, value in {
        "centroid": centroid,
        "som": 1.0,
        "lom": 3.5,
        "bisector": 1 + 0.6875 / 0.5,
    }.items():
        fis = one_term_system((0.0, 5.0), term, "min", method)
        assert fis.evaluate([[0.5]])[0, 0] == pytest.approx(value, abs=1e-14), method


def test_subnormal_ramp_is_a_vertical_flank() -> None:
    """A ramp 1e-313 wide has no float slope; it must act as a flank, not give NaN."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    outs = []
    for c in (2.2250738585e-313, 0.0):
        y = Variable("y", -1.0, 1.0, (Term("T", "trimf", (-1.25, 0.0, c)),))
        for imp in ("min", "prod"):
            fis = Mamdani((x,), (y,), (Rule((1,), (1,)), Rule((1,), (-1,), 0.2)), imp_method=imp)
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                outs.append(fis.evaluate([[0.7]])[0, 0])
    assert np.all(np.isfinite(outs))
    np.testing.assert_allclose(outs[:2], outs[2:], atol=1e-15)


def test_negated_consequent_by_hand() -> None:
    """NOT trimf(1, 2, 3) on [0, 4] at full strength: area 3, symmetric about 2."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable("y", 0.0, 4.0, (Term("T", "trimf", (1.0, 2.0, 3.0)),))
    for method, value in {
        "centroid": 2.0,
        "bisector": 2.0,
        "som": 0.0,
        "lom": 4.0,
        "mom": 2.0,
    }.items():
        fis = Mamdani((x,), (y,), (Rule((1,), (-1,)),), imp_method="prod", defuzz_method=method)
        inf = fis.infer([[1.0]])
        assert inf.output[0, 0] == pytest.approx(value, abs=1e-14), method
        assert inf.area[0, 0] == pytest.approx(3.0, abs=1e-14)


def test_aggregation_areas_by_hand() -> None:
    """trimf(0,1,2) and trimf(1,2,3), both scaled by 0.8: the three aggregations differ."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable(
        "y", 0.0, 3.0, (Term("P", "trimf", (0.0, 1.0, 2.0)), Term("Q", "trimf", (1.0, 2.0, 3.0)))
    )
    rules = (Rule((1,), (1,)), Rule((1,), (2,)))
    # sum: 0.8 (x on [0,1], 1 on [1,2], 3-x on [2,3]) -> area 1.6
    # max: on [1,2] max(2-x, x-1) has area 3/4 -> 0.8 (1/2 + 3/4 + 1/2) = 1.4
    # probor on [1,2]: a + b - ab, a = 0.8(2-x), b = 0.8(x-1): 0.8 - 0.64/6 -> 1.6 - 0.64/6
    areas = {"sum": 1.6, "max": 1.4, "probor": 1.6 - 0.64 / 6}
    for agg, area in areas.items():
        fis = Mamdani((x,), (y,), rules, imp_method="prod", agg_method=agg)
        inf = fis.infer([[0.8]])
        # probor is integrated by quadrature (4096 midpoints): error <= span h^2 max|f''| / 24.
        tol = 1e-14 if agg != "probor" else 3.0 * (3.0 / 4096) ** 2 * 2 * 0.64 / 24
        assert inf.area[0, 0] == pytest.approx(area, abs=tol), agg
        assert inf.output[0, 0] == pytest.approx(1.5, abs=1e-12), agg  # symmetric about 1.5


# --- nothing fired -----------------------------------------------------------------------


def test_no_rule_fired_gives_nan_and_the_mask() -> None:
    x = Variable(
        "x", 0.0, 10.0, (Term("A", "trimf", (0.0, 1.0, 2.0)), Term("B", "trimf", (6.0, 7.0, 8.0)))
    )
    y = Variable("y", 0.0, 1.0, (Term("P", "trimf", (0.0, 0.5, 1.0)),))
    for method in ("centroid", "bisector", "mom", "som", "lom"):
        for kwargs in ({}, {"resolution": 100}):
            fis = Mamdani((x,), (y,), (Rule((1,), (1,)), Rule((2,), (1,))), defuzz_method=method)
            with warnings.catch_warnings(), np.errstate(all="raise"):
                warnings.simplefilter("error")
                inf = fis.infer([[0.5], [4.0], [7.5], [10.0]], **kwargs)
            assert np.isnan(inf.output[[1, 3], 0]).all()
            assert np.isfinite(inf.output[[0, 2], 0]).all()
            assert inf.fired[:, 0].tolist() == [True, False, True, False]
            assert inf.area[[1, 3], 0].tolist() == [0.0, 0.0]


def test_configured_default_when_nothing_fires() -> None:
    x = Variable("x", 0.0, 10.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable("y", 0.0, 1.0, (Term("P", "trimf", (0.0, 0.5, 1.0)),))
    fis = Mamdani((x,), (y,), (Rule((1,), (1,)),), defaults=(0.25,))
    out = fis.evaluate([[1.0], [5.0]])
    assert out[:, 0].tolist() == [pytest.approx(0.5, abs=1e-15), 0.25]
    with pytest.raises(FisError, match="2 default values given for 1 outputs"):
        Mamdani((x,), (y,), (Rule((1,), (1,)),), defaults=(0.0, 1.0))


@pytest.mark.parametrize("agg", ["max", "sum", "probor"])
def test_output_no_rule_speaks_about(agg: str) -> None:
    """A second output that no rule mentions: NaN and not fired, not a numpy error."""
    fis = Mamdani((X1, X2), (Y1, Y2), (Rule((2, 0), (1, 0)),), agg_method=agg)
    inf = fis.infer([[5.0, 0.0], [0.0, 0.0]])
    assert np.isnan(inf.output[:, 1]).all()
    assert not inf.fired[:, 1].any()
    assert inf.fired[:, 0].tolist() == [True, False]


def test_fired_mask_matches_reference() -> None:
    fis = system()
    x = sample_inputs(100, seed=5)
    firing = ref_firing(fis, clip_inputs(fis, x))
    inf = fis.infer(x)
    for o in range(2):
        speaks = np.array([r.consequent[o] != 0 for r in fis.rules])
        np.testing.assert_array_equal(inf.fired[:, o], (firing[:, speaks] > 0).any(axis=1))
        np.testing.assert_array_equal(np.isnan(inf.output[:, o]), ~inf.fired[:, o])


# --- inputs: range policy, bad values, shapes ---------------------------------------------

WIDE = Variable(
    "w", 0.0, 10.0, (Term("W", "trimf", (5.0, 12.0, 20.0)), Term("L", "trimf", (-5.0, 0.0, 5.0)))
)
OUT = Variable(
    "y", 0.0, 1.0, (Term("lo", "trimf", (0.0, 0.25, 0.5)), Term("hi", "trimf", (0.5, 0.75, 1.0)))
)
WIDE_FIS = Mamdani((WIDE,), (OUT,), (Rule((1,), (2,)), Rule((2,), (1,))))


def test_clip_is_the_default_policy() -> None:
    x = np.array([[-3.0], [12.0], [25.0]])
    np.testing.assert_array_equal(WIDE_FIS.evaluate(x), WIDE_FIS.evaluate(np.clip(x, 0, 10)))
    np.testing.assert_array_equal(WIDE_FIS.evaluate(x), WIDE_FIS.evaluate(x, out_of_range="clip"))
    firing = WIDE_FIS.infer(x).firing
    np.testing.assert_allclose(firing[1], [5 / 7, 0.0])  # trimf(5, 12, 20) at 10


def test_extrapolate_evaluates_the_raw_value() -> None:
    x = np.array([[-3.0], [12.0], [16.0]])
    inf = WIDE_FIS.infer(x, out_of_range="extrapolate")
    np.testing.assert_allclose(inf.firing, [[0.0, 0.4], [1.0, 0.0], [0.5, 0.0]], atol=1e-15)
    # Each row fires one symmetric triangle: its centre.
    np.testing.assert_allclose(inf.output, [[0.25], [0.75], [0.75]], atol=1e-12)
    clipped = WIDE_FIS.infer(x)
    np.testing.assert_allclose(
        clipped.firing, [[0.0, 1.0], [5 / 7, 0.0], [5 / 7, 0.0]], atol=1e-15
    )


def test_error_policy_names_the_input_the_row_and_the_range() -> None:
    WIDE_FIS.evaluate([[0.0], [10.0]], out_of_range="error")  # the range is closed
    with pytest.raises(
        InputError, match=r"input 'w' = 10.5 at row 1 is outside its range \[0.0, 10.0\]"
    ):
        WIDE_FIS.evaluate([[1.0], [10.5]], out_of_range="error")
    with pytest.raises(InputError, match="out_of_range must be one of"):
        WIDE_FIS.evaluate([[1.0]], out_of_range="wrap")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_inputs_name_input_and_row(bad: float) -> None:
    x = sample_inputs(4, seed=0)
    x[3, 1] = bad
    with pytest.raises(InputError, match=rf"input 'x2' is {bad} at row 3: inputs must be finite"):
        system().evaluate(x)


@pytest.mark.parametrize("shape", [(3, 1), (3, 3), (2, 2, 2)])  # (3,): one row, tested below
def test_wrong_shapes(shape: tuple[int, ...]) -> None:
    with pytest.raises(
        InputError, match=rf"shape \(N, 2\) for inputs \['x1', 'x2'\], got shape \({shape[0]}"
    ):
        system().evaluate(np.zeros(shape))


def test_non_numeric_and_empty_inputs() -> None:
    with pytest.raises(InputError, match="inputs must be numeric"):
        system().evaluate([["a", "b"]])
    out = system().infer(np.zeros((0, 2)))
    assert out.output.shape == (0, 2) and out.fired.shape == (0, 2)
    out = system().evaluate([[1, 0]])  # integers and lists are fine
    assert out.shape == (1, 2)


@pytest.mark.parametrize(
    "kwargs", [{"resolution": 0}, {"resolution": 2.5}, {"quadrature_points": -1}]
)
def test_bad_sampling_parameters(kwargs: dict) -> None:
    with pytest.raises(InputError, match="must be a positive integer"):
        system().evaluate([[1.0, 0.0]], **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "reason"),
    [
        ({"and_method": "max"}, "AndMethod 'max'"),
        ({"or_method": "min"}, "OrMethod 'min'"),
        ({"imp_method": "sum"}, "ImpMethod 'sum'"),
        ({"agg_method": "min"}, "AggMethod 'min'"),
        ({"defuzz_method": "wtaver"}, "DefuzzMethod 'wtaver'"),
        ({"rules": ()}, "no rules"),
        ({"rules": (Rule((4, 1), (1, 1)),)}, "names term 4"),
    ],
)
def test_invalid_systems(kwargs: dict, reason: str) -> None:
    args = {"inputs": (X1, X2), "outputs": (Y1, Y2), "rules": RULES, **kwargs}
    with pytest.raises(FisError, match=reason):
        Mamdani(**args)


# --- property: outputs stay inside the output range -----------------------------------


def _steep_flank_inside(var: Variable, h: float) -> bool:
    """True if a trimf/trapmf ramp of ``var`` is narrower than ``2 h`` and reaches into the
    range: the aggregate then (nearly) jumps, outside the premise of the error bound."""
    for term in var.terms:
        p = term.params
        pairs = [(0, 1), (1, 2)] if term.shape == "trimf" else [(0, 1), (2, 3)]
        if any(p[j] - p[i] < 2 * h and p[i] < var.hi and p[j] > var.lo for i, j in pairs):
            return True
    return False


def _close_cut_kinks(fis: Mamdani, o: int, firing: np.ndarray, h: float) -> np.ndarray:
    """Rows where a min-implication cut lies within ``2 h`` of a knot of its flank.

    Cutting a flank of width ``w`` at level ``a`` puts a kink ``a w`` from its foot and
    ``(1 - a) w`` from its top: when that is below two sample cells, two kinks share
    a cell and the samples cannot see the aggregate's shape, outside the premise of
    the error bound (such rows are compared for NaN only, like unseen rows).
    """
    close = np.zeros(firing.shape[0], dtype=bool)
    if fis.imp_method != "min":
        return close
    var = fis.outputs[o]
    for r, rule in enumerate(fis.rules):
        code = rule.consequent[o]
        if code == 0:
            continue
        xs, _ = var.terms[abs(code) - 1].knots()
        widths = [b - a for a, b in itertools.pairwise(xs) if b > a]
        a = firing[:, r]
        for w in widths:
            close |= (a > 0) & (np.minimum(a, 1 - a) * w < 2 * h) & (a < 1)
    return close


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems(linear=True), st.sampled_from(["max", "sum"]), st.data())
def test_exact_centroid_of_random_systems_matches_dense_reference(fis, agg, data) -> None:
    """Random piecewise-linear outputs, max or sum aggregation: exact == dense to its bound."""
    fis = dataclasses.replace(fis, agg_method=agg, defuzz_method="centroid")
    points = 20_000
    assume(not any(_steep_flank_inside(v, (v.hi - v.lo) / points) for v in fis.outputs))
    x = np.array([[data.draw(st.floats(v.lo, v.hi)) for v in fis.inputs] for _ in range(4)])
    got = fis.evaluate(x)
    firing = ref_firing(fis, x)
    for o, var in enumerate(fis.outputs):
        assert fis.is_exact(o)
        span = var.hi - var.lo
        h = span / points
        grid = midpoints(var.lo, var.hi, points)
        y = ref_aggregate(fis, o, firing, grid)
        ref = ref_defuzz("centroid", grid, y)
        # Rows whose aggregate the samples barely see are compared for NaN only.
        visible = y.sum(axis=1) * h > 1e-6 * span
        np.testing.assert_array_equal(np.isnan(got[visible, o]), np.isnan(ref[visible]))
        seen = visible & ~_close_cut_kinks(fis, o, firing, h)
        tol = centroid_error_bound(y[seen], h, span, slope_variation(y[seen], h))
        assert np.all(np.abs(got[seen, o] - ref[seen]) <= tol), (got[seen, o], ref[seen], tol)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems(), st.data())
def test_outputs_inside_range_for_random_systems(fis: Mamdani, data) -> None:
    rows = data.draw(st.integers(1, 6))
    x = np.array(
        [
            [data.draw(st.floats(v.lo - (v.hi - v.lo), v.hi + (v.hi - v.lo))) for v in fis.inputs]
            for _ in range(rows)
        ]
    )
    for kwargs in ({}, {"resolution": 64}, {"out_of_range": "extrapolate"}):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                inf = fis.infer(x, **kwargs)
            except InputError as exc:  # a fired set narrower than the 64 samples' step
                assert "resolution 64" in str(exc) and "no area" in str(exc), exc
                continue
        for o, var in enumerate(fis.outputs):
            out = inf.output[:, o]
            ok = np.isnan(out) | ((out >= var.lo) & (out <= var.hi))
            assert ok.all(), (kwargs, out, var)
            # NaN exactly where the aggregate has no area, which is where nothing fired.
            np.testing.assert_array_equal(np.isnan(out), ~(inf.area[:, o] > 0))
            np.testing.assert_array_equal(np.isnan(out), ~inf.fired[:, o])
    # Firing follows MATLAB's formulas; the sampled centroid is their midpoint rule.
    firing = ref_firing(fis, clip_inputs(fis, x))
    np.testing.assert_allclose(fis.infer(x).firing, firing, atol=1e-12)
    if fis.defuzz_method == "centroid":
        firing = np.where(firing < FUZZYLITE_EPSILON, 0.0, firing)
        try:
            got = fis.evaluate(x, resolution=64)
        except InputError:  # checked above
            return
        for o, var in enumerate(fis.outputs):
            grid = midpoints(var.lo, var.hi, 64)
            expected = ref_defuzz("centroid", grid, ref_aggregate(fis, o, firing, grid))
            np.testing.assert_allclose(got[:, o], expected, atol=1e-9 * (var.hi - var.lo))


# --- numerics: no silent NaN where rules fire; bounded resources ------------------------


def _scaled_system(exponent: int, agg: str, defuzz: str) -> Mamdani:
    """Two overlapping output terms on [-1, 1] * 2**exponent (both ramps exact in binary)."""
    s = 2.0**exponent if abs(exponent) < 1000 else math.ldexp(1.0, exponent)
    x = Variable(
        "x",
        0.0,
        2.0,
        (Term("A", "trimf", (0.0, 1.0, 2.0)), Term("B", "trapmf", (0.5, 1.5, 2.0, 2.0))),
    )
    y = Variable(
        "y",
        -1.0 * s,
        1.0 * s,
        (
            Term("L", "trimf", (-1.0 * s, -0.5 * s, 0.75 * s)),
            Term("R", "trapmf", (-0.25 * s, 0.5 * s, 1.0 * s, 1.0 * s)),
        ),
    )
    rules = (Rule((1,), (1,)), Rule((2,), (2,)), Rule((1,), (2,), 0.5))
    return Mamdani((x,), (y,), rules, agg_method=agg, defuzz_method=defuzz)


HUGE = 1022  # ranges of +-2**1022 ~ +-4.5e307 (a finite width): products of abscissae overflow
TINY = -1070  # ranges of +-2**-1070 ~ +-1e-322: subnormal abscissae, slopes overflow


@pytest.mark.parametrize("exponent", [HUGE, 1000, -1000])
@pytest.mark.parametrize("agg", ["max", "sum", "probor"])
@pytest.mark.parametrize("defuzz", ["centroid", "bisector", "mom", "som", "lom"])
@pytest.mark.parametrize("resolution", [None, 200])
def test_output_scales_with_a_power_of_two_range(exponent, agg, defuzz, resolution) -> None:
    """Scaling the output universe by 2**k scales every defuzzified value by 2**k exactly,
    also where x * f(x) overflows (+-4.5e307): never NaN."""
    x = np.array([[0.3], [0.8], [1.0], [1.6], [2.0]])
    unit = _scaled_system(0, agg, defuzz).evaluate(x, resolution=resolution)[:, 0]
    big = _scaled_system(exponent, agg, defuzz).evaluate(x, resolution=resolution)[:, 0]
    assert np.all(np.isfinite(unit))
    np.testing.assert_array_equal(big, np.ldexp(unit, exponent))


def test_range_of_plus_minus_8e307_gives_the_centroid() -> None:
    """trimf(-8e307, 8e307, 8e307) on [-8e307, 8e307] (the widest a float holds, about),
    fully fired: (a + b + c) / 3, although the centroid's moments overflow."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable("y", -8e307, 8e307, (Term("T", "trimf", (-8e307, 8e307, 8e307)),))
    fis = Mamdani((x,), (y,), (Rule((1,), (1,)),))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        value = fis.evaluate([[1.0]])[0, 0]
        sampled = fis.evaluate([[1.0]], resolution=1000)[0, 0]
    assert value == pytest.approx(8e307 / 3, rel=1e-14)
    assert sampled == pytest.approx(8e307 / 3, rel=1e-5)


def test_output_term_too_narrow_to_integrate_is_refused_at_load_time() -> None:
    """gaussmf sigma = 1e-200 in an output is zero at every quadrature point: named error."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable("y", -1.0, 1.0, (Term("spike", "gaussmf", (1e-200, 0.0)),))
    with pytest.raises(FisError, match=r"output 'y'.*term 'spike'.*gaussmf"):
        Mamdani((x,), (y,), (Rule((1,), (1,)),))


@pytest.mark.parametrize("params", [(0.0, 0.0, 0.0), (2.0, 3.0, 4.0), (-5.0, -3.0, -1.0)])
def test_output_term_without_area_in_the_range_is_refused(params) -> None:
    """A zero-width triangle, or one outside the range, can never be defuzzified."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable("y", -1.0, 1.0, (Term("T", "trimf", params),))
    with pytest.raises(FisError, match=r"output 'y'.*term 'T'.*no area"):
        Mamdani((x,), (y,), (Rule((1,), (1,)),))


def test_fired_rule_whose_set_falls_between_the_samples_is_an_error() -> None:
    """A set narrower than the sampling step has no sample: an error, not NaN ('no rule fired')."""
    term = Term("narrow", "trimf", (0.5, 0.5 + 1e-9, 0.5 + 2e-9))
    fis = one_term_system((0.0, 1.0), term, "min", "centroid")
    assert fis.evaluate([[1.0]])[0, 0] == pytest.approx(0.5 + 1e-9, abs=1e-15)  # exact mode
    with pytest.raises(InputError, match=r"output 'y'.*row 1.*resolution 10"):
        fis.evaluate([[0.0], [1.0]], resolution=10)
    assert np.isnan(fis.evaluate([[0.0]], resolution=10)[0, 0])  # nothing fired: NaN


def test_resolution_above_the_limit_is_refused() -> None:
    from fuzzytrack.controller.engine import MAX_RESOLUTION

    assert MAX_RESOLUTION == 1_000_000
    with pytest.raises(InputError, match=r"resolution.*at most 1000000"):
        system().evaluate([[1.0, 0.0]], resolution=10**10)
    with pytest.raises(InputError, match=r"quadrature_points.*at most 1000000"):
        system().evaluate([[1.0, 0.0]], quadrature_points=MAX_RESOLUTION + 1)


def _peak_bytes(fn) -> int:
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_resolution_mode_memory_is_bounded() -> None:
    """25 rows at the largest resolution would need 200 MB per array: rows go in blocks."""
    from fuzzytrack.controller.engine import MAX_RESOLUTION

    fis = system()
    x = sample_inputs(20, 3)
    peak = _peak_bytes(lambda: fis.evaluate(x, resolution=MAX_RESOLUTION))
    assert peak < 120e6


def test_sum_of_ten_thousand_rules_memory_is_bounded() -> None:
    """10,000 rules onto 5 output terms with sum aggregation: one row in bounded memory."""
    n_in = 2000
    c = np.linspace(0.0, 1.0, n_in)
    h = c[1]
    x = Variable(
        "x",
        0.0,
        1.0,
        tuple(Term(f"a{i}", "trimf", (c[i] - h, c[i], c[i] + h)) for i in range(n_in)),
    )
    d = np.linspace(0.0, 1.0, 5)
    y = Variable(
        "y",
        0.0,
        1.0,
        tuple(Term(f"b{j}", "trimf", (d[j] - 0.25, d[j], d[j] + 0.25)) for j in range(5)),
    )
    rules = tuple(Rule((i + 1,), (j + 1,)) for i in range(n_in) for j in range(5))
    fis = Mamdani((x,), (y,), rules, agg_method="sum")
    out = []
    peak = _peak_bytes(lambda: out.append(fis.evaluate([[0.37]])[0, 0]))
    assert peak < 300e6
    # Only the terms of a0.37's two neighbours fire, each rule at its degree, onto all 5
    # output terms with the same two strengths: the sum is symmetric about 0.5.
    assert out[0] == pytest.approx(0.5, abs=1e-12)


# --- resolution mode: FuzzyLite 6's defuzzifiers -------------------------------------------


def _tipper() -> Mamdani:
    """FuzzyLite's tipper (as in its examples): Gaussian service, trapezoid food, 3 rules."""
    service = Variable("service", 0.0, 10.0, (
        Term("poor", "gaussmf", (1.5, 0.0)), Term("good", "gaussmf", (1.5, 5.0)),
        Term("excellent", "gaussmf", (1.5, 10.0)),
    ))  # fmt: skip
    food = Variable("food", 0.0, 10.0, (
        Term("rancid", "trapmf", (0.0, 0.0, 1.0, 3.0)),
        Term("delicious", "trapmf", (7.0, 9.0, 10.0, 10.0)),
    ))  # fmt: skip
    tip = Variable("tip", 0.0, 30.0, (
        Term("cheap", "trimf", (0.0, 5.0, 10.0)),
        Term("average", "trimf", (10.0, 15.0, 20.0)),
        Term("generous", "trimf", (20.0, 25.0, 30.0)),
    ))  # fmt: skip
    rules = (Rule((1, 1), (1,), 1.0, "or"), Rule((2, 0), (2,)), Rule((3, 2), (3,), 1.0, "or"))
    return Mamdani((service, food), (tip,), rules)


@pytest.mark.parametrize(
    ("method", "expected"),
    [("mom", 4.95), ("som", 4.95), ("lom", 25.05), ("bisector", 15.0)],
)
def test_tipper_resolution_mode_is_fuzzylites(method: str, expected: float) -> None:
    """service 0, food 9, R = 100: cheap and generous fire fully, average at 0.0039.

    Samples sit at 0.15 + 0.3 k: the peak near 5 is first reached at 4.95 (degree 0.99;
    5.25 has 0.95), the one near 25 last at 25.05.  FuzzyLite's mean of maximum is the
    middle of the *first* maximal plateau, 4.95 (not 15 between the two peaks).  Its
    bisector grows the area from both ends and averages the last two samples taken
    (14.85 and 15.15 here) weighted by the opposite areas: 15 by symmetry.
    """
    fis = dataclasses.replace(_tipper(), defuzz_method=method)
    assert fis.evaluate([[0.0, 9.0]], resolution=100)[0, 0] == pytest.approx(expected, abs=1e-12)


def _fuzzylite_cli_outputs(fis: Mamdani, x: np.ndarray, resolution: int, folder) -> np.ndarray:
    """Outputs of the C++ ``fuzzylite`` tool (skip if absent) for ``fis`` at ``resolution``."""
    import shutil
    import subprocess

    from fuzzytrack.controller.fll import format_fld, format_fll, parse_fld

    exe = shutil.which("fuzzylite")
    if exe is None:
        pytest.skip("the C++ FuzzyLite tool 'fuzzylite' is not on the PATH (Debian: fuzzylite)")
    (folder / "model.fll").write_text(format_fll(fis, resolution=resolution))
    (folder / "inputs.fld").write_text(format_fld(fis.input_names, x))
    command = ["-i", "model.fll", "-of", "fld", "-d", "inputs.fld", "-o", "out.fld"]
    subprocess.run([exe, *command, "-decimals", "17"], cwd=folder, check=True,
                   capture_output=True, timeout=300)  # fmt: skip
    names, values = parse_fld((folder / "out.fld").read_text())
    return values[:, [names.index(v.name) for v in fis.outputs]]


def _assert_same_as_fuzzylite(fis: Mamdani, x: np.ndarray, resolution: int, folder) -> None:
    ref = _fuzzylite_cli_outputs(fis, x, resolution, folder)
    got = fis.evaluate(x, resolution=resolution)  # inputs clipped, as the .fll says
    np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
    span = np.array([v.hi - v.lo for v in fis.outputs])
    err = np.where(np.isnan(ref), 0.0, np.abs(got - ref)) / span
    assert err.max() <= 1e-9, f"{fis.defuzz_method} R={resolution}: {err.max():.2e} of the range"


DEFUZZ_METHODS = ["centroid", "bisector", "mom", "som", "lom"]


@pytest.mark.parametrize("method", DEFUZZ_METHODS)
def test_resolution_mode_equals_the_fuzzylite_tool_on_the_conformance_files(method, tmp_path):
    root = shared_dir()
    if root is None:
        pytest.skip("no conformance data (set FUZZYTRACK_SHARED or place ../shared)")
    from fuzzytrack.controller.fis import read_fis

    files = sorted((root / "conformance").glob("*.fis"))
    assert files
    for path in files:
        fis = dataclasses.replace(read_fis(path), defuzz_method=method)
        names, values = read_fld(path.with_suffix(".fld"))
        x = values[::4][:, [names.index(n) for n in fis.input_names]]
        for resolution in (100, 1001):
            _assert_same_as_fuzzylite(fis, x, resolution, tmp_path)


@pytest.mark.parametrize("method", DEFUZZ_METHODS)
@pytest.mark.parametrize("agg", ["max", "sum", "probor"])
def test_resolution_mode_equals_the_fuzzylite_tool_on_smooth_outputs(method, agg, tmp_path):
    """Gaussian, bell and sigmoid outputs: at R = 20000 neighbouring samples near a peak
    differ by less than FuzzyLite's tolerance 1e-6, where its scans stop early."""
    y = Variable("y", -3.0, 7.0, (
        Term("a", "gaussmf", (1.2, -1.0)), Term("b", "gbellmf", (1.0, 1.5, 2.5)),
        Term("c", "sigmf", (3.0, 5.0)), Term("d", "trimf", (0.0, 3.0, 5.0)),
    ))  # fmt: skip
    rules = (Rule((1, 1), (1,)), Rule((2, 2), (2,), 0.7, "or"), Rule((3, 0), (3,)),
             Rule((0, 2), (4,), 0.5), Rule((2, 1), (1,), 0.9))  # fmt: skip
    x = sample_inputs(60, 11)
    for imp in ("min", "prod"):
        fis = Mamdani((X1, X2), (y,), rules, imp_method=imp, agg_method=agg, defuzz_method=method)
        for resolution in (37, 20000):
            _assert_same_as_fuzzylite(fis, x, resolution, tmp_path)


@pytest.mark.parametrize("hi", [5e-324, 1e-310])
@pytest.mark.parametrize("resolution", [None, 200])
def test_subnormal_output_range_with_ordinary_terms(hi, resolution) -> None:
    """Terms up to 30 on an output range [0, 5e-324]: rescaling the range must not
    overflow the far knots (it raised OverflowError); the output lies in the range."""
    x = Variable("x", 0.0, 2.0, (Term("A", "trimf", (0.0, 1.0, 2.0)),))
    y = Variable("y", 0.0, hi, (
        Term("ramp", "trimf", (0.0, 0.5, 1.0)), Term("top", "trapmf", (-30.0, -1.0, 10.0, 30.0)),
    ))  # fmt: skip
    fis = Mamdani((x,), (y,), (Rule((1,), (1,)), Rule((1,), (2,), 0.5)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = fis.evaluate([[1.0], [0.4]], resolution=resolution)[:, 0]
    assert np.all((out >= 0.0) & (out <= hi)), out
    # The flat top fills the range: its centroid is the middle of the range.
    assert out[0] == pytest.approx(hi / 2, abs=hi / 4 + 5e-324)


def test_one_input_row_gives_one_row_of_outputs() -> None:
    fis = default_config().fis
    batch = np.array([[3.0, 20.0], [1.0, -45.0]])
    rows = [fis.evaluate(row) for row in batch]
    assert [r.shape for r in rows] == [(1,), (1,)]
    np.testing.assert_array_equal(np.stack(rows), fis.evaluate(batch))
    assert fis.evaluate([3, 20]).shape == (1,)  # a list is a row too, as for evalfis


@pytest.mark.parametrize("row", [[3.0], [3.0, 20.0, 1.0]])
def test_one_input_row_of_the_wrong_length_is_refused(row: list[float]) -> None:
    fis = default_config().fis
    with pytest.raises(InputError, match=rf"one input row must hold 2 values.*got {len(row)}"):
        fis.evaluate(row)
