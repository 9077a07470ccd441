"""The repair's design scores: the certified tier's interval gain check."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from fuzzytrack.analysis.regions.gain_certified import DEFAULT_PHI_0, certify_gain
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.repair.score import (
    DesignScore,
    certified_score,
    sampled_score,
    score_grid,
    with_gain_certificate,
    zero_offset,
)
from fuzzytrack.controller.config import Config, default_config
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


def offset_straight(config=None, peak: float = 3.0):
    """The paper's controller with the output set ``z`` peaking at ``peak`` deg, not 0:
    ``Omega_F(d, 0) != 0`` wherever ``z`` is the only consequent fired at ``phi = 0``."""
    config = default_config() if config is None else config
    out = config.fis.outputs[0]
    terms = list(out.terms)
    i = out.term_index("z")
    a, _, c = terms[i].params
    terms[i] = dataclasses.replace(terms[i], params=(a, peak, c))
    outputs = (dataclasses.replace(out, terms=tuple(terms)),)
    fis = dataclasses.replace(config.fis, outputs=outputs)
    return Config(dataclasses.replace(config.controller, fis=fis), f"z peak {peak} deg")


def test_an_offset_at_zero_angle_is_a_violation_at_both_tiers():
    config = offset_straight()
    assert zero_offset(config.controller, np.linspace(0.5, 19.0, 20)) > 0.0
    assert zero_offset(default_config().controller, np.linspace(0.5, 19.0, 20)) == 0.0
    grid = score_grid(default_config())
    sampled = sampled_score(config, grid, "band", K_LO, LIMIT)
    assert not sampled.feasible
    assert any("Omega_F(d, 0) != 0" in v for v in sampled.violations)
    # the certified tier refuses it with the reason instead of raising
    certified = certified_score(config, "band", K_LO, LIMIT, RegionSettings.quick())
    assert not certified.feasible and certified.band is None
    assert "refuses the controller" in certified.violations[0]
    assert "Omega_F(d, 0) != 0" in certified.violations[0]
