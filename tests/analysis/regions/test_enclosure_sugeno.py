"""Soundness and tightness of the enclosure of a Sugeno system's output over boxes."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from fuzzytrack.analysis.regions.enclosure import (
    ENGINE_PAD_RELATIVE,
    UnsupportedSystemError,
    check_enclosable,
    enclose_fis,
    weighted_average_range,
)
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.controller.fis import parse_fis
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.sugeno import Consequent, Sugeno, SugenoOutput
from sugeno_systems import FIRST, MIXED, WTSUM, ZERO, paper_like


def trapezoids(text: str) -> str:
    """A system's gaussmf/zmf/smf/sigmoid/bell/pi inputs made trapmf (enclosable)."""
    for old, new in [
        ("'gaussmf',[0.8 0]", "'trimf',[-2 0 2]"),
        ("'zmf',[-3 -1]", "'trapmf',[-3 -3 -2 -1]"),
        ("'smf',[1 3]", "'trapmf',[1 2 3 3]"),
        ("'sigmf',[12 0.5]", "'trapmf',[0.3 0.7 1 1]"),
        ("'sigmf',[-12 0.5]", "'trapmf',[0 0 0.3 0.7]"),
        ("'gbellmf',[2 3 0]", "'trimf',[-3 0 3]"),
        ("'pimf',[-5 -4 -3 -1]", "'trapmf',[-5 -4 -3 -1]"),
    ]:
        text = text.replace(old, new)
    return text


SYSTEMS = {
    "zero": parse_fis(ZERO),
    "first": parse_fis(trapezoids(FIRST)),
    "wtsum": parse_fis(trapezoids(WTSUM)),
    "mixed": parse_fis(trapezoids(MIXED)),
    "paper-0": paper_like(0),
    "paper-1": paper_like(1),
}


def random_boxes(fis: Sugeno, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Boxes around points of the widened input ranges, many small, some large."""
    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    span = hi - lo
    centre = rng.uniform(lo - 0.1 * span, hi + 0.1 * span, (n, len(lo)))
    width = rng.uniform(0, 0.4, (n, len(lo))) * span * rng.uniform(0, 1, (n, 1)) ** 3
    return centre - width / 2, centre + width / 2


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_engine_values_at_random_points_lie_inside(name) -> None:
    fis = SYSTEMS[name]
    check_enclosable(fis)
    rng = np.random.default_rng(2024)
    lo, hi = random_boxes(fis, rng, 150)
    enc = enclose_fis(fis, lo, hi)
    n_in = len(fis.inputs)
    corners = np.array(list(itertools.product((0.0, 1.0), repeat=n_in)))
    for i in range(lo.shape[0]):
        t = np.vstack([corners, rng.uniform(0, 1, (200, n_in))])
        pts = lo[i] + t * (hi[i] - lo[i])
        got = fis.infer(pts)
        out = got.output[got.fired[:, 0], 0]
        assert out.min(initial=np.inf) >= enc.output.lo[i], (name, lo[i], hi[i])
        assert out.max(initial=-np.inf) <= enc.output.hi[i], (name, lo[i], hi[i])
        if enc.always_fires[i]:
            assert got.fired.all()


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_point_boxes_are_tight(name) -> None:
    fis = SYSTEMS[name]
    rng = np.random.default_rng(5)
    lo, hi = random_boxes(fis, rng, 400)
    pts = 0.5 * (lo + hi)
    enc = enclose_fis(fis, pts, pts)
    got = fis.infer(pts)
    fired = got.fired[:, 0]
    value = got.output[fired, 0]
    assert np.all(enc.output[fired].contains(value))
    np.testing.assert_array_equal(enc.always_fires, fired)
    # Tight: the width is twice the engine pad (relative to the output range or the
    # largest consequent value), a few ulps beyond it at most.
    var = fis.outputs[0]
    reach = [max(abs(v.lo), abs(v.hi)) for v in fis.inputs]
    largest = max(
        abs(t.constant) + sum(abs(a) * r for a, r in zip(t.coefficients, reach, strict=False))
        for t in var.terms
    )
    width = enc.output.hi[fired] - enc.output.lo[fired]
    assert width.max() <= 2.5 * ENGINE_PAD_RELATIVE * max(var.hi - var.lo, largest)


def test_wide_boxes_give_the_hull_of_the_consequents() -> None:
    """Over the whole input range of the zero-order system every strength ranges over
    [0, its maximum], so the weighted average over the box of strengths (independent
    intervals) spans the hull of the constants: -1 and 4.5, up to the engine pad."""
    fis = SYSTEMS["zero"]
    enc = enclose_fis(fis, [[0.0]], [[10.0]])
    pad = 2 * ENGINE_PAD_RELATIVE * 10.0
    assert -1.0 - pad <= enc.output.lo[0] <= -1.0
    assert 4.5 <= enc.output.hi[0] <= 4.5 + pad
    # Every strength is 0 somewhere in the box: firing everywhere is not proven rule by
    # rule.  On [0, 1] the rule 'lo' is at least 5/6.
    assert not enc.always_fires[0]
    assert enclose_fis(fis, [[0.0]], [[1.0]]).always_fires[0]


def test_weighted_average_range_matches_brute_force_over_the_vertices() -> None:
    """The Karnik-Mendel switch points give the extremes over every vertex of the box."""
    rng = np.random.default_rng(9)
    for _ in range(50):
        r = int(rng.integers(1, 6))
        wl = rng.uniform(0, 1, r) * (rng.uniform(0, 1, r) < 0.6)
        wh = np.minimum(1.0, wl + rng.uniform(0, 1, r))
        zl = rng.normal(0, 3, r)
        zh = zl + rng.uniform(0, 2, r) * (rng.uniform(0, 1, r) < 0.5)
        got = weighted_average_range(Interval(wl[None], wh[None]), Interval(zl[None], zh[None]))
        vertices = np.array(list(itertools.product(*zip(wl, wh, strict=True))))
        vertices = vertices[vertices.sum(axis=1) > 0]
        low = (vertices @ zl) / vertices.sum(axis=1)
        high = (vertices @ zh) / vertices.sum(axis=1)
        assert got.lo[0] <= low.min() <= got.lo[0] + 1e-12 * (1 + abs(low.min()))
        assert got.hi[0] - 1e-12 * (1 + abs(high.max())) <= high.max() <= got.hi[0]


def test_wtsum_is_the_interval_sum() -> None:
    fis = SYSTEMS["wtsum"]
    enc = enclose_fis(fis, [[0.2, -2.8]], [[0.4, -2.6]])
    pts = np.array([[0.2, -2.8], [0.4, -2.6], [0.2, -2.6], [0.4, -2.8], [0.3, -2.7]])
    value = fis.evaluate(pts)[:, 0]
    assert np.all(enc.output.contains(value))
    assert enc.output.hi[0] - enc.output.lo[0] < 3 * (value.max() - value.min()) + 1e-6


def test_unsupported_sugeno_systems_name_the_reason() -> None:
    with pytest.raises(UnsupportedSystemError, match="'slow' of 'de' is gaussmf"):
        check_enclosable(parse_fis(FIRST))
    fis = SYSTEMS["zero"]
    lonely = SugenoOutput("w", 0, 1, (Consequent("k", "constant", (1,)),))
    rules = tuple(Rule(r.antecedent, (*r.consequent, 0)) for r in fis.rules)
    two = Sugeno(fis.inputs, (*fis.outputs, lonely), rules)
    with pytest.raises(UnsupportedSystemError, match="no rule concludes output 'w'"):
        enclose_fis(two, [[0.0]], [[1.0]], output=1)
