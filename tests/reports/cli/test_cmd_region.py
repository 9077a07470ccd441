"""``fuzzytrack region``: the JSON document, its tier label, the files, bad input."""

from __future__ import annotations

import json
from importlib import resources

import pytest
from fuzzytrack.analysis.limits import MAX_GRID_NODES, MAX_ROBOT_STEPS
from fuzzytrack.analysis.regions.candidates import DISTURBANCES
from fuzzytrack.analysis.regions.tiers import TIERS
from fuzzytrack.reports.cli import region as cmd_region
from fuzzytrack.reports.cli.main import main


def test_choices_match_the_analysis() -> None:
    assert cmd_region.TIERS == TIERS
    assert cmd_region.DISTURBANCES == DISTURBANCES


def test_certified_quick_run_prints_one_json_document(tmp_path, capsys) -> None:
    argv = ["region", "--tier", "certified", "--quick", "--disturbance", "disc", "--json"]
    code = main([*argv, "--out", str(tmp_path)])
    captured = capsys.readouterr()
    assert code == 0
    doc = json.loads(captured.out)  # stdout holds the JSON only
    assert "fuzzytrack region:" in captured.err  # progress goes to stderr
    for key in (
        "roa_level",
        "ultimate_bound",
        "distance_band",
        "lambda",
        "tier",
        "counterexamples",
        "undecided_boxes",
    ):
        assert key in doc
    assert doc["tier"] == "certified" and doc["is_proof"] is True
    assert "proof" in doc["tier_label"]
    assert 0 < doc["ultimate_bound"] < doc["roa_level"]
    assert doc["distance_band"]["distance_error"] > 0
    assert doc["counterexamples"] and all(c["vdot"] >= 0 for c in doc["counterexamples"])
    assert doc["paper_claim"]["tier"] == "certified"
    assert doc["wheel_saturation"]["never_saturates"] is True
    assert list(doc)[:4] == ["command", "version", "config_hash", "files"]
    assert doc["command"] == "region" and doc["files"]["region_certified"].endswith(".json")
    for f in doc["files"].values():
        assert (tmp_path / f.split("/")[-1]).exists()
    assert json.loads((tmp_path / "region_certified.json").read_text()) == doc


@pytest.mark.parametrize("bad", ["-1", "nan", "0"])
def test_a_bad_lambda_is_a_clear_error(bad, capsys) -> None:
    assert main(["region", "--tier", "sampled", "--lambda", bad, "--out", "/nonexistent"]) == 2
    assert "--lambda must be a positive number" in capsys.readouterr().err


def _config(tmp_path, old: str, new: str) -> str:
    """The default configuration with the line ``old`` replaced by ``new``."""
    text = resources.files("fuzzytrack.controller").joinpath("default.toml").read_text()
    assert old in text
    path = tmp_path / "custom.toml"
    path.write_text(text.replace(old, new, 1))
    return str(path)


@pytest.mark.parametrize(
    ("old", "new", "named", "limit"),
    [
        ("T = 0.05 ", "T = 1e-12 ", "T = 1e-12 s, tracking.T", MAX_ROBOT_STEPS),
        ("range = [0.0, 20.0]", "range = [0.0, 1e12]", "fuzzy.inputs.d.range", MAX_GRID_NODES),
    ],
)
def test_a_configuration_over_the_limits_is_refused_before_the_analysis(
    tmp_path, capsys, old, new, named, limit
) -> None:
    config, out = _config(tmp_path, old, new), tmp_path / "out"
    argv = ["region", "--tier", "sampled", "--quick", "--config", config, "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert named in err and f"more than the limit of {limit}" in err
    assert "Traceback" not in err and not out.exists()


def test_the_sampled_certificate_and_its_sweep_name_their_models(tmp_path, capsys) -> None:
    argv = ["region", "--tier", "sampled", "--quick", "--disturbance", "disc"]
    argv += ["--sampled", "0.05", "--sampled-sweep", "--out", str(tmp_path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    doc = json.loads((tmp_path / "region_sampled.json").read_text())
    sampled = doc["sampled"]
    label = "certified, sampled T = 0.05 s, with wheel limits, target model disc"
    assert sampled["label"] == label and sampled["T"] == 0.05
    assert sampled["wheel_limit"] is True and sampled["disturbance"] == "disc"
    assert sampled["lambda"] == doc["lambda"]  # the region analysis's lambda
    assert sampled["outcome"] in ("certified", "no certificate", "undecided")
    assert (sampled["distance_band"] is not None) == sampled["exists"]
    assert f"[{label}]\n  {sampled['statement']}" in out
    assert "; continuous-time, without wheel limits, target model disc]" in out
    sweep = doc["sampled_sweep"]
    assert sweep["label"] == "certified, sampled T swept, with wheel limits, target model disc"
    assert 0.05 in [p["T"] for p in sweep["points"]] and sweep["config_T"] == 0.05
    assert f"[{sweep['label']}]" in out
    assert json.loads((tmp_path / "region_sampled_sweep.json").read_text()) == sweep
    for name in ("region_sampled_sweep", "region_sampled_sweep_svg", "region_sampled_sweep_json"):
        assert (tmp_path / doc["files"][name].split("/")[-1]).exists()
    assert doc["timings"]["sampled"] > 0 and doc["timings"]["sampled_sweep"] > 0


def test_without_the_sampled_options_the_document_has_no_sampled_part(tmp_path) -> None:
    argv = ["region", "--tier", "sampled", "--quick", "--out", str(tmp_path)]
    assert main(argv) == 0
    doc = json.loads((tmp_path / "region_sampled.json").read_text())
    assert "sampled" not in doc and "sampled_sweep" not in doc
    assert not (tmp_path / "region_sampled_sweep.png").exists()


@pytest.mark.parametrize("bad", ["0", "-0.05", "nan", "inf"])
def test_a_bad_sampling_period_is_a_one_line_error_naming_the_option(bad, capsys) -> None:
    argv = ["region", "--tier", "sampled", "--sampled", bad, "--out", "/nonexistent"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--sampled" in err and "positive" in err
