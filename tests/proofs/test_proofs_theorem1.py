"""Tests of fuzzytrack.proofs.theorem1: each step of the proof against independent numbers.

The derivative of the paper's candidate V_L = phi^2/2 + lambda d is measured by finite
differences along simulated trajectories of (4) (the oracle), the inequalities are
checked by brute force, and the claimed conclusion by simulation.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import sympy as sp
from fuzzytrack.controller.paper import MIRROR_ANGLE, MIRROR_STEERING, TABLE_1
from fuzzytrack.proofs import printed as P
from fuzzytrack.proofs import theorem1 as T1
from fuzzytrack.proofs.symbols import Omega_T, d, k, k_min, lam, nu_R, nu_T, nuhat_T, phi
from hypothesis import given, settings
from hypothesis import strategies as st
from test_proofs_oracle import TOL, H, circling_target, fd5, los, simulate, still_target

LAM, NU_R, K = 0.3, 1.0, 1.5


@pytest.fixture(scope="module")
def finding():
    items = T1.hypotheses(tuple(TABLE_1)) + T1.steps() + (T1.conclusion(),)
    return {f.name: f for f in items}


@cache
def _f(expr, *symbols):
    return sp.lambdify(symbols, expr, "numpy")


def test_pursuit_sign_of_table_1_and_its_mirror():
    assert T1.pursuit_sign(TABLE_1) == 1
    mirrored = [(dist, MIRROR_ANGLE[a], MIRROR_STEERING[s]) for dist, a, s in TABLE_1]
    assert T1.pursuit_sign(mirrored + [r for r in TABLE_1 if r[1] == "f"]) == 1
    flipped = [(dist, a, MIRROR_STEERING[s]) for dist, a, s in TABLE_1]  # right -> turn left
    assert T1.pursuit_sign(flipped) == -1
    assert T1.pursuit_sign(TABLE_1[:1] + tuple(flipped[:1])) == 0
    assert T1.pursuit_sign([]) == 0


def _vdot_samples(law, t_end=6.0, theta0=0.5):
    """(measured dV_L/dt, sample) along a closed loop around a circling target.

    Keep ``t_end`` short for a law that turns away: phi must not reach the wrap at +-pi,
    where Omega = k phi jumps.
    """
    target = circling_target(center=(3.0, 2.0), radius=1.0, rate=0.3, drift=(0.05, 0.0))
    traj = simulate(law, target, (0.0, 0.0, theta0), t_end)
    out = []
    for t in np.linspace(0.2, t_end - 0.2, 12):
        ts = t + H * np.arange(-2, 3)
        vals = [los(traj.state(s), traj.target.position(s)) for s in ts]
        d_, phi_, _ = np.array(vals).T
        measured = fd5(phi_**2 / 2 + LAM * d_)
        out.append((measured, traj.sample(t)))
    return out


def _pursuit(sign, speed=lambda t: NU_R):
    def law(t, q, p):
        _, phi_, _ = los(q, p)
        return speed(t), sign * K * phi_

    return law


def _printed_vdot(s):
    f = _f(P.PROOF_VDOT.rows[0].rhs, d, phi, k, Omega_T, nuhat_T, lam, nu_R)
    return f(s["d"], s["phi"], K, s["w_t"] / s["d"], s["w_r"], LAM, NU_R)


def test_printed_vdot_is_right_only_at_top_speed_with_table_1_sign(finding):
    at_top = _vdot_samples(_pursuit(+1))
    assert max(abs(m - _printed_vdot(s)) for m, s in at_top) < TOL
    assert finding["V-dot against the correct dynamics with Omega_F = +k phi"].verdict == "holds"
    # (19) as printed (Omega = -k phi, Omega CCW): the printed V-dot is wrong
    away = _vdot_samples(_pursuit(-1), t_end=1.0, theta0=0.8)
    assert max(abs(s["phi"]) for _, s in away) < 3.0
    assert max(abs(m - _printed_vdot(s)) for m, s in away) > 1e-2
    assert finding["V-dot against the correct dynamics with (19) as printed"].verdict == "fails"
    # a robot that is not at top speed: wrong again
    slow = _vdot_samples(_pursuit(+1, speed=lambda t: 0.5 + 0.3 * np.sin(t)))
    assert max(abs(m - _printed_vdot(s)) for m, s in slow) > 1e-2


def test_vdot_from_printed_18_19_is_not_the_printed_one(finding):
    f = _f(T1.vdot_from_printed_18_19(), d, phi, k, Omega_T, nuhat_T, lam, nu_R)
    at_top = _vdot_samples(_pursuit(+1))
    gaps = [
        abs(f(s["d"], s["phi"], K, s["w_t"] / s["d"], s["w_r"], LAM, NU_R) - _printed_vdot(s))
        for _, s in at_top
    ]
    assert max(gaps) > 1e-2
    assert finding["V-dot from the printed (18) and (19)"].verdict == "fails"


@settings(max_examples=200, deadline=None)
@given(st.floats(-np.pi / 2, np.pi / 2), st.floats(0.1, 3), st.floats(0.1, 3))
def test_the_four_inequalities_on_the_stated_range(phi_, lam_, nu_r):
    assert np.cos(phi_) >= 1 - phi_**2 / 2 - 1e-15
    assert phi_ * np.sin(phi_) <= phi_**2 + 1e-15
    # the direction in which the proof uses the first one
    assert -lam_ * nu_r * np.cos(phi_) <= -lam_ * nu_r + lam_ * nu_r * phi_**2 / 2 + 1e-12


def test_inequality_verdicts(finding):
    grid = np.linspace(-10, 10, 20001)  # they hold beyond |phi| < pi/2 too
    assert np.all(np.cos(grid) - 1 + grid**2 / 2 >= -1e-12)
    assert np.all(grid**2 - grid * np.sin(grid) >= -1e-12)
    for name in ("cos(phi) >= 1 - phi^2/2", "phi sin(phi) <= phi^2"):
        assert finding[name].verdict == "holds"


@settings(max_examples=100, deadline=None)
@given(
    st.floats(0.05, 10),
    st.floats(-np.pi / 2, np.pi / 2),
    st.floats(0, 5),
    st.floats(0, 5),
    st.floats(-1, 1),
    st.floats(-1, 1),
)
def test_bound_dominates_the_printed_vdot(d_, phi_, kmin_, extra, u_t, u_r):
    nu_t = 0.5
    printed = _f(P.PROOF_VDOT.rows[0].rhs, d, phi, k, Omega_T, nuhat_T, lam, nu_R)
    bound = _f(T1.bound_printed(), d, phi, k_min, lam, nu_R, nu_T)
    v = printed(d_, phi_, kmin_ + extra, u_t * nu_t / d_, u_r * nu_t, 0.7, 1.0)
    assert v <= bound(d_, phi_, kmin_, 0.7, 1.0, nu_t) + 1e-9


@pytest.mark.parametrize("phi_max", [np.inf, np.pi / 2])
def test_kmin_is_the_exact_threshold(phi_max):
    f = _f(T1.kmin_paper(phi_max if np.isfinite(phi_max) else sp.oo), d, lam, nu_R, nu_T)
    bound = _f(T1.bound_printed(), d, phi, k_min, lam, nu_R, nu_T)
    top = min(phi_max, 60.0)
    grid = np.concatenate([-np.geomspace(1e-4, top, 4000), np.geomspace(1e-4, top, 4000)])
    for d_, lam_ in ((0.2, 0.5), (1.0, 1.0), (4.0, 2.0)):
        kmin_ = f(d_, lam_, 1.0, 0.5)
        assert bound(d_, grid, kmin_ * (1 + 1e-6), lam_, 1.0, 0.5).max() < 0
        assert bound(d_, grid, kmin_ * (1 - 1e-3), lam_, 1.0, 0.5).max() > 0


def test_no_constant_kmin_works_near_collision(finding):
    f = _f(T1.kmin_paper(), d, lam, nu_R, nu_T)
    ds = np.geomspace(1e-3, 1, 10)
    assert np.all(np.diff(f(ds, 1.0, 1.0, 0.5)) < 0) and f(1e-3, 1.0, 1.0, 0.5) > 1e4
    assert finding["choice of lambda and k_min"].verdict == "fails"
    assert finding["a uniform k_min > 0"].verdict == "fails"


def test_final_bound_counterexample_is_positive(finding):
    point = T1.final_bound_counterexample()
    printed = _f(P.PROOF_VDOT.rows[0].rhs, d, phi, k, Omega_T, nuhat_T, lam, nu_R)
    values = {s: float(v) for s, v in point.items()}
    v = printed(*(values[s] for s in (d, phi, k, Omega_T, nuhat_T, lam, nu_R)))
    assert v > 0
    assert values[k] * abs(values[phi]) <= 2 * np.pi / 4 + 1e-12  # |Omega_F| <= K_omega 45 deg
    assert (
        abs(values[nuhat_T]) <= values[nu_T] and abs(values[Omega_T]) <= values[nu_T] / values[d]
    )
    assert finding["final bound"].verdict == "fails"


def test_conclusion_by_simulation(finding):
    # the proof's own model (V = nu_R, pursuit): the robot hits the target in finite time
    target = still_target((4.0, 1.0))

    def hit(t, q):
        return np.hypot(*(target.position(t)[:2] - q[:2])) - 1e-3

    hit.terminal = True
    traj = simulate(_pursuit(+1), target, (0.0, 0.0, 0.2), 20.0, events=hit)
    assert traj.sol.t_events[0].size == 1 and traj.sol.t_events[0][0] < 4.5 / NU_R

    # the controller's velocity rule keeps the safe distance instead: d -> d_s, not 0
    d_s, b = 2.0, 1.0

    def rule(t, q, p):
        d_, phi_, _ = los(q, p)
        return NU_R * np.clip((d_ - d_s) / b, -1, 1), K * phi_

    traj = simulate(rule, target, (0.0, 0.0, 0.2), 40.0)
    d_end, phi_end, _ = los(traj.state(40.0), target.position(40.0))
    assert abs(d_end - d_s) < 1e-3 and abs(phi_end) < 1e-3
    assert finding["conclusion"].verdict == "fails"
    assert all(r == 0 for r in T1.rest_point_with_velocity_rule())


def test_remaining_findings_are_reported(finding):
    for name in ("LaSalle", "LaSalle's principle applies", "robot speed V = nu_R"):
        assert finding[name].verdict == "fails"
    assert finding["sign of (19) against Table 1, (4) and (11)"].verdict == "convention"
    assert finding["nu_R > nu_T"].verdict == "holds"
    for f in finding.values():
        assert set(f.as_dict()) == {
            "name", "label", "verdict", "printed", "derived", "note", "summary"
        }  # fmt: skip
