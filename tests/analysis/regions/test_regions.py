"""The tiers: labels, what each claims, the paper's counterexamples, simulation, gain curve."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions import tiers as R
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.levels import Domain, Levels
from fuzzytrack.analysis.regions.surrogate import build_surrogate, region_grid
from fuzzytrack.analysis.surface.sampling import sample_surface
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError

CONFIG = default_config()
CONTROLLER = CONFIG.controller
DOMAIN = Domain((0.2, 8.0))
CAND = Candidate("corrected", 0.5, CONFIG.params, "disc")


@pytest.fixture(scope="module")
def surface():
    return sample_surface(CONTROLLER, *region_grid(CONTROLLER, DOMAIN, (0.1, math.radians(3.0))))


def test_only_the_certified_tier_is_labelled_a_proof() -> None:
    assert R.TIERS == ("sampled", "optimised", "certified")
    for tier in ("sampled", "optimised"):
        assert "not proof" in R.TIER_LABELS[tier]
    assert "proof" in R.TIER_LABELS["certified"] and "not" not in R.TIER_LABELS["certified"]
    levels = Levels(0.1, 0.2, 0.01, 1.0)
    for tier in R.TIERS:
        result = R.RegionResult(tier, CAND, DOMAIN, levels)
        doc = result.as_dict()
        assert doc["tier"] == tier and doc["tier_label"] == R.TIER_LABELS[tier]
        assert result.is_proof == (tier == "certified") == doc["is_proof"]
        # the tier is named once, by whoever shows the statement: no bracketed label in it
        assert R.TIER_LABELS[tier] not in result.statement() and "[" not in result.statement()
        assert ("0 proven on" in result.statement()) == (tier == "certified")
        assert ("not proven" in result.statement()) == (tier != "certified")
    empty = R.RegionResult("certified", CAND, DOMAIN, Levels(None, None, 0.0, 1.0))
    assert not empty.is_proof and "no annulus" in empty.statement()
    with pytest.raises(ConfigError, match="tier"):
        R.check_tier("guessed")


def test_sampled_region_and_its_limiting_points(surface) -> None:
    result = R.sampled_region(CAND, DOMAIN, surface)
    assert result.levels.exists
    lv = result.levels
    assert lv.floor <= lv.ultimate_bound < lv.roa_level <= lv.cap
    for p in result.limiting_points:
        assert p["vdot"] >= 0.0  # bad nodes, exactly evaluated
        if p["level"] == "ultimate_bound":
            assert p["value"] <= lv.ultimate_bound
        else:
            assert p["value"] >= lv.roa_level


def test_paper_counterexamples_are_exactly_nonnegative(surface) -> None:
    out = R.paper_counterexamples(CONTROLLER, CONFIG.params, DOMAIN, "sampled", surface=surface)
    assert out["count"] > 0 and out["tier"] == "sampled"
    for c in out["counterexamples"]:
        cand = Candidate("paper", R.PAPER_LAMBDA, CONFIG.params)
        exact = float(cand.vdot(c["d"], c["phi"], CONTROLLER.omega(c["d"], c["phi"])))
        assert c["vdot"] == exact and exact >= 0.0


def test_optimised_region_is_labelled_and_has_a_margin(surface) -> None:
    s = build_surrogate(CONTROLLER, surface)
    result = R.optimised_region(CONTROLLER, s, CAND, DOMAIN)
    assert result.tier == "optimised" and not result.is_proof
    assert result.details["surrogate"]["error_max"] > 0.0
    assert result.details["max_vdot"]["exact_vdot"] >= result.details["max_vdot"]["value"] - 0.5


def test_simulation_check_holds_for_a_still_target(surface) -> None:
    result = R.sampled_region(CAND, DOMAIN, surface)
    sim = R.simulation_check(CONTROLLER, result, n_starts=3, duration=12.0)
    assert sim["checked"] and set(sim["targets"]) == {"stationary", "circle", "sudden"}
    still = sim["targets"]["stationary"]
    assert still["max_invariance_excess"] <= 1e-9
    assert still["long_run_max_W"] <= result.levels.ultimate_bound
    assert isinstance(sim["violations"], list)
    assert (
        R.simulation_check(
            CONTROLLER, R.RegionResult("sampled", CAND, DOMAIN, Levels(None, None, 0, 1))
        )["checked"]
        is False
    )


def test_gain_curve_grows_with_the_target_speed(surface) -> None:
    curve = R.gain_curve(CAND, DOMAIN, surface, np.array([0.0, 0.25, 0.5]), (0.2, 0.5, 1.0, 2.0))
    assert curve["tier"] == "sampled"
    bands = curve["distance_band"]
    assert None not in bands
    assert bands[0] < bands[1] < bands[2]


def test_noise_gain_curve_is_rigorous_in_the_noise_and_shrinks_the_region() -> None:
    rng = np.random.default_rng(4)
    d, phi = rng.uniform(0.5, 4.0, 40), rng.uniform(-3.0, 3.0, 40)
    omega, dm = R.noisy_omega(CONTROLLER, d, phi, 0.1)
    for u in rng.uniform(-1, 1, (20, 2)):
        dd = d * (1 + 0.1 * u[0])
        pp = phi + 0.1 * np.abs(phi) * u[1]
        pp = (pp + np.pi) % (2 * np.pi) - np.pi
        assert np.all(omega.contains(CONTROLLER.omega(dd, pp)))
        assert np.all(dm.contains(dd))
    curve = R.noise_gain_curve(
        CONTROLLER, CAND, DOMAIN, np.array([0.0, 0.05]), (0.1, math.radians(4.0)), (0.3, 1.0)
    )
    assert curve["tier"] == "sampled" and curve["fraction"] == [0.0, 0.05]
    bands = curve["distance_band"]
    assert bands[0] is not None and (bands[1] is None or bands[1] >= bands[0])


def test_curve_limits_name_the_last_value_with_a_region_and_the_first_without() -> None:
    values = [0.0, 0.1, 0.2, 0.3, 0.4]
    assert R.curve_limits(values, [0.1, 0.2, 0.3, None, None]) == {
        "largest_with_region": 0.2,
        "smallest_without": 0.3,
    }
    # any order; a curve that finds a region everywhere has no "without"
    assert R.curve_limits(values[::-1], [0.5, 0.4, 0.3, 0.2, 0.1]) == {
        "largest_with_region": 0.4,
        "smallest_without": None,
    }
    assert R.curve_limits(values, [None] * 5) == {
        "largest_with_region": None,
        "smallest_without": 0.0,
    }
    # regions that come and go show as largest_with_region > smallest_without
    gappy = R.curve_limits(values, [0.1, None, 0.3, None, None])
    assert gappy["largest_with_region"] == 0.2 > gappy["smallest_without"] == 0.1
    with pytest.raises(ConfigError, match="2 values but 1 bounds"):
        R.curve_limits([0.0, 0.1], [None])
