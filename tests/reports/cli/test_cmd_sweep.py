"""End-to-end tests of ``fuzzytrack sweep``: JSON and text output, files, resume, errors, Dask."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import pytest
from fuzzytrack.reports.cli import main as cli
from toml_text import sweep_spec

SPEC = sweep_spec(
    9,
    {"nu_T_ratio": [0.3, 0.6], "noise": [0.0, 0.3]},
    {"scenario": "circle", "starts": 2, "duration": 5.0},
    title="tiny CLI sweep",
    question={
        "along": "nu_T_ratio",
        "where": {"noise": 0.3},
        "metric": "simulate.safe_distance_violated.fraction",
        "at_most": 0.0,
    },
)


@pytest.fixture
def main(monkeypatch):
    """``fuzzytrack`` with only this command registered (the others are not under test)."""
    monkeypatch.setattr(cli, "COMMAND_MODULES", ("fuzzytrack.reports.cli.sweep",))
    return cli.main


@pytest.fixture
def spec_file(tmp_path) -> Path:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    return path


def test_the_command_is_registered_once():
    assert cli.COMMAND_MODULES.count("fuzzytrack.reports.cli.sweep") == 1


def assert_lists_the_svg_copies(files: dict[str, str]) -> None:
    """``files`` (a document's) lists the SVG copy of each PNG figure, and they exist."""
    pngs = [Path(f) for f in files.values() if f.endswith(".png")]
    svgs = {Path(f) for f in files.values() if f.endswith(".svg")}
    assert pngs and svgs == {p.with_suffix(".svg") for p in pngs}
    assert all(f.stat().st_size > 0 for f in svgs)


def test_json_prints_one_document_and_writes_the_table_and_figures(main, spec_file, tmp_path,
                                                                   capsys):  # fmt: skip
    out = tmp_path / "out"
    assert main(["sweep", str(spec_file), "--out", str(out), "--workers", "2", "--json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert (doc["points"], doc["computed"], doc["failed"], doc["lost"]) == (4, 4, 0, 0)
    assert doc["complete"] is True and doc["executor"] == "local processes (2)"
    assert doc["parameters"] == {"nu_T_ratio": [0.3, 0.6], "noise": [0.0, 0.3]}
    assert doc["answer"]["along"] == "nu_T_ratio" and doc["answer"]["statement"]
    assert len(doc["answer"]["values"]) == 2
    assert json.loads((out / "summary.json").read_text()) == doc
    assert Path(doc["table_csv"]).read_text().count("\n") == 5
    assert list(doc)[:4] == ["command", "version", "config_hash", "files"]
    assert doc["command"] == "sweep" and doc["files"]["summary_json"] == str(out / "summary.json")
    figures = [f for f in doc["files"].values() if f.endswith(".png")]
    names = {Path(f).name for f in figures}
    assert {"question.png", "violation_vs_noise.png"} <= names
    assert any(n.startswith("heatmap_simulate_safe_distance_violated") for n in names)
    assert all(Path(f).stat().st_size > 10_000 for f in figures)
    assert_lists_the_svg_copies(doc["files"])
    assert "fuzzytrack sweep: 100 % 4/4 points, " in captured.err  # the last line is shown
    assert "\r" not in captured.err  # not a terminal: plain lines

    assert main(["sweep", str(spec_file), "--out", str(out), "--workers", "1", "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert (again["computed"], again["skipped"]) == (0, 4)
    assert again["answer"] == doc["answer"]


def test_text_output_states_the_answer_and_the_files(main, spec_file, tmp_path, capsys):
    assert main(["sweep", str(spec_file), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert "tiny CLI sweep: 4 points, 4 computed now, 0 already there, 0 failed, 0 lost" in text
    assert "answer: simulate.safe_distance_violated.fraction <= 0" in text
    assert "table.csv" in text and "question.png" in text


def test_bad_specs_and_options_exit_2_with_a_message(main, spec_file, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.replace("[simulate]", "[simulte]"))
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "fuzzytrack sweep: error: " in err and "did you mean 'simulate'" in err
    args = ["sweep", str(spec_file), "--scheduler", "tcp://127.0.0.1:1", "--workers", "2"]
    assert main(args) == 2
    assert "--workers applies to local processes" in capsys.readouterr().err


def test_scheduler_runs_the_same_sweep_on_a_dask_cluster(main, spec_file, tmp_path, capsys):
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed is not installed (pip install 'fuzzytrack[sweep]')"
    )
    local = tmp_path / "local"
    assert main(["sweep", str(spec_file), "--out", str(local), "--workers", "1", "--json"]) == 0
    capsys.readouterr()
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
        dashboard_address=None, silence_logs=logging.ERROR,
    ) as cluster:  # fmt: skip
        address = cluster.scheduler_address
        assert main(["sweep", str(spec_file), "--out", str(tmp_path / "dask"),
                     "--scheduler", address, "--json"]) == 0  # fmt: skip
    doc = json.loads(capsys.readouterr().out)
    assert doc["executor"] == f"dask scheduler {address}" and doc["computed"] == 4
    assert (tmp_path / "dask" / "table.csv").read_bytes() == (local / "table.csv").read_bytes()
