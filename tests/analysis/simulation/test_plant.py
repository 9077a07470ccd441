"""Tests of fuzzytrack.analysis.simulation.plant: the unicycle (4), the Euler map (20) and RK4."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.plant import (
    as_states,
    euler_step,
    rk4_step,
    stepper,
    unicycle_rhs,
)
from fuzzytrack.controller.errors import ConfigError, InputError


def exact_arc(state, V, Omega, T):
    """Closed-form solution of (4) for constant V, Omega != 0 over [0, T]."""
    x, y, th = state.T
    th1 = th + Omega * T
    return np.stack(
        [
            x + V / Omega * (np.sin(th1) - np.sin(th)),
            y - V / Omega * (np.cos(th1) - np.cos(th)),
            th1,
        ],
        axis=1,
    )


def test_euler_step_is_eq20_term_by_term():
    state = np.array([[1.0, 2.0, 0.3], [-4.0, 0.5, -2.9]])
    V = np.array([0.7, -0.2])
    Omega = np.array([0.25, -1.1])
    T = 0.05
    new = euler_step(state, V, Omega, T)
    # (20): x + V cos(theta(kT)) T, y + V sin(theta(kT)) T, theta + Omega T, exactly.
    assert np.array_equal(new[:, 0], state[:, 0] + V * np.cos(state[:, 2]) * T)
    assert np.array_equal(new[:, 1], state[:, 1] + V * np.sin(state[:, 2]) * T)
    assert np.array_equal(new[:, 2], state[:, 2] + Omega * T)


def test_euler_uses_the_heading_at_the_start_of_the_period():
    # A pure rotation then a move: the move follows the *old* heading.
    state = np.array([[0.0, 0.0, 0.0]])
    new = euler_step(state, np.array([1.0]), np.array([np.pi]), 1.0)
    assert new[0].tolist() == [1.0, 0.0, np.pi]


def test_unicycle_rhs_is_eq4():
    state = np.array([[3.0, -1.0, np.pi / 3]])
    rhs = unicycle_rhs(state, np.array([2.0]), np.array([-0.5]))
    assert np.allclose(rhs, [[2.0 * np.cos(np.pi / 3), 2.0 * np.sin(np.pi / 3), -0.5]])


def test_rk4_matches_the_exact_arc_far_better_than_euler():
    state = np.array([[0.5, -0.2, 0.4]])
    V, Omega, T = np.array([1.0]), np.array([0.8]), 0.1
    exact = exact_arc(state, V, Omega, T)
    rk4_err = np.abs(rk4_step(state, V, Omega, T) - exact).max()
    euler_err = np.abs(euler_step(state, V, Omega, T) - exact).max()
    assert rk4_err < 1e-7
    assert euler_err > 1e-3
    # Halving T divides the local RK4 error by about 2^5.
    half = np.abs(rk4_step(state, V, Omega, T / 2) - exact_arc(state, V, Omega, T / 2)).max()
    assert 20 < rk4_err / half < 45


def test_steps_are_row_wise_independent():
    rng = np.random.default_rng(3)
    state = rng.normal(size=(5, 3))
    V, Omega = rng.normal(size=5), rng.normal(size=5)
    for step in (euler_step, rk4_step):
        batch = step(state, V, Omega, 0.05)
        for i in range(5):
            single = step(state[i : i + 1], V[i : i + 1], Omega[i : i + 1], 0.05)
            assert np.allclose(batch[i], single[0], rtol=0, atol=1e-15)


def test_stepper_names_and_unknown_integrator():
    assert stepper("euler") is euler_step
    assert stepper("rk4") is rk4_step
    with pytest.raises(ConfigError, match="integrator 'rk45' is unknown"):
        stepper("rk45")


def test_as_states_shapes_and_bad_values():
    assert as_states([1.0, 2.0, 3.0]).shape == (1, 3)
    assert as_states(np.zeros((4, 3))).shape == (4, 3)
    with pytest.raises(InputError, match=r"shape \(3,\) or \(N, 3\)"):
        as_states(np.zeros((2, 2)))
    with pytest.raises(InputError, match="row 1 is not finite"):
        as_states([[0, 0, 0], [np.nan, 0, 0]])
