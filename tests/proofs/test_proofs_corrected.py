"""Tests of fuzzytrack.proofs.corrected: the corrected Lyapunov derivative and its conditions.

The derivative of W = phi^2/2 + lambda/2 (d - d_s)^2 is measured by finite differences
along closed-loop trajectories (the oracle, with the velocity rule written here from
scratch), the worst cases and thresholds are checked by brute force, and the
ultimate-boundedness statement by simulating moving targets.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import sympy as sp
from fuzzytrack.proofs import corrected as C
from fuzzytrack.proofs.symbols import Omega, b, d, d_s, k, lam, nu_R, nu_T, phi, w_r, w_t
from hypothesis import given, settings
from hypothesis import strategies as st
from test_proofs_oracle import (
    TOL,
    H,
    circling_target,
    fd5,
    los,
    simulate,
    straight_target,
    unwrap_around,
)

PAR = {"lam": 1.0, "d_s": 2.0, "nu_R": 1.0, "nu_T": 0.5, "b": 1.0}


@cache
def _num(name: str):
    """Lambdified expressions of fuzzytrack.proofs.corrected, with the parameters as arguments."""
    common = (lam, d_s, nu_R, b)
    exprs = {
        "wdot": (C.wdot(), (d, phi, Omega, w_r, w_t, *common)),
        "box": (C.wdot_worst("box"), (d, phi, Omega, *common, nu_T)),
        "disc": (C.wdot_worst("disc"), (d, phi, Omega, *common, nu_T)),
        "k_box": (C.k_required("box"), (d, phi, *common, nu_T)),
    }
    expr, args = exprs[name]
    return sp.lambdify(args, expr, "numpy")


def _p():
    return (PAR["lam"], PAR["d_s"], PAR["nu_R"], PAR["b"])


def _rule(d_):
    return PAR["nu_R"] * np.clip((d_ - PAR["d_s"]) / PAR["b"], -1, 1)


def _law(gain=1.5):
    def law(t, q, p):
        d_, phi_, _ = los(q, p)
        return _rule(d_), gain * np.sin(phi_)  # continuous across the wrap

    return law


def test_wdot_matches_finite_differences_along_closed_loops():
    targets = (
        circling_target(center=(3.0, 1.0), radius=1.0, rate=0.3, drift=(0.1, 0.0)),
        straight_target(start=(2.0, 3.0), velocity=(0.45, -0.2)),
    )
    checked = 0
    for target in targets:
        traj = simulate(_law(), target, (0.0, 0.0, 1.0), 10.0)
        for t in np.linspace(0.3, 9.7, 25):
            s = traj.sample(t)
            if abs(abs(s["d"] - PAR["d_s"]) - PAR["b"]) < 0.02:
                continue  # the velocity rule's kink: W(t) is only C^1 there
            ts = t + H * np.arange(-2, 3)
            vals = np.array([los(traj.state(u), target.position(u)) for u in ts])
            phis = unwrap_around(vals[:, 1])
            W = phis**2 / 2 + PAR["lam"] / 2 * (vals[:, 0] - PAR["d_s"]) ** 2
            model = _num("wdot")(s["d"], s["phi"], s["Omega"], s["w_r"], s["w_t"], *_p())
            assert abs(fd5(W) - model) < TOL
            checked += 1
    assert checked > 30


@settings(max_examples=200, deadline=None)
@given(
    st.floats(0.05, 8),
    st.floats(-np.pi, np.pi),
    st.floats(-3, 3),
    st.floats(-1, 1),
    st.floats(-np.pi, np.pi),
)
def test_worst_cases_dominate_every_admissible_target(d_, phi_, om, radius, angle):
    nu_t = PAR["nu_T"]
    wr_, wt_ = nu_t * radius * np.cos(angle), nu_t * radius * np.sin(angle)  # in the disc
    actual = _num("wdot")(d_, phi_, om, wr_, wt_, *_p())
    disc = _num("disc")(d_, phi_, om, *_p(), nu_t)
    box = _num("box")(d_, phi_, om, *_p(), nu_t)
    assert actual <= disc + 1e-9 <= box + 2e-9
    # the box supremum is attained at a vertex, the disc one on the circle
    c_r, c_t = PAR["lam"] * (d_ - PAR["d_s"]), phi_ / d_
    vertex = _num("wdot")(d_, phi_, om, nu_t * np.sign(c_r), nu_t * np.sign(c_t), *_p())
    assert abs(vertex - box) < 1e-9
    norm = np.hypot(c_r, c_t)
    if norm > 0:
        best = _num("wdot")(d_, phi_, om, nu_t * c_r / norm, nu_t * c_t / norm, *_p())
        assert abs(best - disc) < 1e-9


@settings(max_examples=200, deadline=None)
@given(st.floats(0.05, 6), st.floats(-np.pi, np.pi).filter(lambda v: abs(v) > 1e-3))
def test_k_required_is_the_threshold(d_, phi_):
    k_req = _num("k_box")(d_, phi_, *_p(), PAR["nu_T"])
    eps = 1e-6 * (1 + abs(k_req))
    above = _num("box")(d_, phi_, (k_req + eps) * phi_, *_p(), PAR["nu_T"])
    below = _num("box")(d_, phi_, (k_req - eps) * phi_, *_p(), PAR["nu_T"])
    assert above < 0 < below


def test_distance_band_by_brute_force():
    half = float(C.distance_band().half_width.subs({b: PAR["b"], nu_T: 0.5, nu_R: 1.0}))
    ds = np.linspace(0.05, 6, 20001)
    worst0 = _num("box")(ds, 0.0, 0.0, *_p(), PAR["nu_T"])
    not_negative = ds[worst0 >= -1e-12]
    assert abs(not_negative.min() - (PAR["d_s"] - half)) < 1e-3
    assert abs(not_negative.max() - (PAR["d_s"] + half)) < 1e-3
    with np.errstate(divide="ignore", invalid="ignore"):
        k_req = _num("k_box")(ds, 0.0, *_p(), PAR["nu_T"])
    assert np.all(np.isposinf(k_req[worst0 >= 0])) and np.all(np.isneginf(k_req[worst0 < 0]))


def test_levels_keep_the_safe_distance():
    values = {lam: PAR["lam"], d_s: PAR["d_s"], nu_R: 1.0, nu_T: 0.5, b: PAR["b"]}
    c_max = float(C.level_max().subs(values))
    c_min = float(C.level_min().subs(values))
    D, P = np.meshgrid(np.linspace(-1, 5, 601), np.linspace(-4, 4, 801))
    W = P**2 / 2 + PAR["lam"] / 2 * (D - PAR["d_s"]) ** 2
    assert np.all(D[W < c_max] > 0) and np.all(np.abs(P[W < c_max]) < np.pi)
    assert PAR["lam"] / 2 * PAR["d_s"] ** 2 >= c_max  # W at the collision point (d, phi) = (0, 0)
    half = PAR["b"] * 0.5 / 1.0
    assert np.isclose(c_min, PAR["lam"] / 2 * half**2)


def test_obstruction_growth_rate():
    growth = float(C.obstruction().subs({lam: PAR["lam"], nu_R: 1.0, nu_T: 0.5}))
    ds = np.array([100.0, 1000.0])
    worst = _num("box")(ds, np.pi, 0.0, *_p(), PAR["nu_T"])
    assert np.allclose(worst / (ds - PAR["d_s"]), growth, rtol=1e-2)
    # no bounded steering helps: |Omega| <= pi/2 rad/s at phi = pi
    assert _num("box")(50.0, np.pi, np.pi / 2, *_p(), PAR["nu_T"]) > 0


C_IN, C_OUT = 0.2, 1.5


def _bounded_law(q_unused, d_, phi_):
    return _rule(d_), 2.0 * np.clip(phi_, -np.pi / 4, np.pi / 4)  # |Omega| <= pi/2


def test_conditions_hold_for_a_bounded_reference_law():
    values = {lam: PAR["lam"], d_s: PAR["d_s"], nu_R: 1.0, nu_T: 0.5, b: PAR["b"]}
    assert float(C.level_min().subs(values)) < C_IN < C_OUT < float(C.level_max().subs(values))
    D, P = np.meshgrid(np.linspace(0.2, 4.0, 700), np.linspace(-2.0, 2.0, 701))
    W = P**2 / 2 + PAR["lam"] / 2 * (D - PAR["d_s"]) ** 2
    annulus = (W >= C_IN) & (W <= C_OUT)
    _, Om = _bounded_law(None, D, P)
    worst = _num("box")(D[annulus], P[annulus], Om[annulus], *_p(), PAR["nu_T"])
    assert worst.max() < 0


@pytest.mark.parametrize(
    "target",
    [
        straight_target(start=(3.0, 0.0), velocity=(0.5, 0.0)),  # receding at nu_T
        circling_target(center=(1.0, 1.0), radius=1.5, rate=0.3, drift=(0.0, 0.0)),
        circling_target(center=(2.0, -1.0), radius=0.8, rate=-0.5, drift=(0.05, 0.05)),
    ],
)
def test_ultimate_boundedness_by_simulation(target):
    # start on the boundary of {W <= C_OUT}: it must stay inside and enter {W <= C_IN}
    x_T0, y_T0 = target.position(0.0)
    e0, phi0 = 1.1, -0.7  # W = 0.245 + 0.605 = 0.85 < C_OUT
    d0 = PAR["d_s"] + e0
    psi0 = 0.3  # bearing robot -> target
    x0 = (x_T0 - d0 * np.cos(psi0), y_T0 - d0 * np.sin(psi0), psi0 - phi0)

    def law(t, q, p):
        d_, phi_, _ = los(q, p)
        return _bounded_law(q, d_, phi_)

    traj = simulate(law, target, x0, 40.0)
    ts = np.linspace(0, 40, 801)
    vals = np.array([los(traj.state(t), target.position(t)) for t in ts])
    W = vals[:, 1] ** 2 / 2 + PAR["lam"] / 2 * (vals[:, 0] - PAR["d_s"]) ** 2
    assert np.isclose(W[0], 0.85)
    assert W.max() <= C_OUT and vals[:, 0].min() > 0
    entered = np.argmax(W <= C_IN)
    assert W[entered] <= C_IN and np.all(W[entered:] <= C_IN)


def test_statement_fields():
    s = C.statement()
    assert s.verdict == "holds" and len(s.conditions) == 4
    assert set(s.as_dict()) >= {"candidate", "wdot", "k_required", "conclusion", "obstruction"}
    assert C.k_required("box").has(sp.Piecewise) and k not in C.k_required("box").free_symbols
