"""End-to-end tests of ``fuzzytrack report`` (quick mode), including a real browser."""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from fis_text import GAPPY, LEANING
from fuzzytrack.analysis.limits import MAX_ROBOT_STEPS
from fuzzytrack.reports import browser
from fuzzytrack.reports.cli.main import main
from fuzzytrack.reports.cli.report import PARTIAL
from fuzzytrack.reports.stability.report import build_report, report_steps
from fuzzytrack.reports.text import num3, num4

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


#: The tests of ``default_report`` (``tests/conftest.py``), shared with the browser tests.
ON_DEFAULT = pytest.mark.xdist_group("default-report")
#: The tests of ``gappy_report``.
ON_GAPPY = pytest.mark.xdist_group("gappy-report")


@pytest.fixture(scope="module")
def report_dir(default_report) -> Path:
    """The paper's controller's quick report by ``fuzzytrack report --quick`` (``--pdf``
    too where Chromium is installed)."""
    return default_report


@ON_DEFAULT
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


@ON_DEFAULT
def test_report_json_is_reproducible(report_dir, tmp_path):
    again = tmp_path / "again"  # by the library function, without a PDF
    assert build_report(None, again, quick=True).not_computed == []
    a = json.loads((report_dir / "report.json").read_text())
    b = json.loads((again / "report.json").read_text())
    a.pop("run")
    b.pop("run")
    assert a == b


@ON_DEFAULT
def test_the_regions_section_states_the_sampled_certificate(report_dir):
    doc = json.loads((report_dir / "report.json").read_text())
    data = doc["sections"]["regions"]
    sampled = data["sampled"]
    T, model = data["params"]["T"], data["disturbance"]
    label = f"certified, sampled T = {T:g} s, with wheel limits, target model {model}"
    assert sampled["label"] == label and sampled["T"] == T and sampled["wheel_limit"] is True
    assert sampled["lambda"] == data["lambda"] and data["sampled_sweep"] is None  # quick
    md = (report_dir / "report.md").read_text()
    section = md.split('<a id="regions"></a>')[1].split('<a id="local"></a>')[0]
    claim = section.split(f"For the sampled-data loop ({label}; tier **certified**")[1]
    if sampled["exists"]:
        band = sampled["distance_band"]["distance_error"]
        assert f"$|d - d_s| \\le {num3(band)}\\ \\mathrm{{m}}$" in claim.split(". ")[0]
    else:
        assert claim.split("): ", 1)[1].startswith(f"{sampled['outcome']}: ")
        assert "nothing is claimed for (20)" in claim
    assert "continuous-time loop without wheel limits" in section
    assert "is not covered" not in section and "The analysis ignores wheel" not in section
    t_max = doc["sections"]["local"]["largest_stable_T"]
    assert f"the linearisation's largest stable $T$ is {num4(t_max)} s" in section
    assert f"| largest stable $T$ (**linearised**, still target) [s] | {num4(t_max)} |" in section
    assert "region_sampled_sweep.png" not in section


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


@ON_DEFAULT
def test_html_renders_in_chromium(report_dir, tmp_path):
    if browser.find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium'; .ci/run installs it)")
    page = tmp_path / "page.html"
    html = (report_dir / "report.html").read_text()
    page.write_text(html.replace("</body>", CHECK_SCRIPT + "</body>"))
    dom = browser.dump_dom(page)  # its own process group and profile, killed on a timeout
    match = re.search(r'<div id="fuzzytrack-check">([^<]*)</div>', dom)
    assert match, "Chromium did not render the page (the checking script did not run)"
    check = json.loads(match.group(1).replace("&quot;", '"'))
    assert check["images"] > 0
    assert check["loaded"] == check["images"], check
    # every section's verdict, and the overall verdict where the front before the contents has one
    assert set(check["verdicts"]) - {"overall"} == {s.key for s in report_steps()}


# --- a system that does not allow every analysis ---------------------------------------------


@pytest.fixture(scope="module")
def gappy_report(tmp_path_factory) -> tuple[Path, str]:
    """The quick report of :data:`fis_text.GAPPY` (no rule fires where d > 3.5 m and
    phi <= -135 deg), and the command's stderr (run in this process: ``capsys`` is per
    test, the report per module)."""
    folder = tmp_path_factory.mktemp("gappy")
    fis = folder / "gappy.fis"
    fis.write_text(GAPPY)
    out = folder / "report"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = main(["report", "--quick", *("--fis", str(fis)), "--out", str(out)])
    assert status == PARTIAL, err.getvalue()[-3000:]
    return out, err.getvalue()


@ON_GAPPY
def test_an_uncovered_region_gives_a_complete_report_and_exit_3(gappy_report):
    out, err = gappy_report
    doc = json.loads((out / "report.json").read_text())
    keys = [s.key for s in report_steps()]
    assert set(doc["sections"]) == set(keys)
    missing = {f["key"]: f for f in doc["not_computed"]}
    assert "regions" in missing and "summary" not in missing and "surface" not in missing
    regions = missing["regions"]
    assert regions["status"] == "fail" and regions["error"] == "ControllerFinding"
    found = re.search(
        r"no rule fires at d in \[([\d.]+), 20\] m, phi in \[-180, (-[\d.]+)\] deg \(\[",
        regions["reason"],
    )
    assert found, regions["reason"]
    # within a cell of the region grid (0.1 m x 2 deg in quick mode) of the exact region
    assert abs(float(found.group(1)) - 3.5) <= 0.1 and abs(float(found.group(2)) + 135) <= 2
    assert "'d is far and phi is rb'" in regions["reason"]
    assert "Omega_F(d, 0)" not in regions["reason"]
    assert regions["where"] in regions["reason"]
    assert all(f["status"] in ("fail", "undecided") and f["reason"] for f in missing.values())
    assert all(doc["sections"][k] == f for k, f in missing.items())
    last = err.strip().splitlines()[-1]
    assert re.fullmatch(
        re.escape(
            f"fuzzytrack report: wrote {out / 'report.html'} ({len(keys) - len(missing)} "
            f"sections computed, {len(missing)} not computed: {', '.join(missing)}, see "
            "not_computed in report.json) in "
        )
        + r"\d+ s",
        last,
    ), last
    assert err.count("fuzzytrack report: wrote") == 1
    md = (out / "report.md").read_text()
    assert "**Verdict [FAIL].** Not computed: this system does not allow the analysis" in md
    assert "](figures/coverage.png)" in md and (out / "figures/coverage.png").stat().st_size > 1000
    assert "the paper's fuzzy controller" not in md.lower()
    assert "The fuzzy controller 'gappy' against the reference law" in md
    summary = doc["sections"]["summary"]
    undecided = [c for c in summary["claims"] if c[1] == "undecided"]
    assert any("needs 'Regions and bounds', which failed" in c[2] for c in undecided)
    assert any("'if d is far and phi is rb'" in change for change in summary["changes"])


@ON_GAPPY
def test_the_unfired_region_in_report_json_is_where_the_engine_fires_nothing(gappy_report):
    from fuzzytrack.analysis.surface.sampling import evaluate_omega
    from fuzzytrack.controller.config import load_fis_config

    out, _ = gappy_report
    cover = json.loads((out / "report.json").read_text())["sections"]["surface"]["coverage"]
    assert not cover["complete"] and len(cover["boxes"]) == 1
    (box,) = cover["boxes"]
    hd, hp = cover["resolution"]
    assert box["rules"] == ["d is far and phi is rb"]
    assert [m["terms"] for m in cover["missing_rules"]] == [{"d": "far", "phi": "rb"}]
    ctl = load_fis_config(out.parent / "gappy.fis").controller
    d = np.linspace(box["d"][0] - hd, box["d"][1], 60)
    phi = np.linspace(box["phi"][0], box["phi"][1] + hp, 60)
    D, P = np.meshgrid(d, phi, indexing="ij")
    fired = evaluate_omega(ctl, D, P)[1]
    inside = (D > box["d"][0] + hd) & (P < box["phi"][1] - hp)
    outside = (D < box["d"][0] - hd / 2) | (P > box["phi"][1] + hp / 2)
    assert not fired[inside].any() and fired[outside].all()
    # the exact region is d > 3.5 m, phi <= -135 deg: the box is within a cell of it
    assert abs(box["d"][0] - 3.5) <= hd and abs(box["phi"][1] - math.radians(-135)) <= hp


def test_omega_at_zero_angle_is_named_as_the_cause(tmp_path, capsys):
    fis = tmp_path / "leaning.fis"
    fis.write_text(LEANING)
    out = tmp_path / "r"
    assert main(["report", "--quick", "--fis", str(fis), "--out", str(out)]) == PARTIAL
    doc = json.loads((out / "report.json").read_text())
    regions = {f["key"]: f for f in doc["not_computed"]}["regions"]
    assert regions["status"] == "fail"
    assert "Omega_F(d, 0) != 0" in regions["reason"] and "no rule fires" not in regions["reason"]
    assert regions["where"].startswith("phi = 0, d in [")
    assert doc["sections"]["surface"]["coverage"]["complete"]
    assert "report.html" in capsys.readouterr().err.strip().splitlines()[-1]


@ON_DEFAULT
def test_the_default_report_computes_every_section(report_dir):
    doc = json.loads((report_dir / "report.json").read_text())
    assert doc["not_computed"] == []
    assert doc["sections"]["surface"]["coverage"]["complete"]
    assert "not computed" not in (report_dir / "report.md").read_text()


def test_exit_statuses_are_in_the_help(capsys):
    with pytest.raises(SystemExit):
        main(["report", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "Exit status: 0 when the report was written with every section computed; 3 when" in (
        text
    )
    assert "2 for bad input or an error, with nothing written" in text
