"""End-to-end tests of ``fuzzytrack report`` (quick mode), including a real browser."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from fuzzytrack.analysis.limits import MAX_ROBOT_STEPS
from fuzzytrack.reports.cli.main import main
from fuzzytrack.reports.stability.report import report_steps

CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)

#: Appended to a copy of the report: records which images decoded and which verdicts exist.
CHECK_SCRIPT = """<script>
window.addEventListener('load', function () {
  var imgs = Array.from(document.images);
  var out = {images: imgs.length,
    loaded: imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length,
    verdicts: Array.from(document.querySelectorAll('[data-verdict]')).map(
      function (e) { return e.getAttribute('data-verdict'); })};
  var div = document.createElement('div');
  div.id = 'fuzzytrack-check';
  div.textContent = JSON.stringify(out);
  document.body.appendChild(div);
});
</script>"""


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report") / "report"
    assert main(["report", "--quick", "--out", str(out)]) == 0
    return out


def test_report_has_every_section_and_file(report_dir):
    doc = json.loads((report_dir / "report.json").read_text())
    keys = [s.key for s in report_steps()]
    assert set(doc["sections"]) == set(keys)
    md = (report_dir / "report.md").read_text()
    for step in report_steps():
        assert f'<a id="{step.key}"></a>' in md
    figures = re.findall(r"\]\(figures/([^)]+)\)", md)
    assert figures, "the report has no figures"
    for name in figures:
        assert (report_dir / "figures" / name).stat().st_size > 1000, name


def test_report_json_is_reproducible(report_dir, tmp_path):
    again = tmp_path / "again"
    assert main(["report", "--quick", "--out", str(again)]) == 0
    a = json.loads((report_dir / "report.json").read_text())
    b = json.loads((again / "report.json").read_text())
    a.pop("run")
    b.pop("run")
    assert a == b


def test_report_bad_config_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[tracking]\nd_s = -2.0\n")  # the rest is the default's
    assert main(["report", "--quick", "--config", str(bad), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "bad.toml: d_s = -2.0 must be positive" in err and "error" in err
    assert not (tmp_path / "r").exists()


def test_a_sampling_period_over_the_robot_step_limit_is_refused_before_any_step(tmp_path, capsys):
    text = (Path(__file__).parents[3] / "controller" / "default.toml").read_text()
    assert "T = 0.05 " in text
    config = tmp_path / "tiny_T.toml"
    config.write_text(text.replace("T = 0.05 ", "T = 1e-12 ", 1))
    out = tmp_path / "r"
    assert main(["report", "--quick", "--config", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "T = 1e-12 s, tracking.T" in err and f"limit of {MAX_ROBOT_STEPS}" in err
    assert "[1/" not in err, "a step started"
    assert not out.exists()


def test_html_renders_in_chromium(report_dir, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium'; .ci/run installs it)")
    page = tmp_path / "page.html"
    html = (report_dir / "report.html").read_text()
    page.write_text(html.replace("</body>", CHECK_SCRIPT + "</body>"))
    result = subprocess.run(
        [
            chromium,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={tmp_path / 'profile'}",
            "--virtual-time-budget=10000",
            "--dump-dom",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    match = re.search(r'<div id="fuzzytrack-check">([^<]*)</div>', result.stdout)
    assert match, f"Chromium did not render the page: {result.stderr[-2000:]}"
    check = json.loads(match.group(1).replace("&quot;", '"'))
    assert check["images"] > 0
    assert check["loaded"] == check["images"], check
    assert set(check["verdicts"]) == {s.key for s in report_steps()}
