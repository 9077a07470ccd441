"""The surrogate: its measured error, the sign guard, numpy and CasADi agreement."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions.levels import Domain
from fuzzytrack.analysis.regions.surrogate import build_surrogate, region_grid
from fuzzytrack.analysis.surface.sampling import evaluate_omega, sample_surface
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from region_toys import step_gain_controller, zero_controller

CONTROLLER = default_config().controller
DOMAIN = Domain((0.5, 5.0))
COARSE = (0.1, math.radians(3.0))


@pytest.fixture(scope="module")
def surface():
    return sample_surface(CONTROLLER, *region_grid(CONTROLLER, DOMAIN, COARSE))


@pytest.mark.parametrize("kind", ["bspline", "linear"])
def test_error_is_measured_against_the_engine_at_the_cell_centres(surface, kind) -> None:
    s = build_surrogate(CONTROLLER, surface, kind)
    dm = 0.5 * (s.d[1:] + s.d[:-1])
    pm = 0.5 * (s.phi[1:] + s.phi[:-1])
    D, P = np.meshgrid(dm, pm, indexing="ij")
    exact, _, _ = evaluate_omega(CONTROLLER, D, P)
    err = np.abs(s.omega(D, P) - exact)
    assert s.error_max == pytest.approx(err.max(), rel=1e-12)
    assert s.check_points == D.size
    # the local margin covers the error at every check point
    assert np.all(s.margin(D, P) >= err * np.abs(P) - 1e-15)
    # the nodes are interpolated exactly
    Dn, Pn = surface.mesh()
    assert np.allclose(s.omega(Dn, Pn), surface.omega, atol=1e-9)


def test_numpy_and_casadi_evaluations_agree(surface) -> None:
    s = build_surrogate(CONTROLLER, surface)
    rng = np.random.default_rng(1)
    d, phi = rng.uniform(0.5, 5.0, 300), rng.uniform(-math.pi, math.pi, 300)
    ca_omega = np.asarray(s.function.map(300)(d[None], phi[None])).ravel()
    ca_eps = np.asarray(s.error_function.map(300)(d[None], phi[None])).ravel()
    assert np.allclose(ca_omega, s.omega(d, phi), atol=1e-12)
    assert np.allclose(ca_eps, s.error_numpy(d, phi), atol=1e-15)


def test_sign_guard_replaces_an_overshooting_spline() -> None:
    steep = step_gain_controller()
    dom = Domain((3.0, 7.0))
    surf = sample_surface(steep, *region_grid(steep, dom, (0.5, math.radians(10.0))))
    s = build_surrogate(steep, surf, "bspline")
    assert s.kind == "linear" and "overshoot" in s.guard
    assert s.sign_flips == 0


def test_a_zero_law_has_a_zero_surrogate() -> None:
    zero = zero_controller()
    surf = sample_surface(zero, *region_grid(zero, DOMAIN, (0.5, math.radians(10.0))))
    s = build_surrogate(zero, surf)
    assert s.error_max == 0.0 and s.kind == "bspline" and s.guard == "none needed"


def test_bad_arguments(surface) -> None:
    with pytest.raises(ConfigError, match="kind"):
        build_surrogate(CONTROLLER, surface, "cubic")
    with pytest.raises(ConfigError, match="spacing"):
        region_grid(CONTROLLER, DOMAIN, (0.0, 1.0))
