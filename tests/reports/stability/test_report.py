"""Tests of the report framework: atomic output, reproducibility, self-contained HTML."""

from __future__ import annotations

import json
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from fuzzytrack.analysis.findings import ControllerFinding
from fuzzytrack.analysis.regions.enclosure import UnsupportedSystemError
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError, OutputError
from fuzzytrack.reports.stability.assembly.builder import (
    ReportError,
    Step,
    failure_status,
    write_report,
)
from fuzzytrack.reports.stability.assembly.document import Figure, Paragraph, Section, Table


def _figure_step(ctx):
    fig, ax = plt.subplots()
    rng = np.random.default_rng(ctx.seed)
    values = rng.normal(size=5)
    ax.plot(values)
    fig.savefig(ctx.figures / "line.png")
    plt.close(fig)
    section = Section(
        "demo",
        "Demo",
        f"Five normal draws with mean {values.mean():.3f}.",
        "pass",
        [Paragraph("A **bold** claim with `code`."), Figure("line.png", "A line.")],
    )
    return section, {"values": values, "mean": values.mean()}


def _table_step(ctx):
    previous = ctx.results["demo"]["mean"]
    return Section("table", "Table", "A table.", "info", [Table(("a", "b"), (("1", "x|y"),))]), {
        "previous_mean": previous
    }


def _failing_step(ctx):
    raise RuntimeError("boom")


STEPS = [Step("demo", "Demo", _figure_step), Step("table", "Table", _table_step)]


@pytest.fixture(scope="module")
def config():
    return default_config()


def test_writes_all_files_and_later_steps_see_earlier_results(tmp_path, config):
    out = write_report(config, tmp_path / "r", STEPS, seed=3).out
    for name in ("report.md", "report.html", "report.json", "figures/line.png"):
        assert (out / name).is_file(), name
    doc = json.loads((out / "report.json").read_text())
    assert doc["sections"]["table"]["previous_mean"] == doc["sections"]["demo"]["mean"]
    assert doc["seed"] == 3
    assert doc["config_hash"] == config.hash()
    assert set(doc["run"]["timings_s"]) == {"demo", "table"}


def test_json_is_reproducible_apart_from_the_run_field(tmp_path, config):
    a = json.loads((write_report(config, tmp_path / "a", STEPS).out / "report.json").read_text())
    b = json.loads((write_report(config, tmp_path / "b", STEPS).out / "report.json").read_text())
    a.pop("run")
    b.pop("run")
    assert a == b
    c = json.loads(
        (write_report(config, tmp_path / "c", STEPS, seed=1).out / "report.json").read_text()
    )
    assert c["sections"]["demo"]["values"] != a["sections"]["demo"]["values"]


def test_failed_step_leaves_previous_report_and_names_the_step(tmp_path, config):
    out = write_report(config, tmp_path / "r", STEPS).out
    before = (out / "report.json").read_bytes()
    with pytest.raises(ReportError, match=r"step 2/2 'Broken' failed: RuntimeError: boom"):
        write_report(config, out, [STEPS[0], Step("broken", "Broken", _failing_step)])
    assert (out / "report.json").read_bytes() == before
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "r"]
    assert leftovers == []


def test_failed_first_report_leaves_nothing(tmp_path, config):
    with pytest.raises(ReportError):
        write_report(config, tmp_path / "r", [Step("broken", "Broken", _failing_step)])
    assert list(tmp_path.iterdir()) == []


def test_html_is_self_contained(tmp_path, config):
    html = (write_report(config, tmp_path / "r", STEPS).out / "report.html").read_text()
    sources = re.findall(r'src="([^"]+)"', html)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    assert "href='http" not in html and 'href="http' not in html
    assert "<strong>bold</strong>" in html and "<code>code</code>" in html
    assert "data-verdict='demo'" in html


def test_markdown_escapes_table_pipes_and_links_figures(tmp_path, config):
    md = (write_report(config, tmp_path / "r", STEPS).out / "report.md").read_text()
    assert "x\\|y" in md
    assert "](figures/line.png)" in md
    assert "**Verdict [PASS].**" in md


# --- sections the system does not allow -------------------------------------------------------


def _finding_step(ctx):
    raise ControllerFinding("no rule fires at d in [3, 4] m", "d in [3, 4] m")


def _unsupported_step(ctx):
    raise UnsupportedSystemError("term 'g' of 'phi' is gaussmf (only trimf, trapmf)")


def _needs_step(ctx):
    raise AssertionError("a step whose need failed must not be built")


def _uses_step(ctx):
    missing = ctx.missing("finding")
    return Section("uses", "Uses", f"partly: {missing}", "info"), {"missing": missing}


def _failing_prepare(ctx):
    raise UnsupportedSystemError("cannot start")


PARTIAL_STEPS = [
    STEPS[0],
    Step("finding", "Finding", _finding_step),
    Step("needs", "Needs", _needs_step, needs=("finding",)),
    Step("uses", "Uses", _uses_step, uses=("finding",)),
    Step("undecided", "Undecided", _unsupported_step),
    Step("unstarted", "Unstarted", _needs_step, prepare=_failing_prepare),
]


def test_a_section_the_system_does_not_allow_is_written_with_badge_and_reason(tmp_path, config):
    report = write_report(config, tmp_path / "r", PARTIAL_STEPS)
    doc = json.loads((report.out / "report.json").read_text())
    listed = {f["key"]: f for f in doc["not_computed"]}
    assert list(listed) == ["finding", "needs", "undecided", "unstarted"]
    assert report.not_computed == doc["not_computed"] and report.n_sections == 6
    assert listed["finding"]["status"] == "fail"
    assert listed["finding"]["where"] == "d in [3, 4] m"
    assert listed["finding"]["error"] == "ControllerFinding"
    assert listed["undecided"]["status"] == "undecided"
    assert "gaussmf" in listed["undecided"]["reason"]
    assert listed["unstarted"]["reason"] == "cannot start"
    needs = listed["needs"]
    assert needs["needs"] == "finding" and needs["status"] == "undecided"
    assert needs["reason"] == "needs 'Finding', which failed: no rule fires at d in [3, 4] m"
    assert doc["sections"]["uses"]["missing"] == (
        "not computed: needs 'Finding', which failed: no rule fires at d in [3, 4] m"
    )
    assert doc["sections"]["demo"]["values"]  # the sections before are computed
    assert doc["sections"]["finding"] == listed["finding"]
    md = (report.out / "report.md").read_text()
    assert "**Verdict [FAIL].** Not computed: this system does not allow the analysis" in md
    assert "**Verdict [UNDECIDED].** Not computed: needs 'Finding', which failed" in md
    html = (report.out / "report.html").read_text()
    assert "class='verdict undecided'" in html and "<span class='badge'>UNDECIDED</span>" in html


def test_a_programming_error_still_stops_the_report(tmp_path, config):
    with pytest.raises(ReportError, match=r"step 3/3 'Broken' failed: RuntimeError: boom"):
        write_report(
            config,
            tmp_path / "r",
            [STEPS[0], PARTIAL_STEPS[1], Step("broken", "Broken", _failing_step)],
        )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("exc", "status"),
    [
        (ControllerFinding("x", "y"), "fail"),
        (UnsupportedSystemError("x"), "undecided"),
        (ConfigError("x"), "undecided"),
        (OutputError("x"), None),
        (RuntimeError("x"), None),
        (KeyboardInterrupt(), None),
    ],
)
def test_failure_status(exc, status):
    assert failure_status(exc) == status


def test_findings_cross_from_a_worker_process():
    import pickle

    from fuzzytrack.analysis.simulation.simulate import SimulationError

    finding = pickle.loads(pickle.dumps(ControllerFinding("no rule fires", "d in [3, 4] m")))
    assert (str(finding), finding.where) == ("no rule fires", "d in [3, 4] m")
    error = SimulationError(1.5, 30, 2, np.array([1.0, 2.0, 0.5]), 3.7, -3.1, 1)
    again = pickle.loads(pickle.dumps(error))
    assert str(again) == str(error) and again.where == error.where
    assert failure_status(again) == "fail"
