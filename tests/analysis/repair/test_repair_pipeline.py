"""repair(): the paper's controller is repaired with a certificate; bounds that allow
nothing better say so; a user's .fis; the search's loss and front."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions.pipeline import find_region
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.repair.pipeline import (
    FrontPoint,
    RepairResult,
    better,
    certified_front,
    repair,
)
from fuzzytrack.analysis.repair.score import DesignScore
from fuzzytrack.analysis.repair.search import Trial, loss, pareto
from fuzzytrack.analysis.repair.space import Design
from fuzzytrack.controller.config import default_config, load_fis_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.fis import format_fis
from fuzzytrack.controller.tracking import TrackingController
from sugeno_systems import paper_like

CONFIG = default_config()
#: The certified tier with the quick settings, and boxes fine enough for the paper's
#: controller to have a certified region (1/128 rather than 1/64), so that the tests
#: run in seconds.
QUICK = RegionSettings.quick(min_width=(1.0 / 128.0, 1.0 / 128.0))


def certified_band(config) -> float | None:
    region = find_region(config, QUICK, tier="certified").region.as_dict()
    band = region["distance_band"]
    return None if band is None else band["distance_error"]


@pytest.fixture(scope="module")
def repaired() -> RepairResult:
    return repair(CONFIG, budget=4.0, settings=QUICK)


def test_the_paper_controller_is_repaired_with_a_certified_narrower_band(repaired):
    assert repaired.improved
    assert repaired.after.tier == repaired.before.tier == "certified"
    assert repaired.after.feasible and repaired.after.k_min > 0
    assert repaired.after.dead_zone == 0.0 and repaired.before.dead_zone > 0.2
    assert not repaired.before.feasible  # the dead zone: k = 0 on a fifth of the domain
    # independently of the result's own numbers: the region analysis of the repaired
    after = certified_band(repaired.repaired)
    assert after is not None and repaired.before.band is not None
    assert after < repaired.before.band
    assert math.isclose(after, repaired.after.band, rel_tol=1e-12)
    objective = repaired.goal.split(" Asked also")[0]  # then the safe distance's sentences
    assert "everywhere: achieved" in objective and "not achieved" not in objective
    # k >= k_lo interval-certified outside the strip about phi = 0, and the goal says so
    assert repaired.after.k_certified and not repaired.before.k_certified
    assert "proven by interval branch and bound at every bearing more than" in objective


def test_the_repair_changes_the_dead_zone_rules_and_keeps_the_mirror(repaired):
    fis = repaired.repaired.fis
    far_rf = next(r for r in fis.rules if r.antecedent == (3, 3))
    far_lf = next(r for r in fis.rules if r.antecedent == (3, 5))
    steer = fis.outputs[0].terms
    assert steer[far_rf.consequent[0] - 1].name in ("vr", "r")
    assert steer[far_lf.consequent[0] - 1].name in ("vl", "l")
    d, phi = np.meshgrid(np.linspace(0.3, 19.0, 30), np.linspace(0.01, 3.1, 30))
    omega = repaired.repaired.controller.omega
    assert np.allclose(omega(d, -phi), -omega(d, phi), rtol=0, atol=1e-12)


def test_the_result_records_the_search(repaired):
    assert repaired.evaluations > 5 and repaired.throughput > 0
    assert {
        "space",
        "original_sampled",
        "rules",
        "continuous",
        "original_certified",
        "waiting",
        "certify",
        "original_safety",
        "safety",
    } <= set(repaired.timings)
    beside = ("original_certified", "original_safety")  # the original's ran alongside
    steps = {k: v for k, v in repaired.timings.items() if k not in beside}
    assert repaired.seconds >= sum(steps.values()) - 1e-9
    assert repaired.front[0].config is CONFIG
    assert any(p.config is repaired.repaired for p in repaired.front)
    assert repaired.space.to_dict()["rules"][0]["label"] == "(far, rf) + (far, lf)"
    for p in repaired.front[1:]:
        assert p.score.feasible and p.score.tier == "certified"


def test_both_controllers_are_checked_for_the_safe_distance_and_the_choice_says_so(repaired):
    before, after = repaired.safety
    assert before.b == CONFIG.params.b and after.b == repaired.repaired.params.b
    assert [s.scenario for s in before.scenarios] == [s.scenario for s in after.scenarios]
    assert before.broken  # the paper's controller goes below d_s in the sudden turns
    worse = after.worse_than(before)
    assert repaired.safety_worse == worse
    assert ("Safety got worse" in repaired.goal) == bool(worse)
    assert "Asked also to keep d >= d_s in simulation where the original broke it" in (
        repaired.goal
    )


def test_the_front_figure(repaired):
    from matplotlib.figure import Figure

    fig = repaired.plot()
    assert isinstance(fig, Figure)
    labels = [t.get_text() for t in fig.axes[0].texts]
    assert labels == ["original", "repaired"]


def test_the_document(repaired):
    pytest.importorskip("fuzzytrack.analysis.repair.changes")
    doc = repaired.to_dict()
    assert doc["improved"] is True and doc["before"]["tier"] == "certified"
    assert doc["changes"]


def test_bounds_that_allow_nothing_better_say_so():
    fixed = {"rules": "none", "breakpoints": "none", "K_omega": [2.0, 2.0], "b": [1.0, 1.0]}
    config = dataclasses.replace(CONFIG, repair=fixed)
    result = repair(config, budget=30.0, settings=QUICK)
    assert result.space.is_empty
    assert not result.improved and result.repaired is config
    assert result.after == result.before
    assert "not achieved within the bounds" in result.goal
    assert result.safety_after is result.safety_before and not result.safety_worse
    assert result.front == (result.front[0],) and result.front[0].config is config


def test_an_unknown_objective_or_a_negative_budget_is_refused():
    with pytest.raises(ConfigError, match="objective must be one of band, roa, effort"):
        repair(CONFIG, objective="speed")
    with pytest.raises(ConfigError, match="budget = -1 s"):
        repair(CONFIG, budget=-1.0)


def test_a_sugeno_system_or_one_the_certified_tier_cannot_bound_is_refused():
    sugeno = TrackingController(paper_like(1), CONFIG.params, "deg")
    with pytest.raises(ConfigError, match=r"Mamdani system's rules .* Sugeno system"):
        repair(dataclasses.replace(CONFIG, controller=sugeno), budget=1.0)
    bisector = dataclasses.replace(CONFIG.fis, defuzz_method="bisector")
    controller = dataclasses.replace(CONFIG.controller, fis=bisector)
    with pytest.raises(ConfigError, match=r"interval tier, which cannot bound .*bisector"):
        repair(dataclasses.replace(CONFIG, controller=controller), budget=1.0)


def test_a_real_fis_from_the_corpus_is_searched_and_its_result_is_consistent():
    config = load_fis_config("tests/corpus/ihcenebenaicha_goal_v5.fis")
    result = repair(config, budget=1.0, settings=QUICK)
    assert result.space.breakpoints and [g.name for g in result.space.gains] == ["K_omega"]
    assert result.evaluations >= 0
    if result.improved:
        assert better(result.after, result.before, "band")
    else:
        assert result.repaired is config and "not achieved" in result.goal
        assert format_fis(result.repaired.fis) == format_fis(config.fis)


def test_a_real_tracking_controller_with_the_velocity_rule_gets_a_narrower_certified_band():
    """A target-seeking controller from outside (bearing 't' in rad, turn rate 'w' in
    rad/s, no mirror symmetry), its speed output replaced by the velocity rule: a region
    exists, and the repair narrows its certified band (checked by the region analysis of
    the repaired controller, not only by the result's own numbers)."""
    config = load_fis_config("tests/corpus/wentaobi_ts.fis", roles={"speed": "none"})
    result = repair(config, budget=6.0, settings=QUICK)
    assert not result.space.mirrored and "v" not in {b.variable for b in result.space.breakpoints}
    assert result.improved and result.after.k_certified
    after = certified_band(result.repaired)
    assert after is not None and result.before.band is not None
    assert after < result.before.band
    assert math.isclose(after, result.after.band, rel_tol=1e-12)
    # the file's own wiring is kept: the repaired controller still steers by 'w' in rad/s
    wiring = result.repaired.controller.wiring
    assert (wiring.steer_kind, wiring.speed) == ("turn_rate", None)


def _score(band, area, effort, feasible=True, k_min=0.3, dead=0.0):
    return DesignScore(
        "sampled", band, 0.5, area, band, 1.0, k_min, dead, effort, feasible,
        () if feasible else ("k_min = 0 1/s is below k_lo = 0.05 1/s",), 10.0,
    )  # fmt: skip


def test_every_feasible_design_comes_before_every_infeasible_one():
    good = _score(5.0, 0.1, 3.0)
    bad = _score(0.1, 9.0, 0.1, feasible=False, k_min=0.0, dead=0.2)
    for objective in ("band", "roa", "effort"):
        assert loss(good, objective, 6.0, 0.05, 20.0) < loss(bad, objective, 6.0, 0.05, 20.0)
    # a deeper violation costs more
    worse = _score(0.1, 9.0, 0.1, feasible=False, k_min=-1.0, dead=0.4)
    assert loss(bad, "band", None, 0.05, 20.0) < loss(worse, "band", None, 0.05, 20.0)


def test_effort_may_not_widen_the_band():
    narrow = _score(0.5, 1.0, 0.9)
    wide = _score(0.8, 1.0, 0.8)
    assert loss(narrow, "effort", 0.6, 0.05, 20.0) < loss(wide, "effort", 0.6, 0.05, 20.0)
    assert better(narrow, _score(0.6, 1.0, 1.0), "effort")
    assert not better(narrow, _score(0.6, 1.0, 0.5), "effort")  # more effort
    assert better(narrow, _score(0.6, 1.0, 0.5, feasible=False), "effort")  # a repair
    assert not better(wide, _score(0.6, 1.0, 1.0), "effort")  # a wider band


def test_the_pareto_front_keeps_only_undominated_feasible_designs():
    scores = [
        _score(0.5, 2.0, 1.0),  # front
        _score(0.6, 3.0, 1.0),  # front (larger region)
        _score(0.6, 2.0, 1.0),  # dominated by the first
        _score(0.7, 2.5, 0.5),  # front (least effort)
        _score(0.1, 9.0, 0.1, feasible=False),
    ]
    trials = [Trial(Design((i,), ()), None, s, 0.0) for i, s in enumerate(scores)]
    kept = [t.design.choices[0] for t in pareto(trials, 6)]
    assert kept == [0, 1, 3]
    assert len(pareto(trials, 2)) == 2


def test_the_certified_front_keeps_the_original_and_the_undominated_feasible_points():
    scores = [
        _score(1.0, 2.0, 0.7, feasible=False),  # the original: always kept
        _score(0.5, 3.0, 1.0),
        _score(0.5, 2.5, 1.0),  # dominated by the one before
        _score(0.6, 2.0, 0.8),
        _score(0.1, 9.0, 0.1, feasible=False),  # infeasible: left out
    ]
    configs = [dataclasses.replace(CONFIG, source=f"design {i}") for i in range(len(scores))]
    points = [FrontPoint(c, s) for c, s in zip(configs, scores, strict=True)]
    kept = [p.config.source for p in certified_front(points)]
    assert kept == ["design 0", "design 1", "design 3"]
