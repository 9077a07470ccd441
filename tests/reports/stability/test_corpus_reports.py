"""Real controllers get a complete report, or a clear refusal, from ``fuzzytrack report``.

Every corpus file that is not a two-input tracking controller is refused before any
work: exit 2, one line naming the file and what is missing, no folder written.
Every tracking controller gets a complete quick report (exit 0, or 3 with every
section not computed named, with its reason, in ``report.json``), its wiring
inferred; ``auvsl_controller.fis``, a car-like vehicle, is analysed with the bicycle
plant its authors simulate (``--plant bicycle --wheelbase 2.0``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fuzzytrack.reports.cli.main import main
from fuzzytrack.reports.stability.assembly.document import literal

CORPUS = Path(__file__).resolve().parents[2] / "corpus"

#: The files ``fuzzytrack report`` refuses, and a part of the one-line reason.
REFUSED = {
    "aidanob_FuzzyController.fis": "no output can steer both ways",
    "cpowei_controlModel_trained.fis": "not centred on 0 as a bearing is",
    "cpowei_truck_fuzzyParameter_model.fis": "sigma must be non-zero",
    "dhruv2423_FCproject.fis": "has 4 input(s)",
    "firiusz123_fuzzy_controller.fis": "no input is a bearing",
    "ihcenebenaicha_smoother_v4.fis": "its only output 'K' spans [0, 1], one sign only",
    "jwarcholc_robot.fis": "has 4 input(s)",
    "montjoile_mobile_robot.fis": "has 3 input(s)",
    "nielsencastelo_tank.fis": "not a tracking controller: it has 1 input ('Erro')",
    "thekana_MTRN4010_ang.fis": "not a tracking controller: it has 1 input ('dq')",
    "thesidjway_part1.fis": "no output can steer both ways",
    "wentaobi_fbs.fis": "no input is a bearing",
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_what_is_not_a_tracking_controller_is_refused_before_any_work(name, tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["report", "--quick", "--fis", str(CORPUS / name), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    (line,) = [x for x in err.splitlines() if x.startswith("fuzzytrack report: error:")]
    assert str(CORPUS / name) in line and REFUSED[name] in line
    assert "[1/" not in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("name", "options"),
    [
        ("wentaobi_ts.fis", []),
        ("auvsl_controller.fis", ["--plant", "bicycle", "--wheelbase", "2.0"]),
        ("arash-salemi_FLC.fis", []),
        ("cmhart2_Mamdani_Fuzzy_Logic.fis", []),
        ("ihcenebenaicha_goal_v5.fis", []),
        ("ihcenebenaicha_Laser_obs_av_l.fis", []),
    ],
)
def test_a_real_tracking_controller_gets_a_complete_report(name, options, tmp_path, capsys):
    out = tmp_path / "r"
    args = ["report", "--quick", "--fis", str(CORPUS / name), "--out", str(out), *options]
    status = main(args)
    err = capsys.readouterr().err
    assert status in (0, 3), err
    assert "Traceback" not in err and "inferred: " in err
    doc = json.loads((out / "report.json").read_text())
    assert (status == 3) == bool(doc["not_computed"])
    for missing in doc["not_computed"]:
        assert missing["status"] in ("fail", "undecided") and missing["reason"], missing
    sections = doc["sections"]
    assert len(sections) == 13 and sections["system"]["inferred"]
    roles = sections["system"]["roles"]
    assert roles["speed"] is not None and roles["bearing_unit"] == "rad"
    html = (out / "report.html").read_text()
    markdown = (out / "report.md").read_text()
    name = literal(sections["system"]["fis"]["name"])  # as the document writes it
    assert f"For '{name}'" in markdown, "verdicts name the system"
    assert "<img" in html and "data:image/png;base64," in html
