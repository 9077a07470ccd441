"""Tests of fuzzytrack.analysis.sweeps.pipeline: run_sweep, from a spec to its answer."""

from __future__ import annotations

import json

import pytest
from fuzzytrack.analysis.sweeps.pipeline import SweepResult, run_sweep
from fuzzytrack.analysis.sweeps.store import SweepError
from fuzzytrack.controller.errors import OutputError
from matplotlib.figure import Figure
from toml_text import sweep_spec

SIMULATE = {"scenario": "circle", "starts": 2, "duration": 5.0}
QUESTION = {
    "along": "nu_T_ratio",
    "where": {"noise": 0.3},
    "metric": "simulate.safe_distance_violated.fraction",
    "at_most": 0.0,
}


@pytest.fixture(scope="module")
def answered(tmp_path_factory) -> SweepResult:
    folder = tmp_path_factory.mktemp("sweep")
    spec = folder / "spec.toml"
    grid = {"nu_T_ratio": [0.3, 0.6], "noise": [0.0, 0.3]}
    spec.write_text(sweep_spec(9, grid, SIMULATE, title="tiny", question=QUESTION))
    return run_sweep(spec, folder / "out", workers=1)


def test_the_result_holds_every_row_and_the_answer(answered):
    assert len(answered.points) == 4 and len(answered.rows) == 4
    assert answered.summary["computed"] == 4 and answered.lost == 0
    assert answered.answer["along"] == "nu_T_ratio" and answered.answer["statement"]
    doc = answered.to_dict()
    assert doc["parameters"] == {"nu_T_ratio": [0.3, 0.6], "noise": [0.0, 0.3]}
    assert doc["answer"] == answered.answer and doc["executor"] == "local processes (1)"
    json.dumps(doc, allow_nan=False)


def test_a_second_run_computes_nothing_and_gives_the_same_answer(answered):
    again = run_sweep(answered.spec, answered.out, workers=1)
    assert (again.summary["computed"], again.summary["skipped"]) == (0, 4)
    assert again.answer == answered.answer


def test_plot_draws_the_answer(answered):
    fig = answered.plot()
    assert isinstance(fig, Figure)
    assert "nu_T" in fig.axes[0].get_xlabel()


def test_without_a_question_plot_draws_a_heat_map(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(sweep_spec(3, {"nu_T_ratio": [0.3, 0.6], "noise": [0.0, 0.3]}, SIMULATE))
    fig = run_sweep(spec, tmp_path / "out", workers=1).plot()
    assert len(fig.axes) == 2  # the map and its colour bar


def test_nothing_to_draw_is_a_clear_error(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(sweep_spec(3, {"nu_T_ratio": [0.3, 0.6]}, SIMULATE))
    with pytest.raises(SweepError, match="nothing to draw"):
        run_sweep(spec, tmp_path / "out", workers=1).plot()


def test_a_folder_fuzzytrack_did_not_write_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    spec = tmp_path / "spec.toml"
    spec.write_text(sweep_spec(3, {"nu_T_ratio": [0.3]}, SIMULATE))
    with pytest.raises(OutputError):
        run_sweep(spec, tmp_path, workers=1)
    assert (tmp_path / "notes.txt").read_text() == "mine"
