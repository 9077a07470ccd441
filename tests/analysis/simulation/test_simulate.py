"""Tests of fuzzytrack.analysis.simulation.simulate: the closed loop, its errors, seeds and
batching."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.baselines import AicardiController, ProportionalController
from fuzzytrack.analysis.simulation.plant import euler_step
from fuzzytrack.analysis.simulation.sensing import NoiseModel, relative_measurement
from fuzzytrack.analysis.simulation.simulate import (
    SimulationError,
    TrackingConditionWarning,
    horizon,
    simulate,
)
from fuzzytrack.analysis.simulation.targets import Circle, FunctionTarget, Polyline, Stationary
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError, InputError
from fuzzytrack.controller.rules import rule_from_names
from fuzzytrack.controller.tracking import TrackingController


@pytest.fixture(scope="module")
def fuzzy():
    return default_config().controller


@pytest.fixture(scope="module")
def params(fuzzy):
    return fuzzy.params


@pytest.fixture(scope="module")
def proportional(params):
    return ProportionalController(params, 0.8)


def starts_around(d, phis, d_s=None):
    """Robots at distance d from the origin on the -x side, seeing each phi."""
    return np.array([[-d, 0.0, -phi] for phi in phis])


@pytest.mark.parametrize("name", ["fuzzy", "proportional", "aicardi"])
def test_target_at_the_safe_distance_straight_ahead_is_an_equilibrium(name, fuzzy, params):
    controller = {
        "fuzzy": fuzzy,
        "proportional": ProportionalController(params, 0.8),
        "aicardi": AicardiController(params, 0.8),
    }[name]
    start = np.array([[-params.d_s, 0.0, 0.0]])
    r = simulate(controller, Stationary((0.0, 0.0)), start, 2.0)
    assert np.allclose(r.V, 0.0, atol=1e-12)
    assert np.allclose(r.Omega, 0.0, atol=1e-12)
    assert np.allclose(r.state, start, atol=1e-12)
    assert np.allclose(r.d, params.d_s, atol=1e-12)
    assert np.allclose(r.phi, 0.0, atol=1e-12)


def test_a_small_offset_from_the_equilibrium_converges_back(fuzzy, params):
    start = np.array([[-params.d_s - 0.3, 0.0, 0.2]])
    r = simulate(fuzzy, Stationary(), start, 15.0)
    assert abs(r.d[-1, 0] - params.d_s) < 0.01
    assert abs(r.phi[-1, 0]) < 0.05


def test_the_recorded_loop_is_the_euler_map_20(proportional):
    r = simulate(proportional, Circle(), [[-3.0, 1.0, 0.5]], 1.0)
    for k in range(r.n_steps):
        nxt = euler_step(r.state[k], r.V[k], r.Omega[k], r.params.T)
        assert np.array_equal(nxt, r.state[k + 1])
        d, phi = relative_measurement(r.state[k], r.target[k])
        assert np.array_equal(d, r.d[k]) and np.array_equal(phi, r.phi[k])
        assert np.array_equal(r.d_measured[k], r.d[k])  # no noise: measured = true


def test_nan_from_the_engine_is_caught_with_time_and_state(fuzzy):
    fis = fuzzy.fis
    only_near = rule_from_names({"d": "near"}, {"dtheta": "z"}, fis.inputs, fis.outputs)
    sparse = TrackingController(replace(fis, rules=(only_near,)), fuzzy.params)
    # The target runs away: once d >= 2 m no rule fires and Omega is NaN.
    with pytest.raises(SimulationError) as info:
        simulate(sparse, Polyline(((1.0, 0.0), (50.0, 0.0)), 0.5), [[0.0, 0.0, 0.0]], 10.0)
    err = info.value
    assert 0.0 < err.time < 10.0
    assert err.step == round(err.time / fuzzy.params.T)
    assert err.run == 0 and err.d >= 2.0
    assert err.state.shape == (3,) and np.isfinite(err.state).all()
    assert f"t = {err.time:.4g} s" in str(err) and "state x =" in str(err)


class _NanBelow:
    """A controller that returns NaN for one run once d < 3 m (a stand-in for the engine)."""

    def __init__(self, params):
        self.params = params

    def command(self, d, phi):
        V = np.ones_like(d)
        Omega = np.where(d < 3.0, np.nan, 0.0)
        return V, Omega


def test_nan_names_the_failing_run_of_a_batch(params):
    starts = np.array([[-10.0, 0.0, 0.0], [-4.0, 0.0, 0.0]])
    with pytest.raises(SimulationError, match="in run 1 of the batch") as info:
        simulate(_NanBelow(params), Stationary(), starts, 5.0)
    assert info.value.run == 1
    assert info.value.state[0] == pytest.approx(-3.0, abs=0.06)


def test_same_seed_is_bit_identical_and_another_seed_differs(fuzzy):
    starts = starts_around(6.0, [0.3, -1.0])
    noise = NoiseModel.relative(0.5)
    a = simulate(fuzzy, Circle(), starts, 1.0, noise=noise, seed=7)
    b = simulate(fuzzy, Circle(), starts, 1.0, noise=noise, seed=7)
    c = simulate(fuzzy, Circle(), starts, 1.0, noise=noise, seed=8)
    for name in ("state", "d_measured", "phi_measured", "V", "Omega"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.d_measured, c.d_measured)
    assert not np.array_equal(a.state, c.state)


def test_a_batch_equals_its_starts_run_one_by_one(fuzzy):
    starts = np.array([[-8.0, 1.0, 0.4], [1.0, 1.0, 3.0], [3.0, -4.0, -2.0]])
    noise = NoiseModel.relative(0.3)
    seeds = [11, 12, 13]
    batch = simulate(fuzzy, Circle(), starts, 1.5, noise=noise, seed=seeds)
    for i in range(3):
        one = simulate(fuzzy, Circle(), starts[i], 1.5, noise=noise, seed=[seeds[i]])
        sub = batch.runs(i)
        for name in ("state", "d", "phi", "d_measured", "V", "Omega", "omega_L"):
            assert np.allclose(getattr(sub, name), getattr(one, name), rtol=0, atol=1e-12)


def test_rk4_converges_to_euler_as_T_shrinks(fuzzy, proportional):
    start = [[-6.0, 2.0, 1.0]]
    for controller in (proportional, fuzzy):
        gaps = []
        for T in (0.1, 0.05, 0.025):
            ctl = replace(controller, params=replace(controller.params, T=T))
            euler = simulate(ctl, Circle(), start, 3.0, method="euler")
            rk4 = simulate(ctl, Circle(), start, 3.0, method="rk4")
            gaps.append(np.abs(euler.state[-1] - rk4.state[-1]).max())
        assert gaps[0] > gaps[1] > gaps[2]
        # First order: halving T roughly halves the gap.
        assert 0.3 < gaps[2] / gaps[1] < 0.7
        assert gaps[2] < 0.02


def test_start_on_the_target_is_refused(proportional):
    with pytest.raises(InputError, match=r"start 1 .* exactly on the target \(d = 0\)"):
        simulate(proportional, Stationary((1.0, 2.0)), [[0, 0, 0], [1.0, 2.0, 0.3]], 1.0)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"T": 0.0}, "T = 0.0"),
        ({"T": -0.05}, "T = -0.05"),
        ({"nu_R": -1.0}, "nu_R = -1.0"),
        ({"nu_T": -0.5}, "nu_T = -0.5"),
        ({"l": 0.0}, "l = 0.0"),
        ({"d_s": -1.0}, "d_s = -1.0"),
    ],
)
def test_bad_parameters_raise_config_error(proportional, change, match):
    ctl = replace(proportional, params=replace(proportional.params, **change))
    with pytest.raises(ConfigError, match=match):
        simulate(ctl, Stationary(), [[-3.0, 0.0, 0.0]], 1.0)


def test_bad_duration_and_horizon(proportional):
    with pytest.raises(ConfigError, match="duration"):
        simulate(proportional, Stationary(), [[-3.0, 0.0, 0.0]], 0.0)
    assert horizon(1.0, 0.05) == 20
    assert horizon(1.01, 0.05) == 21
    assert horizon(0.001, 0.05) == 1


def test_nu_T_at_least_nu_R_runs_but_warns_and_records(proportional):
    ctl = replace(proportional, params=replace(proportional.params, nu_T=1.0, nu_R=1.0))
    with pytest.warns(TrackingConditionWarning, match=r"nu_T = 1 m/s >= nu_R = 1 m/s"):
        r = simulate(ctl, Circle(speed=1.0), [[-6.0, 0.0, 0.0]], 2.0)
    assert r.n_steps == 40 and np.isfinite(r.state).all()
    assert any("Theorem 1 assumes nu_T < nu_R" in w for w in r.warnings)


def test_a_target_faster_than_nu_T_is_warned_about(proportional):
    fast = FunctionTarget(lambda t: np.stack([0.8 * t, 0 * t], axis=-1), max_speed=0.8)
    with pytest.warns(TrackingConditionWarning, match="above its bound nu_T"):
        r = simulate(proportional, fast, [[-6.0, 0.0, 0.0]], 1.0)
    assert len(r.warnings) == 1


def test_wheel_saturation_is_recorded_and_respected(proportional):
    limit = 6.0
    ctl = replace(proportional, params=replace(proportional.params, wheel_speed_max=limit))
    r = simulate(ctl, Stationary(), [[-10.0, 0.0, 2.0]], 3.0)
    peak = np.maximum(np.abs(r.omega_L), np.abs(r.omega_R))
    assert peak.max() <= limit * (1 + 1e-12)
    assert r.saturated.any()
    assert np.array_equal(r.saturated, peak >= limit * (1 - 1e-12))


def test_runs_selects_a_sub_batch(proportional):
    r = simulate(proportional, Circle(), starts_around(5.0, [0.0, 1.0, 2.0]), 0.5)
    sub = r.runs([0, 2])
    assert sub.n_runs == 2 and sub.state.shape == (11, 2, 3)
    assert np.array_equal(sub.V[:, 1], r.V[:, 2])
    assert np.array_equal(sub.target, r.target)


def test_progress_goes_to_the_callback_and_nothing_is_printed(proportional, capsys):
    reports = []
    simulate(
        proportional, Stationary(), [[-3.0, 0.0, 0.0]], 1.0,
        progress=lambda fraction, message: reports.append((fraction, message)),
    )  # fmt: skip
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    fractions = [f for f, _ in reports]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert len(reports) == 20  # 20 periods, fewer than PROGRESS_REPORTS: one report each
    assert reports[-1][1] == "period 20/20 of 1 runs"


def test_a_long_simulation_reports_at_most_progress_reports_times(proportional):
    from fuzzytrack.analysis.simulation.simulate import PROGRESS_REPORTS

    reports = []
    simulate(
        proportional,
        Stationary(),
        [[-3.0, 0.0, 0.0]],
        30.0,
        progress=lambda f, m: reports.append(f),
    )
    assert 0 < len(reports) <= PROGRESS_REPORTS + 1 and reports[-1] == 1.0
