"""Tests of fuzzytrack.proofs.derive against the independent oracle (finite differences along
(4))."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import sympy as sp
from fuzzytrack.proofs import derive as D
from fuzzytrack.proofs.symbols import (
    Delta_x,
    Delta_y,
    Omega,
    Omega_k,
    Omega_L,
    Omega_R,
    T,
    V,
    V_k,
    d,
    ell,
    nu_x,
    nu_y,
    phi,
    psi,
    r_w,
    theta,
    theta_k,
    w_r,
    w_t,
    x_k,
    y_k,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from test_proofs_oracle import TOL, body_rates, samples, scenarios, two_wheel_robot


@pytest.fixture(scope="module")
def sampled():
    return samples(scenarios())


@cache
def _f(expr, *symbols):
    return sp.lambdify(symbols, expr, "numpy")


def test_polar_rates_match_finite_differences(sampled):
    rates = D.polar_rates()
    ddot = _f(rates.ddot, d, phi, V, w_r)
    phidot = _f(rates.phidot, d, phi, V, Omega, w_t)
    err_d = max(abs(ddot(s["d"], s["phi"], s["V"], s["w_r"]) - s["d_dot"]) for s in sampled)
    err_p = max(
        abs(phidot(s["d"], s["phi"], s["V"], s["Omega"], s["w_t"]) - s["phi_dot"]) for s in sampled
    )
    assert err_d < TOL
    assert err_p < TOL


def test_cartesian_rates_match_finite_differences(sampled):
    rates = D.cartesian_rates()
    args = (Delta_x, Delta_y, theta, V, Omega, nu_x, nu_y)
    ddot, phidot = _f(rates.ddot, *args), _f(rates.phidot, *args)
    for s in sampled:
        values = (
            s["x_T"] - s["x"],
            s["y_T"] - s["y"],
            s["theta"],
            s["V"],
            s["Omega"],
            s["v_x"],
            s["v_y"],
        )
        assert abs(ddot(*values) - s["d_dot"]) < TOL
        assert abs(phidot(*values) - s["phi_dot"]) < TOL


def test_target_part_is_isolated_and_bounded(sampled):
    rates = D.polar_rates()
    assert rates.robot_ddot.free_symbols <= {V, phi}
    assert rates.robot_phidot.free_symbols <= {V, phi, d, Omega}
    assert rates.target_ddot.free_symbols == {w_r}
    assert rates.target_phidot.free_symbols == {w_t, d}
    target_d = _f(rates.target_ddot, w_r)
    target_p = _f(rates.target_phidot, w_t, d)
    for s in sampled:
        speed = np.hypot(s["v_x"], s["v_y"])
        assert abs(target_d(s["w_r"])) <= speed + 1e-12
        assert abs(target_p(s["w_t"], s["d"])) <= speed / s["d"] + 1e-12


def test_theta_drops_out_of_the_polar_rates():
    rates = D.polar_rates()
    assert theta not in (rates.ddot.free_symbols | rates.phidot.free_symbols)


@settings(max_examples=50, deadline=None)
@given(
    st.floats(-10, 10),
    st.floats(-3, 3),
    st.floats(-3, 3),
)
def test_los_components_are_a_rotation(psi_, vx, vy):
    wr_, wt_ = (float(e.subs({psi: psi_, nu_x: vx, nu_y: vy})) for e in D.los_components())
    assert abs(wr_**2 + wt_**2 - (vx**2 + vy**2)) < 1e-9
    # and the inverse of los_velocity
    back = {
        k_: float(v.subs({w_r: wr_, w_t: wt_, theta: psi_, phi: 0}))
        for k_, v in D.los_velocity().items()
    }
    assert abs(back[nu_x] - vx) < 1e-9 and abs(back[nu_y] - vy) < 1e-9


def test_disturbance_norm_identity():
    assert D.disturbance_norm() == 0
    assert sp.simplify(D.lateral_disturbance_bound() - 1 / d) == 0


def test_wheel_kinematics_match_two_rolling_wheels():
    wheels = D.wheel_kinematics()
    speed = _f(wheels.V, Omega_L, Omega_R, r_w, ell)
    rate = _f(wheels.Omega, Omega_L, Omega_R, r_w, ell)
    omega_L = lambda t: 3.0 + np.sin(t)  # noqa: E731
    omega_R = lambda t: 5.0 - 0.5 * t  # noqa: E731
    pose = two_wheel_robot(omega_L, omega_R, 0.1, 0.8, 4.0)
    for t in (0.7, 1.9, 3.2):
        forward, lateral, turn = body_rates(pose, t)
        assert abs(forward - speed(omega_L(t), omega_R(t), 0.1, 0.8)) < TOL
        assert abs(lateral) < TOL  # no lateral slip: (6)
        assert abs(turn - rate(omega_L(t), omega_R(t), 0.1, 0.8)) < TOL
    # and the unicycle model (4) is what the derivation says the midpoint does
    assert sp.simplify(
        wheels.velocity - wheels.V * sp.Matrix([sp.cos(theta), sp.sin(theta)])
    ) == sp.zeros(2, 1)


def test_nonholonomic_constraint_along_trajectories(sampled):
    assert D.nonholonomic_constraint() == 0
    for s in sampled:
        assert abs(-np.sin(s["theta"]) * s["x_dot"] + np.cos(s["theta"]) * s["y_dot"]) < TOL


def test_lie_bracket_motion_reaches_sideways():
    # forward, turn, back, turn back: a net sideways step of order eps^2, which a
    # holonomic (integrable) constraint would forbid; the bracket determinant is non-zero.
    assert D.lie_bracket_determinant() != 0
    eps = 0.1
    q = np.zeros(3)
    for V_, Om_ in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        q = q + eps * np.array([V_ * np.cos(q[2]), V_ * np.sin(q[2]), Om_])
    assert abs(q[2]) < 1e-12
    assert abs(q[1]) > 0.5 * eps**2  # lateral displacement with the heading restored


def test_left_side_phi_is_positive():
    assert D.left_side_phi() == sp.pi / 2
    assert np.isclose(np.arctan2(1.0, 0.0), float(D.left_side_phi()))


def test_euler_step_against_an_integrator():
    step = D.euler_step()
    args = (x_k, y_k, theta_k, V_k, Omega_k, T)
    exact = _f(sp.ImmutableMatrix(step.exact), *args)
    first = _f(sp.ImmutableMatrix(step.first_order), *args)
    state, V_, Om_ = np.array([0.3, -0.2, 0.8]), 0.9, 0.6
    for T_ in (0.05, 0.2):
        sol = solve_ivp(
            lambda t, q: [V_ * np.cos(q[2]), V_ * np.sin(q[2]), Om_],
            (0, T_),
            state,
            rtol=1e-12,
            atol=1e-12,
        )
        assert np.allclose(np.ravel(exact(*state, V_, Om_, T_)), sol.y[:, -1], atol=1e-10)
        euler = state + T_ * np.array([V_ * np.cos(state[2]), V_ * np.sin(state[2]), Om_])
        assert np.allclose(np.ravel(first(*state, V_, Om_, T_)), euler, atol=1e-14)
    # local error / T^2 tends to the remainder coefficients
    remainder = _f(sp.ImmutableMatrix(step.remainder), *args)
    T_ = 1e-3
    err = (np.ravel(exact(*state, V_, Om_, T_)) - np.ravel(first(*state, V_, Om_, T_))) / T_**2
    assert np.allclose(err, np.ravel(remainder(*state, V_, Om_, T_)), atol=1e-3)
