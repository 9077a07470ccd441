"""Tests of fuzzytrack.analysis.surface.gain_bounds: the paper's k_min(d) and the corrected
k_req(d, phi)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope
from fuzzytrack.analysis.surface.gain_bounds import (
    achieved_gain,
    check_speeds,
    corrected_condition,
    paper_condition,
    sampled_annulus,
)
from fuzzytrack.analysis.surface.sampling import default_grid, positive_d, sample_surface
from fuzzytrack.analysis.surface.sector import boxes
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.proofs import callables as pc

LAM = 1.0


@pytest.fixture(scope="module")
def grid():
    config = default_config()
    ctl, p = config.controller, config.params
    d, phi = default_grid(ctl, 41, 73)
    s = sample_surface(ctl, d, phi)
    k = gain_grid(s, zero_slope(ctl, d))
    dpos, _ = positive_d(d)
    return ctl, p, s, k[d > 0], dpos, phi


@pytest.mark.parametrize(
    ("nu_R", "nu_T", "lam", "match"),
    [
        (1.0, 0.5, 0.0, r"lambda \(--lambda\) = 0.0 must be positive"),
        (1.0, 0.5, -2.0, "must be positive"),
        (0.0, 0.0, 1.0, "nu_R .* must be positive"),
        (1.0, -0.1, 1.0, "non-negative"),
        (1.0, 0.5, math.inf, "finite"),
    ],
)
def test_bad_speeds_and_lambda_are_clear_errors(nu_R, nu_T, lam, match):
    with pytest.raises(ConfigError, match=match):
        check_speeds(nu_R, nu_T, lam)


def test_paper_condition_means_the_proofs_bound_is_negative(grid):
    _, p, _, k, d, phi = grid
    cond = paper_condition(k, d, phi, p.nu_R, p.nu_T, LAM)
    fine = np.linspace(1e-4, math.pi / 2 - 1e-4, 4001)
    rng = np.random.default_rng(0)
    for i, j in zip(rng.integers(0, d.size, 60), rng.integers(0, phi.size, 60), strict=True):
        if not cond.in_scope[i, j]:
            assert not cond.holds[i, j]
            continue
        # the bound with k_min := k(d, phi), over the proof's whole range of phi
        worst = pc.paper_vdot_bound(
            d[i], fine, k_min=k[i, j], lam=LAM, nu_R=p.nu_R, nu_T=p.nu_T
        ).max()
        if abs(k[i, j] - cond.required[i, j]) > 1e-6:
            assert cond.holds[i, j] == (worst < 0), (d[i], phi[j])


def test_paper_condition_scope_and_fractions(grid):
    _, p, _, k, d, phi = grid
    cond = paper_condition(k, d, phi, p.nu_R, p.nu_T, LAM)
    assert not cond.holds[:, np.abs(phi) >= math.pi / 2].any()
    assert 0 <= cond.fraction <= cond.fraction_in_scope <= 1
    assert cond.fraction < 0.05  # the paper's controller barely meets its own proof's bound
    doc = cond.as_dict()
    assert doc["failing_boxes"] == boxes(cond.in_scope & ~cond.holds, d, phi)
    assert not doc["holds_everywhere"]


def test_corrected_condition_is_the_worst_case_wdot_sign(grid):
    _, p, s, k, d, phi = grid
    cond = corrected_condition(k, d, phi, p.d_s, p.b, p.nu_R, p.nu_T, LAM)
    D, P = np.meshgrid(d, phi, indexing="ij")
    wdot = pc.corrected_vdot_worst(
        D, P, s.omega[s.d > 0], lam=LAM, d_s=p.d_s, nu_R=p.nu_R, nu_T=p.nu_T, b=p.b
    )
    decided = np.abs(wdot) > 1e-9
    np.testing.assert_array_equal(cond.holds[decided], (wdot < 0)[decided])
    # at phi = 0 the gain does not matter: it holds exactly outside the band
    zero = phi == 0.0
    band = p.b * p.nu_T / p.nu_R
    np.testing.assert_array_equal(cond.holds[:, zero][:, 0], np.abs(d - p.d_s) > band)


def test_disc_model_is_less_demanding(grid):
    _, p, _, k, d, phi = grid
    box = corrected_condition(k, d, phi, p.d_s, p.b, p.nu_R, p.nu_T, LAM)
    disc = corrected_condition(k, d, phi, p.d_s, p.b, p.nu_R, p.nu_T, LAM, "disc")
    assert (disc.holds >= box.holds).all() and disc.fraction > box.fraction


def test_sampled_annulus_is_the_largest_failing_level(grid):
    _, p, _, k, d, phi = grid
    cond = corrected_condition(k, d, phi, p.d_s, p.b, p.nu_R, p.nu_T, LAM)
    ann = sampled_annulus(cond, p.d_s, p.b, p.nu_R, p.nu_T, LAM)
    D, P = np.meshgrid(d, phi, indexing="ij")
    W = P**2 / 2 + LAM / 2 * (D - p.d_s) ** 2
    failing = ~cond.holds
    assert ann["c_max"] == pytest.approx(min(LAM * p.d_s**2 / 2, math.pi**2 / 2))
    assert ann["c_in"] == pytest.approx(W[failing & (W < ann["c_max"])].max())
    assert ann["found"] == (ann["c_in"] < ann["c_max"])
    # every node of the annulus meets the condition
    annulus = (W >= ann["c_in"]) & (W <= ann["c_out"])
    assert cond.holds[annulus & (W > ann["c_in"])].all()


def test_achieved_gain_is_the_minimum_over_the_front_half(grid):
    _, _, _, k, _, phi = grid
    front = np.abs(phi) < math.pi / 2
    np.testing.assert_array_equal(achieved_gain(k, phi), k[:, front].min(axis=1))
