"""Tests of fuzzytrack.analysis.simulation.baselines: Remark 3's proportional law and Aicardi et
al.'s law."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.baselines import (
    CONTROLLERS,
    AicardiController,
    ProportionalController,
    fitted_gain,
    make_controllers,
)
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.analysis.simulation.targets import Stationary
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingParams, velocity_rule

PARAMS = TrackingParams(d_s=2.0, nu_R=1.0, nu_T=0.5, b=1.0, T=0.05)
D = np.array([0.5, 2.0, 3.0, 10.0, 2.2])
PHI = np.array([0.3, -0.3, np.pi, -2.0, 0.0])


def test_proportional_law_sign_and_velocity_rule():
    ctl = ProportionalController(PARAMS, 0.7)
    V, Omega = ctl.command(D, PHI)
    assert np.allclose(Omega, 0.7 * PHI)  # + k phi: target on the left -> turn left
    assert np.array_equal(V, velocity_rule(D, 2.0, 1.0, 1.0))


def test_aicardi_law_cancels_the_los_rate():
    ctl = AicardiController(PARAMS, 0.9)
    assert ctl.gamma == pytest.approx(PARAMS.nu_R / PARAMS.b)
    V, Omega = ctl.command(D, PHI)
    assert np.allclose(V, np.clip((D - 2.0) * np.cos(PHI), -1.0, 1.0))
    # phi' = (V/d) sin(phi) - Omega = -k phi for a still target, (16).
    assert np.allclose((V / D) * np.sin(PHI) - Omega, -0.9 * PHI)
    assert AicardiController(PARAMS, 1.0, gamma=0.2).command(D, PHI)[0][3] == pytest.approx(
        0.2 * 8.0 * np.cos(-2.0)
    )


@pytest.mark.parametrize("cls", [ProportionalController, AicardiController])
def test_baselines_stabilise_the_bearing_from_both_sides(cls):
    ctl = cls(PARAMS, 0.8)
    starts = np.array([[-5.0, 0.0, 1.2], [-5.0, 0.0, -1.2], [0.0, -6.0, -1.0]])
    r = simulate(ctl, Stationary(), starts, 25.0)
    assert np.all(np.abs(r.phi[-1]) < 0.02)
    assert np.all(np.abs(r.d[-1] - 2.0) < 0.02)


@pytest.mark.parametrize("cls", [ProportionalController, AicardiController])
def test_baselines_use_the_same_wheel_saturation(cls):
    params = replace(PARAMS, wheel_speed_max=5.0)
    V, Omega = cls(params, 3.0).command(D, PHI)
    wheel = np.maximum(np.abs(V - Omega * 0.4), np.abs(V + Omega * 0.4)) / 0.1
    assert wheel.max() == pytest.approx(5.0)


@pytest.mark.parametrize("k", [0.0, -1.0, np.inf])
def test_bad_gains(k):
    with pytest.raises(ConfigError, match="must be a finite number > 0"):
        ProportionalController(PARAMS, k)
    with pytest.raises(ConfigError, match="Aicardi gain k"):
        AicardiController(PARAMS, k)


def test_fitted_gain_is_the_least_squares_slope():
    fuzzy = default_config().controller
    k = fitted_gain(fuzzy, 21, 37)
    assert k > 0
    d, phi = np.meshgrid(np.linspace(0, 20, 21), np.linspace(-np.pi, np.pi, 37), indexing="ij")
    omega = fuzzy.omega(d, phi)

    def residual(g):
        return np.sum((omega - g * phi) ** 2)

    assert residual(k) < residual(1.05 * k) and residual(k) < residual(0.95 * k)


def test_make_controllers():
    fuzzy = default_config().controller
    built = make_controllers(fuzzy, CONTROLLERS, k=0.5)
    assert list(built) == ["fuzzy", "proportional", "aicardi"]
    assert built["fuzzy"] is fuzzy
    assert built["proportional"].k == 0.5 and built["aicardi"].k == 0.5
    assert built["aicardi"].params is fuzzy.params
    with pytest.raises(ConfigError, match="controller 'pid' is unknown"):
        make_controllers(fuzzy, ("pid",))
