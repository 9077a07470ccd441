"""Tests of fuzzytrack.analysis.simulation.lookup: the sampled-surface fast path."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.lookup import SampledSurface, interpolation_error
from fuzzytrack.analysis.simulation.simulate import SimulationError, simulate
from fuzzytrack.analysis.simulation.targets import Circle
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import peak_wheel_speed, saturate_wheels


@pytest.fixture(scope="module")
def fuzzy():
    return default_config().controller


@pytest.fixture(scope="module")
def coarse(fuzzy):
    return SampledSurface.build(fuzzy, d_step=0.5, phi_step_deg=5.0)


def test_grid_covers_the_universe_and_matches_the_engine_at_nodes(fuzzy, coarse):
    assert coarse.d_grid[0] == 0.0 and coarse.d_grid[-1] == 20.0
    assert coarse.phi_grid[0] == -np.pi and coarse.phi_grid[-1] == np.pi
    assert coarse.table.shape == (41, 73)
    d, phi = np.meshgrid(coarse.d_grid[::7], coarse.phi_grid[1::9], indexing="ij")
    assert np.allclose(coarse.omega(d, phi), fuzzy.omega(d, phi), rtol=0, atol=1e-12)
    # phi = -pi is phi = pi in (-pi, pi] (docs/design.md); the surface jumps there.
    assert coarse.omega(3.0, -np.pi) == coarse.omega(3.0, np.pi) == fuzzy.omega(3.0, np.pi)


def test_bilinear_between_nodes(coarse):
    i, j = 5, 10
    d = 0.5 * (coarse.d_grid[i] + coarse.d_grid[i + 1])
    phi = 0.5 * (coarse.phi_grid[j] + coarse.phi_grid[j + 1])
    expected = coarse.table[i : i + 2, j : j + 2].mean()
    assert coarse.omega(d, phi) == pytest.approx(expected)


def test_clipping_and_wrapping(coarse):
    assert coarse.omega(35.0, 0.4) == pytest.approx(coarse.omega(20.0, 0.4))
    assert coarse.omega(3.0, 0.4 + 2 * np.pi) == pytest.approx(coarse.omega(3.0, 0.4))
    assert coarse.omega(3.0, np.pi) == pytest.approx(coarse.table[6, -1])


def test_error_shrinks_with_the_grid(fuzzy, coarse):
    fine = SampledSurface.build(fuzzy, d_step=0.25, phi_step_deg=2.5)
    e_coarse = interpolation_error(coarse, n=4000)
    e_fine = interpolation_error(fine, n=4000)
    assert e_fine["rms"] < 0.5 * e_coarse["rms"]
    assert e_fine["max_abs"] < e_coarse["max_abs"]
    assert e_fine["max_rel"] < 0.05


def test_commands_keep_the_exact_velocity_rule_and_saturation(fuzzy, coarse):
    d = np.array([0.5, 2.0, 7.0])
    phi = np.array([-2.0, 0.1, 1.0])
    V, _ = coarse.command(d, phi)
    V_exact, _ = fuzzy.command(d, phi)
    assert np.array_equal(V, V_exact)
    r = simulate(coarse, Circle(), [[-6.0, 0.0, 0.3]], 5.0)
    exact = simulate(fuzzy, Circle(), [[-6.0, 0.0, 0.3]], 5.0)
    assert np.abs(r.d - exact.d).max() < 0.05


def test_the_wheel_limit_check_is_skipped_only_where_it_cannot_bind(fuzzy, coarse):
    rng = np.random.default_rng(5)
    d, phi = rng.uniform(-1.0, 25.0, 5000), rng.uniform(-4.0, 4.0, 5000)
    p = coarse.params
    assert coarse.below_wheel_limit  # (1 m/s + max |Omega_F| 0.4 m) / 0.1 m < 20 rad/s
    V, Omega = coarse.command(d, phi)
    assert peak_wheel_speed(V, Omega, p.r_w, p.l).max() < p.wheel_speed_max
    tight = replace(coarse, exact=replace(fuzzy, params=replace(p, wheel_speed_max=5.0)))
    assert not tight.below_wheel_limit
    V, Omega = tight.command(d, phi)
    Vs, Oms, sat = saturate_wheels(tight.velocity(d, phi), tight.omega(d, phi), p.r_w, p.l, 5.0)
    assert sat.any()
    np.testing.assert_array_equal(V, Vs)
    np.testing.assert_array_equal(Omega, Oms)


def test_nan_cells_surface_as_simulation_errors(fuzzy, coarse):
    table = coarse.table.copy()
    table[:, :] = np.nan
    broken = replace(coarse, table=table)
    with pytest.raises(SimulationError, match="t = 0 s"):
        simulate(broken, Circle(), [[-6.0, 0.0, 0.3]], 1.0)


def test_bad_steps(fuzzy):
    with pytest.raises(ConfigError, match="lookup steps must be > 0"):
        SampledSurface.build(fuzzy, d_step=0.0)
