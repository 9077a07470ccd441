"""Controllers whose V is not the velocity rule: a fuzzy speed output, and a bicycle.

Every analysis must take the controller's own ``V``: the sampled derivative is the
candidate's formula with the engine's ``V``, the certified enclosure contains the
exact derivative (a seeded soundness property on random boxes), and the bicycle,
which cannot turn standing still, is reported rather than crashing.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.analysis.regions import tiers as R
from fuzzytrack.analysis.regions.candidates import CANDIDATES, Candidate
from fuzzytrack.analysis.regions.certify import Boxes, exact_vdot, vdot_enclosure
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.regions.levels import default_domain
from fuzzytrack.analysis.regions.pipeline import corrected_region, find_region
from fuzzytrack.analysis.regions.settings import DISTURBANCES, RegionSettings
from fuzzytrack.analysis.regions.surrogate import build_surrogate, region_grid
from fuzzytrack.analysis.surface.gain import zero_slope
from fuzzytrack.analysis.surface.sampling import sample_surface
from fuzzytrack.controller.config import default_config, load_fis_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.fis import write_fis
from fuzzytrack.controller.tracking import velocity_rule
from region_toys import (
    WHEELBASE,
    bicycle_controller,
    bicycle_system,
    fuzzy_speed_controller,
    fuzzy_speed_system,
)

PARAMS = default_config().params
SPEED = fuzzy_speed_controller()
CAR = bicycle_controller()
TINY = RegionSettings.quick(
    grid=(0.25, 6.0), lambdas=(0.5, 5.0, 3), sim_starts=2, sim_duration=5.0,
    gain_fractions=(0.0, 0.5),
)  # fmt: skip


def worst_by_hand(d, phi, V, omega, lam, disturbance):
    """The corrected candidate's worst-case derivative, written out from (12), (16)."""
    e = d - PARAMS.d_s
    nominal = phi * (V * np.sin(phi) / d - omega) - lam * e * V * np.cos(phi)
    c_r, c_t = lam * e, phi / d
    if disturbance == "box":
        return nominal + PARAMS.nu_T * (np.abs(c_r) + np.abs(c_t))
    return nominal + PARAMS.nu_T * np.hypot(c_r, c_t)


def test_the_fuzzy_speed_is_not_the_rule_and_depends_on_phi() -> None:
    d = np.array([1.0, 3.0, 5.0])
    ahead, behind = SPEED.velocity(d, 0.0), SPEED.velocity(d, math.pi)
    assert not np.allclose(ahead, velocity_rule(d, PARAMS.d_s, PARAMS.nu_R, PARAMS.b))
    assert behind[2] < ahead[2]  # slow when the target is behind
    assert ahead[0] < 0 < ahead[1]  # backs off when near, drives when far


@pytest.mark.parametrize("disturbance", DISTURBANCES)
def test_sampled_vdot_is_the_formula_with_the_controllers_v(disturbance) -> None:
    domain = default_domain(SPEED)
    surface = sample_surface(SPEED, *region_grid(SPEED, domain, (0.25, math.radians(6.0))))
    assert surface.velocity is not None
    D, P = surface.mesh()
    values = SPEED.values(D, P)
    assert np.array_equal(surface.velocity, values.velocity)
    cand = Candidate("corrected", 0.7, PARAMS, disturbance)
    _, _, vdot = R._grid_vdot(cand, surface)
    keep = D > 0
    expected = worst_by_hand(D, P, values.velocity, values.omega, 0.7, disturbance)
    assert np.allclose(vdot[keep], expected[keep], rtol=1e-12, atol=1e-12)
    rule_V = velocity_rule(D, PARAMS.d_s, PARAMS.nu_R, PARAMS.b)
    assert not np.allclose(vdot[keep], cand.vdot(D, P, values.omega)[keep])
    # the any-speed form with the rule's V is the rule's closed form
    assert np.allclose(
        cand.vdot(D[keep], P[keep], values.omega[keep], rule_V[keep]),
        cand.vdot(D[keep], P[keep], values.omega[keep]),
        rtol=1e-12,
        atol=1e-12,
    )


def test_the_default_surface_leaves_v_to_the_rule() -> None:
    ctl = default_config().controller
    surface = sample_surface(ctl, np.array([1.0, 2.0]), np.array([-1.0, 0.5]))
    assert surface.velocity is None


def random_boxes(rng: np.random.Generator, n: int) -> Boxes:
    d0 = rng.uniform(0.05, 8.0, n)
    p0 = rng.uniform(-math.pi, math.pi - 0.02, n)
    wd = rng.choice([1e-3, 0.02, 0.3, 1.5], n)
    wp = rng.choice([1e-3, 0.01, 0.1, 0.8], n)
    return Boxes(Interval(d0, d0 + wd), Interval(p0, np.minimum(p0 + wp, math.pi)))


@pytest.mark.parametrize("name", CANDIDATES)
@pytest.mark.parametrize("disturbance", DISTURBANCES)
@pytest.mark.parametrize("controller", [SPEED, CAR], ids=["fuzzy_speed", "bicycle"])
def test_the_certified_enclosure_contains_the_exact_derivative(
    controller, name, disturbance
) -> None:
    rng = np.random.default_rng(20261217)
    boxes = random_boxes(rng, 300)
    cand = Candidate(name, 0.8, PARAMS, disturbance)
    enc, fires = vdot_enclosure(controller, cand, boxes)
    assert fires.any()
    u = rng.uniform(0.0, 1.0, (2, boxes.d.lo.size, 20))
    d = boxes.d.lo[:, None] + u[0] * (boxes.d.hi - boxes.d.lo)[:, None]
    phi = boxes.phi.lo[:, None] + u[1] * (boxes.phi.hi - boxes.phi.lo)[:, None]
    d = np.concatenate([d, boxes.d.lo[:, None], boxes.d.hi[:, None]], axis=1)
    phi = np.concatenate([phi, boxes.phi.hi[:, None], boxes.phi.lo[:, None]], axis=1)
    exact = exact_vdot(controller, cand, d, phi)
    ok = np.isfinite(exact)
    assert ok[fires].all()
    lo, hi = np.broadcast_to(enc.lo[:, None], d.shape), np.broadcast_to(enc.hi[:, None], d.shape)
    assert ((lo[ok] <= exact[ok]) & (exact[ok] <= hi[ok])).all()
    small = (boxes.d.hi - boxes.d.lo < 0.01) & (boxes.phi.hi - boxes.phi.lo < 0.005)
    assert np.median((enc.hi - enc.lo)[small & fires]) < 0.05  # not vacuous


def test_noisy_enclosures_contain_the_measured_commands() -> None:
    rng = np.random.default_rng(3)
    d, phi = rng.uniform(0.3, 6.0, 200), rng.uniform(-math.pi, math.pi, 200)
    fraction = 0.1
    omega, dm = R.noisy_omega(SPEED, d, phi, fraction)
    speed = R.noisy_velocity(SPEED, d, phi, fraction)
    cand = Candidate("corrected", 1.0, PARAMS)
    bound = cand.vdot_range(Interval.point(d), Interval.point(phi), omega, dm, speed)
    for _ in range(10):
        d_m = d * (1.0 + fraction * rng.uniform(-1, 1, d.size))
        phi_m = np.clip(phi + fraction * np.abs(phi) * rng.uniform(-1, 1, d.size), -np.pi, np.pi)
        values = SPEED.values(d_m, phi_m)
        assert ((speed.lo <= values.velocity) & (values.velocity <= speed.hi)).all()
        exact = cand.vdot(d, phi, values.omega, values.velocity)
        assert ((bound.lo <= exact) & (exact <= bound.hi)).all()


def test_the_optimised_tier_is_refused_for_a_fuzzy_speed_with_the_reason(tmp_path) -> None:
    domain = default_domain(SPEED)
    surface = sample_surface(SPEED, *region_grid(SPEED, domain, (0.25, math.radians(6.0))))
    with pytest.raises(ConfigError, match="optimised tier is not available for a fuzzy speed"):
        build_surrogate(SPEED, surface)
    cand = Candidate("corrected", 1.0, PARAMS)
    with pytest.raises(ConfigError, match="fuzzy speed output"):
        corrected_region(SPEED, cand, domain, surface, None, "optimised")
    path = fis_file(tmp_path, "speed.fis", fuzzy_speed_system())
    config = load_fis_config(path, roles={"speed": "speed", "speed_unit": "nu_R"})
    with pytest.raises(ConfigError, match="sampled and certified tiers use its actual V"):
        find_region(config, TINY, tier="optimised")


def fis_file(tmp_path: Path, name: str, fis) -> Path:
    path = tmp_path / name
    write_fis(fis, path)
    return path


def test_certified_tier_of_a_fuzzy_speed_refines_around_the_sampled_levels() -> None:
    config = default_config().with_params(nu_T=0.2)
    ctl = fuzzy_speed_controller()
    ctl = type(ctl)(ctl.fis, config.params, ctl.wiring)
    domain = default_domain(ctl)
    surface = sample_surface(ctl, *region_grid(ctl, domain, TINY.spacing))
    base = Candidate("corrected", 1.0, config.params)
    search = R.search("certified", base, domain, surface, None)
    assert search.best_bound is not None
    cand = Candidate("corrected", search.best_bound, config.params)
    result, cert = corrected_region(
        ctl, cand, domain, surface, None, "certified", min_width=TINY.min_width
    )
    assert result.tier == "certified" and cert is not None
    assert "sampled_hint" in result.details and "fuzzy speed" in result.details["surrogate"]
    assert result.levels.exists and result.is_proof
    # the band at phi = 0 is the controller's: where (d - d_s) V(d, 0) <= |d - d_s| nu_T
    band = result.bands()["ultimate"]["distance_error"]
    d = np.linspace(0.5, 4.0, 3501)
    weak = (d - 2.0) * ctl.velocity(d, 0.0) <= np.abs(d - 2.0) * 0.2
    assert band >= np.abs(d[weak] - 2.0).max() - 1e-3


def test_a_bicycle_cannot_turn_standing_still_and_the_region_says_so(tmp_path) -> None:
    d = PARAMS.d_s + np.array([-1e-2, -1e-3, 0.0, 1e-3, 1e-2])
    k0 = zero_slope(CAR, d).k0
    assert k0[2] == 0.0
    assert np.all(np.abs(k0) <= 2.0 * np.abs(d - PARAMS.d_s) / WHEELBASE)
    assert abs(k0[3]) < abs(k0[4]) and abs(k0[1]) < abs(k0[0])
    assert k0[0] < 0 < k0[4]  # reversing, the car turns away from the target
    path = fis_file(tmp_path, "car.fis", bicycle_system())
    config = load_fis_config(path, robot={"plant": "bicycle", "wheelbase": WHEELBASE})
    analysis = find_region(config, TINY, tier="sampled")
    assert not analysis.region.claimed
    assert "cannot turn" in analysis.region.statement()
    assert "cannot turn" in analysis.to_dict()["statement"]
    # the standstill line d = d_s: W does not decrease there at any phi
    phi = np.linspace(-3.0, 3.0, 61)
    cand = Candidate("corrected", 1.0, PARAMS)
    assert (exact_vdot(CAR, cand, np.full(phi.size, PARAMS.d_s), phi) >= 0).all()
