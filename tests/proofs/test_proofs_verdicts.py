"""Every verdict of fuzzytrack.proofs.verdicts, backed by an independent numerical check.

Each test computes evidence with the oracle of ``test_proofs_oracle`` (trajectories of
(4) integrated by scipy, d and phi from (11), finite differences) or with plain numpy,
then asserts that the verdict is the one the evidence implies.  The printed equations
are evaluated as transcribed, with the identification the verdict's note states.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
import sympy as sp
from fuzzytrack.controller.paper import TABLE_1
from fuzzytrack.proofs import printed as P
from fuzzytrack.proofs import verdicts as Vd
from fuzzytrack.proofs.symbols import (
    Delta_x,
    Delta_y,
    Omega,
    Omega_L,
    Omega_R,
    Omega_T,
    T,
    V,
    V_k,
    beta,
    d,
    ell,
    nu,
    nu_R,
    nu_T,
    nuhat_T,
    phi,
    r_w,
    theta,
    theta_k,
    theta_T,
    x,
    x_k,
    x_T,
    y,
    y_k,
    y_T,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from test_proofs_oracle import (
    TOL,
    body_rates,
    fd5,
    los,
    open_loop,
    samples,
    scenarios,
    simulate,
    still_target,
    two_wheel_robot,
)

MISMATCH = 1e-2  #: a printed rate this far from the measured one is wrong


@pytest.fixture(scope="module")
def verdict():
    everything = Vd.equations(tuple(TABLE_1)) + Vd.relations()
    return {v.key: v for v in everything}


@pytest.fixture(scope="module")
def sampled():
    return samples(scenarios())


@cache
def _f(expr, *symbols):
    return sp.lambdify(symbols, expr, "numpy")


def _target_speed_heading(s):
    return np.hypot(s["v_x"], s["v_y"]), np.arctan2(s["v_y"], s["v_x"])


def test_every_item_has_a_valid_verdict_and_both_sides(verdict):
    assert [k for k in verdict if k.startswith("(") and k[1:-1].isdigit()] == [
        f"({i})" for i in range(1, 21)
    ]
    for v in verdict.values():
        assert v.verdict in Vd.VERDICTS
        assert v.printed.latex and v.derived.latex and v.printed.text and v.note
        assert set(v.as_dict()) == {
            "verdict", "printed", "derived", "difference", "note", "summary", "label"
        }  # fmt: skip


# --- (1), (2), (4), (5), (6): wheels and kinematics ------------------------------------------


def test_eq1_eq2_against_two_rolling_wheels(verdict):
    omega_L, omega_R = (lambda t: 4.0 + 0.5 * t), (lambda t: 2.0 + np.cos(t))
    pose = two_wheel_robot(omega_L, omega_R, 0.1, 0.8, 3.0)
    speed = _f(P.EQ1.rows[0].rhs, Omega_L, Omega_R, r_w, ell)
    printed_rate = _f(P.EQ2.rows[0].rhs, Omega_L, Omega_R, r_w, ell)
    for t in (0.5, 1.5, 2.5):
        forward, _, turn = body_rates(pose, t)
        wl, wr = omega_L(t), omega_R(t)
        assert abs(forward - speed(wl, wr, 0.1, 0.8)) < TOL
        # printed (2) is the negative of the measured CCW rate: the clockwise rate
        assert abs(turn - printed_rate(wl, wr, 0.1, 0.8)) > MISMATCH
        assert abs(turn + printed_rate(wl, wr, 0.1, 0.8)) < TOL
    assert verdict["(1)"].verdict == "holds"
    assert verdict["(2)"].verdict == "convention"
    w = verdict["(2)"].witness  # right wheel faster: the robot turns left
    measured = 0.1 / 0.8 * (float(w[Omega_R]) - float(w[Omega_L]))
    assert measured > 0 > printed_rate(float(w[Omega_L]), float(w[Omega_R]), 0.1, 0.8)


def test_eq4_eq6_against_two_rolling_wheels(verdict):
    pose = two_wheel_robot(lambda t: 3.0, lambda t: 3.5 + np.sin(2 * t), 0.1, 0.8, 3.0)
    for t in (0.4, 1.3, 2.2):
        _, lateral, _ = body_rates(pose, t)
        assert abs(lateral) < TOL  # the midpoint moves along its heading: (4) rows 1-2, (6)
    assert verdict["(4)"].verdict == "holds" and verdict["(6)"].verdict == "holds"


@settings(max_examples=30, deadline=None)
@given(st.floats(-4, 4), st.floats(-2, 2), st.floats(-2, 2))
def test_eq5_matrix_form_numerically(th, V_, Om):
    G = np.array([[np.cos(th), 0], [np.sin(th), 0], [0, 1]])
    product = _f(sp.ImmutableMatrix(P.EQ5.rows[0].rhs.doit()), theta, V, Omega)(th, V_, Om)
    assert np.allclose(np.ravel(product), G @ [V_, Om])
    assert np.allclose(G @ [V_, Om], [V_ * np.cos(th), V_ * np.sin(th), Om])


def test_eq3_eq7_are_model_statements(verdict):
    assert verdict["(3)"].verdict == "holds" and verdict["(7)"].verdict == "holds"


# --- (8)-(11), (17): geometry ------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(*(st.floats(-5, 5) for _ in range(4)), st.floats(-3, 3))
def test_distance_and_angle_definitions_agree(x_, y_, xt, yt, th):
    if math.hypot(xt - x_, yt - y_) < 1e-6:
        return
    args = (x, y, x_T, y_T, theta)
    d8 = _f(P.EQ8.rows[0].rhs, *args)(x_, y_, xt, yt, th)
    d11, phi11 = (_f(r, *args)(x_, y_, xt, yt, th) for r in P.EQ11.rhs())
    e1, e2 = (_f(r, *args)(x_, y_, xt, yt, th) for r in P.EQ17.rhs())
    assert np.isclose(d8, math.hypot(xt - x_, yt - y_)) and np.isclose(d8, d11)
    assert np.isclose(e1, d11) and np.isclose(e2, phi11)
    assert np.isclose(phi11, math.atan2(yt - y_, xt - x_) - th)


def test_verdicts_8_11_17(verdict):
    assert {verdict[k].verdict for k in ("(8)", "(11)", "(17)")} == {"holds"}


def test_eq9_loses_the_quadrant(verdict):
    beta9 = _f(P.EQ9.rows[2].rhs, P.EQ9.rows[0].lhs, P.EQ9.rows[1].lhs)
    rng = np.random.default_rng(3)
    robots, targets = rng.uniform(-5, 5, (200, 2)), rng.uniform(-5, 5, (200, 2))
    printed = beta9(*(robots - targets).T)  # d_x = x - x_T, d_y = y - y_T
    bearing = np.arctan2(*(targets - robots)[:, ::-1].T)
    wrong = np.abs(np.angle(np.exp(1j * (printed - bearing)))) > 1e-6
    assert wrong.mean() > 0.5  # right in at most one quadrant
    assert verdict["(9)"].verdict == ("fails" if wrong.any() else "holds")
    w = verdict["(9)"].witness
    dx, dy = float(w[x] - w[x_T]), float(w[y] - w[y_T])
    assert not np.isclose(beta9(dx, dy), math.atan2(-dy, -dx))


@settings(max_examples=200, deadline=None)
@given(st.sampled_from([-2.5, -1.0, 0.0, 0.3, 4.0]), st.sampled_from([-3.0, -0.5, 0.0, 1.0, 2.0]))
def test_eq10_is_the_standard_atan2(y_, x_):
    value = P.ATAN2_PIECEWISE.subs({x: x_, y: y_})
    if x_ == 0 and y_ == 0:
        assert value is sp.nan
    else:
        assert math.isclose(float(value), math.atan2(y_, x_), abs_tol=1e-12)


def test_eq10_verdict(verdict):
    assert verdict["(10)"].verdict == "holds"


# --- (12)-(18): error dynamics against finite differences ---------------------------------------


def test_eq12_eq16_hold_with_nu_equal_V(verdict, sampled):
    ddot12 = _f(P.EQ12.rows[0].rhs, nu, phi, nuhat_T)
    phidot16 = _f(P.EQ16.rows[0].rhs, nu, d, phi, Omega, Omega_T)
    err12 = max(abs(ddot12(s["V"], s["phi"], s["w_r"]) - s["d_dot"]) for s in sampled)
    err16 = max(
        abs(phidot16(s["V"], s["d"], s["phi"], s["Omega"], s["w_t"] / s["d"]) - s["phi_dot"])
        for s in sampled
    )
    assert err12 < TOL and err16 < TOL
    assert verdict["(12)"].verdict == "holds" and verdict["(16)"].verdict == "holds"
    # the identification matters: with nu = nu_R = 1 (V varies) (12) is off
    off = max(abs(ddot12(1.0, s["phi"], s["w_r"]) - s["d_dot"]) for s in sampled)
    assert off > MISMATCH


def test_eq13_bounds_the_measured_rate(verdict, sampled):
    rhs13 = _f(P.EQ13.rows[0].rhs, nu, phi, nu_T)
    bound = max(np.hypot(s["v_x"], s["v_y"]) for s in sampled)
    assert all(s["d_dot"] <= rhs13(s["V"], s["phi"], bound) + TOL for s in sampled)
    assert verdict["(13)"].verdict == "holds"


def _eq14_args(s, nu_R_):
    speed, heading = _target_speed_heading(s)
    return (s["x_T"] - s["x"], s["y_T"] - s["y"], s["theta"], nu_R_, speed, heading, s["Omega"])


def test_eq14_eq15_need_V_not_nu_R(verdict, sampled):
    args = (Delta_x, Delta_y, theta, nu_R, nu_T, theta_T, Omega)
    eq14 = _f(P.EQ14.rows[0].rhs, *args)
    at_V = max(abs(eq14(*_eq14_args(s, s["V"])) - s["phi_dot"]) for s in sampled)
    at_max = max(abs(eq14(*_eq14_args(s, 1.0)) - s["phi_dot"]) for s in sampled)
    assert at_V < TOL and at_max > MISMATCH
    eq15 = _f(P.EQ15.rows[0].rhs, d, beta, theta, nu_R, nu_T, theta_T, Omega)
    for s in sampled[::5]:
        speed, heading = _target_speed_heading(s)
        values = (s["d"], s["psi"], s["theta"], s["V"], speed, heading, s["Omega"])
        assert abs(eq15(*values) - s["phi_dot"]) < TOL  # with beta the bearing and nu_R = V
    expected = "fails" if at_max > MISMATCH else "holds"
    assert verdict["(14)"].verdict == expected and verdict["(15)"].verdict == expected


def _measured_rates(x0, target, V_, Om, t=0.0):
    """Finite-difference (ddot, phidot) of a robot started at x0 with constant inputs."""
    traj = simulate(open_loop(lambda s: V_, lambda s: Om), still_target(target), x0, 0.1)
    s = traj.sample(0.01 + t)
    return s["d_dot"], s["phi_dot"]


def test_eq14_counterexample_is_physical(verdict):
    w = verdict["(14)"].witness  # robot at the origin heading along x, target at Delta
    target = (float(w[Delta_x]), float(w[Delta_y]))
    V_ = float(w[V])
    # the witness has a still target (nu_T = 0) and Omega = 0: start slightly before the
    # sample time so that the configuration at the sample is the witness's
    x0 = (-V_ * 0.01, 0.0, float(w[theta]))
    _, phidot = _measured_rates(x0, target, V_, float(w[Omega]))
    args = (Delta_x, Delta_y, theta, nu_R, nu_T, theta_T, Omega)
    printed = _f(P.EQ14.rows[0].rhs, *args)(*(float(w[s]) for s in args))
    assert abs(printed - phidot) > MISMATCH
    assert abs(phidot - 0.25) < TOL  # the value the note gives for the derived side
    assert "derived 1/4" in verdict["(14)"].note


def test_eq18_both_rows(verdict, sampled):
    row1 = _f(P.EQ18.rows[0].rhs, nu_R, phi, nuhat_T)
    row2 = _f(P.EQ18.rows[1].rhs, Omega, nu_R, d, phi, Omega_T)
    # with nu_R read as the actual speed, row 1 is right and row 2 is not
    err1 = max(abs(row1(s["V"], s["phi"], s["w_r"]) - s["d_dot"]) for s in sampled)
    err2 = max(
        abs(row2(s["Omega"], s["V"], s["d"], s["phi"], s["w_t"] / s["d"]) - s["phi_dot"])
        for s in sampled
    )
    assert err1 < TOL and err2 > MISMATCH
    # nor does flipping the sign of Omega alone (the clockwise reading) repair it
    err2_cw = max(
        abs(row2(-s["Omega"], s["V"], s["d"], s["phi"], s["w_t"] / s["d"]) - s["phi_dot"])
        for s in sampled
    )
    assert err2_cw > MISMATCH
    assert verdict["(18)"].verdict == "fails"


def test_eq18_counterexample_is_physical(verdict):
    w = verdict["(18)"].witness
    d_, phi_, V_, Om = (float(w[s]) for s in (d, phi, V, Omega))
    # robot at the origin heading along x; the target at distance d, bearing phi
    target = (d_ * np.cos(phi_), d_ * np.sin(phi_))
    traj = simulate(open_loop(lambda s: V_, lambda s: Om), still_target(target), (0, 0, 0), 0.1)
    ts = 0.0 + 1e-3 * np.arange(0, 5)  # one-sided: the configuration is the witness at t = 0
    phis = np.array([los(traj.state(t), np.array(target))[1] for t in ts])
    phidot = (-25 * phis[0] + 48 * phis[1] - 36 * phis[2] + 16 * phis[3] - 3 * phis[4]) / 12e-3
    printed = float(P.EQ18.rows[1].rhs.subs({Omega: Om, nu_R: V_, d: d_, phi: phi_, Omega_T: 0}))
    assert abs(phidot - (V_ / d_ * np.sin(phi_) - Om)) < 1e-6
    assert abs(printed - phidot) > MISMATCH


def test_eq19_sign_by_closed_loop_simulation(verdict):
    # pursuit needs Omega_F * phi > 0 under (4), (11): Omega = +k sin(phi) (continuous
    # across the wrap, the sign of phi on |phi| < pi) turns towards the target, the
    # printed sign turns away until the target is straight behind.  Table 1 (target
    # right -> turn right) has the first sign.
    target = (6.0, 3.0)

    def final_phi(sign):
        def law(t, q, p):
            _, phi_, _ = los(q, p)
            return 0.5, sign * 1.0 * np.sin(phi_)

        traj = simulate(law, still_target(target), (0.0, 0.0, -0.8), 10.0)
        return abs(los(traj.state(10.0), np.array(target))[1])

    start = abs(los(np.array([0.0, 0.0, -0.8]), np.array(target))[1])
    assert final_phi(+1) < 0.05 * start
    assert final_phi(-1) > 0.9 * np.pi
    assert verdict["(19)"].verdict == "convention"


def test_eq20_is_euler_forward(verdict):
    rhs = _f(
        sp.ImmutableMatrix(P.EQ20.rhs()),
        x_k,
        y_k,
        theta_k,
        V_k,
        sp.Symbol("Omega_k", real=True),
        T,
    )
    q0, V_, Om = np.array([0.5, -1.0, 0.4]), 0.8, 0.7

    def exact(T_):
        f = lambda t, q: [V_ * np.cos(q[2]), V_ * np.sin(q[2]), Om]  # noqa: E731
        return solve_ivp(f, (0, T_), q0, rtol=1e-12, atol=1e-13).y[:, -1]

    errors = [np.linalg.norm(np.ravel(rhs(*q0, V_, Om, T_)) - exact(T_)) for T_ in (0.1, 0.05)]
    assert 3.5 < errors[0] / errors[1] < 4.5  # local error O(T^2): Euler forward
    assert verdict["(20)"].verdict == "holds"


# --- relations ---------------------------------------------------------------------------------


def test_phi_range_needs_the_wrap(verdict):
    w = verdict["phi in (-pi, pi]"].witness
    raw = math.atan2(float(w[y_T] - w[y]), float(w[x_T] - w[x])) - float(w[theta])
    assert raw > math.pi
    wrapped = (raw + math.pi) % (2 * math.pi) - math.pi
    assert -math.pi < wrapped <= math.pi
    assert verdict["phi in (-pi, pi]"].verdict == "fails"


def test_nonintegrable_by_a_sideways_manoeuvre(verdict):
    q = np.zeros(3)
    for V_, Om in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        traj = simulate(open_loop(lambda t, v=V_: v, lambda t, w=Om: w), still_target(), q, 0.2)
        q = traj.state(0.2)
    assert abs(q[2]) < 1e-9 and abs(q[1]) > 0.01  # heading restored, displaced sideways
    assert verdict["(6) is non-integrable"].verdict == "holds"


def test_disturbance_bounds_by_freezing_the_robot(verdict):
    # the target's own contribution to the rates: differentiate with the robot frozen
    for traj in scenarios().values():
        for t in (1.0, 4.0, 9.0):
            q = traj.state(t)
            ts = t + 1e-3 * np.arange(-2, 3)
            d_, phi_, _ = np.array([los(q, traj.target.position(s)) for s in ts]).T
            speed = np.linalg.norm(traj.target.velocity(t))
            assert abs(fd5(d_)) <= speed + 1e-8
            assert abs(fd5(phi_)) <= speed / d_[2] + 1e-8
    assert verdict["|nuhat_T| <= nu_T"].verdict == "holds"
    assert verdict["|Omega_T| <= nu_T/d"].verdict == "holds"


def test_delta_dot_needs_V(verdict):
    for traj in scenarios().values():
        for t in (2.0, 6.0):
            ts = t + 1e-3 * np.arange(-2, 3)
            delta_x = [traj.target.position(s)[0] - traj.state(s)[0] for s in ts]
            q, v = traj.state(t), traj.target.velocity(t)
            V_, _ = traj.law(t, q, traj.target.position(t))
            assert abs(fd5(delta_x) - (v[0] - V_ * np.cos(q[2]))) < TOL
    w = verdict["Delta-dot"].witness
    printed = _f(P.REL_DELTA_DOT.rows[0].rhs, nu_T, theta_T, nu_R, theta)
    true = -float(w[V]) * math.cos(float(w[theta]))  # still target
    assert abs(printed(*(float(w[s]) for s in (nu_T, theta_T, nu_R, theta))) - true) > MISMATCH
    assert verdict["Delta-dot"].verdict == "fails"


def test_beta_conventions(verdict, sampled):
    for s in sampled:
        delta = np.array([s["x_T"] - s["x"], s["y_T"] - s["y"]])
        beta9 = math.atan2(s["y"] - s["y_T"], s["x"] - s["x_T"])  # the orientation of (9)
        bearing = s["psi"]
        assert np.allclose(delta, s["d"] * np.array([np.cos(bearing), np.sin(bearing)]))
        assert np.allclose(delta, -s["d"] * np.array([np.cos(beta9), np.sin(beta9)]))
        # theta + phi - beta = pi holds (mod 2 pi) for beta9 only
        assert np.isclose(np.cos(s["theta"] + s["phi"] - beta9), -1.0)
        assert np.isclose(np.cos(s["theta"] + s["phi"] - bearing), 1.0)
    assert verdict["Delta = d (cos beta, sin beta)"].verdict == "convention"
    assert verdict["theta + phi - beta = pi"].verdict == "convention"
    # the witnesses: (9)'s beta breaks Delta = d (cos, sin) beta; the bearing breaks the other
    w = {k_.name: float(v) for k_, v in verdict["Delta = d (cos beta, sin beta)"].witness.items()}
    delta = np.array([w["x_T"] - w["x"], w["y_T"] - w["y"]])
    beta9 = math.atan2(w["y"] - w["y_T"], w["x"] - w["x_T"])
    assert not np.allclose(delta, np.hypot(*delta) * np.array([np.cos(beta9), np.sin(beta9)]))
    w = {k_.name: float(v) for k_, v in verdict["theta + phi - beta = pi"].witness.items()}
    _, phi_, psi_ = los(np.array([w["x"], w["y"], w["theta"]]), np.array([w["x_T"], w["y_T"]]))
    assert not np.isclose(np.cos(w["theta"] + phi_ - psi_), -1.0)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.2, 5), st.floats(-3, 3), st.floats(-3, 3), st.floats(0, 2), st.floats(0, 1))
def test_14_to_15_and_the_identity(d_, beta_, theta_, nuR, nuT):
    args14 = (Delta_x, Delta_y, theta, nu_R, nu_T, theta_T, Omega)
    args15 = (d, beta, theta, nu_R, nu_T, theta_T, Omega)
    v14 = _f(P.EQ14.rows[0].rhs, *args14)(
        d_ * np.cos(beta_), d_ * np.sin(beta_), theta_, nuR, nuT, 0.3, 0.1
    )
    v15 = _f(P.EQ15.rows[0].rhs, *args15)(d_, beta_, theta_, nuR, nuT, 0.3, 0.1)
    assert np.isclose(v14, v15)
    lhs = np.cos(beta_) * np.sin(theta_) - np.sin(beta_) * np.cos(theta_)
    assert np.isclose(lhs, np.sin(theta_ - beta_))


def test_step_15_to_16_by_finite_differences(verdict, sampled):
    # the route printed (beta = theta + phi - pi) gives -(V/d) sin(phi); the measured
    # phidot has +(V/d) sin(phi)
    route = lambda s: -s["V"] / s["d"] * np.sin(s["phi"]) - s["Omega"] + s["w_t"] / s["d"]  # noqa: E731
    assert max(abs(route(s) - s["phi_dot"]) for s in sampled) > MISMATCH
    assert verdict["(15) -> (16)"].verdict == "fails"
    assert verdict["(14) -> (15)"].verdict == "holds"
    assert verdict["sin(theta - beta) identity"].verdict == "holds"


def test_18_is_not_12_and_16_collected(verdict):
    row2 = _f(P.EQ18.rows[1].rhs, Omega, nu_R, d, phi, Omega_T)
    eq16 = _f(P.EQ16.rows[0].rhs, nu, d, phi, Omega, Omega_T)
    assert abs(row2(0.3, 1.0, 2.0, 0.5, 0.0) - eq16(1.0, 2.0, 0.5, 0.3, 0.0)) > MISMATCH
    assert verdict["(18) collects (12) and (16)"].verdict == "fails"
    w = {k_.name: float(v) for k_, v in verdict["(18) collects (12) and (16)"].witness.items()}
    args = (w["Omega"], w["nu_R"], w["d"], w["phi"], w["Omega_T"])
    assert abs(row2(*args) - eq16(w["nu_R"], w["d"], w["phi"], w["Omega"], w["Omega_T"])) > 0.1
