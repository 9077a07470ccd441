"""The repair's design scores: the certified tier's interval gain check."""

from __future__ import annotations

import json

import pytest
from fuzzytrack.analysis.regions.gain_certified import DEFAULT_PHI_0, certify_gain
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.repair.score import (
    DesignScore,
    certified_score,
    sampled_score,
    score_grid,
    with_gain_certificate,
)
from fuzzytrack.controller.config import default_config
from gain_systems import far_front_repair

K_LO, LIMIT = 0.05, 20.0


def feasible_score() -> DesignScore:
    return DesignScore("certified", 0.8, 0.5, 3.0, 0.9, 1.5, 0.1, 0.0, 0.8, True, (), 10.0)


@pytest.fixture(scope="module")
def scores() -> dict[str, DesignScore]:
    quick = RegionSettings.quick()
    return {
        "paper": certified_score(default_config(), "band", K_LO, LIMIT, quick),
        "repaired": certified_score(far_front_repair(), "band", K_LO, LIMIT, quick),
    }


def test_a_refuted_gain_check_makes_a_design_infeasible():
    gain = certify_gain(default_config().controller, K_LO)
    score = with_gain_certificate(feasible_score(), gain)
    assert not score.feasible and score.k_certified is False
    assert score.k_strip == gain.phi_0
    assert score.violations == (gain.failure(),)


def test_a_proven_gain_check_keeps_a_feasible_design_feasible():
    gain = certify_gain(far_front_repair().controller, K_LO)
    score = with_gain_certificate(feasible_score(), gain)
    assert score.feasible and score.violations == ()
    assert score.k_certified is True and score.k_strip == gain.phi_0


def test_an_undecided_gain_check_is_a_violation():
    gain = certify_gain(far_front_repair().controller, K_LO, max_boxes=1)
    score = with_gain_certificate(feasible_score(), gain)
    assert not score.feasible and score.k_certified is False
    assert "not proven" in score.violations[0]


def test_the_certified_score_carries_the_interval_gain_check(scores):
    paper, repaired = scores["paper"], scores["repaired"]
    assert paper.k_certified is False and not paper.feasible
    assert any("refuted by the interval gain check" in v for v in paper.violations)
    assert repaired.k_certified is True
    assert not any("interval gain check" in v for v in repaired.violations)
    assert paper.k_strip == repaired.k_strip == DEFAULT_PHI_0


def test_to_dict_has_the_gain_check_and_is_strict_json(scores):
    doc = json.loads(json.dumps(scores["paper"].to_dict(), allow_nan=False))
    assert doc["k_certified"] is False and doc["k_strip"] == DEFAULT_PHI_0
    assert doc["violations"] == list(scores["paper"].violations)


def test_the_sampled_score_makes_no_interval_claim():
    config = default_config()
    score = sampled_score(config, score_grid(config), "band", K_LO, LIMIT)
    assert score.k_certified is None and score.k_strip is None
    assert score.to_dict()["k_certified"] is None
