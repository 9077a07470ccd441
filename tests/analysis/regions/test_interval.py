"""Tests of the outward-rounded interval arithmetic, against exact rationals (python-flint)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from flint import arb, ctx, fmpq
from fuzzytrack.analysis.regions.interval import (
    ATAN_RELATIVE_ERROR,
    LAMBDIFY_MODULE,
    PI_UP,
    TRIG_ERROR,
    Interval,
    clip,
    cumsum,
    down,
    iabs,
    iatan,
    iatan2,
    icos,
    imax,
    imin,
    isin,
    isqrt,
    mul_nonneg,
    reciprocal,
    scale,
    sqr,
    up,
)

RNG = np.random.default_rng(7)


def _q(x: float) -> fmpq:
    """The exact rational value of a float."""
    num, den = float(x).as_integer_ratio()
    return fmpq(num, den)


def _inside(iv: Interval, exact: list[fmpq]) -> bool:
    return all(
        _q(lo) <= e <= _q(hi)
        for lo, hi, e in zip(iv.lo.ravel(), iv.hi.ravel(), exact, strict=True)
    )


def _random(n: int = 300) -> tuple[np.ndarray, np.ndarray]:
    a = RNG.normal(size=n) * 10.0 ** RNG.integers(-8, 8, size=n)
    b = RNG.normal(size=n) * 10.0 ** RNG.integers(-8, 8, size=n)
    return a, b


def test_down_up_move_at_least_one_ulp() -> None:
    x = np.concatenate([_random()[0], [0.0, 1.0, -1.0, 2.0**-1074, 2.0**1000, 0.5, 4.0]])
    assert np.all(down(x) <= np.nextafter(x, -np.inf))
    assert np.all(up(x) >= np.nextafter(x, np.inf))
    assert np.all(down(x) < x) and np.all(up(x) > x)


@pytest.mark.parametrize(
    "op, exact",
    [
        (lambda a, b: a + b, lambda a, b: a + b),
        (lambda a, b: a - b, lambda a, b: a - b),
        (lambda a, b: a * b, lambda a, b: a * b),
        (lambda a, b: a / b, lambda a, b: a / b),
    ],
    ids=["add", "sub", "mul", "div"],
)
def test_arithmetic_encloses_the_exact_result_of_points(op, exact) -> None:
    a, b = _random()
    got = op(Interval.point(a), Interval.point(b))
    assert _inside(got, [exact(_q(x), _q(y)) for x, y in zip(a, b, strict=True)])


def test_arithmetic_on_intervals_encloses_every_combination() -> None:
    lo = RNG.normal(size=200)
    x = Interval(lo, lo + RNG.uniform(0, 2, 200))
    y = Interval(lo - 1.0, lo + RNG.uniform(0, 1, 200))
    for op in (lambda p, q: p + q, lambda p, q: p - q, lambda p, q: p * q):
        out = op(x, y)
        for u, v in ((x.lo, y.lo), (x.lo, y.hi), (x.hi, y.lo), (x.hi, y.hi), (x.mid, y.mid)):
            exact = [op(_q(s), _q(t)) for s, t in zip(u, v, strict=True)]
            assert _inside(out, exact)


def test_sign_aware_products_enclose() -> None:
    a = np.abs(_random()[0])
    b = np.abs(_random()[1])
    assert _inside(
        mul_nonneg(Interval.point(a), Interval.point(b)),
        [_q(x) * _q(y) for x, y in zip(a, b, strict=True)],
    )
    s = _random()[0]
    assert _inside(scale(s, Interval.point(b)), [_q(x) * _q(y) for x, y in zip(s, b, strict=True)])


def test_reciprocal_straddling_zero_is_the_whole_line() -> None:
    r = reciprocal(Interval(np.array([-1.0, 2.0]), np.array([1.0, 3.0])))
    assert r.lo[0] == -np.inf and r.hi[0] == np.inf
    assert _q(r.lo[1]) <= fmpq(1, 3) <= _q(r.hi[1]) and _q(r.hi[1]) >= fmpq(1, 2)


def test_sqrt_and_square_enclose() -> None:
    a = np.abs(_random()[0])
    s = isqrt(Interval.point(a))
    for lo, hi, x in zip(s.lo, s.hi, a, strict=True):
        assert _q(lo) ** 2 <= _q(x) <= _q(hi) ** 2
    x = Interval(np.array([-2.0, 1.0]), np.array([3.0, 2.0]))
    assert sqr(x).lo.tolist() == [0.0, pytest.approx(1.0)] and sqr(x).hi[0] >= 9.0
    assert iabs(x).lo.tolist() == [0.0, 1.0] and iabs(x).hi.tolist() == [3.0, 2.0]


def test_sin_cos_enclose_arb_values_and_interior_extrema() -> None:
    x = RNG.uniform(-4 * math.pi, 4 * math.pi, 400)
    for f, g in ((isin, "sin"), (icos, "cos")):
        out = f(Interval.point(x))
        for lo, hi, v in zip(out.lo, out.hi, x, strict=True):
            exact = getattr(arb(_q(v)), g)()
            assert arb(_q(lo)) <= exact and exact <= arb(_q(hi))
    assert isin(Interval(1.5, 1.7)).hi == 1.0 and icos(Interval(3.0, 3.3)).lo == -1.0
    assert icos(Interval(0.0, 10.0)).lo == -1.0 and icos(Interval(0.0, 10.0)).hi == 1.0
    assert TRIG_ERROR < 1e-14


def test_atan_encloses_arb_values_at_every_scale() -> None:
    x = np.concatenate(
        [
            RNG.normal(size=400) * 10.0 ** RNG.integers(-300, 300, size=400),
            RNG.uniform(-3.0, 3.0, 400),
            [0.0, 1.0, -1.0, 2.0**-1074, -(2.0**-1074), 1e308, -1e308],
        ]
    )
    out = iatan(Interval.point(x))
    with ctx.workprec(200):
        for lo, hi, v in zip(out.lo, out.hi, x, strict=True):
            exact = arb(_q(v)).atan()
            assert arb(_q(lo)) <= exact and exact <= arb(_q(hi))
    assert np.all(out.hi - out.lo <= 4.0 * ATAN_RELATIVE_ERROR * np.abs(np.arctan(x)) + 1e-300)


def test_atan2_of_boxes_contains_the_angle_of_their_points() -> None:
    n = 2000
    x0, y0 = RNG.uniform(-2.0, 3.0, n), RNG.uniform(-3.0, 3.0, n)
    wx, wy = RNG.uniform(0.0, 1.0, n), RNG.uniform(0.0, 1.0, n)
    box = iatan2(Interval(y0, y0 + wy), Interval(x0, x0 + wx))
    for _ in range(20):
        x = x0 + RNG.uniform(0.0, 1.0, n) * wx
        y = y0 + RNG.uniform(0.0, 1.0, n) * wy
        assert box.contains(np.arctan2(y, x)).all()
    left = x0 <= 0.0
    assert np.all(box.lo[left] == -PI_UP) and np.all(box.hi[left] == PI_UP)
    assert np.all(box.hi[~left] - box.lo[~left] < np.pi)


def test_cumsum_encloses_exact_running_sums() -> None:
    v = RNG.normal(size=(3, 50)) * 1e3
    iv = cumsum(Interval.point(v), axis=1)
    for row in range(3):
        running = fmpq(0)
        for k in range(50):
            running += _q(v[row, k])
            assert _q(iv.lo[row, k]) <= running <= _q(iv.hi[row, k])


def test_min_max_clip_are_exact_and_variadic() -> None:
    a, b, c = Interval(0.0, 1.0), Interval(-1.0, 2.0), Interval(0.5, 0.6)
    assert (imin(a, b, c).lo, imin(a, b, c).hi) == (-1.0, 0.6)
    assert (imax(a, b).lo, imax(a, b).hi) == (0.0, 2.0)
    assert (clip(b, -0.5, 0.5).lo, clip(b, -0.5, 0.5).hi) == (-0.5, 0.5)


def test_lambdified_sympy_expression_is_an_enclosure() -> None:
    x, y = sp.symbols("x y", real=True)
    expr = x * sp.sin(y) - sp.Abs(x) / 2 + sp.Min(1, sp.Max(-1, x)) * sp.cos(y) ** 2
    f = sp.lambdify((x, y), expr, [LAMBDIFY_MODULE])
    g = sp.lambdify((x, y), expr, "numpy")
    xs = Interval(np.array([-1.0, 0.2]), np.array([0.5, 0.3]))
    ys = Interval(np.array([0.0, 2.0]), np.array([1.0, 2.1]))
    out = f(xs, ys)
    for t in np.linspace(0, 1, 11):
        for s in np.linspace(0, 1, 11):
            v = g(xs.lo + t * (xs.hi - xs.lo), ys.lo + s * (ys.hi - ys.lo))
            assert np.all(out.contains(v))
