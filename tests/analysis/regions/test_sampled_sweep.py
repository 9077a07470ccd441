"""The sampled-data certificate against T: the band's limit, the largest T, bad input."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.levels import default_domain
from fuzzytrack.analysis.regions.sampled_sweep import (
    SampledSettings,
    sampled_point,
    sampled_sweep,
    statement_label,
)
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from matplotlib.figure import Figure

BASE = default_config().controller
LAM = 0.28
#: Few periods, to keep the test short: one small, the configuration's, one large.
PERIODS = (0.005, 1.0)


def _candidate(model: str) -> Candidate:
    return Candidate("corrected", LAM, BASE.params, model)


@cache
def _sweep():
    return sampled_sweep(
        BASE, _candidate("disc"), default_domain(BASE), SampledSettings.quick(), PERIODS
    )


def test_the_band_at_a_small_period_is_near_the_continuous_band() -> None:
    sweep = _sweep()
    smallest = sweep.sorted_points()[0]
    assert smallest.T == min(PERIODS) and smallest.exists
    continuous = sweep.continuous["distance_band"]["distance_error"]
    sampled = smallest.band["distance_error"]
    # The one-period certificate is a little more conservative, never less.
    assert continuous <= sampled <= 1.05 * continuous


def test_the_band_grows_with_the_period_and_the_largest_period_is_bracketed() -> None:
    sweep = _sweep()
    certified = [p for p in sweep.sorted_points() if p.exists]
    bands = [p.band["distance_error"] for p in certified]
    assert bands == sorted(bands)
    assert sweep.largest_T == max(p.T for p in certified)
    assert sweep.above_T is not None and not sweep.at(sweep.above_T).exists
    assert sweep.above_T <= sweep.largest_T * (1.0 + sweep.settings.tolerance)
    # Every period tried above the largest certified one has no certificate.
    assert all(not p.exists for p in sweep.points if p.T > sweep.largest_T)
    assert not sweep.at(max(PERIODS)).exists
    assert sweep.at(BASE.params.T).exists  # the configuration's T is always swept


def test_the_sweep_document_and_figure() -> None:
    sweep = _sweep()
    doc = sweep.to_dict()
    assert doc["label"] == "certified, sampled T swept, with wheel limits, target model disc"
    assert doc["wheel_limit"] is True and doc["lambda"] == LAM
    assert doc["config_T"] == BASE.params.T
    assert [p["T"] for p in doc["points"]] == sorted(p["T"] for p in doc["points"])
    for p in doc["points"]:
        assert p["label"] == f"certified, sampled T = {p['T']:g} s, with wheel limits, " + (
            "target model disc"
        )
        assert (p["distance_band"] is not None) == p["exists"]
    fig = sweep.plot()
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert "with wheel limits" in ax.get_title() and ax.get_xscale() == "log"
    labels = ax.get_legend_handles_labels()[1]
    assert "no certificate" in labels and "continuous-time band (same box widths)" in labels


def test_a_point_that_runs_out_of_boxes_is_undecided_not_certified() -> None:
    tiny = replace(SampledSettings.quick(), max_boxes=10)
    point = sampled_point(BASE, _candidate("disc"), default_domain(BASE), 0.05, tiny)
    assert point.outcome == "undecided" and not point.exists
    assert point.band is None and point.ultimate_bound is None
    assert "undecided" in point.statement and "No sampled-data region" in point.statement


def test_a_certified_point_states_its_model_and_numbers() -> None:
    point = _sweep().at(BASE.params.T)
    assert point.label == "certified, sampled T = 0.05 s, with wheel limits, target model disc"
    assert f"{point.band['distance_error']:.3g} m" in point.statement
    assert point.ultimate_bound < point.roa_level


@pytest.mark.parametrize("T", [None, 0.1])
def test_the_statement_label_names_the_loop(T) -> None:
    text = statement_label(T, "box", wheel_limit=T is not None)
    expected = "continuous-time, without" if T is None else "sampled T = 0.1 s, with"
    assert text == f"{expected} wheel limits, target model box"


@pytest.mark.parametrize("bad", [0.0, -0.05, math.nan, math.inf])
def test_a_bad_period_is_a_clear_error(bad) -> None:
    with pytest.raises(ConfigError, match="sampling period T"):
        sampled_point(BASE, _candidate("disc"), default_domain(BASE), bad, SampledSettings.quick())
    with pytest.raises(ConfigError, match="sampling period T"):
        sampled_sweep(
            BASE, _candidate("disc"), default_domain(BASE), SampledSettings.quick(), [bad]
        )


@pytest.mark.parametrize("field", ["tolerance", "max_boxes"])
def test_bad_settings_are_refused(field) -> None:
    with pytest.raises(ConfigError, match=field):
        replace(SampledSettings.quick(), **{field: 0})
