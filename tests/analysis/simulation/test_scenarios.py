"""Tests of fuzzytrack.analysis.simulation.scenarios: the paper's scenarios, their starts, and
running them."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.baselines import AicardiController, ProportionalController
from fuzzytrack.analysis.simulation.scenarios import (
    NAMED_STARTS,
    SCENARIOS,
    build_scenario,
    run_scenario,
    scenario_starts,
)
from fuzzytrack.analysis.simulation.sensing import NoiseModel, relative_measurement
from fuzzytrack.analysis.simulation.targets import Stationary, observed_max_speed
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingParams

PARAMS = TrackingParams(d_s=2.0, nu_R=1.0, nu_T=0.5)


@pytest.mark.parametrize("name", SCENARIOS)
def test_named_starts_have_the_stated_distance_and_angle(name):
    sc = build_scenario(name, PARAMS)
    assert sc.labels == ("far", "near", "behind", "facing away")
    d, phi = relative_measurement(sc.starts, sc.target.position(0.0))
    expected_d = [k * PARAMS.d_s for _, k, _, _ in NAMED_STARTS]
    expected_phi = np.radians([p for *_, p in NAMED_STARTS])
    assert np.allclose(d, expected_d)
    assert np.allclose(phi, expected_phi)
    assert sc.window == sc.duration / 2


@pytest.mark.parametrize("name", SCENARIOS)
def test_targets_move_at_nu_T(name):
    sc = build_scenario(name, PARAMS)
    t = np.linspace(0, sc.duration, 2001)
    expected = 0.0 if name == "stationary" else PARAMS.nu_T
    assert observed_max_speed(sc.target, t) == pytest.approx(expected)


def test_random_starts_are_seeded_and_in_range():
    a, labels = scenario_starts(Stationary(), 2.0, 30, seed=4)
    b, _ = scenario_starts(Stationary(), 2.0, 30, seed=4)
    c, _ = scenario_starts(Stationary(), 2.0, 30, seed=5)
    assert a.shape == (30, 3) and len(labels) == 30 and labels[4] == "random 0"
    assert np.array_equal(a, b) and not np.array_equal(a[4:], c[4:])
    d, _ = relative_measurement(a[4:], (0.0, 0.0))
    assert d.min() >= 0.5 and d.max() <= 16.0
    assert scenario_starts(Stationary(), 2.0, 2)[1] == ("far", "near")


def test_behind_means_chasing_the_target_from_its_wake():
    sc = build_scenario("circle", PARAMS)
    behind = sc.starts[sc.labels.index("behind")]
    v0 = sc.target.velocity(0.0)
    assert np.isclose(behind[2], np.arctan2(v0[1], v0[0]))


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: build_scenario("square", PARAMS), "scenario 'square' is unknown"),
        (lambda: build_scenario("circle", PARAMS, n_starts=0), "number of starts"),
        (lambda: build_scenario("spiral", replace(PARAMS, nu_T=0.0)), "needs nu_T > 0"),
        (lambda: build_scenario("circle", PARAMS, duration=-5.0), "duration"),
        (lambda: build_scenario("circle", replace(PARAMS, nu_T=-1.0)), "speed = -1.0"),
    ],
)
def test_bad_scenarios(call, match):
    with pytest.raises(ConfigError, match=match):
        call()


def test_run_scenario_gives_every_controller_the_same_noise():
    sc = build_scenario("circle", PARAMS, n_starts=3, duration=2.0)
    controllers = {
        "proportional": ProportionalController(PARAMS, 0.5),
        "aicardi": AicardiController(PARAMS, 0.5),
    }
    noise = NoiseModel(0.5, 0.0)
    runs = run_scenario(sc, controllers, noise=noise, seed=np.random.default_rng(3))
    assert list(runs) == ["proportional", "aicardi"]
    units = [(r.result.d_measured / r.result.d[:-1] - 1.0) / 0.5 for r in runs.values()]
    assert np.allclose(units[0], units[1])
    assert not np.allclose(runs["proportional"].result.d, runs["aicardi"].result.d)
    m = runs["aicardi"].metrics
    assert m["window"] == 1.0 and m["final_distance_error"].shape == (3,)
