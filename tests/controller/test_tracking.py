"""Tests of fuzzytrack.controller.tracking: Omega, the velocity rule, wheel speeds, saturation.

The sign convention (docs/design.md): theta and Omega counter-clockwise positive,
phi > 0 when the target is on the robot's left.  Wheel kinematics are derived
here from the rigid-body velocity of each wheel's contact point.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.tracking import (
    TrackingController,
    TrackingParams,
    apply_wheel_limit,
    body_speeds,
    peak_wheel_speed,
    saturate_wheels,
    velocity_rule,
    wheel_speeds,
)
from fuzzytrack.controller.variable import Term, Variable
from hypothesis import given, settings
from hypothesis import strategies as st

CFG = default_config()
CTRL = CFG.controller


def grid(n_d: int = 41, n_phi: int = 73) -> tuple[np.ndarray, np.ndarray]:
    d, phi = np.meshgrid(np.linspace(0, 20, n_d), np.linspace(-math.pi, math.pi, n_phi))
    return d, phi


# --- symmetry and sign -------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(
    st.floats(-5.0, 30.0, allow_subnormal=False),
    st.floats(-math.pi, math.pi, allow_subnormal=False),
)
def test_omega_is_exactly_odd_in_phi(d: float, phi: float) -> None:
    """Omega_F(d, -phi) == -Omega_F(d, phi) bitwise (the engine is written for it)."""
    plus = CTRL.omega(np.array([d]), np.array([phi]))[0]
    minus = CTRL.omega(np.array([d]), np.array([-phi]))[0]
    assert minus == -plus
    deg = math.degrees(phi)
    out = CFG.fis.evaluate([[d, deg], [d, -deg]])[:, 0]
    assert out[1] == -out[0]


def test_omega_is_odd_on_the_whole_grid() -> None:
    d, phi = grid(81, 361)
    np.testing.assert_array_equal(CTRL.omega(d, -phi), -CTRL.omega(d, phi))


def test_target_on_the_left_turns_left() -> None:
    d, phi = grid()
    omega = CTRL.omega(d, phi)
    assert np.all(omega[phi > 0] >= 0)
    assert np.all(omega[phi < 0] <= 0)
    # Strictly where a turning set fires: |phi| >= 50 deg, or not purely "far" (d <= 3).
    strict = (np.abs(phi) >= math.radians(50)) | ((d <= 3.0) & (phi != 0))
    assert np.all(np.sign(omega[strict]) == np.sign(phi[strict]))
    assert np.all(omega[phi == 0] == 0)


def test_far_and_front_steers_straight() -> None:
    """Table 1 sends far & rf/f/lf to z: Omega_F = 0 there, so k(d, phi) = 0 (not > 0)."""
    d = np.full(5, 10.0)
    phi = np.radians([-40.0, -20.0, 0.0, 20.0, 40.0])
    np.testing.assert_array_equal(CTRL.omega(d, phi), np.zeros(5))


def test_geometry_turns_towards_the_target() -> None:
    """A target at (0, 5) seen from (0, 0) heading +x: phi = +pi/2, the robot turns CCW."""
    x, y, theta = 0.0, 0.0, 0.0
    xt, yt = 0.0, 5.0
    phi = math.atan2(yt - y, xt - x) - theta
    d = math.hypot(xt - x, yt - y)
    v, omega = CTRL.command(np.array([d]), np.array([phi]))
    assert phi == pytest.approx(math.pi / 2)
    assert omega[0] > 0
    # One Euler step of (20): the line-of-sight angle shrinks.
    T = CFG.params.T
    x, y, theta = (
        x + v[0] * math.cos(theta) * T,
        y + v[0] * math.sin(theta) * T,
        theta + omega[0] * T,
    )
    assert abs(math.atan2(yt - y, xt - x) - theta) < abs(phi)


# --- units at the boundary ------------------------------------------------------------


def _scaled(var: Variable, k: float) -> Variable:
    terms = tuple(Term(t.name, t.shape, tuple(p * k for p in t.params)) for t in var.terms)
    return Variable(var.name, var.lo * k, var.hi * k, terms)


def test_radian_system_gives_the_same_steering() -> None:
    fis = CFG.fis
    k = math.pi / 180
    rad = Mamdani(
        (fis.inputs[0], _scaled(fis.inputs[1], k)), (_scaled(fis.outputs[0], k),), fis.rules
    )
    ctrl_rad = TrackingController(rad, CFG.params, "rad")
    d, phi = grid()
    np.testing.assert_allclose(
        ctrl_rad.steering(d, phi), CTRL.steering(d, phi), rtol=1e-12, atol=1e-15
    )
    # steering is in radians: the largest command is below 45 deg.
    assert np.abs(CTRL.steering(d, phi)).max() <= math.radians(45)


def test_omega_is_gain_times_steering_and_keeps_shape() -> None:
    d, phi = grid()
    np.testing.assert_array_equal(CTRL.omega(d, phi), CFG.params.K_omega * CTRL.steering(d, phi))
    assert CTRL.omega(d, phi).shape == d.shape
    assert CTRL.omega(3.0, np.array([0.1, 0.2])).shape == (2,)


# --- linear velocity ------------------------------------------------------------------


def test_velocity_rule_values() -> None:
    d = np.array([0.0, 1.0, 1.5, 2.0, 2.5, 3.0, 10.0])
    # d_s = 2, b = 1, nu_R = 1: -1 below d_s - b, linear through 0 at d_s, 1 above d_s + b.
    np.testing.assert_allclose(velocity_rule(d, 2.0, 1.0, 1.0), [-1, -1, -0.5, 0, 0.5, 1, 1])
    np.testing.assert_allclose(
        velocity_rule(d, 2.0, 0.5, 2.0), [-0.5, -0.25, -0.125, 0, 0.125, 0.25, 0.5]
    )
    np.testing.assert_array_equal(
        CTRL.velocity(d, np.zeros_like(d)), velocity_rule(d, 2.0, 1.0, 1.0)
    )


# --- wheels --------------------------------------------------------------------------


def test_wheel_speeds_from_rigid_body_kinematics() -> None:
    """Each wheel's ground speed is V e_x + Omega e_z x r_wheel, left wheel at +l/2."""
    rng = np.random.default_rng(0)
    V, Om = rng.uniform(-2, 2, 50), rng.uniform(-3, 3, 50)
    r_w, track = 0.1, 0.8
    wl, wr = wheel_speeds(V, Om, r_w, track)
    for i in range(50):
        for pos, got in (
            (np.array([0.0, track / 2, 0.0]), wl[i]),
            (np.array([0.0, -track / 2, 0.0]), wr[i]),
        ):
            v = np.array([V[i], 0.0, 0.0]) + np.cross([0.0, 0.0, Om[i]], pos)
            assert got == pytest.approx(v[0] / r_w, abs=1e-12)
    assert np.all((wr > wl) == (Om > 0))


def test_body_speeds_invert_wheel_speeds() -> None:
    rng = np.random.default_rng(1)
    V, Om = rng.uniform(-2, 2, 100), rng.uniform(-3, 3, 100)
    back = body_speeds(*wheel_speeds(V, Om, 0.1, 0.8), 0.1, 0.8)
    np.testing.assert_allclose(back[0], V, atol=1e-14)
    np.testing.assert_allclose(back[1], Om, atol=1e-14)


def test_saturation_keeps_curvature() -> None:
    rng = np.random.default_rng(2)
    V, Om = rng.uniform(-2, 2, 200), rng.uniform(-4, 4, 200)
    limit = 12.0
    Vs, Oms, sat = saturate_wheels(V, Om, 0.1, 0.8, limit)
    wl, wr = wheel_speeds(Vs, Oms, 0.1, 0.8)
    assert np.all(np.maximum(np.abs(wl), np.abs(wr)) <= limit * (1 + 1e-12))
    np.testing.assert_allclose(Vs * Om, V * Oms, atol=1e-12)  # Omega / V unchanged
    assert np.all(np.sign(Vs) == np.sign(V)) and np.all(np.sign(Oms) == np.sign(Om))
    peak = np.maximum(*map(np.abs, wheel_speeds(V, Om, 0.1, 0.8)))
    np.testing.assert_array_equal(sat, peak > limit)
    np.testing.assert_array_equal(Vs[~sat], V[~sat])
    np.testing.assert_allclose(np.maximum(np.abs(wl), np.abs(wr))[sat], limit)
    Vi, Oi, si = saturate_wheels(V, Om, 0.1, 0.8, math.inf)
    np.testing.assert_array_equal(Vi, V)
    np.testing.assert_array_equal(Oi, Om)
    assert not si.any()


def test_peak_wheel_speed_is_the_faster_wheel_bit_for_bit() -> None:
    """(|V| + |Omega| l / 2) / r_w rounds exactly like max(|omega_L|, |omega_R|)."""
    rng = np.random.default_rng(3)
    n = 20_000
    scale = 10.0 ** rng.integers(-310, 300, n)  # subnormal to overflowing
    V = rng.standard_normal(n) * scale
    Om = rng.standard_normal(n) * rng.permutation(scale)
    V[:20], Om[20:40], V[40:60], Om[60:80], V[80:100] = 0.0, -0.0, np.nan, np.inf, -np.inf
    for r_w, track in ((0.1, 0.8), (0.05, 0.33), (0.3, 1.7)):
        peak = np.maximum(*map(np.abs, wheel_speeds(V, Om, r_w, track)))
        np.testing.assert_array_equal(peak_wheel_speed(V, Om, r_w, track), peak)


def test_apply_wheel_limit_is_saturate_wheels() -> None:
    rng = np.random.default_rng(4)
    params = TrackingParams(wheel_speed_max=12.0)
    V, Om = rng.uniform(-2, 2, 200), rng.uniform(-4, 4, 200)
    Vs, Oms, sat = saturate_wheels(V, Om, params.r_w, params.l, params.wheel_speed_max)
    assert sat.any() and not sat.all()
    for got, want in zip(apply_wheel_limit(V, Om, params), (Vs, Oms), strict=True):
        np.testing.assert_array_equal(got, want)
    # Below the limit the controller's own arrays come back as they are.
    V_free, Om_free = V[~sat], Om[~sat]
    got_V, got_Om = apply_wheel_limit(V_free, Om_free, params)
    assert got_V is V_free and got_Om is Om_free


def test_command_applies_saturation() -> None:
    params = TrackingParams(wheel_speed_max=5.0)
    ctrl = TrackingController(CFG.fis, params, "deg")
    d, phi = grid()
    V, Om = ctrl.command(d, phi)
    Vs, Oms, _ = saturate_wheels(ctrl.velocity(d, phi), ctrl.omega(d, phi), 0.1, 0.8, 5.0)
    np.testing.assert_array_equal(V, Vs)
    np.testing.assert_array_equal(Om, Oms)
    wl, wr = wheel_speeds(V, Om, 0.1, 0.8)
    assert np.maximum(np.abs(wl), np.abs(wr)).max() <= 5.0 * (1 + 1e-12)
