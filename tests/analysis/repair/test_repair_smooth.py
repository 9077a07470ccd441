"""The smooth Mamdani model, IPOPT on its proxy, and the continuous search around it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.repair import search as S
from fuzzytrack.analysis.repair import smooth as M
from fuzzytrack.analysis.repair.score import sampled_score, score_grid, surface_of
from fuzzytrack.analysis.repair.space import Design, apply_design, repair_space
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError

CONFIG = default_config()
GRID = score_grid(CONFIG)
SPACE = repair_space(CONFIG, surface_of(CONFIG.controller, GRID))
ORIGINAL = SPACE.original()
#: A coarse score grid (every knot of the paper's sets still a node) for the searches.
COARSE = score_grid(CONFIG, RegionSettings.quick(grid=(0.25, 9.0), lambdas=(0.05, 5.0, 5)))
#: The stated largest error of the model on the paper's controller, a share of the
#: largest |Omega_F| of the design (module docstring of the smooth model: 4 % to 5 %).
STATED_ERROR = 0.06


def middle(choices: tuple[int, ...]) -> Design:
    """Every coordinate at the middle of its bounds."""
    return Design(choices, tuple(0.5 * (SPACE.lower + SPACE.upper)))


def feasible_choices() -> tuple[int, ...]:
    """The rule choices of the rule search (which remove the paper's dead zone)."""
    evaluator = S.Evaluator(CONFIG, SPACE, COARSE, "band", math.inf)
    return S.rule_search(evaluator, ORIGINAL).choices


def test_the_smooth_model_matches_the_engine_on_the_default_and_a_changed_design():
    changed = middle(tuple((g.current + 1) % len(g.options) for g in SPACE.rules))
    for design in (ORIGINAL, changed):
        model = M.smooth_model(CONFIG, SPACE, GRID, design.choices, stride=M.IPOPT_STRIDE)
        error = M.model_error(model, CONFIG, SPACE, design)
        exact = surface_of(apply_design(CONFIG, SPACE, design).controller, GRID).omega
        assert error < STATED_ERROR * np.nanmax(np.abs(exact))
        # and it converges to the engine as the temperature falls
        finer = M.smooth_model(
            CONFIG, SPACE, GRID, design.choices, M.TEMPERATURE / 4, stride=M.IPOPT_STRIDE
        )
        assert M.model_error(finer, CONFIG, SPACE, design) < 0.5 * error


def test_the_model_is_odd_in_phi_where_the_space_keeps_the_mirror():
    model = M.smooth_model(CONFIG, SPACE, GRID, ORIGINAL.choices, stride=M.IPOPT_STRIDE)
    omega = model.omega(np.asarray(ORIGINAL.x))
    assert GRID.mirrored and model.phi[0] == 0.0
    assert np.max(np.abs(omega[:, 0])) < 1e-12


def test_a_model_for_other_rule_choices_is_refused_for_a_design():
    model = M.smooth_model(CONFIG, SPACE, GRID, ORIGINAL.choices, stride=M.IPOPT_STRIDE)
    other = middle(tuple((g.current + 1) % len(g.options) for g in SPACE.rules))
    with pytest.raises(ConfigError, match="rule choices"):
        M.model_error(model, CONFIG, SPACE, other)


def test_an_unsupported_system_is_named_and_refused():
    fis = dataclasses.replace(CONFIG.fis, defuzz_method="bisector")
    controller = dataclasses.replace(CONFIG.controller, fis=fis)
    config = dataclasses.replace(CONFIG, controller=controller)
    assert "centroid" in M.smooth_unavailable(config)
    assert M.smooth_unavailable(CONFIG) is None
    with pytest.raises(ConfigError, match="centroid"):
        M.smooth_model(config, SPACE, GRID, ORIGINAL.choices)


def test_ipopt_returns_designs_feasible_by_the_exact_engine_on_a_small_problem():
    config = dataclasses.replace(CONFIG, repair={"breakpoints": ["dtheta"], "b": [1.0, 1.0]})
    space = repair_space(config, surface_of(config.controller, GRID))
    start = Design(feasible_choices(), space.original().x)
    runs = M.ipopt_designs(config, space, GRID, "band", start, 1.0, math.inf, 120.0, seed=1)
    assert len(runs) == 1 + M.RANDOM_STARTS
    solved = [r for r in runs if r.status == "Solve_Succeeded"]
    assert solved
    for run in solved:
        assert run.design.choices == start.choices
        x = np.asarray(run.design.x)
        assert np.all((x >= space.lower) & (x <= space.upper))
        assert x[~space.free].tolist() == np.asarray(start.x)[~space.free].tolist()
        score = sampled_score(
            apply_design(config, space, run.design), GRID, "band", space.k_lo,
            space.max_wheel_speed,
        )  # fmt: skip
        assert score.k_min >= space.k_lo
        assert score.peak_wheel_speed <= space.max_wheel_speed


def gains_only(budget: float) -> tuple[S.Evaluator, Design]:
    """An evaluator of the space of the gains alone (the rule search's choices), started."""
    space = dataclasses.replace(SPACE, breakpoints=())
    evaluator = S.Evaluator(CONFIG, space, COARSE, "band", math.inf)
    start = Design(feasible_choices(), tuple(g.value for g in space.gains))
    evaluator.evaluate(start)
    evaluator.start(budget)
    return evaluator, start


def test_the_search_with_the_stage_stops_at_the_deadline(monkeypatch):
    evaluator, start = gains_only(0.0)
    assert S.continuous_search(evaluator, start) == start
    assert evaluator.evaluations == 1  # nothing scored after the deadline
    assert evaluator.notes == ["IPOPT stage not run: Powell used all the time"]

    late = Design(start.choices, tuple(0.5 * (SPACE.lower + SPACE.upper)[-2:]))

    def spends_the_time(config, space, grid, objective, start, lam, level, seconds, seed):
        evaluator.deadline = -math.inf  # IPOPT used the time left
        return [M.IpoptRun(late, "Solve_Succeeded", 0.5, 3, seconds)]

    evaluator, start = gains_only(600.0)
    monkeypatch.setattr(M, "ipopt_designs", spends_the_time)
    best = S.continuous_search(evaluator, start)
    assert all(t.design != late for t in evaluator.trials)  # it came too late to be scored
    assert best == evaluator.best().design


def test_the_stage_only_adds_designs_after_powell(monkeypatch):
    monkeypatch.setattr(M, "MAX_ITER", 20)  # the order of the designs is what is tested
    without, start = gains_only(600.0)
    S.continuous_search(without, start, smooth=False)
    with_stage, _ = gains_only(600.0)
    S.continuous_search(with_stage, start)
    n = without.evaluations
    assert [t.design for t in with_stage.trials[:n]] == [t.design for t in without.trials]
    assert with_stage.evaluations > n  # IPOPT's designs were scored
    assert with_stage.best().loss <= without.best().loss
    assert len(with_stage.notes) == 1 and with_stage.notes[0].startswith("IPOPT stage: 3 run(s)")


def test_a_failing_stage_leaves_powell_alone_and_says_so(monkeypatch):
    def fails(*args, **kwargs):
        raise RuntimeError("Error in Function::call for 'repair'")

    monkeypatch.setattr(M, "ipopt_designs", fails)
    evaluator, start = gains_only(600.0)
    best = S.continuous_search(evaluator, start)
    assert any("failed" in n and "Powell alone" in n for n in evaluator.notes)
    assert evaluator.evaluations > 2  # Powell searched
    assert evaluator.evaluate(best).loss <= evaluator.evaluate(start).loss
