"""Tests of fuzzytrack.analysis.surface.gain: k = Omega_F / phi, its phi -> 0 limit and the fitted
model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.surface.gain import (
    fit_gain,
    fit_residuals,
    gain_grid,
    holdout_mask,
    zero_slope,
)
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.rules import rule_from_names
from fuzzytrack.controller.tracking import TrackingController, TrackingParams
from fuzzytrack.controller.variable import Term, Variable


@pytest.fixture(scope="module")
def controller() -> TrackingController:
    return default_config().controller


def biased_controller(offset_deg: float) -> TrackingController:
    """One rule 'phi is f -> steer is z', with z shifted by ``offset_deg``: Omega_F(d, 0) != 0."""
    d = Variable("d", 0, 20, (Term("any", "trapmf", (0, 0, 20, 20)),))
    phi = Variable("phi", -180, 180, (Term("f", "trapmf", (-180, -180, 180, 180)),))
    z = (-15 + offset_deg, offset_deg, 15 + offset_deg)
    out = Variable("steer", -45, 45, (Term("z", "trimf", z),))
    rules = (rule_from_names({"d": "any", "phi": "f"}, {"steer": "z"}, (d, phi), (out,)),)
    return TrackingController(Mamdani((d, phi), (out,), rules), TrackingParams(), "deg")


def middle_centroid_deg(u: float) -> float:
    """Hand-computed centroid [deg] at d = d_s = 2 m (only 'middle' fires), phi = 45 u deg.

    Rules middle/f -> z (strength 1 - u) and middle/lf -> l (strength u). The
    aggregate is max(min(z, 1 - u), min(l, u)); z cut at 1 - u has area 15 (1 - u^2)
    and centroid 0, l cut at u has area 15 u (2 - u) and centroid 15, and their
    overlap has area 15 u - 15 u^2 and centroid 7.5 (valid for 0 <= u <= 1/2).
    """
    area = 15 * (1 - u**2) + 15 * u * (2 - u) - (15 * u - 15 * u**2)
    moment = 15 * u * (2 - u) * 15 - (15 * u - 15 * u**2) * 7.5
    return moment / area


@pytest.mark.parametrize("phi_deg", [1.0, 5.0, 10.0, 22.5])
def test_k_against_hand_computed_omega(controller, phi_deg):
    phi = math.radians(phi_deg)
    s = sample_surface(controller, np.array([1.0, 2.0]), np.array([-phi, phi]))
    z = zero_slope(controller, s.d)
    k = gain_grid(s, z)
    expected = controller.params.K_omega * math.radians(middle_centroid_deg(phi_deg / 45)) / phi
    assert k[1, 1] == pytest.approx(expected, rel=1e-12)
    assert k[1, 0] == pytest.approx(expected, rel=1e-12)


def test_zero_slope_matches_the_hand_derivative(controller):
    # d(centroid)/du at u = 0 is 337.5 / 15 deg; u = phi/45 deg, Omega = K dtheta: k0 = K / 2.
    # Between sets the z cut is the constant c = mu(d) of the dominant set, and the slope
    # becomes K / (2 c (2 - c)); at d = 3.49 the l cut saturates at mu_middle = 0.0067,
    # i.e. phi = 0.3 deg, well below the first step h_0 = 2.8 deg.
    K = controller.params.K_omega
    d = np.array([0.25, 2.0, 1.25, 3.49, 10.0])
    c = np.array([1.0, 1.0, 0.5, (3.49 - 2.0) / 1.5, 1.0])
    z = zero_slope(controller, d)
    expected = K / (2 * c * (2 - c))
    expected[-1] = 0.0  # far only: far/rf, far/f, far/lf -> z, Omega_F = 0 for |phi| < 45 deg
    np.testing.assert_allclose(z.right, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(z.left, expected, rtol=0, atol=1e-9)
    assert (z.error < 1e-8).all()
    assert (np.abs(z.right - expected) <= 10 * z.error + 1e-10).all()
    assert not z.asymmetric.any()
    np.testing.assert_array_equal(z.omega0, 0.0)
    np.testing.assert_allclose(z.k0, expected, rtol=0, atol=1e-9)


def test_phi_zero_nodes_use_the_limit_not_a_division(controller):
    d, phi = default_grid(controller, 11, 9)
    s = sample_surface(controller, d, phi)
    z = zero_slope(controller, d)
    k = gain_grid(s, z)
    assert phi[4] == 0.0
    np.testing.assert_array_equal(k[:, 4], z.k0)
    assert np.isfinite(k).all()


def test_nonzero_omega_at_phi_zero_gives_minus_infinity():
    ctl = biased_controller(5.0)
    z = zero_slope(ctl, np.array([1.0, 5.0]))
    assert (z.omega0 > 0).all()
    assert (z.k0 == -np.inf).all()
    unbiased = zero_slope(biased_controller(0.0), np.array([1.0]))
    assert unbiased.omega0[0] == 0.0 and unbiased.k0[0] == 0.0


def test_fit_reproduces_training_nodes_and_epsilon_is_a_direct_holdout(controller):
    d, phi = default_grid(controller, 25, 49)
    s = sample_surface(controller, d, phi)
    k = gain_grid(s, zero_slope(controller, d))
    fit = fit_gain(s, k, stride=3)
    D, P = s.mesh()
    train = ~holdout_mask(fit, s.shape)
    np.testing.assert_allclose(fit(D[train], P[train]), k[train], atol=1e-9)
    res = fit_residuals(fit, s, k)
    hold = ~train
    assert res.n_points == int(hold.sum()) == 25 * 49 - fit.train_d.size * fit.train_phi.size
    # independent evaluation: the tracking law itself at the held-out points
    omega = controller.omega(D[hold], P[hold])
    direct = np.abs(omega - fit(D[hold], P[hold]) * P[hold])
    assert res.omega_max == pytest.approx(direct.max(), rel=1e-12)
    assert res.omega_rms == pytest.approx(np.sqrt(np.mean(direct**2)), rel=1e-12)
    assert res.omega_max > 0
    assert fit.model.startswith("tensor-product cubic")


def test_fit_refuses_undefined_k():
    ctl = biased_controller(5.0)
    d, phi = np.linspace(0.5, 10, 12), np.linspace(-math.pi, math.pi, 13)
    s = sample_surface(ctl, d, phi)
    k = gain_grid(s, zero_slope(ctl, d))
    with pytest.raises(InputError, match="pole at phi = 0"):
        fit_gain(s, k, stride=2)


def test_fit_needs_enough_nodes(controller):
    d, phi = default_grid(controller, 5, 9)
    s = sample_surface(controller, d, phi)
    k = gain_grid(s, zero_slope(controller, d))
    with pytest.raises(InputError, match="at least 4 training nodes along d"):
        fit_gain(s, k, stride=3)
    with pytest.raises(InputError, match="stride"):
        fit_gain(s, k, stride=1)
