"""The repair's safety check: the closing distance against a simulated target driving at the
robot, the check's scenarios, the choice among the better designs, the goal's sentence."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fuzzytrack.analysis.repair.goal import safety_goal
from fuzzytrack.analysis.repair.pipeline import FrontPoint, RepairResult, choose
from fuzzytrack.analysis.repair.safety import (
    SAFETY_SCENARIOS,
    SafetyCheck,
    ScenarioSafety,
    closing_distance,
    safety_check,
)
from fuzzytrack.analysis.repair.score import DesignScore
from fuzzytrack.analysis.simulation.pipeline import simulate as simulate_scenario
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.analysis.simulation.targets import Polyline
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.stability.assembly.settings import ReportSettings

CONFIG = default_config()


def _controller(b: float, nu_T: float):
    params = dataclasses.replace(CONFIG.params, b=b, nu_T=nu_T)
    return dataclasses.replace(CONFIG.controller, params=params)


@pytest.mark.parametrize(("b", "nu_T"), [(1.0, 0.5), (0.2, 0.5), (0.5, 0.8)])
def test_a_target_driving_straight_at_the_robot_holds_it_at_the_closing_distance(b, nu_T):
    """The robot faces the target on the x axis (phi = 0 throughout, Omega_F(d, 0) = 0 by the
    rules' mirror symmetry); inside the band the Euler map (20) contracts d - d* by
    1 - T nu_R / b (0.95 at the most here) a period, so after the 40 s left once the robot
    is within b of d_s (about 10 s) the error is below 1e-15 m: what remains is rounding
    of positions of size 100 m, hence 1e-9 m."""
    controller = _controller(b, nu_T)
    target = Polyline(((12.0, 0.0), (-100.0, 0.0)), nu_T)
    run = simulate(controller, target, [0.0, 0.0, 0.0], 60.0)
    settled = run.d[-200:, 0]  # the last 10 s
    expected = CONFIG.params.d_s - b * nu_T / CONFIG.params.nu_R
    assert closing_distance(controller) == pytest.approx(expected, rel=1e-15)
    assert np.abs(settled - expected).max() < 1e-9
    assert np.abs(run.phi[:, 0]).max() < 1e-9  # the robot faced the target all along


def test_no_closing_distance_for_a_speed_output_or_a_target_the_robot_cannot_outrun():
    assert closing_distance(_controller(1.0, 1.0)) == 0.0  # nu_T = nu_R
    slow_wheels = dataclasses.replace(CONFIG.params, wheel_speed_max=4.0)  # r_w 4 = 0.4 m/s
    assert closing_distance(dataclasses.replace(CONFIG.controller, params=slow_wheels)) == 0.0
    assert closing_distance(_controller(8.0, 0.5)) == 0.0  # d_s - b nu_T / nu_R < 0


def test_the_check_runs_the_full_reports_scenarios_and_agrees_with_its_runs():
    full, quick = ReportSettings.full(), ReportSettings.quick()
    assert [(s, noise) for s, noise, _ in SAFETY_SCENARIOS] == [
        ("sudden", 0.0),
        ("spiral", full.noise_levels[-1]),
    ]
    assert full.noise_levels[-1] == quick.noise_levels[-1] == 0.5
    check = safety_check(CONFIG, seed=3)
    assert [s.label for s in check.scenarios] == ["sudden turns", "spiral with 50 % noise"]
    assert check.closing == closing_distance(CONFIG.controller) and check.b == CONFIG.params.b
    # the full report runs the three controllers together: the fuzzy one's runs are the same
    for mine, (scenario, noise, _) in zip(check.scenarios, SAFETY_SCENARIOS, strict=True):
        report = simulate_scenario(
            CONFIG, scenario, controllers="all", starts=full.starts, seed=3, noise=noise
        )
        fuzzy = report.metrics["fuzzy"]
        assert mine.n_runs == full.starts
        assert mine.below == int(fuzzy["safe_distance_violated"].sum())
        assert mine.min_distance == report.aggregates["fuzzy"]["min_distance"]["min_outside"]
    assert check.scenarios[0].below > 0  # the paper's controller breaks d_s in the turns


def _check(b: float, sudden: tuple[int, float], spiral: tuple[int, float]) -> SafetyCheck:
    runs = (
        ScenarioSafety("sudden", "sudden turns", 0.0, 12, *sudden),
        ScenarioSafety("spiral", "spiral with 50 % noise", 0.5, 12, *spiral),
    )
    return SafetyCheck(2.0, b, 2.0 - 0.5 * b, runs, 0.1)


def _point(band: float) -> FrontPoint:
    score = DesignScore(
        "certified", band, 0.5, 2.0, band, 1.0, 0.3, 0.0, 1.0, True, (), 1.0,
    )  # fmt: skip
    return FrontPoint(dataclasses.replace(CONFIG, source=f"band {band}"), score)


ORIGINAL = _check(1.0, (12, 1.58), (3, 1.82))


def test_a_winner_with_worse_safety_is_not_chosen_when_one_no_worse_exists():
    best, second, third = _point(0.1), _point(0.3), _point(0.5)
    worse = _check(0.2, (12, 1.93), (9, 1.56))  # narrowest band, but closer on the spiral
    no_worse = _check(0.4, (12, 1.8), (3, 1.82))
    also = _check(0.6, (12, 1.7), (2, 1.9))
    chosen, check = choose([best, second, third], [worse, no_worse, also], ORIGINAL, "band")
    assert chosen is second and check is no_worse
    assert [s.scenario for s in worse.worse_than(ORIGINAL)] == ["spiral"]
    assert no_worse.worse_than(ORIGINAL) == ()


def test_with_no_winner_no_worse_the_best_is_kept_and_the_goal_says_safety_got_worse():
    best, second = _point(0.1), _point(0.3)
    worse = _check(0.2, (12, 1.93), (9, 1.56))
    also_worse = _check(0.4, (12, 1.5), (3, 1.9))
    chosen, check = choose([second, best], [also_worse, worse], ORIGINAL, "band")
    assert chosen is best and check is worse
    assert choose([], [], ORIGINAL, "band") == (None, None)
    text = safety_goal(ORIGINAL, worse)
    assert text.startswith(
        "Asked also to keep d >= d_s in simulation where the original broke it (the sudden "
        "turns and the spiral with 50 % noise): not achieved."
    )
    assert (
        "No design of the search space can keep it against a target that closes in, as in the "
        "sudden turns: at d = d_s the velocity rule gives V = 0, so the distance rate d' of "
        "(12) is the target's radial velocity alone, and a target closing at nu_T holds the "
        "robot at d_s - b nu_T / nu_R = 1.5 m with the original's b = 1 m and 1.9 m with the "
        "repaired's b = 0.2 m." in text
    )
    assert (
        "Best found, original -> repaired: sudden turns: smallest distance 1.58 m -> 1.93 m, "
        "runs below d_s 12/12 -> 12/12; spiral with 50 % noise: smallest distance 1.82 m -> "
        "1.56 m, runs below d_s 3/12 -> 9/12." in text
    )
    assert text.endswith(
        "Safety got worse in the spiral with 50 % noise: no certified design better on the "
        "objective keeps every smallest distance at least the original's, so the best on the "
        "objective is kept."
    )


def test_safety_kept_where_the_original_broke_it_is_achieved():
    kept = _check(0.2, (0, 2.0), (0, 2.01))
    text = safety_goal(ORIGINAL, kept)
    assert text.startswith(
        "Asked also to keep d >= d_s in simulation where the original broke it (the sudden "
        "turns and the spiral with 50 % noise): achieved (original -> repaired: sudden turns: "
        "smallest distance 1.58 m -> 2 m"
    )
    assert "No design" not in text and "worse" not in text
    partly = safety_goal(ORIGINAL, _check(0.2, (12, 1.9), (0, 2.01)))
    assert ": achieved in the spiral with 50 % noise only. No design of the search" in partly


def test_the_result_carries_both_checks_into_its_goal_and_document():
    point = _point(0.1)
    after = _check(0.2, (12, 1.93), (9, 1.56))
    result = RepairResult(
        CONFIG, point.config, "band", point.score, point.score, False, (point,), 0, 1.0, 1.0,
        {}, None, ORIGINAL, after,
    )  # fmt: skip
    assert result.goal.endswith(safety_goal(ORIGINAL, after))
    doc = result.to_dict()["safety"]
    assert doc["worse"] == ["spiral"]
    assert doc["original"]["closing_distance"] == 1.5 and doc["repaired"]["b"] == 0.2
    assert doc["repaired"]["scenarios"][1] == {
        "scenario": "spiral",
        "label": "spiral with 50 % noise",
        "noise": 0.5,
        "n_runs": 12,
        "below_d_s": 9,
        "min_distance": 1.56,
    }
    unchecked = dataclasses.replace(result, safety_before=None, safety_after=None)
    assert "d >= d_s" not in unchecked.goal and unchecked.to_dict()["safety"]["worse"] == []
