"""The optimised tier: IPOPT finds a known maximum; profiles, polishing, the lambda search."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.levels import Domain, default_domain
from fuzzytrack.analysis.regions.surrogate import build_surrogate, region_grid
from fuzzytrack.analysis.regions.worst_case import (
    Profile,
    candidate_profile,
    level_curve,
    level_curves,
    max_vdot,
    polish_levels,
    profile_levels,
    search_lambda,
)
from fuzzytrack.analysis.surface.sampling import sample_surface
from fuzzytrack.controller.config import default_config
from region_toys import zero_controller
from scipy.optimize import minimize_scalar

CONFIG = default_config()


def test_multistart_ipopt_finds_the_known_maximum() -> None:
    # Omega_F = 0, still target, V = nu_R on d >= 3: the derivative is
    # nu_R (phi sin(phi)/d - (d - 2) cos(phi)); on [3.5, 6] x [-pi, pi] it is largest at
    # d = 6 (it grows with d where cos(phi) < 0), at the 1-D maximiser in phi below.
    toy = zero_controller(nu_T=0.0)
    nu_R = toy.params.nu_R
    best = minimize_scalar(
        lambda p: -nu_R * (p * np.sin(p) / 6.0 - 4.0 * np.cos(p)),
        bounds=(math.pi / 2, math.pi),
        method="bounded",
        options={"xatol": 1e-12},
    )
    dom = Domain((3.5, 6.0), exclusion=(0.0, 0.0))
    surf = sample_surface(toy, *region_grid(toy, dom, (0.25, math.radians(10.0))))
    s = build_surrogate(toy, surf)
    cand = Candidate("corrected", 1.0, toy.params)
    worst = max_vdot(toy, s, cand, dom, starts=4, seed=3)
    assert worst.value == pytest.approx(-best.fun, rel=1e-8)
    assert worst.d == pytest.approx(6.0, abs=1e-6)
    assert abs(worst.phi) == pytest.approx(best.x, abs=1e-4)
    assert worst.exact_vdot == pytest.approx(worst.value, rel=1e-8)


def test_profile_levels_bracket_the_gap() -> None:
    levels = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    worst = np.array([0.3, 0.1, -0.2, -0.1, 0.2])
    prof = Profile(levels, worst, np.zeros((5, 2)))
    g = profile_levels(prof, floor=0.05, cap=1.0)
    assert (g.ultimate_bound, g.roa_level) == (0.2, 0.4)  # c = 0.5 covers [0.4, 0.5]


@pytest.fixture(scope="module")
def setting():
    c = CONFIG.controller
    dom = Domain((0.2, 8.0))
    surf = sample_surface(c, *region_grid(c, dom, (0.1, math.radians(3.0))))
    return c, dom, build_surrogate(c, surf), Candidate("corrected", 0.5, CONFIG.params, "disc")


def test_polishing_only_narrows_the_gap_with_bad_points(setting) -> None:
    _, dom, s, cand = setting
    profile, rough = candidate_profile(s, cand, dom, n_levels=32)
    assert rough.exists
    polished, points = polish_levels(s, cand, dom, profile, rough, seed=1)
    assert polished.ultimate_bound >= rough.ultimate_bound
    assert polished.roa_level <= polished.cap
    for key in ("ultimate_bound", "roa_level"):
        if points[key] is not None:
            d, phi = points[key]
            g = cand.vdot(d, phi, s.omega(d, phi)) + s.margin(d, phi)
            assert g >= -1e-9


def test_lambda_search_names_its_winners(setting) -> None:
    _, dom, s, cand = setting
    grid = (0.1, 0.3, 1.0, 3.0)
    found = search_lambda(s, cand, dom, grid)
    ok = [r for r in found.results if r.levels.exists]
    assert ok, "the disc model has a region at some lambda"
    assert found.best_bound == min(ok, key=lambda r: r.distance_band).lam
    assert found.best_region == max(ok, key=lambda r: r.roa_area).lam
    assert set(found.as_dict()) == {"best_bound", "best_region", "grid"}


@pytest.mark.parametrize("lam", [0.05, 0.356, 5.0])
def test_all_level_curves_at_once_are_the_curves_one_by_one(lam) -> None:
    """Bit for bit: the lambda search's profiles do not change with the batching."""
    domain = default_domain(CONFIG.controller)
    cand = Candidate("corrected", lam, CONFIG.params, "box")
    levels = np.sort(np.random.default_rng(1).uniform(1e-3, 8.0, 64))
    d, phi, sizes = level_curves(cand, domain, levels, 720)
    one_by_one = [level_curve(cand, domain, float(c), 720) for c in levels]
    assert sizes == [c[0].size for c in one_by_one] and 0 < sum(sizes) < 64 * 720
    assert np.array_equal(d, np.concatenate([c[0] for c in one_by_one]))
    assert np.array_equal(phi, np.concatenate([c[1] for c in one_by_one]))
