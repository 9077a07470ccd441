"""End to end: ``fuzzytrack repair --quick`` on a small budget, its files, the side-by-side
page in a browser, the repaired .fis in FuzzyLite; and the refusals that cost nothing."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fuzzy_reference import read_fld
from fuzzytrack.analysis.repair import pipeline
from fuzzytrack.analysis.repair.score import OBJECTIVES
from fuzzytrack.controller.config import load_config
from fuzzytrack.controller.errors import OutputError
from fuzzytrack.controller.fis import read_fis
from fuzzytrack.reports import browser
from fuzzytrack.reports.cli.main import main
from fuzzytrack.reports.cli.repair import DEFAULT_BUDGET, NOT_IMPROVED, OBJECTIVE_CHOICES
from fuzzytrack.reports.output import check_replaceable, read_manifest
from fuzzytrack.reports.stability.assembly.document import literal
from fuzzytrack.reports.stability.report import report_steps
from fuzzytrack.reports.text import num3

FUZZYLITE = os.environ.get("FUZZYLITE") or shutil.which("fuzzylite")

#: The files every repair writes, relative to --out.
FILES = (
    "repaired.fis", "repaired.toml", "changes.md", "repair.json", "front.png", "front.svg",
    "report/index.html", "report/index.md", "report/figures/front.png",
    "report/original/report.html", "report/original/report.json",
    "report/repaired/report.html", "report/repaired/report.json",
)  # fmt: skip


@pytest.fixture(scope="module")
def repaired(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """``fuzzytrack repair --quick --budget 2 --json`` of the paper's controller."""
    out = tmp_path_factory.mktemp("repair") / "out"
    command = [sys.executable, "-m", "fuzzytrack.reports.cli.main", "repair", "--quick"]
    command += ["--budget", "2", "--json", "--out", str(out)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    return out, done


@pytest.fixture(scope="module")
def document(repaired) -> dict:
    out, done = repaired
    assert done.returncode in (0, NOT_IMPROVED), done.stderr
    return json.loads((out / "repair.json").read_text())


def test_every_file_is_written_and_the_json_is_repair_json(repaired, document):
    out, done = repaired
    for name in FILES:
        assert (out / name).is_file() and (out / name).stat().st_size > 100, name
    assert json.loads(done.stdout) == document
    assert (
        document["command"] == "repair" and document["config_hash"] == document["original"]["hash"]
    )
    assert done.returncode == (0 if document["improved"] else NOT_IMPROVED)
    for path in document["files"].values():
        assert Path(path).is_file(), path
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith(f"fuzzytrack repair: wrote {out / 'report' / 'index.html'} (")
    before, after = num3(document["before"]["band"]), num3(document["after"]["band"])
    done = "improved" if document["improved"] else "not improved"
    assert f"({done}: certified band {before} m -> {after} m) in " in last


def test_progress_names_the_search_and_both_reports(repaired):
    _, done = repaired
    err = done.stderr
    assert "fuzzytrack repair: " in err
    original = err.index("the original controller's stability report (1/2)")
    assert original < err.index("the repaired controller's stability report (2/2)")
    assert err.count(f"[{len(report_steps())}/{len(report_steps())}] ") >= 2


def test_the_repaired_toml_loads_back_to_the_repaired_controller(repaired, document):
    out, _ = repaired
    config = load_config(out / "repaired.toml")
    assert config.hash() == document["repaired"]["hash"]
    assert config.fis == read_fis(out / "repaired.fis")
    changed = document["improved"]
    assert (document["repaired"]["hash"] != document["original"]["hash"]) == changed


def test_the_page_names_both_controllers_and_the_certified_numbers(repaired, document):
    out, _ = repaired
    md = (out / "report" / "index.md").read_text()
    before, after = document["before"], document["after"]
    assert before["tier"] == after["tier"] == "certified"
    finding = (
        f"Certified band max $|d - d_s|$: {num3(before['band'])} m → {num3(after['band'])} m."
    )
    assert finding in md
    assert f"area {num3(before['roa_area'])} m rad → {num3(after['roa_area'])} m rad" in md
    proven = "proven" if after["k_certified"] else "not proven"
    assert (
        "$k \\ge k_{\\mathrm{lo}}$ = 0.05 1/s at every bearing more than "
        f"{num3(math.degrees(after['k_strip']))} deg from 0: not proven for the original, "
        f"{proven} for the repaired controller." in md
    )
    assert "[the original controller's full report](original/report.html)" in md
    assert "[the repaired controller's full report](repaired/report.html)" in md
    for step in report_steps():
        assert f"\n| {step.title} | **[" in md, step.title
    assert "Scenario 2: sudden heading changes" in md and "spiral with 50 % noise" in md
    comparison = document["comparison"]
    assert [s["key"] for s in comparison["sections"]["original"]] == [
        s.key for s in report_steps()
    ]
    assert {row["scenario"] for row in comparison["scenarios"]} >= {"sudden", "spiral, noise 50 %"}
    for change in document["changes"]:
        assert f" | {literal(change)} |" in md, change


def test_the_safety_check_of_both_controllers_is_in_every_file(repaired, document):
    out, done = repaired
    safety = document["safety"]
    before, after = safety["original"], safety["repaired"]
    assert [s["scenario"] for s in before["scenarios"]] == ["sudden", "spiral"]
    assert before["b"] == 1.0 and before["closing_distance"] == pytest.approx(1.5, rel=1e-12)
    assert after["b"] == load_config(out / "repaired.toml").params.b
    worse = [
        a["scenario"]
        for a, b in zip(before["scenarios"], after["scenarios"], strict=True)
        if b["min_distance"] < a["min_distance"]
    ]
    assert safety["worse"] == worse
    assert ("Safety got worse" in document["goal"]) == bool(worse)
    assert "Asked also to keep d >= d_s in simulation" in document["goal"]
    assert f"fuzzytrack repair: {document['goal']}\n" in done.stderr
    changes = (out / "changes.md").read_text()
    assert document["goal"] in changes and "## Safety in simulation" in changes
    sudden = before["scenarios"][0]["min_distance"], after["scenarios"][0]["min_distance"]
    md = (out / "report" / "index.md").read_text()
    finding = f"sudden turns: smallest distance {sudden[0]:.4g} m → {sudden[1]:.4g} m"
    assert finding in md.split("## ")[1]  # the key findings, with the repair's numbers
    assert "$d \\ge d_s$" in md and "k >= k_lo" not in md.split("## ")[1]


def test_the_folder_is_the_repairs_and_nothing_else_may_be_replaced(repaired):
    out, _ = repaired
    manifest = read_manifest(out)
    assert manifest.command == "repair"
    assert set(FILES) <= set(manifest.files) and set(manifest.files.values()) == {"repair"}
    check_replaceable(out, out, "repair")  # a second run may replace it
    mine = out / "report" / "notes.txt"
    mine.write_text("my notes")
    try:
        with pytest.raises(OutputError, match=r"holds report, which fuzzytrack repair did not"):
            check_replaceable(out, out, "repair")
    finally:
        mine.unlink()


def test_the_page_renders_in_chromium(repaired, tmp_path):
    if browser.find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium'; .ci/run installs it)")
    out, _ = repaired
    from test_cmd_report import CHECK_SCRIPT

    page = out / "report" / "check.html"
    html = (out / "report" / "index.html").read_text()
    page.write_text(html.replace("</body>", CHECK_SCRIPT + "</body>"))
    try:
        dom = browser.dump_dom(page)
    finally:
        page.unlink()
    match = re.search(r'<div id="fuzzytrack-check">([^<]*)</div>', dom)
    assert match, "Chromium did not render the page (the checking script did not run)"
    check = json.loads(match.group(1).replace("&quot;", '"'))
    assert check["images"] == 1 and check["loaded"] == 1, check
    assert set(check["verdicts"]) == {
        "overall", "repair", "changes", "front", "sections", "simulation", "reports", "fis"
    }  # fmt: skip


def test_fuzzylite_computes_what_fuzzytrack_computes_with_the_repaired_fis(repaired, tmp_path):
    """FuzzyLite reads ``repaired.fis`` itself (100 midpoints): fuzzytrack's engine at the
    same resolution agrees to 1e-6 of the output range, its exact evaluation to 1e-3 of the
    range against FuzzyLite at 10000 midpoints (the corpus tests' tolerances)."""
    if FUZZYLITE is None:
        pytest.skip("FuzzyLite's command-line tool is not installed: put fuzzylite on PATH")
    out, _ = repaired
    model = out / "repaired.fis"
    fis = read_fis(model)
    d, phi = np.meshgrid(np.linspace(0.0, 20.0, 41), np.linspace(-180.0, 180.0, 37))
    rows = np.column_stack([d.ravel(), phi.ravel()])
    table = tmp_path / "inputs.txt"
    lines = [" ".join(fis.input_names)] + [" ".join(repr(float(v)) for v in r) for r in rows]
    table.write_text("\n".join(lines) + "\n")
    span = fis.outputs[0].hi - fis.outputs[0].lo
    for resolution, fl_resolution, tolerance in ((100, None, 1e-6), (None, 10000, 1e-3)):
        expected = _fuzzylite(model, table, fl_resolution, tmp_path)
        got = fis.evaluate(rows, resolution=resolution)[:, 0]
        assert np.isfinite(expected).all() and np.isfinite(got).all()
        error = np.abs(got - expected).max() / span
        assert error <= tolerance, (resolution, error)


def _fuzzylite(model: Path, table: Path, resolution: int | None, tmp: Path) -> np.ndarray:
    """FuzzyLite's output on ``table``'s rows: reading the ``.fis`` itself (``resolution``
    None), or its FuzzyLite form with ``resolution`` midpoints."""
    engine, kind = model, "fis"
    if resolution is not None:
        engine, kind = tmp / "engine.fll", "fll"
        _run([FUZZYLITE, "-i", model, "-if", "fis", "-o", engine, "-of", "fll"])
        text, count = re.subn(
            r"^(\s*defuzzifier: \w+) \d+$", rf"\g<1> {resolution}", engine.read_text(), flags=re.M
        )
        assert count == 1
        engine.write_text(text)
    result = tmp / "fuzzylite.fld"
    _run([FUZZYLITE, "-i", engine, "-if", kind, "-o", result, "-of", "fld", "-d", table,
          "-decimals", "12", "-dheader", "true", "-dinputs", "true"])  # fmt: skip
    _, data = read_fld(result)
    return data[:, -1]


def _run(args: list) -> None:
    done = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr


# --- refusals before any work -----------------------------------------------------------


def test_the_objectives_and_the_budget_are_the_repairs():
    assert OBJECTIVE_CHOICES == OBJECTIVES
    assert DEFAULT_BUDGET == pipeline.DEFAULT_BUDGET


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--budget", "-1"], "argument --budget: '-1' is not a number of seconds >= 0"),
        (["--budget", "nan"], "argument --budget: 'nan' is not a number of seconds >= 0"),
        (["--objective", "speed"], "argument --objective: invalid choice: 'speed'"),
    ],
)
def test_bad_options_are_clear_errors(args, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["repair", *args, "--out", str(tmp_path / "r")])
    assert exit_.value.code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_out_is_required(capsys):
    with pytest.raises(SystemExit):
        main(["repair"])
    assert "the following arguments are required: --out" in capsys.readouterr().err


def test_a_folder_of_the_users_is_refused_before_the_search(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    assert main(["repair", "--budget", "0", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--out {out}: holds files fuzzytrack repair did not write (notes.txt)" in err
    assert "searching" not in err and "certifying" not in err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert (out / "notes.txt").read_text() == "keep me"


def test_a_bad_configuration_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[repair]\nspan = 0.9\n")
    assert (
        main(["repair", "--config", str(bad), "--budget", "0", "--out", str(tmp_path / "r")]) == 2
    )
    err = capsys.readouterr().err
    assert "fuzzytrack repair: error: " in err and "span" in err
    assert not (tmp_path / "r").exists()


def test_the_help_names_the_files_and_the_exit_statuses(capsys):
    with pytest.raises(SystemExit):
        main(["repair", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for name in ("repaired.fis", "repaired.toml", "changes.md", "repair.json", "front.png",
                 "report/index.html", "report/original/", "report/repaired/"):  # fmt: skip
        assert name in text, name
    assert f"{NOT_IMPROVED} when everything was written but no design beat the original" in text
