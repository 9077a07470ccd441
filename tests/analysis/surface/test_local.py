"""Tests of fuzzytrack.analysis.surface.local: the closed loop in python-control, its poles and the
Euler loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fis_text import fis_text
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.analysis.simulation.targets import Stationary
from fuzzytrack.analysis.surface.gain import zero_slope
from fuzzytrack.analysis.surface.local import (
    closed_loop,
    discrete_step,
    equilibrium,
    largest_stable_period,
    linearise,
    sampled_analysis,
)
from fuzzytrack.controller.config import default_config, load_fis_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.rules import rule_from_names
from fuzzytrack.controller.tracking import TrackingController, TrackingParams
from fuzzytrack.controller.variable import Term, Variable
from fuzzytrack.proofs import callables as pc


@pytest.fixture(scope="module")
def config():
    return default_config()


def two_set_controller(left_centre: float, right_centre: float) -> TrackingController:
    """phi is R (falling) or L (rising) over the whole circle; R -> right_centre, L -> left."""
    d = Variable("d", 0, 20, (Term("any", "trapmf", (0, 0, 20, 20)),))
    phi = Variable(
        "phi",
        -180,
        180,
        (Term("R", "trimf", (-180, -180, 180)), Term("L", "trimf", (-180, 180, 180))),
    )
    out = Variable(
        "steer",
        -45,
        45,
        (
            Term("r", "trimf", (right_centre - 10, right_centre, right_centre + 10)),
            Term("l", "trimf", (left_centre - 10, left_centre, left_centre + 10)),
        ),
    )
    rules = tuple(
        rule_from_names({"d": "any", "phi": a}, {"steer": s}, (d, phi), (out,))
        for a, s in (("R", "r"), ("L", "l"))
    )
    return TrackingController(Mamdani((d, phi), (out,), rules), TrackingParams(), "deg")


def rhs(ctl, x):
    """The closed-loop right-hand side, built directly (not through python-control)."""
    V, W = ctl.command(np.array([x[0]]), np.array([x[1]]))
    return np.array([pc.d_dot(x[0], x[1], V, 0.0)[0], pc.phi_dot(x[0], x[1], V, W, 0.0)[0]])


def central_jacobian(ctl, x0, h=1e-7):
    J = np.empty((2, 2))
    for i in range(2):
        e = np.zeros(2)
        e[i] = h
        J[:, i] = (rhs(ctl, x0 + e) - rhs(ctl, x0 - e)) / (2 * h)
    return J


def test_poles_match_an_independent_jacobian(config):
    ctl, p = config.controller, config.params
    lin = linearise(ctl)
    assert (lin.equilibrium.d, lin.equilibrium.phi) == (p.d_s, 0.0)
    J = central_jacobian(ctl, np.array([p.d_s, 0.0]))
    np.testing.assert_allclose(lin.A, J, atol=1e-5)
    np.testing.assert_allclose(
        np.sort(lin.poles.real), np.sort(np.linalg.eigvals(J).real), atol=1e-5
    )
    # and against the structure: -nu_R / b from the velocity rule, -k(d_s, 0) from the engine
    k0 = zero_slope(ctl, np.array([p.d_s])).k0[0]
    np.testing.assert_allclose(np.sort(lin.poles.real), np.sort([-p.nu_R / p.b, -k0]), atol=1e-5)
    assert lin.differentiable and lin.verdict == "asymptotically stable"
    np.testing.assert_allclose(lin.zeta, 1.0)
    np.testing.assert_allclose(lin.B, [[1.0, 0.0], [0.0, 1.0 / p.d_s]], atol=1e-6)


def test_nonlinear_system_has_the_named_signals(config):
    sys = closed_loop(config.controller)
    assert sys.state_labels == ["d", "phi"] and sys.input_labels == ["w_r", "w_t"]
    np.testing.assert_allclose(
        sys._rhs(0.0, [3.0, 0.4], [0.2, -0.1]),
        [
            pc.d_dot(3.0, 0.4, 1.0, 0.2),
            pc.phi_dot(3.0, 0.4, 1.0, config.controller.omega(3.0, 0.4), -0.1),
        ],
    )


def test_discrete_step_is_the_simulators_loop(config):
    ctl = config.controller
    d, phi = np.array([3.0, 2.5]), np.array([0.3, -1.0])
    d1, phi1 = discrete_step(ctl, d, phi, 0.1)
    # the same period with the simulator: robot at the origin, target at d e^{i phi}
    for i in range(2):
        target = Stationary((d[i] * math.cos(phi[i]), d[i] * math.sin(phi[i])))
        run = simulate(config.with_params(T=0.1).controller, target, [0.0, 0.0, 0.0], 0.1)
        assert run.d[1, 0] == pytest.approx(d1[i], abs=1e-12)
        assert run.phi[1, 0] == pytest.approx(phi1[i], abs=1e-12)


def test_largest_stable_period_against_direct_simulation(config):
    ctl = config.controller
    lin = linearise(ctl)
    sampled = sampled_analysis(ctl, lin)
    t_max = sampled.T_max
    assert t_max == pytest.approx(2.0, rel=1e-5)  # both poles at -1: T* = 2 / 1
    assert sampled.rho_below < 1 < sampled.rho_above
    assert sampled.deviation_from_euler < 1e-6
    np.testing.assert_allclose(np.abs(sampled.eigenvalues), 1 - config.params.T, atol=1e-6)
    p = config.params
    start = [[-(p.d_s + 0.02), 0.0, 0.01]]  # target at the origin, robot 2.02 m away
    errors = {}
    for factor in (0.9, 1.1):
        loop = config.with_params(T=factor * t_max).controller
        run = simulate(loop, Stationary(), start, 60 * t_max)
        errors[factor] = np.hypot(run.d[:, 0] - p.d_s, run.phi[:, 0])
    assert errors[0.9][-1] < 1e-3 * errors[0.9][0]  # decays below T*
    assert errors[1.1].max() > 10 * errors[1.1][0]  # grows above T*


def test_largest_stable_period_formula():
    assert largest_stable_period(np.diag([-1.0, -4.0])) == pytest.approx(0.5)
    A = np.array([[-1.0, 2.0], [-2.0, -1.0]])  # poles -1 +- 2j: T* = 2 * 1 / 5
    assert largest_stable_period(A) == pytest.approx(0.4)
    assert largest_stable_period(np.diag([-1.0, 0.0])) is None


def test_zero_slope_at_the_rest_point_is_inconclusive(config):
    # d_s = 5 m lies in the far region: far/rf, far/f, far/lf -> z, Omega_F = 0 near phi = 0
    ctl = config.with_params(d_s=5.0).controller
    lin = linearise(ctl)
    assert lin.verdict == "inconclusive"
    assert any("pole at 0" in n for n in lin.notes)
    sampled = sampled_analysis(ctl, lin)
    assert sampled.T_max is None and sampled.rho_below is None


def test_asymmetric_rule_base_reports_both_sides(tmp_path):
    fis = tmp_path / "asym.fis"
    fis.write_text(ASYMMETRIC_FIS)
    ctl = load_fis_config(fis).controller
    lin = linearise(ctl)
    assert not lin.differentiable
    assert lin.A[1, 1] != pytest.approx(lin.A_left[1, 1], rel=1e-3)
    sampled = sampled_analysis(ctl, lin)
    assert sampled.T_max == pytest.approx(
        min(largest_stable_period(lin.A), largest_stable_period(lin.A_left))
    )


def test_rest_point_off_zero_is_found():
    ctl = two_set_controller(left_centre=20.0, right_centre=-10.0)
    eq = equilibrium(ctl)
    assert eq.phi != 0.0
    assert abs(ctl.omega(eq.d, eq.phi)) < 1e-9


def test_no_rest_point_is_a_clear_error():
    ctl = two_set_controller(left_centre=30.0, right_centre=15.0)  # always turns left
    with pytest.raises(InputError, match="no rest point"):
        equilibrium(ctl)


ASYMMETRIC_FIS = fis_text(
    "asym",
    [
        ("d", "0 20", ("'any':'trapmf',[0 0 20 20]",)),
        (
            "phi",
            "-180 180",
            (
                "'right':'trimf',[-180 -180 0]",
                "'front':'trimf',[-90 0 90]",
                "'left':'trimf',[0 180 180]",
            ),
        ),
    ],
    [
        (
            "steer",
            "-45 45",
            ("'r':'trimf',[-30 -15 0]", "'z':'trimf',[-15 0 15]", "'l':'trimf',[0 30 45]"),
        )
    ],
    ["1 1, 1 (1) : 1", "1 2, 2 (1) : 1", "1 3, 3 (1) : 1"],
)


def test_no_rule_at_the_safe_distance_is_a_clear_error():
    d = Variable("d", 0, 20, (Term("near", "trimf", (0, 0, 1)), Term("far", "trimf", (3, 20, 20))))
    phi = Variable("phi", -180, 180, (Term("any", "trapmf", (-180, -180, 180, 180)),))
    out = Variable("steer", -45, 45, (Term("z", "trimf", (-15, 0, 15)),))
    rules = tuple(
        rule_from_names({"d": n, "phi": "any"}, {"steer": "z"}, (d, phi), (out,))
        for n in ("near", "far")
    )
    ctl = TrackingController(Mamdani((d, phi), (out,), rules), TrackingParams(), "deg")
    with pytest.raises(InputError, match="no rule fires at d = d_s = 2 m"):
        equilibrium(ctl)
