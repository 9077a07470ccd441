"""The least distance and the entry time a certificate guarantees, against the loop."""

from __future__ import annotations

import math
from functools import cache
from itertools import pairwise

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import certify, exact_vdot
from fuzzytrack.analysis.regions.guarantee import (
    distance_guarantee,
    entry_bound,
    least_decrease,
    minimum_distance,
)
from fuzzytrack.analysis.regions.levels import band, default_domain
from fuzzytrack.analysis.regions.sampled_data import certify_sampled
from fuzzytrack.analysis.simulation.scenarios import start_from
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.analysis.simulation.targets import Circle, Spiral, sudden_turns
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError

RNG = np.random.default_rng(7)
BASE = default_config().controller
PARAMS = BASE.params
#: The disc model's certificate at a coarse width (fast); the box model's needs a finer one.
MODELS = {"disc": (0.28, 1.0 / 64.0), "box": (0.2, 1.0 / 256.0)}
BINS = 200
#: Simulated time [s]: every run enters the ultimate bound well before it.
HORIZON = 60.0


def _candidate(model: str) -> Candidate:
    return Candidate("corrected", MODELS[model][0], PARAMS, model)


@cache
def _continuous(model: str):
    width = MODELS[model][1]
    return certify(
        BASE, _candidate(model), default_domain(BASE), min_width=(width, width), levels_only=True
    )


@cache
def _sampled():
    width = MODELS["disc"][1]
    return certify_sampled(
        BASE, _candidate("disc"), default_domain(BASE), PARAMS.T, min_width=(width, width)
    )


def _inside(candidate: Candidate, level: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Random points of ``{W < level}`` (rejection sampling in its band)."""
    r = band(candidate, level)
    d = RNG.uniform(*r["d"], 50 * n)
    phi = RNG.uniform(*r["phi"], 50 * n)
    keep = candidate.value(d, phi) < level
    return d[keep][:n], phi[keep][:n]


@pytest.mark.parametrize("level", [0.01, 0.1, 0.3])
def test_the_minimum_distance_is_the_least_d_of_the_sublevel_set(level) -> None:
    cand = _candidate("disc")
    d_min = minimum_distance(cand, level)
    d, _ = _inside(cand, level, 5000)
    assert d.size == 5000
    assert (d >= d_min).all()
    # It is reached at phi = 0, on the set's boundary.
    assert cand.value(d_min, 0.0) == pytest.approx(level, rel=1e-12)


def test_no_distance_is_claimed_when_the_set_reaches_the_target() -> None:
    cand = _candidate("disc")
    touching = cand.lam * PARAMS.d_s**2 / 2.0
    assert minimum_distance(cand, 0.99 * touching) > 0.0
    assert minimum_distance(cand, touching) == 0.0
    assert minimum_distance(cand, 2.0 * touching) == 0.0


@pytest.mark.parametrize("model", ["disc", "box"])
def test_the_distance_guarantee_uses_the_certified_levels(model) -> None:
    cert = _continuous(model)
    levels = cert.levels
    g = distance_guarantee(cert)
    assert g.level == levels.roa_level and g.ultimate_level == levels.ultimate_bound
    assert g.transient == minimum_distance(cert.candidate, levels.roa_level)
    assert 0.0 < g.transient < g.ultimate < PARAMS.d_s
    assert g.collision_free and g.ultimately_collision_free
    # Below the ultimate bound the start level does not help: {W <= b*} is what is invariant.
    low = distance_guarantee(cert, 0.5 * levels.ultimate_bound)
    assert low.transient == g.ultimate


@pytest.mark.parametrize("model", ["disc", "box"])
def test_epsilon_bounds_the_exact_derivative_on_the_annulus(model) -> None:
    cert = _continuous(model)
    cand, b, c = cert.candidate, cert.levels.ultimate_bound, cert.levels.roa_level
    d, phi = _inside(cand, c, 4000)
    w = cand.value(d, phi)
    top = float(np.quantile(w, 0.9))
    ann = (w > b) & (w <= top)
    assert ann.sum() > 100
    eps = least_decrease(cert, top)
    assert eps > 0.0
    assert (exact_vdot(BASE, cand, d[ann], phi[ann]) <= -eps).all()
    # The bins' own rates hold on their bins, and are no smaller than the annulus's.
    edges = np.linspace(b, top, 5)
    for lo, hi in pairwise(edges):
        rate = least_decrease(cert, hi, lo)
        inside = (w >= lo) & (w <= hi)
        assert rate >= eps
        assert (exact_vdot(BASE, cand, d[inside], phi[inside]) <= -rate).all()


@pytest.mark.parametrize("model", ["disc", "box"])
def test_the_continuous_entry_time_follows_from_epsilon(model) -> None:
    cert = _continuous(model)
    b, c = cert.levels.ultimate_bound, cert.levels.roa_level
    w0 = 0.5 * (b + c)
    one = entry_bound(cert, w0)
    assert one.periods is None
    assert one.time == pytest.approx((w0 - b) / least_decrease(cert, w0), rel=1e-12)
    assert 0.0 < entry_bound(cert, w0, BINS).time <= one.time
    assert entry_bound(cert, 0.5 * b).time == 0.0


def _targets():
    nu = PARAMS.nu_T
    headings = np.radians([0.0, 90.0, -45.0, 45.0, -90.0])
    return [
        Circle((0.0, 0.0), 5.0, nu),
        sudden_turns((0.0, 0.0), headings, 15.0, nu),
        Spiral((0.0, 0.0), 2.0, 0.1 * nu, nu),
    ]


def test_sampled_runs_keep_the_distance_and_enter_the_bound_in_time() -> None:
    sc = _sampled()
    assert sc.exists
    cand, b, m = sc.candidate, sc.certificate.levels.ultimate_bound, sc.ultimate_bound
    guarantee = distance_guarantee(sc)
    d0, phi0 = _inside(cand, sc.roa_level, 30)
    # The start |d - d_s| = 1 m, phi = 0 on both sides of d_s.
    d0 = np.concatenate([[PARAMS.d_s - 1.0, PARAMS.d_s + 1.0], d0])
    phi0 = np.concatenate([[0.0, 0.0], phi0])
    w0 = cand.value(d0, phi0)
    bounds = [entry_bound(sc, float(x), BINS) for x in w0]
    bearing = RNG.uniform(-math.pi, math.pi, d0.size)
    for target in _targets():
        assert target.max_speed <= PARAMS.nu_T
        p0, v0 = target.position(0.0), target.velocity(0.0)
        starts = start_from(p0, float(np.arctan2(v0[1], v0[0])), d0, bearing, phi0)
        run = simulate(BASE, target, starts, HORIZON)
        np.testing.assert_allclose(run.d[0], d0, atol=1e-9)
        w = cand.value(run.d, run.phi)
        assert (run.d >= guarantee.transient).all()
        for i, e in enumerate(bounds):
            entered = np.flatnonzero(w[:, i] <= b)
            assert entered.size and entered[0] <= e.periods
            # Once in {W <= b*} the run stays in {W <= m}.
            assert (w[entered[0] :, i] <= m).all()
            assert (run.d[entered[0] :, i] >= guarantee.ultimate).all()


def test_the_sampled_entry_periods_follow_from_delta() -> None:
    sc = _sampled()
    b, c = sc.certificate.levels.ultimate_bound, sc.roa_level
    w0 = 0.5 * (b + c)
    one = entry_bound(sc, w0)
    assert one.periods == math.ceil((w0 - b) / least_decrease(sc, w0))
    assert one.time == one.periods * PARAMS.T
    # Over the whole annulus the rate is the certificate's own delta.
    assert least_decrease(sc, math.nextafter(c, 0.0)) == sc.least_decrease
    assert entry_bound(sc, 0.5 * b).periods == 0


def test_bad_input_is_refused_naming_it() -> None:
    cert = _continuous("disc")
    c = cert.levels.roa_level
    with pytest.raises(ConfigError, match="start_level"):
        entry_bound(cert, -0.1)
    with pytest.raises(ConfigError, match="start_level"):
        entry_bound(cert, c)
    with pytest.raises(ConfigError, match="start_level"):
        entry_bound(cert, math.nan)
    with pytest.raises(ConfigError, match="bins"):
        entry_bound(cert, 0.5 * c, 0)
    with pytest.raises(ConfigError, match="level"):
        distance_guarantee(cert, 1.01 * c)
    with pytest.raises(ConfigError, match="level"):
        distance_guarantee(cert, -1.0)
    with pytest.raises(ConfigError, match="lower"):
        least_decrease(cert, 0.5 * c, 0.6 * c)
    with pytest.raises(ConfigError, match="level"):
        minimum_distance(cert.candidate, -0.5)
    with pytest.raises(ConfigError, match="candidate"):
        minimum_distance(Candidate("paper", 0.28, PARAMS, "disc"), 0.1)


def test_a_certificate_without_a_region_is_refused() -> None:
    width = MODELS["disc"][1]
    cand = Candidate("corrected", 0.05, PARAMS, "disc")
    cert = certify(BASE, cand, default_domain(BASE), min_width=(width, width), levels_only=True)
    assert not cert.levels.exists
    with pytest.raises(ConfigError, match="certificate"):
        distance_guarantee(cert)
    with pytest.raises(ConfigError, match="certificate"):
        entry_bound(cert, 0.01)
