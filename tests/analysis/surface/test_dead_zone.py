"""Tests of fuzzytrack.analysis.surface.dead_zone: the share where k = 0, from the rules."""

from __future__ import annotations

import math

import pytest
from fuzzytrack.analysis.surface.dead_zone import (
    RuleCells,
    dead_zone,
    rule_cells,
    zero_centred,
)
from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope
from fuzzytrack.analysis.surface.pipeline import check_gains
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.analysis.surface.sector import sector_check
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.rules import rule_from_names
from fuzzytrack.controller.tracking import TrackingController, TrackingParams
from fuzzytrack.controller.variable import Term, Variable


def zone_of(ctl: TrackingController, grid: tuple[int, int], bound: float = 0.0):
    s = sample_surface(ctl, *default_grid(ctl, *grid))
    sc = sector_check(s, gain_grid(s, zero_slope(ctl, s.d)), zero_slope(ctl, s.d), bound)
    return dead_zone(ctl, s, sc.flagged, sc.violations, bound), sc


def paper_share(ctl: TrackingController) -> float:
    """d in [3.5, 20] m (of [0, 20]) x |phi| < 45 deg (of 360 deg), from the rule base:
    there only 'far' and the front terms fire, and their rules conclude 'z'."""
    fis = ctl.fis
    d_var, phi_var = fis.inputs
    far = d_var.terms[d_var.term_index("far")].params
    front = phi_var.terms[phi_var.term_index("f")].params
    return (d_var.hi - far[1]) * (front[2] - front[0]) / ((d_var.hi - d_var.lo) * 360.0)


@pytest.mark.parametrize("grid", [(101, 181), (201, 361), (40, 70)])
def test_the_papers_dead_zone_is_exact_and_independent_of_the_grid(grid) -> None:
    ctl = default_config().controller
    zone, sc = zone_of(ctl, grid)
    assert paper_share(ctl) == pytest.approx(16.5 * 90 / (20 * 360), rel=1e-15)
    assert zone.exact and zone.share == pytest.approx(paper_share(ctl), rel=1e-12)
    assert zone.boxes == [{"d": [3.5, 20.0], "phi": [-math.pi / 4, math.pi / 4]}]
    assert zone.grid == grid and zone.grid_share == sc.fraction
    assert "exact" in zone.method and f"{grid[0]} x {grid[1]}" in zone.method


def test_the_documents_fraction_is_the_exact_share() -> None:
    config = default_config()
    doc = check_gains(config, grid=(21, 37), overlap=False).to_dict()
    assert doc["sector_violation_fraction"] == doc["dead_zone"]["share"]
    assert doc["sector_violation_fraction"] == pytest.approx(paper_share(config.controller))
    assert doc["dead_zone"]["exact"] and doc["sector_violations"] == doc["dead_zone"]["boxes"]
    # the grid's own share is a different number, kept under its own name
    assert doc["dead_zone"]["grid_share"] != doc["sector_violation_fraction"]


def test_another_bound_is_sampled_with_its_grid_named() -> None:
    zone, sc = zone_of(default_config().controller, (41, 73), bound=0.5)
    assert not zone.exact and zone.share == sc.fraction == zone.grid_share
    assert "41 x 73 grid" in zone.method and "k <= 0.5" in zone.method


def skewed_controller(zero_term: tuple[float, float, float]) -> TrackingController:
    """Far and ahead steer by the term 'z' = trimf(zero_term); elsewhere to the left."""
    d = Variable(
        "d", 0, 20, (Term("near", "trapmf", (0, 0, 2, 4)), Term("far", "trapmf", (2, 4, 20, 20)))
    )
    phi = Variable(
        "phi",
        -180,
        180,
        (
            Term("right", "trapmf", (-180, -180, -60, 0)),
            Term("ahead", "trimf", (-60, 0, 60)),
            Term("left", "trapmf", (0, 60, 180, 180)),
        ),
    )
    out = Variable(
        "steer",
        -45,
        45,
        (
            Term("r", "trimf", (-30, -15, 0)),
            Term("z", "trimf", zero_term),
            Term("l", "trimf", (0, 15, 30)),
        ),
    )
    table = [("near", "right", "r"), ("near", "ahead", "z"), ("near", "left", "l")]
    table += [("far", "right", "r"), ("far", "ahead", "z"), ("far", "left", "l")]
    rules = tuple(
        rule_from_names({"d": a, "phi": b}, {"steer": s}, (d, phi), (out,)) for a, b, s in table
    )
    return TrackingController(Mamdani((d, phi), (out,), rules), TrackingParams(), "deg")


def test_zero_centred_terms() -> None:
    out = Variable("o", -45, 45, (Term("z", "trimf", (-15, 0, 15)),))
    assert zero_centred(Term("z", "trimf", (-15, 0, 15)), out)
    assert not zero_centred(Term("z", "trimf", (-10, 0, 15)), out)
    assert not zero_centred(Term("g", "gaussmf", (5, 0)), out)
    narrow = Variable("o", -10, 45, (Term("z", "trimf", (-15, 0, 15)),))
    assert not zero_centred(Term("z", "trimf", (-15, 0, 15)), narrow)


def test_a_skewed_zero_term_has_no_dead_zone() -> None:
    cells = rule_cells(skewed_controller((-15, 0, 15)), (0, 20), (-math.pi, math.pi))
    assert isinstance(cells, RuleCells)
    # 'ahead' always fires with 'right' or 'left' beside it: no cell is dead
    assert not cells.dead.any()
    zone, _ = zone_of(skewed_controller((-15, 0, 15)), (41, 73))
    assert zone.exact and zone.share == 0.0 and zone.boxes == []


def test_a_dead_cell_appears_where_only_zero_rules_fire() -> None:
    ctl = skewed_controller((-15, 0, 15))
    fis = ctl.fis
    d = fis.inputs[0]
    # 'right' and 'left' stop short of 'ahead''s peak region: |phi| < 30 deg fires 'ahead' only
    phi2 = Variable(
        "phi",
        -180,
        180,
        (
            Term("right", "trapmf", (-180, -180, -60, -30)),
            Term("ahead", "trimf", (-60, 0, 60)),
            Term("left", "trapmf", (30, 60, 180, 180)),
        ),
    )
    rules = fis.rules
    ctl2 = TrackingController(Mamdani((d, phi2), fis.outputs, rules), TrackingParams(), "deg")
    zone, _ = zone_of(ctl2, (41, 73))
    assert zone.exact
    assert zone.share == pytest.approx(60 / 360)
    assert zone.boxes == [{"d": [0.0, 20.0], "phi": [-math.pi / 6, math.pi / 6]}]
    # an off-centre 'z' steers left there: k < 0 for phi < 0, a set the rule cells
    # (which know only k = 0) do not decide, so the share is the grid's
    skew = Variable(
        "steer",
        -45,
        45,
        (fis.outputs[0].terms[0], Term("z", "trimf", (-10, 0, 15)), fis.outputs[0].terms[2]),
    )
    ctl3 = TrackingController(Mamdani((d, phi2), (skew,), rules), TrackingParams(), "deg")
    zone3, sc3 = zone_of(ctl3, (41, 73))
    assert not zone3.exact and "differs from the rule cells" in zone3.method
    assert zone3.share == sc3.fraction > 0 and zone3.boxes == sc3.violations


def test_a_non_linear_input_term_is_left_to_the_grid() -> None:
    d = Variable("d", 0, 20, (Term("any", "gaussmf", (10, 10)),))
    phi = Variable("phi", -180, 180, (Term("all", "trapmf", (-180, -180, 180, 180)),))
    out = Variable("steer", -45, 45, (Term("z", "trimf", (-15, 0, 15)),))
    rules = (rule_from_names({"d": "any", "phi": "all"}, {"steer": "z"}, (d, phi), (out,)),)
    ctl = TrackingController(Mamdani((d, phi), (out,), rules), TrackingParams(), "deg")
    assert rule_cells(ctl, (0, 20), (-math.pi, math.pi)) == (
        "an input term is not piecewise linear"
    )
    zone, sc = zone_of(ctl, (11, 19))
    assert not zone.exact and zone.share == sc.fraction == 1.0
    assert "11 x 19 grid" in zone.method
