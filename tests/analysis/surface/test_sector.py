"""Tests of fuzzytrack.analysis.surface.sector: k_min/k_max, flagged boxes, Lemma 1 checks, output
range."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.analysis.surface.sector import (
    boxes,
    centroid_denominator,
    continuity,
    fraction,
    largest_boxes,
    lemma1_structure,
    node_cells,
    output_range,
    sector_check,
)
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.rules import rule_from_names
from fuzzytrack.controller.tracking import TrackingController, TrackingParams
from fuzzytrack.controller.variable import Term, Variable


@pytest.fixture(scope="module")
def controller() -> TrackingController:
    return default_config().controller


@pytest.fixture(scope="module")
def analysed(controller):
    d, phi = default_grid(controller, 81, 73)  # 0.25 m, 5 deg
    s = sample_surface(controller, d, phi)
    z = zero_slope(controller, d)
    return s, z, gain_grid(s, z)


def step_controller() -> TrackingController:
    """'left' membership jumps from 0 to 1 at phi = 30 deg: a discontinuous fuzzy map."""
    d = Variable("d", 0, 20, (Term("any", "trapmf", (0, 0, 20, 20)),))
    phi = Variable(
        "phi",
        -180,
        180,
        (
            Term("ahead", "trapmf", (-180, -180, 30, 30)),
            Term("left", "trapmf", (30, 30, 180, 180)),
        ),
    )
    out = Variable(
        "steer", -45, 45, (Term("z", "trimf", (-15, 0, 15)), Term("l", "trimf", (0, 15, 30)))
    )
    rules = tuple(
        rule_from_names({"d": "any", "phi": a}, {"steer": s}, (d, phi), (out,))
        for a, s in (("ahead", "z"), ("left", "l"))
    )
    return TrackingController(Mamdani((d, phi), (out,), rules), TrackingParams(), "deg")


def covered(bxs, d, phi):
    """Nodes whose cell centre lies in some box, and the number of boxes covering it."""
    d_lo, d_hi = node_cells(d)
    p_lo, p_hi = node_cells(phi)
    cd, cp = np.meshgrid(0.5 * (d_lo + d_hi), 0.5 * (p_lo + p_hi), indexing="ij")
    count = np.zeros(cd.shape, dtype=int)
    for b in bxs:
        count += (cd >= b["d"][0]) & (cd <= b["d"][1]) & (cp >= b["phi"][0]) & (cp <= b["phi"][1])
    return count


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_boxes_cover_exactly_the_flagged_cells(seed):
    rng = np.random.default_rng(seed)
    d = np.sort(rng.uniform(0, 20, 17))
    phi = np.sort(rng.uniform(-3, 3, 23))
    mask = rng.random((17, 23)) < 0.4
    mask[3:9, 5:15] = True  # a block, to exercise merging
    bxs = boxes(mask, d, phi)
    count = covered(bxs, d, phi)
    np.testing.assert_array_equal(count, mask.astype(int))  # exact cover, no overlap
    area = sum((b["d"][1] - b["d"][0]) * (b["phi"][1] - b["phi"][0]) for b in bxs)
    assert area / ((d[-1] - d[0]) * (phi[-1] - phi[0])) == pytest.approx(fraction(mask, d, phi))
    assert len(bxs) < mask.sum()


def test_boxes_of_empty_and_full_masks():
    d, phi = np.linspace(0, 1, 4), np.linspace(-1, 1, 5)
    assert boxes(np.zeros((4, 5), bool), d, phi) == []
    assert boxes(np.ones((4, 5), bool), d, phi) == [{"d": [0.0, 1.0], "phi": [-1.0, 1.0]}]


def test_paper_controller_k_is_zero_in_the_far_front_sector(analysed):
    s, z, k = analysed
    sc = sector_check(s, k, z)
    D, P = s.mesh()
    # far (d >= 3.5 m) and |phi| <= 45 deg: far/rf, far/f, far/lf all command z.
    far_front = (D >= 3.5) & (np.abs(P) <= math.radians(45) + 1e-12)
    assert (k[far_front] == 0).all()
    np.testing.assert_array_equal(sc.flagged, far_front)
    assert sc.k_min == 0.0 and not sc.holds_everywhere
    assert sc.k_max == pytest.approx(4 / 3, rel=1e-9)  # k(1.25, 0): z cut at 1/2
    assert sc.k_max_at[0] == 1.25
    assert len(sc.violations) == 1
    (box,) = sc.violations
    assert box["d"][1] == 20.0 and box["d"][0] < 3.5
    assert box["phi"] == pytest.approx([-box["phi"][1], box["phi"][1]])


def test_user_bound_grows_the_flagged_set(analysed):
    s, z, k = analysed
    low, high = sector_check(s, k, z, 0.0), sector_check(s, k, z, 0.5)
    assert (high.flagged >= low.flagged).all() and high.fraction > low.fraction
    assert (~(k[high.flagged] > 0.5)).all() and (k[~high.flagged] > 0.5).all()


def test_zero_line_is_checked_when_the_grid_has_no_phi_zero(controller):
    d = np.linspace(1.0, 10.0, 10)
    phi = np.linspace(-3.0, 3.0, 10)  # no phi = 0 node
    s = sample_surface(controller, d, phi)
    z = zero_slope(controller, d)
    sc = sector_check(s, gain_grid(s, z), z)
    line = [b for b in sc.violations if b["phi"] == [0.0, 0.0]]
    assert line and line[0]["d"][1] == 10.0
    np.testing.assert_array_equal(sc.flagged_zero_line, d >= 3.5)


def test_lemma1_structure_flags_a_step_membership(controller):
    ok = lemma1_structure(controller.fis)
    assert all(c["holds"] for c in ok.values())
    bad = lemma1_structure(step_controller().fis)
    assert not bad["1"]["holds"] and "phi.ahead jumps at 30" in bad["1"]["detail"]


def test_centroid_denominator_finds_dead_nodes(analysed):
    s, _, _ = analysed
    assert centroid_denominator(s)["holds"]
    d = Variable("d", 0, 20, (Term("near", "trimf", (0, 0, 8)),))
    phi = Variable("phi", -180, 180, (Term("any", "trapmf", (-180, -180, 180, 180)),))
    out = Variable("steer", -45, 45, (Term("z", "trimf", (-15, 0, 15)),))
    rule = rule_from_names({"d": "near", "phi": "any"}, {"steer": "z"}, (d, phi), (out,))
    ctl = TrackingController(Mamdani((d, phi), (out,), (rule,)), TrackingParams(), "deg")
    dead = centroid_denominator(sample_surface(ctl, np.array([1.0, 9.0]), np.array([0.0, 1.0])))
    assert not dead["holds"] and dead["n_not_fired"] == 2 and dead["min_area"] == 0.0


def test_continuity_of_the_paper_surface_and_its_wrap_jump(controller, analysed):
    s, _, _ = analysed
    c = continuity(controller, s)
    assert c.holds and c.residual_jump < 1e-8
    assert c.lipschitz_phi > 0 and c.lipschitz_d > 0
    # phi = +pi and -pi are the same direction, but Omega_F is +-K * 100/3 deg there.
    assert c.wrap_jump == pytest.approx(2 * 2 * math.radians(100 / 3), rel=1e-12)


def test_continuity_finds_a_jump_where_it_is():
    ctl = step_controller()
    d, phi = np.linspace(0, 20, 5), np.linspace(-math.pi, math.pi, 37)
    c = continuity(ctl, sample_surface(ctl, d, phi))
    assert not c.holds
    spots = np.array(c.discontinuities)
    np.testing.assert_allclose(spots[:, 1], math.radians(30), atol=1e-7)
    assert (spots[:, 2] > 0.1).all()


def test_output_range_of_the_paper_controller(controller, analysed):
    s, _, _ = analysed
    r = output_range(s, controller)
    assert r["max_abs_omega"] == pytest.approx(2 * math.radians(100 / 3), rel=1e-12)
    assert r["range_limit"] == pytest.approx(2 * math.radians(45), rel=1e-12)
    assert r["ratio"] == pytest.approx(100 / 3 / 45, rel=1e-12)


def test_largest_boxes_orders_by_area_and_limits():
    small = {"d": [0.0, 1.0], "phi": [0.0, 0.1]}
    large = {"d": [0.0, 2.0], "phi": [0.0, 0.5]}
    line = {"d": [0.0, 5.0], "phi": [0.2, 0.2]}
    assert largest_boxes([small, line, large]) == [large, small, line]
    assert largest_boxes([small, line, large], 1) == [large]
    assert largest_boxes([], 3) == []
