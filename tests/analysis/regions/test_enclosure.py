"""Soundness and tightness of the enclosure of the fuzzy output over boxes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fuzzytrack.analysis.regions.enclosure import (
    ENGINE_PAD_RELATIVE,
    UnsupportedSystemError,
    check_enclosable,
    enclose_fis,
    enclose_omega,
    membership_range,
)
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term

FIS = default_config().fis
CONTROLLER = default_config().controller


def _boxes(rng, n, max_w=(3.0, 60.0)):
    c = np.stack([rng.uniform(-1, 21, n), rng.uniform(-185, 185, n)], 1)
    w = np.stack([rng.uniform(0, max_w[0], n), rng.uniform(0, max_w[1], n)], 1)
    w *= rng.uniform(0, 1, (n, 1)) ** 3  # many small boxes, some large
    return c - w / 2, c + w / 2


def _check_sound(fis, seed: int, n: int = 120) -> None:
    rng = np.random.default_rng(seed)
    lo, hi = _boxes(rng, n)
    enc = enclose_fis(fis, lo, hi)
    for i in range(n):
        grid = np.stack(
            np.meshgrid(np.linspace(lo[i, 0], hi[i, 0], 17), np.linspace(lo[i, 1], hi[i, 1], 17)),
            -1,
        ).reshape(-1, 2)
        pts = np.vstack([grid, rng.uniform(lo[i], hi[i], (150, 2))])
        out = fis.evaluate(pts)[:, 0]
        out = out[np.isfinite(out)]
        assert out.min() >= enc.output.lo[i] and out.max() <= enc.output.hi[i], (lo[i], hi[i])


def _variant(**changes):
    return dataclasses.replace(FIS, **changes)


def _weighted_or_not():
    rng = np.random.default_rng(3)
    rules = [dataclasses.replace(r, weight=float(rng.uniform(0.3, 1))) for r in FIS.rules]
    rules[3] = Rule((1, -3), (2,), 0.7, "or")
    rules[8] = Rule((2, 5), (4,), 0.9, "or")
    return _variant(rules=tuple(rules), or_method="probor")


@pytest.mark.parametrize(
    "fis",
    [
        FIS,
        _variant(and_method="prod", imp_method="prod"),
        _variant(and_method="min", imp_method="prod"),
        _variant(and_method="prod", imp_method="min"),
        _weighted_or_not(),
    ],
    ids=["default", "prod-prod", "min-prod", "prod-min", "weights-or-not"],
)
def test_dense_engine_samples_lie_inside_the_enclosure(fis) -> None:
    _check_sound(fis, seed=11)


def test_point_boxes_are_tight_and_contain_the_engine_value() -> None:
    rng = np.random.default_rng(5)
    pts = np.stack([rng.uniform(0, 20, 500), rng.uniform(-180, 180, 500)], 1)
    enc = enclose_fis(FIS, pts, pts)
    value = FIS.evaluate(pts)[:, 0]
    assert np.all(enc.output.contains(value))
    pad = 2.5 * ENGINE_PAD_RELATIVE * 90.0
    assert np.max(enc.output.hi - enc.output.lo) <= pad
    assert enc.always_fires.all()


def test_enclosure_shrinks_to_the_point_value() -> None:
    rng = np.random.default_rng(6)
    pts = np.stack([rng.uniform(0.5, 19.5, 300), rng.uniform(-179, 179, 300)], 1)
    widths = []
    for s in (1.0, 1e-2, 1e-4, 1e-6):
        e = enclose_fis(FIS, pts - s, pts + s)
        widths.append(float(np.median(e.output.hi - e.output.lo)))
    assert widths[0] > widths[1] > widths[2] > widths[3]
    assert widths[3] < 1e-4  # about as fast as the output varies: Lipschitz-like


def test_membership_range_is_the_exact_range_with_steps() -> None:
    near = Term("near", "trapmf", (0.0, 0.0, 0.5, 2.0))  # step at 0 from 0 to 1
    lo = np.array([0.0, 0.2, -1.0, 1.0])
    hi = np.array([0.3, 0.4, 0.1, 3.0])
    r = membership_range(near, lo, hi)
    # [0, 0.3] starts at the step: only its right value (1) is attained.
    assert r.lo[0] == 1.0 and r.hi[0] == 1.0
    assert r.lo[2] == 0.0 and r.hi[2] == 1.0  # straddles the step
    assert r.lo[3] == 0.0 and r.hi[3] == pytest.approx(2.0 / 3.0)


def test_omega_enclosure_contains_the_controller_output_in_rad_per_s() -> None:
    rng = np.random.default_rng(8)
    d0, p0 = rng.uniform(0.2, 10, 50), rng.uniform(-3.1, 3.1, 50)
    d, p = Interval(d0, d0 + 0.05), Interval(p0, p0 + 0.02)
    enc = enclose_omega(CONTROLLER, d, p)
    for t in np.linspace(0, 1, 7):
        for s in np.linspace(0, 1, 7):
            w = CONTROLLER.omega(d0 + 0.05 * t, p0 + 0.02 * s)
            assert np.all(enc.output.contains(w))


def test_unsupported_systems_raise_a_clear_error() -> None:
    with pytest.raises(UnsupportedSystemError, match="AggMethod 'sum'"):
        check_enclosable(_variant(agg_method="sum"))
    with pytest.raises(UnsupportedSystemError, match="bisector"):
        check_enclosable(_variant(defuzz_method="bisector"))
    out = FIS.outputs[0]
    terms = (Term("g", "gaussmf", (5.0, 0.0)), *out.terms[1:])
    gauss = _variant(outputs=(dataclasses.replace(out, terms=terms),))
    with pytest.raises(UnsupportedSystemError, match="gaussmf"):
        check_enclosable(gauss)
