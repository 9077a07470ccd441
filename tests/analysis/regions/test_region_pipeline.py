"""find_region: the typed result, its document, its figure, the settings, bad input."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
from fuzzytrack.analysis.regions import certify, surrogate, tiers, worst_case
from fuzzytrack.analysis.regions.pipeline import (
    NO_REGION,
    SEARCHED,
    RegionAnalysis,
    choose_lambda,
    find_region,
)
from fuzzytrack.analysis.regions.settings import DISTURBANCES, TIERS, RegionSettings
from fuzzytrack.analysis.sweeps import spec as sweep_spec
from fuzzytrack.analysis.sweeps.spec import RegionTask
from fuzzytrack.analysis.sweeps.tasks import region_point
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.proofs.corrected import DISTURBANCE_MODELS
from matplotlib.figure import Figure

#: A slow target (nu_T = 0.2 nu_R), for which the coarse grid finds a region.
CONFIG = default_config().with_params(nu_T=0.2 * default_config().params.nu_R)
#: Coarser than --quick, so that the tests run in seconds.
TINY = RegionSettings.quick(
    grid=(0.25, 6.0), lambdas=(0.5, 5.0, 3), sim_starts=2, sim_duration=5.0,
    gain_fractions=(0.0, 0.5),
)  # fmt: skip
DOCUMENT_KEYS = [
    "tier", "tier_label", "is_proof", "config_source", "params", "nu_T_ge_nu_R",
    "disturbance", "settings", "domain", "lambda", "lambda_choice", "roa_level",
    "ultimate_bound", "distance_band", "roa_band", "statement", "counterexamples",
    "undecided_boxes", "region", "paper_claim", "lambda_search", "simulation", "gain_curve",
    "noise_gain_curve", "wheel_saturation", "timings", "elapsed_seconds",
]  # fmt: skip


@pytest.fixture(scope="module")
def sampled() -> RegionAnalysis:
    return find_region(CONFIG, TINY, tier="sampled")


def test_the_result_holds_the_region_the_search_and_the_checks(sampled) -> None:
    a = sampled
    assert (a.tier, a.is_proof, a.certificate) == ("sampled", False, None)
    assert "not proof" in a.tier_label
    assert a.lambda_choice == SEARCHED and a.lam == a.search.best_bound
    assert min(abs(a.lam - lam) for lam in TINY.lambda_values()) < 1e-12
    assert a.candidate.lam == a.lam == a.region.candidate.lam
    assert 0 < a.region.levels.ultimate_bound < a.region.levels.roa_level
    assert a.paper_claim["counterexamples"] and a.paper_claim["tier"] == "sampled"
    assert all(c["vdot"] >= 0 for c in a.paper_claim["counterexamples"])
    assert a.simulation["checked"] and "trajectories" in a.simulation
    assert a.gain_curve["nu_T"] == [0.0, 0.5 * CONFIG.params.nu_R]
    assert a.noise_gain_curve == {"skipped": "not computed with --quick (run without it)"}
    assert a.wheel_saturation.never_saturates is True
    assert a.wheel_saturation.wheel_speed_bound <= a.wheel_saturation.wheel_speed_max
    assert list(a.timings) == [
        "derivation", "surface", "lambda_search", "sampled", "paper_claim", "simulation",
        "gain_curve", "noise_gain_curve",
    ]  # fmt: skip
    assert a.elapsed_seconds >= sum(a.timings.values()) * 0.999


def test_to_dict_is_the_region_document_and_strict_json(sampled) -> None:
    doc = sampled.to_dict()
    assert list(doc) == DOCUMENT_KEYS
    assert json.loads(json.dumps(doc, allow_nan=False)) == doc
    assert doc["lambda"] == sampled.lam and doc["settings"] == "quick"
    assert doc["ultimate_bound"] == sampled.region.levels.ultimate_bound
    assert doc["distance_band"]["distance_error"] == pytest.approx(
        math.sqrt(2 * doc["ultimate_bound"] / doc["lambda"])
    )
    assert "trajectories" not in doc["simulation"] and doc["simulation"]["checked"] is True
    assert doc["wheel_saturation"]["never_saturates"] is True
    assert doc["region"]["statement"] == doc["statement"] == sampled.region.statement()


def test_plot_returns_the_sign_map_with_the_tier_label(sampled) -> None:
    fig = sampled.plot()
    assert isinstance(fig, Figure)
    assert sampled.tier_label in fig.axes[0].get_title()
    assert isinstance(sampled.plot_paper(), Figure)
    assert isinstance(sampled.plot_levels(), Figure)
    assert sampled.plot_certificate() is None  # sampled tier: no boxes
    assert sampled.plot_noise_curve() is None  # quick: no noise curve


def test_the_sweep_task_computes_the_same_region(sampled) -> None:
    task = RegionTask(tier="sampled", lambdas=TINY.lambdas, grid=TINY.grid)
    row = region_point(task, CONFIG, None, 0)
    assert (row["lambda"], row["lambda_choice"]) == (sampled.lam, sampled.lambda_choice)
    assert row["ultimate_bound"] == sampled.region.levels.ultimate_bound
    assert row["roa_level"] == sampled.region.levels.roa_level


def test_a_given_lambda_is_used_and_the_search_still_runs() -> None:
    a = find_region(CONFIG, TINY, tier="sampled", lam=0.7, given="given (--lambda)")
    assert (a.lam, a.lambda_choice, a.candidate.lam) == (0.7, "given (--lambda)", 0.7)
    assert len(a.search.as_dict()["grid"]) == TINY.lambdas[2]


def test_choose_lambda_without_a_region_shows_lambda_one() -> None:
    empty = worst_case.LambdaSearch([])
    assert choose_lambda(None, empty) == (1.0, NO_REGION)
    assert choose_lambda(2.0, None) == (2.0, "given")
    with pytest.raises(ValueError, match="needs the lambda search"):
        choose_lambda(None, None)


@pytest.mark.parametrize("bad", [-1.0, 0.0, math.nan, math.inf])
def test_a_bad_lambda_is_a_clear_error(bad) -> None:
    with pytest.raises(ConfigError, match="lambda must be a positive number"):
        find_region(CONFIG, TINY, tier="sampled", lam=bad)


def test_a_bad_tier_or_disturbance_is_a_clear_error() -> None:
    with pytest.raises(ConfigError, match="tier must be one of sampled, optimised, certified"):
        find_region(CONFIG, TINY, tier="proven")
    with pytest.raises(ConfigError, match="disturbance must be one of"):
        RegionSettings.quick(disturbance="square")


def test_quick_and_full_differ_as_documented() -> None:
    quick, full = RegionSettings.quick(), RegionSettings.full()
    assert (quick.name, full.name) == ("quick", "default")
    assert quick.grid[0] > full.grid[0] and quick.grid[1] > full.grid[1]
    assert quick.lambdas[2] < full.lambdas[2]
    assert quick.min_width[0] > full.min_width[0]
    assert quick.paper_min_width[0] > full.paper_min_width[0]
    assert (quick.sim_starts, quick.sim_duration) < (full.sim_starts, full.sim_duration)
    assert len(quick.gain_fractions) < len(full.gain_fractions)
    assert quick.noise_fractions == () and full.noise_fractions
    assert (quick.report_tier, full.report_tier) == ("optimised", "certified")
    assert RegionSettings.of(True) == quick and RegionSettings.of(False) == full
    assert RegionSettings.of(True, seed=5).seed == 5 and quick.seed == 0


def test_the_full_settings_are_the_analysis_defaults() -> None:
    full = RegionSettings.full()
    assert worst_case.DEFAULT_LAMBDAS == full.lambda_values()
    assert surrogate.DEFAULT_SPACING == (0.025, math.radians(1.0)) == full.spacing
    assert certify.DEFAULT_MIN_WIDTH == full.min_width


def test_names_are_defined_once() -> None:
    assert tiers.TIERS is TIERS and sweep_spec.TIERS is TIERS
    assert DISTURBANCES == DISTURBANCE_MODELS


def test_importing_the_settings_stays_light() -> None:
    code = "import sys, fuzzytrack.analysis.regions.settings; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False"]


def test_a_safe_distance_beyond_the_distance_universe_has_no_region():
    """The candidates are centred on (d_s, 0): with d_s past the universe, nothing to find."""
    config = default_config().with_params(d_s=25.0)  # the universe ends at 20 m
    with pytest.raises(ConfigError, match=r"d_s = 25 m is not inside the distance universe"):
        find_region(config, RegionSettings.quick(), tier="sampled")
