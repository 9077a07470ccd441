"""Tests of fuzzytrack.analysis.simulation.pipeline: one scenario as one typed result."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.baselines import make_controllers
from fuzzytrack.analysis.simulation.metrics import METRICS, aggregate
from fuzzytrack.analysis.simulation.names import CONTROLLERS, SCENARIOS
from fuzzytrack.analysis.simulation.pipeline import (
    COMPARE_COLUMNS,
    SimulationResult,
    aggregate_runs,
    check_batch,
    compare_rows,
    simulate,
)
from fuzzytrack.analysis.simulation.scenarios import SCENARIOS as SCENARIO_NAMES
from fuzzytrack.analysis.simulation.simulate import Trajectories
from fuzzytrack.controller.config import resolve_config
from fuzzytrack.controller.errors import ConfigError
from matplotlib.figure import Figure

DURATION = 1.5
N_STARTS = 5


@pytest.fixture(scope="module")
def config():
    return resolve_config(None, None)


@pytest.fixture(scope="module")
def result(config) -> SimulationResult:
    return simulate(
        config,
        "circle",
        controllers="all",
        starts=N_STARTS,
        duration=DURATION,
        seed=2,
        noise=0.2,
        progress=False,
    )


def test_names_are_defined_once():
    assert SCENARIO_NAMES is SCENARIOS
    assert SCENARIOS == ("stationary", "circle", "sudden", "spiral")
    assert CONTROLLERS == ("fuzzy", "proportional", "aicardi")


def test_time_histories_have_the_documented_shapes(result, config):
    K = int(np.ceil(DURATION / config.params.T))
    assert result.selection == "all" and result.controllers == CONTROLLERS
    assert set(result.trajectories) == set(CONTROLLERS)
    assert result.scenario.starts.shape == (N_STARTS, 3)
    assert len(result.scenario.labels) == N_STARTS
    for traj in result.trajectories.values():
        assert isinstance(traj, Trajectories)
        assert traj.t.shape == (K + 1,)
        assert traj.state.shape == (K + 1, N_STARTS, 3)
        assert traj.d.shape == traj.phi.shape == (K + 1, N_STARTS)
        assert traj.V.shape == traj.Omega.shape == (K, N_STARTS)
        np.testing.assert_array_equal(traj.state[0], result.scenario.starts)
    # The same noise realisation for every controller.
    first = result.trajectories["fuzzy"]
    for traj in result.trajectories.values():
        np.testing.assert_array_equal(traj.d[0], first.d[0])


def test_metrics_and_aggregates(result):
    for name in CONTROLLERS:
        metrics = result.metrics[name]
        for metric in METRICS:
            assert np.shape(metrics[metric]) == (N_STARTS,)
        agg = result.aggregates[name]
        assert agg == aggregate_runs(metrics)
        plain = aggregate(metrics)
        assert set(agg) == set(plain) and agg["n_runs"] == N_STARTS
        assert "min_outside" in agg["min_distance"]
    rows = result.compare()
    assert rows == compare_rows(result.aggregates)
    assert [row["controller"] for row in rows] == list(CONTROLLERS)
    for metric, stat, _, _ in COMPARE_COLUMNS:
        assert f"{stat}_{metric}" in rows[0]
    assert result.baseline_gains["proportional"]["k"] > 0
    assert "fuzzy" not in result.baseline_gains


def test_min_outside_is_the_closest_approach_of_the_outside_starts():
    metrics = {
        "min_distance": np.array([0.5, 1.5, 1.2]),
        "started_inside": np.array([True, False, False]),
    }
    metrics |= {m: np.zeros(3) for m in METRICS if m not in metrics}
    metrics["safe_distance_violated"] = np.zeros(3, dtype=bool)
    metrics["convergence"] = np.array(["settled"] * 3)
    assert aggregate_runs(metrics)["min_distance"]["min_outside"] == 1.2
    metrics["started_inside"] = np.ones(3, dtype=bool)
    assert aggregate_runs(metrics)["min_distance"]["min_outside"] is None


def test_to_dict_is_strict_json_with_the_commands_keys(result):
    doc = result.to_dict()
    text = json.dumps(doc, allow_nan=False)
    assert json.loads(text) == doc
    assert "files" not in doc
    assert doc["scenario"] == "circle" and doc["controller"] == "all"
    assert doc["controllers"] == list(CONTROLLERS)
    assert doc["n_starts"] == N_STARTS and doc["duration"] == DURATION
    assert doc["noise"] == 0.2 and doc["seed"] == 2 and doc["fuzzy_engine"] == "exact"
    assert len(doc["runs"]) == N_STARTS * len(CONTROLLERS)
    assert doc["runs"][0]["label"] == "far" and doc["runs"][0]["controller"] == "fuzzy"
    assert doc["runs"][0]["x0"] == pytest.approx(float(result.scenario.starts[0, 0]))
    assert doc["metric_options"]["window"] == DURATION / 2
    assert doc["nu_T_ge_nu_R"] is False and doc["warnings"] == []


def test_plot_returns_a_figure(result):
    import matplotlib.pyplot as plt

    fig = result.plot()
    try:
        assert isinstance(fig, Figure)
        ax = fig.axes[0]
        assert "fuzzy" in ax.get_title() and "noise 20 %" in ax.get_title()
        assert len(ax.lines) > N_STARTS
    finally:
        plt.close(fig)
    fig = result.plot("aicardi")
    try:
        assert "aicardi" in fig.axes[0].get_title()
    finally:
        plt.close(fig)
    with pytest.raises(ConfigError, match="was not simulated"):
        result.plot("nobody")


def test_one_controller_by_name_and_reused_controllers(config):
    alone = simulate(config, "stationary", starts=1, duration=0.5, progress=False)
    assert alone.selection == "fuzzy" and alone.controllers == ("fuzzy",)
    assert alone.to_dict()["controller"] == "fuzzy"
    built = make_controllers(config.controller)
    again = simulate(
        config,
        "stationary",
        controllers=("proportional",),
        starts=1,
        duration=0.5,
        built=built,
        progress=False,
    )
    fresh = simulate(
        config, "stationary", controllers="proportional", starts=1, duration=0.5, progress=False
    )
    assert again.aggregates == fresh.aggregates
    assert again.baseline_gains == fresh.baseline_gains


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"scenario": "nowhere"}, "scenario 'nowhere' is unknown"),
        ({"starts": 0}, "number of starts"),
        ({"starts": 2.5}, "whole number"),
        ({"starts": True}, "whole number"),
        ({"controllers": ("fuzzy", "nobody")}, "controller 'nobody' is unknown"),
        ({"controllers": ()}, "no controller"),
        ({"duration": -1.0}, "duration"),
        ({"noise": -0.1}, "fraction_d"),
        ({"starts": 10**11}, "robot-steps"),
    ],
)
def test_bad_arguments_give_config_errors(config, kwargs, match):
    with pytest.raises(ConfigError, match=match):
        simulate(config, **{"scenario": "circle", **kwargs})


def test_check_batch_names_the_library_parameters_by_default(config):
    with pytest.raises(ConfigError, match="starts = 3000 x 3 controllers") as caught:
        check_batch("circle", config.params, 3000, None, 3)
    assert "fewer starts" in str(caught.value)
    check_batch("circle", config.params, 4, None, 3)  # within the limit: no error
