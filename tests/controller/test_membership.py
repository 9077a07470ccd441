"""Tests of fuzzytrack.controller.membership: the eleven MATLAB membership functions.

Each function is compared with MATLAB's documented formula written out here,
point by point with :mod:`math` (independent of the vectorised code), and,
where scikit-fuzzy is installed, with scikit-fuzzy's implementation.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from fuzzytrack.controller import membership as mf
from fuzzytrack.controller.errors import FisError

# --- MATLAB's formulas, one scalar at a time --------------------------------------------


def m_trimf(x: float, a: float, b: float, c: float) -> float:
    """MATLAB: max(min((x-a)/(b-a), (c-x)/(c-b)), 0), with y(x == b) = 1."""
    if x == b:
        return 1.0
    left = (x - a) / (b - a) if b != a else (1.0 if x >= a else 0.0)
    right = (c - x) / (c - b) if c != b else (1.0 if x <= c else 0.0)
    return max(min(left, right), 0.0)


def m_trapmf(x: float, a: float, b: float, c: float, d: float) -> float:
    """MATLAB: max(min((x-a)/(b-a), 1, (d-x)/(d-c)), 0)."""
    left = 1.0 if x >= b else ((x - a) / (b - a) if x >= a else 0.0)
    right = 1.0 if x <= c else ((d - x) / (d - c) if x <= d else 0.0)
    return max(min(left, 1.0, right), 0.0)


def m_gaussmf(x: float, sigma: float, c: float) -> float:
    return math.exp(-((x - c) ** 2) / (2 * sigma**2))


def m_gauss2mf(x: float, s1: float, c1: float, s2: float, c2: float) -> float:
    f1 = m_gaussmf(x, s1, c1) if x <= c1 else 1.0
    f2 = m_gaussmf(x, s2, c2) if x >= c2 else 1.0
    return f1 * f2


def m_gbellmf(x: float, a: float, b: float, c: float) -> float:
    return 1.0 / (1.0 + abs((x - c) / a) ** (2 * b))


def m_sigmf(x: float, a: float, c: float) -> float:
    z = -a * (x - c)
    return 0.0 if z > 700 else 1.0 / (1.0 + math.exp(z))


def m_dsigmf(x: float, a1: float, c1: float, a2: float, c2: float) -> float:
    return abs(m_sigmf(x, a1, c1) - m_sigmf(x, a2, c2))


def m_psigmf(x: float, a1: float, c1: float, a2: float, c2: float) -> float:
    return m_sigmf(x, a1, c1) * m_sigmf(x, a2, c2)


def m_smf(x: float, a: float, b: float) -> float:
    if a >= b:
        return 1.0 if x >= (a + b) / 2 else 0.0
    if x <= a:
        return 0.0
    if x <= (a + b) / 2:
        return 2 * ((x - a) / (b - a)) ** 2
    if x <= b:
        return 1 - 2 * ((x - b) / (b - a)) ** 2
    return 1.0


def m_zmf(x: float, a: float, b: float) -> float:
    if a >= b:
        return 1.0 if x <= (a + b) / 2 else 0.0
    if x <= a:
        return 1.0
    if x <= (a + b) / 2:
        return 1 - 2 * ((x - a) / (b - a)) ** 2
    if x <= b:
        return 2 * ((x - b) / (b - a)) ** 2
    return 0.0


def m_pimf(x: float, a: float, b: float, c: float, d: float) -> float:
    return m_smf(x, a, b) * m_zmf(x, c, d)


MATLAB = {
    "trimf": m_trimf,
    "trapmf": m_trapmf,
    "gaussmf": m_gaussmf,
    "gauss2mf": m_gauss2mf,
    "gbellmf": m_gbellmf,
    "sigmf": m_sigmf,
    "dsigmf": m_dsigmf,
    "psigmf": m_psigmf,
    "smf": m_smf,
    "zmf": m_zmf,
    "pimf": m_pimf,
}

#: Parameter sets in MATLAB order; several per shape, including degenerate ones.
CASES = [
    ("trimf", (-1.0, 0.5, 2.0)),
    ("trimf", (0.0, 0.0, 1.0)),  # left shoulder a == b
    ("trimf", (0.0, 1.0, 1.0)),  # right shoulder b == c
    ("trimf", (-3.0, 2.5, 2.75)),
    ("trapmf", (-2.0, -1.0, 1.0, 3.0)),
    ("trapmf", (0.0, 0.0, 0.5, 2.0)),  # a == b
    ("trapmf", (-1.0, 0.5, 2.0, 2.0)),  # c == d
    ("trapmf", (-1.0, 0.5, 0.5, 2.0)),  # b == c: a triangle
    ("gaussmf", (0.7, 0.3)),
    ("gaussmf", (-1.3, -2.0)),  # sigma enters squared
    ("gauss2mf", (0.5, -1.0, 1.2, 1.0)),
    ("gauss2mf", (1.0, 1.0, 0.5, -1.0)),  # c1 > c2: product, peak below 1
    ("gbellmf", (1.5, 2.0, 0.5)),
    ("gbellmf", (0.4, 0.7, -1.0)),
    ("sigmf", (3.0, 0.5)),
    ("sigmf", (-2.0, -1.0)),
    ("dsigmf", (5.0, -1.0, 5.0, 1.0)),
    ("dsigmf", (2.0, 1.0, 6.0, -0.5)),  # second sigmoid above the first: abs matters
    ("psigmf", (4.0, -1.0, -4.0, 1.5)),
    ("smf", (-1.0, 2.0)),
    ("smf", (1.0, 1.0)),  # a == b: a step at (a + b) / 2
    ("smf", (2.0, -1.0)),  # a > b
    ("zmf", (-1.0, 2.0)),
    ("zmf", (0.5, 0.5)),
    ("pimf", (-2.0, -1.0, 1.0, 2.5)),
    ("pimf", (-2.0, 0.0, 0.0, 2.5)),
]


def _points(params: tuple[float, ...]) -> np.ndarray:
    """A grid over the interesting region plus every parameter and midpoint exactly."""
    grid = np.linspace(-4.0, 4.0, 801)
    special = [*params, *((p + q) / 2 for p, q in itertools.pairwise(params))]
    return np.concatenate([grid, np.array(special), np.nextafter(special, np.inf)])


@pytest.mark.parametrize(("shape", "params"), CASES, ids=lambda v: str(v))
def test_matches_matlab_formula(shape: str, params: tuple[float, ...]) -> None:
    """Every shape equals MATLAB's documented formula (to rounding), also at breakpoints."""
    x = _points(params)
    got = mf.SHAPES[shape].function(x, *params)
    expected = np.array([MATLAB[shape](float(v), *params) for v in x])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    assert got.shape == x.shape
    assert np.all((got >= 0) & (got <= 1))


def test_eleven_shapes_in_matlab_parameter_order() -> None:
    expected = {
        "trimf": ("a", "b", "c"),
        "trapmf": ("a", "b", "c", "d"),
        "gaussmf": ("sigma", "c"),
        "gauss2mf": ("sig1", "c1", "sig2", "c2"),
        "gbellmf": ("a", "b", "c"),
        "sigmf": ("a", "c"),
        "dsigmf": ("a1", "c1", "a2", "c2"),
        "psigmf": ("a1", "c1", "a2", "c2"),
        "smf": ("a", "b"),
        "zmf": ("a", "b"),
        "pimf": ("a", "b", "c", "d"),
    }
    assert {name: s.params for name, s in mf.SHAPES.items()} == expected


def test_breakpoint_values() -> None:
    """Values at the breakpoints, by hand."""
    assert mf.trimf([0.0, 1.0, 3.0, 0.5, 2.0], 0, 1, 3).tolist() == [0, 1, 0, 0.5, 0.5]
    assert mf.trapmf([0.0, 1.0, 2.0, 4.0, 3.0], 0, 1, 2, 4).tolist() == [0, 1, 1, 0, 0.5]
    assert mf.smf([0.0, 1.0, 2.0], 0, 2).tolist() == [0.0, 0.5, 1.0]
    assert mf.zmf([0.0, 1.0, 2.0], 0, 2).tolist() == [1.0, 0.5, 0.0]
    assert mf.pimf([0.0, 1.0, 2.0, 3.0, 4.0], 0, 1, 3, 4).tolist() == [0, 1, 1, 1, 0]
    assert mf.gaussmf(2.0, 1.0, 2.0) == 1.0
    assert mf.gbellmf([1.0, 3.0, 2.0], 1.0, 3.0, 2.0).tolist() == [0.5, 0.5, 1.0]
    assert mf.sigmf(0.7, 5.0, 0.7) == 0.5
    assert mf.gauss2mf([-1.0, 0.0, 1.0], 0.5, -1.0, 0.5, 1.0).tolist() == [1.0, 1.0, 1.0]


def test_shoulders_a_equals_b() -> None:
    """a == b makes a vertical flank: 0 left of it, 1 at it (MATLAB's y(x == b) = 1)."""
    x = np.array([-1e-12, 0.0, 1e-12, 0.5, 1.0])
    assert mf.trimf(x, 0, 0, 1).tolist() == [0.0, 1.0, 1 - 1e-12, 0.5, 0.0]
    assert mf.trapmf(x, 0, 0, 0.5, 1).tolist() == [0.0, 1.0, 1.0, 1.0, 0.0]
    assert mf.trapmf(np.array([0.5, 1.0, 1.0 + 1e-12]), 0, 0.5, 1, 1).tolist() == [1, 1, 0]
    spike = mf.trimf(np.array([-1e-9, 0.0, 1e-9]), 0, 0, 0)
    assert spike.tolist() == [0.0, 1.0, 0.0]


def test_gauss2mf_overlapping_centres_is_the_product() -> None:
    """With c1 > c2 MATLAB multiplies the halves: the peak stays below 1."""
    x = np.linspace(-3, 3, 601)
    y = mf.gauss2mf(x, 1.0, 1.0, 1.0, -1.0)
    assert y.max() < 1.0
    assert y.max() == pytest.approx(math.exp(-0.5) ** 2, abs=1e-4)  # at x = 0: both halves e^-1/2


def test_sigmoids_do_not_overflow() -> None:
    with np.errstate(all="raise"):
        y = mf.sigmf(np.array([-1e6, 0.0, 1e6]), 50.0, 0.0)
    assert 0.0 <= y[0] < 1e-300
    assert y[1:].tolist() == [0.5, 1.0]


def test_any_input_shape_is_kept() -> None:
    x = np.linspace(-2, 2, 24).reshape(2, 3, 4)
    for shape, params in CASES:
        assert mf.SHAPES[shape].function(x, *params).shape == (2, 3, 4)


def test_knots_reproduce_the_piecewise_linear_shapes() -> None:
    """The knots the exact engine integrates interpolate trimf/trapmf exactly."""
    x = np.linspace(-4, 4, 1601)
    for shape, params in CASES:
        spec = mf.SHAPES[shape]
        if spec.knots is None:
            assert shape not in ("trimf", "trapmf")
            continue
        xs, ys = spec.knots(*params)
        if any(q == p for p, q in itertools.pairwise(xs)):
            continue  # vertical flank: interpolation is ambiguous there by design
        interp = np.interp(x, xs, ys, left=0.0, right=0.0)
        np.testing.assert_allclose(spec.function(x, *params), interp, atol=1e-12)
    assert {n for n, s in mf.SHAPES.items() if s.knots is not None} == {"trimf", "trapmf"}


def test_subnormal_ramps_become_vertical_flanks() -> None:
    """A ramp narrower than the smallest normal float has no slope: its knots merge."""
    tiny = 2.2250738585e-313
    assert mf.SHAPES["trimf"].knots(0.0, 1.0, 1.0 + tiny) == ([0.0, 1.0, 1.0], [0.0, 1.0, 0.0])
    assert mf.SHAPES["trapmf"].knots(-tiny, 0.0, 1.0, 2.0)[0] == [0.0, 0.0, 1.0, 2.0]
    assert mf.SHAPES["trimf"].knots(0.0, 1e-300, 1.0)[0] == [0.0, 1e-300, 1.0]  # normal: kept


# --- scikit-fuzzy as an independent peer ----------------------------------------------


def _skfuzzy_call(sk, shape: str, p: tuple[float, ...], x: np.ndarray) -> np.ndarray:
    """scikit-fuzzy's function for a MATLAB shape, with its own parameter order."""
    if shape == "trimf":
        return sk.trimf(x, list(p))
    if shape == "trapmf":
        return sk.trapmf(x, list(p))
    if shape == "gaussmf":
        return sk.gaussmf(x, p[1], p[0])  # (mean, sigma)
    if shape == "gauss2mf":
        return sk.gauss2mf(x, p[1], p[0], p[3], p[2])  # (mean1, sigma1, mean2, sigma2)
    if shape == "gbellmf":
        return sk.gbellmf(x, *p)
    if shape == "sigmf":
        return sk.sigmf(x, p[1], p[0])  # (centre, slope)
    if shape == "dsigmf":
        return np.abs(sk.dsigmf(x, p[1], p[0], p[3], p[2]))  # skfuzzy: no abs
    if shape == "psigmf":
        return sk.psigmf(x, p[1], p[0], p[3], p[2])
    if shape in ("smf", "zmf", "pimf"):
        return getattr(sk, shape)(x, *p)
    raise AssertionError(shape)


@pytest.mark.parametrize(("shape", "params"), CASES, ids=lambda v: str(v))
def test_matches_scikit_fuzzy(shape: str, params: tuple[float, ...]) -> None:
    sk = pytest.importorskip("skfuzzy")
    if shape in ("smf", "zmf") and params[0] >= params[1]:
        pytest.skip("scikit-fuzzy requires a < b for smf/zmf")
    if shape == "pimf" and params[1] == params[2]:
        pytest.skip("scikit-fuzzy's pimf leaves x == b == c at its default")
    if shape == "gauss2mf" and params[1] > params[3]:
        pytest.skip("scikit-fuzzy requires c1 <= c2 (MATLAB multiplies the halves)")
    if shape in ("trimf", "trapmf") and len(set(params)) < len(params):
        # scikit-fuzzy's own degenerate conventions differ at the single flank point;
        # compare away from it.
        x = np.setdiff1d(_points(params), np.array(params))
    else:
        x = _points(params)
    with np.errstate(over="ignore"):
        expected = _skfuzzy_call(sk, shape, params, x)
    np.testing.assert_allclose(mf.SHAPES[shape].function(x, *params), expected, atol=1e-12)


# --- validation -------------------------------------------------------------------------


def test_validate_unknown_shape_names_the_known_ones() -> None:
    with pytest.raises(FisError, match=r"term 'x': unknown membership function 'trimff'.*trimf"):
        mf.validate_shape("trimff", (0.0, 1.0, 2.0), "term 'x'")


@pytest.mark.parametrize(("shape", "count"), [("trimf", 2), ("trapmf", 3), ("gaussmf", 3)])
def test_validate_wrong_parameter_count(shape: str, count: int) -> None:
    expected = len(mf.SHAPES[shape].params)
    with pytest.raises(FisError, match=rf"{shape} takes {expected} parameters .* got {count}"):
        mf.validate_shape(shape, tuple(float(i) for i in range(count)), "here")


@pytest.mark.parametrize(
    ("shape", "params"),
    [
        ("trimf", (0.0, 2.0, 1.0)),
        ("trimf", (1.0, 0.0, 2.0)),
        ("trapmf", (0.0, 1.0, 3.0, 2.0)),
        ("pimf", (0.0, 2.0, 1.0, 3.0)),
    ],
)
def test_validate_unordered(shape: str, params: tuple[float, ...]) -> None:
    with pytest.raises(FisError, match="must be non-decreasing"):
        mf.validate_shape(shape, params, "here")


@pytest.mark.parametrize(
    ("shape", "params", "reason"),
    [
        ("gaussmf", (0.0, 1.0), "sigma must be non-zero"),
        ("gauss2mf", (1.0, 0.0, 0.0, 1.0), "sigma must be non-zero"),
        ("gbellmf", (0.0, 2.0, 1.0), "width a must be non-zero"),
        ("trimf", (0.0, math.nan, 1.0), "must be finite"),
        ("sigmf", (math.inf, 0.0), "must be finite"),
    ],
)
def test_validate_bad_values(shape: str, params: tuple[float, ...], reason: str) -> None:
    with pytest.raises(FisError, match=reason):
        mf.validate_shape(shape, params, "here")


# --- extreme parameters: exact limits, never NaN, no floating-point warnings --------------

EXTREME_X = np.array([-1e308, -1.0, -1e-200, 0.0, 1e-200, 0.3, 1.0, 1e308])


@pytest.mark.parametrize(
    ("shape", "params"),
    [
        ("gaussmf", (1e-200, 0.0)),
        ("gaussmf", (1e200, 0.0)),
        ("gaussmf", (1.0, 1e308)),
        ("gauss2mf", (1e-200, 0.0, 1e-200, 0.0)),
        ("gauss2mf", (1e200, -1e308, 1e-300, 1e308)),
        ("gbellmf", (1e-200, 2.0, 0.0)),
        ("gbellmf", (0.5, 1e300, 0.0)),
        ("gbellmf", (0.5, -2.0, 0.0)),
        ("gbellmf", (1e300, 1e-300, -1e308)),
        ("sigmf", (1e300, 0.0)),
        ("sigmf", (0.0, -1e308)),
        ("dsigmf", (1e300, 0.0, 1e300, 0.5)),
        ("psigmf", (0.0, 1e308, -1e300, -1e308)),
        ("smf", (-1e308, 1e308)),
        ("zmf", (-1e308, 1e308)),
        ("pimf", (-1e308, -1e300, 1e300, 1e308)),
        ("trimf", (-1e308, 1e308, 1e308)),
        ("trimf", (-1e308, -1e308, 1e308)),
        ("trapmf", (-1e308, 0.0, 0.0, 1e308)),
        ("trapmf", (-1e308, -1e308, 1e308, 1e308)),
    ],
)
def test_extreme_parameters_give_finite_degrees_without_warnings(shape, params) -> None:
    """Tiny or huge widths and far centres: degrees in [0, 1], no overflow or 0/0 on the way."""
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        y = mf.SHAPES[shape].function(EXTREME_X, *params)
    assert np.all((y >= 0.0) & (y <= 1.0)), y


def test_narrow_gaussian_is_one_at_its_centre_and_zero_elsewhere() -> None:
    """sigma = 1e-200: sigma^2 underflows to 0; the degree at the centre is 1, not 0/0."""
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        y = mf.gaussmf(np.array([-1.0, -1e-195, 0.0, 1e-200, 1.0]), 1e-200, 0.0)
    assert y.tolist() == [0.0, 0.0, 1.0, math.exp(-0.5), 0.0]
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        wide = mf.gaussmf(np.array([0.0, 1e200]), 1e200, 0.0)  # sigma^2 overflows
    assert wide.tolist() == [1.0, math.exp(-0.5)]


def test_narrow_bell_is_one_half_at_its_width() -> None:
    """gbellmf a = 1e-200: |x - c| / a overflows away from c (degree 0), exact at c +- a."""
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        y = mf.gbellmf(np.array([-1.0, -1e-200, 0.0, 1e-200, 1.0]), 1e-200, 2.0, 0.0)
    assert y.tolist() == [0.0, 0.5, 1.0, 0.5, 0.0]


def test_ramps_spanning_the_whole_float_range_are_linear() -> None:
    """A ramp from -1e308 to 1e308 is 2e308 wide (overflows): its degrees are still linear."""
    x = np.array([-1e308, -5e307, 0.0, 5e307, 1e308])
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        up = mf.trimf(x, -1e308, 1e308, 1e308)
        s = mf.smf(x, -1e308, 1e308)
    np.testing.assert_allclose(up, [0.0, 0.25, 0.5, 0.75, 1.0], rtol=1e-15)
    np.testing.assert_allclose(s, [0.0, 0.125, 0.5, 0.875, 1.0], rtol=1e-15)
