"""Tests of fuzzytrack.proofs.callables: the numpy and CasADi functions are the derived
dynamics."""

from __future__ import annotations

import inspect

import casadi as ca
import numpy as np
import pytest
from fuzzytrack.controller.errors import InputError
from fuzzytrack.proofs import callables as F
from hypothesis import given, settings
from hypothesis import strategies as st
from test_proofs_oracle import TOL, samples, scenarios

PAR = {"lam": 0.8, "d_s": 2.0, "nu_R": 1.0, "nu_T": 0.5, "b": 1.2}

PUBLIC = (
    F.d_dot,
    F.phi_dot,
    F.los_disturbances,
    F.velocity_rule,
    F.paper_lyapunov,
    F.paper_vdot,
    F.paper_vdot_printed,
    F.paper_vdot_bound,
    F.paper_kmin,
    F.corrected_lyapunov,
    F.corrected_vdot,
    F.corrected_vdot_worst,
    F.corrected_k_required,
    F.corrected_distance_band,
    F.corrected_levels,
    F.casadi_function,
    F.to_casadi,
)


@pytest.fixture(scope="module")
def sampled():
    return samples(scenarios(), n=15)


def test_rates_match_finite_differences(sampled):
    for s in sampled:
        w_r, w_t = F.los_disturbances(s["psi"], s["v_x"], s["v_y"])
        assert abs(w_r - s["w_r"]) < 1e-12 and abs(w_t - s["w_t"]) < 1e-12
        assert abs(F.d_dot(s["d"], s["phi"], s["V"], w_r) - s["d_dot"]) < TOL
        assert abs(F.phi_dot(s["d"], s["phi"], s["V"], s["Omega"], w_t) - s["phi_dot"]) < TOL


def test_paper_vdot_is_the_chain_rule(sampled):
    for s in sampled:
        expected = s["phi"] * s["phi_dot"] + 0.7 * s["d_dot"]
        got = F.paper_vdot(s["d"], s["phi"], s["V"], s["Omega"], s["w_r"], s["w_t"], lam=0.7)
        assert abs(got - expected) < 10 * TOL


def test_broadcasting_and_shapes():
    d = np.linspace(1, 3, 4)[:, None]
    phi = np.linspace(-1, 1, 5)[None, :]
    assert F.d_dot(d, phi, 1.0, 0.0).shape == (4, 5)
    assert F.phi_dot(d, phi, 0.5, 0.1, 0.0).shape == (4, 5)
    assert F.corrected_k_required(d, phi, **PAR).shape == (4, 5)
    assert F.paper_kmin(d, lam=1.0, nu_R=1.0, nu_T=0.5).shape == (4, 1)
    assert F.velocity_rule(2.0, d_s=2.0, nu_R=1.0, b=1.0).shape == ()
    assert F.paper_lyapunov(d, phi, lam=1.0).dtype == np.float64


def test_closed_forms():
    assert np.allclose(
        F.velocity_rule(np.array([0.0, 1.5, 2.0, 2.6, 9.0]), d_s=2.0, nu_R=1.0, b=1.0),
        [-1.0, -0.5, 0.0, 0.6, 1.0],
    )
    assert F.corrected_distance_band(nu_R=1.0, nu_T=0.5, b=1.2) == pytest.approx(0.6)
    c_min, c_max = F.corrected_levels(**PAR)
    assert c_min == pytest.approx(0.8 / 2 * 0.6**2) and c_max == pytest.approx(0.8 * 2.0)
    # the paper's threshold: nu_R/d + lam nu_R/2 + nu_T^2/(4 lam (nu_R - nu_T) d^2)
    assert F.paper_kmin(0.5, lam=1.0, nu_R=1.0, nu_T=0.5) == pytest.approx(2 + 0.5 + 0.5)


def _random_args(spec_names, draw):
    values = []
    for name in spec_names:
        if name in ("d", "b", "lam", "nu_R", "d_s"):
            values.append(draw(st.floats(0.1, 5)))
        elif name == "nu_T":
            values.append(draw(st.floats(0.0, 0.09)))  # below the nu_R range
        elif name == "phi_max":
            values.append(draw(st.sampled_from([np.pi / 2, np.inf])))
        else:
            values.append(draw(st.floats(-3, 3)))
    return values


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(F.CASADI_NAMES), st.data())
def test_casadi_agrees_with_numpy(name, data):
    names = F._SPECS[name].names
    args = _random_args(names, data.draw)
    fun = F.casadi_function(name)
    assert fun.name_in() == list(names)
    numpy_out = F._numpy(name)(*args)
    casadi_out = fun(*args)
    casadi_out = casadi_out if isinstance(casadi_out, tuple) else (casadi_out,)
    for a, c in zip(numpy_out, casadi_out, strict=True):
        c = float(c)
        assert (np.isinf(a) and np.isinf(c) and np.sign(a) == np.sign(c)) or np.isclose(
            a, c, rtol=1e-10, atol=1e-12
        )


def test_casadi_mx_and_map():
    fun = F.casadi_function("corrected_vdot_worst_disc", "MX")
    batch = fun.map(3)
    d = np.array([[1.0, 2.5, 4.0]])
    out = np.asarray(batch(d, 0.3, 0.5, PAR["lam"], 2.0, 1.0, 0.5, 1.2)).ravel()
    ref = F.corrected_vdot_worst(d.ravel(), 0.3, 0.5, disturbance="disc", **PAR)
    assert np.allclose(out, ref)
    # gradients are available to an optimiser
    x = ca.SX.sym("x", 2)
    g = ca.gradient(F.casadi_function("phi_dot")(x[0], x[1], 1.0, 0.2, 0.0), x)
    grad = np.asarray(ca.Function("g", [x], [g])([2.0, 0.5])).ravel()
    assert np.allclose(grad, [-np.sin(0.5) / 4.0, np.cos(0.5) / 2.0])


def test_errors_name_the_argument():
    with pytest.raises(InputError, match="d must be > 0"):
        F.d_dot(np.array([1.0, 0.0]), 0.0, 1.0, 0.0)
    with pytest.raises(InputError, match="disturbance"):
        F.corrected_vdot_worst(1.0, 0.0, 0.0, disturbance="ball", **PAR)
    with pytest.raises(InputError, match="unknown callable"):
        F.casadi_function("nope")
    with pytest.raises(InputError, match="nu_R > nu_T"):
        F.paper_kmin(1.0, lam=1.0, nu_R=0.4, nu_T=0.5)
    with pytest.raises(NotImplementedError):
        F.to_casadi(__import__("sympy").gamma(F.S.d), {F.S.d: ca.SX.sym("d")})


def test_public_functions_are_documented():
    for f in PUBLIC:
        doc = inspect.getdoc(f)
        assert doc and len(doc.splitlines()) >= 3, f.__name__
        assert "Parameters" in doc, f.__name__


@pytest.mark.parametrize("disturbance", ["box", "disc"])
@pytest.mark.parametrize("d", [1.0, 2.0])
def test_required_gain_at_an_underflowing_phi_is_its_limit(disturbance, d):
    # phi**2 underflows to 0 for |phi| < 1e-154 rad: the value must be the phi -> 0
    # limit, not 0/0: -inf at d = 1 m (outside the band |d - d_s| <= b nu_T / nu_R),
    # +inf at d = d_s (inside it), where the numerator vanishes with phi too.
    args = dict(lam=1.0, d_s=2.0, nu_R=1.0, nu_T=0.05, b=1.0, disturbance=disturbance)
    at_zero = F.corrected_k_required(d, 0.0, **args)
    assert at_zero == (-np.inf if d == 1.0 else np.inf)
    for phi in (2.2e-313, -1e-200, 1e-170):  # phi**2 == 0.0 in floating point
        with np.errstate(over="ignore", invalid="ignore"):
            assert F.corrected_k_required(d, phi, **args) == at_zero
