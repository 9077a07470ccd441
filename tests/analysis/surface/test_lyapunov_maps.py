"""Tests of fuzzytrack.analysis.surface.lyapunov_maps: worst-case V-dot maps and what a grid
shows."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.surface.lyapunov_maps import (
    SAFETY,
    cell_margin,
    corrected_vdot_map,
    paper_vdot_map,
    worst_case,
)
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import InputError
from fuzzytrack.proofs import callables as pc

LAM = 1.0


@pytest.fixture(scope="module")
def config():
    return default_config()


@pytest.fixture(scope="module")
def surface(config):
    return sample_surface(config.controller, *default_grid(config.controller, 21, 37))


def test_box_worst_case_bounds_every_admissible_motion(config):
    p = config.params
    rng = np.random.default_rng(1)
    d, phi = rng.uniform(0.2, 20, 50), rng.uniform(-3, 3, 50)
    V = config.controller.velocity(d, phi)
    omega = config.controller.omega(d, phi)

    def vdot(w_r, w_t):
        return pc.paper_vdot(d, phi, V, omega, w_r, w_t, lam=LAM)

    box = worst_case(vdot, p.nu_T, "box")
    disc = worst_case(vdot, p.nu_T, "disc")
    for _ in range(200):
        w = rng.uniform(-p.nu_T, p.nu_T, 2)
        assert (vdot(*w) <= box + 1e-12).all()
        a = rng.uniform(0, 2 * math.pi)
        assert (vdot(p.nu_T * math.cos(a), p.nu_T * math.sin(a)) <= disc + 1e-12).all()
    assert (disc <= box + 1e-12).all()
    # the paper's separate bounds: nominal + nu_T (lambda + |phi|/d)
    expected = vdot(0.0, 0.0) + p.nu_T * (LAM + np.abs(phi) / d)
    np.testing.assert_allclose(box, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("model", ["box", "disc"])
def test_generic_worst_case_agrees_with_the_proofs_corrected_worst_case(config, model):
    p = config.params
    rng = np.random.default_rng(2)
    d, phi = rng.uniform(0.2, 20, 40), rng.uniform(-3, 3, 40)
    omega = config.controller.omega(d, phi)
    kw = {"lam": LAM, "d_s": p.d_s, "nu_R": p.nu_R, "b": p.b}
    mine = worst_case(
        lambda w_r, w_t: pc.corrected_vdot(d, phi, omega, w_r, w_t, **kw), p.nu_T, model
    )
    theirs = pc.corrected_vdot_worst(d, phi, omega, nu_T=p.nu_T, disturbance=model, **kw)
    np.testing.assert_allclose(mine, theirs, rtol=1e-12, atol=1e-12)


def test_paper_map_at_the_rest_point_grows_for_a_receding_target(config):
    ctl = config.controller
    d = np.array([1.0, config.params.d_s, 3.0])
    s = sample_surface(ctl, d, np.array([-0.5, 0.0, 0.5]))
    m = paper_vdot_map(s, ctl, LAM)
    # d = d_s, phi = 0: V = 0 and Omega = 0, so V-dot = lambda w_r, worst at w_r = nu_T
    assert m.vdot[1, 1] == pytest.approx(LAM * config.params.nu_T)
    assert m.nonnegative[1, 1]


def test_fractions_add_up_and_d0_is_excluded(config, surface):
    ctl = config.controller
    for m in (paper_vdot_map(surface, ctl, LAM), corrected_vdot_map(surface, ctl, LAM)):
        f = m.fractions()
        assert f["negative"] + f["nonnegative"] == pytest.approx(1.0)
        assert f["robustly_negative"] + f["undecided"] == pytest.approx(f["negative"])
        assert m.excluded_d0 == 1 and m.d[0] > 0 and m.vdot.shape == (20, 37)
        assert "d = 0 excluded" in m.statement() and "evidence, not proof" in m.statement()
        assert m.wheel_saturation == 0.0
        assert (m.robust <= ~m.nonnegative).all()
        doc = m.as_dict()
        assert doc["fractions"] == f and isinstance(doc["nonnegative_boxes"], list)


def test_grid_with_one_positive_distance_is_refused(config):
    s = sample_surface(config.controller, np.array([0.0, 1.0]), np.array([0.0, 1.0]))
    with pytest.raises(InputError, match="1 distance node"):
        paper_vdot_map(s, config.controller, LAM)


def test_wheel_saturation_is_reported(config, surface):
    slow = config.with_params()  # same controller
    tight = type(slow.controller)(slow.fis, type(slow.params)(wheel_speed_max=5.0), "deg")
    m = paper_vdot_map(surface, tight, LAM)
    assert 0 < m.wheel_saturation < 1


def test_cell_margin_of_a_linear_function():
    d = np.linspace(1, 3, 5)
    phi = np.linspace(-1, 1, 9)
    D, P = np.meshgrid(d, phi, indexing="ij")
    margin = cell_margin(2.0 * D - 3.0 * P, d, phi)
    hd, hp = 0.5 * (d[1] - d[0]), 0.5 * (phi[1] - phi[0])
    np.testing.assert_allclose(margin, SAFETY * (2.0 * hd + 3.0 * hp))
