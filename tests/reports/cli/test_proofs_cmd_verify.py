"""Tests of fuzzytrack.reports.cli.verify: the ``fuzzytrack verify-derivation`` command."""

from __future__ import annotations

import argparse
import io
import json
import subprocess
import sys
from contextlib import redirect_stdout
from pathlib import Path

import pytest
from fuzzytrack.controller.errors import OutputError
from fuzzytrack.controller.paper import TABLE_1
from fuzzytrack.proofs import verdicts as Vd
from fuzzytrack.reports.cli import main as cli
from fuzzytrack.reports.cli import verify as cmd_verify

VERDICTS = {"holds", "fails", "convention", "undecided"}


def _run(argv: list[str]) -> tuple[int, str]:
    parser = argparse.ArgumentParser(prog="fuzzytrack")
    cmd_verify.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    buf = io.StringIO()
    with redirect_stdout(buf):
        rc = args.func(args)
    return rc, buf.getvalue()


@pytest.fixture(scope="module")
def json_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("verify")
    rc, stdout = _run(["verify-derivation", "--json", "--out", str(out)])
    return rc, stdout, out


def test_json_document_has_the_frame_and_every_check(json_run):
    rc, stdout, _ = json_run
    assert rc == 0
    doc = json.loads(stdout)  # one document and nothing else
    assert list(doc)[:4] == ["command", "version", "config_hash", "files"]
    assert doc["command"] == "verify-derivation" and doc["config_hash"] is None
    assert set(doc["files"]) == {"markdown"}
    assert set(doc) - {"command", "version", "config_hash", "files"} == {
        "equations", "relations", "theorem1", "corrected"
    }  # fmt: skip
    assert list(doc["equations"]) == [f"({i})" for i in range(1, 21)]
    for entry in [*doc["equations"].values(), *doc["relations"].values()]:
        assert set(entry) == {
            "verdict", "printed", "derived", "difference", "note", "summary", "label"
        }  # fmt: skip
        assert entry["verdict"] in VERDICTS and entry["printed"] and entry["note"]
    t1 = doc["theorem1"]
    assert set(t1) == {"hypotheses", "steps", "conclusion"}
    assert set(t1["conclusion"]) == {"verdict", "label", "printed", "derived", "note", "summary"}
    assert all(step["verdict"] in VERDICTS for step in t1["hypotheses"] + t1["steps"])
    assert doc["corrected"]["verdict"] in VERDICTS


def test_json_is_the_library_result(json_run):
    doc = json.loads(json_run[1])
    for v in Vd.equations(tuple(TABLE_1)):
        assert doc["equations"][v.key] == v.as_dict()


def test_markdown_appendix(json_run):
    out = json_run[2]
    text = (out / cmd_verify.MARKDOWN_NAME).read_text(encoding="utf-8")
    assert text.startswith("# Appendix")
    for i in range(1, 21):
        assert f"### ({i}) — `" in text
    assert text.count("$$") % 2 == 0 and text.count("$$") > 80
    assert "## 4. A corrected statement" in text
    assert not list(out.glob(".*.tmp*"))  # the temporary file was renamed


def test_table_mode(tmp_path):
    rc, stdout = _run(["verify-derivation", "--out", str(tmp_path)])
    assert rc == 0
    assert "EQUATIONS (1)-(20)" in stdout and "THEOREM 1: PROOF STEPS" in stdout
    for i in (1, 12, 18, 20):
        assert f"\n({i}) " in stdout
    assert (tmp_path / cmd_verify.MARKDOWN_NAME).exists()


def test_out_must_be_a_directory(tmp_path):
    not_a_dir = tmp_path / "file"
    not_a_dir.write_text("x")
    with pytest.raises(OutputError, match="not a folder"):
        _run(["verify-derivation", "--out", str(not_a_dir)])


def test_registered_and_light_to_import():
    assert "fuzzytrack.reports.cli.verify" in cli.COMMAND_MODULES
    code = "import sys, fuzzytrack.reports.cli.verify; print('sympy' in sys.modules)"
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        cwd=Path(__file__).resolve().parents[3],
    )
    assert result.stdout.strip() == "False"


def _speed_fis(tmp_path: Path) -> Path:
    """The paper's system with a speed output that stops at 2.75 m (not at d_s = 2 m)."""
    from dataclasses import replace

    from fuzzytrack.controller.config import default_config
    from fuzzytrack.controller.fis import write_fis
    from fuzzytrack.controller.variable import Term, Variable

    fis = default_config().fis
    speed = Variable(
        "speed", -1.0, 1.0,
        (Term("back", "trimf", (-1.0, -0.5, 0.0)), Term("go", "trimf", (0.0, 0.5, 1.0))),
    )  # fmt: skip
    by_distance = {1: 1, 2: 1, 3: 2}  # near, middle -> back; far -> go
    rules = tuple(
        replace(r, consequent=(*r.consequent, by_distance[r.antecedent[0]])) for r in fis.rules
    )
    path = tmp_path / "in" / "speed.fis"
    path.parent.mkdir()
    write_fis(replace(fis, outputs=(*fis.outputs, speed), rules=rules, defaults=()), path)
    return path


def test_closed_loop_of_a_fis_in_json_and_markdown(tmp_path):
    fis = _speed_fis(tmp_path)
    rc, stdout = _run(
        ["verify-derivation", "--json", "--fis", str(fis), "--out", str(tmp_path / "out")]
    )
    assert rc == 0
    doc = json.loads(stdout)
    assert doc["config_hash"] is not None
    assert {"equations", "relations", "theorem1", "corrected", "closed_loop"} <= set(doc)
    loop = doc["closed_loop"]
    assert loop["source"] == str(fis) and loop["speed_source"] == "fuzzy"
    assert loop["formulas"]["V"]["text"] == "V = V_F(d, phi)"
    rest = loop["rest_point"]
    assert rest["holds"] is False and rest["speed_value"] == pytest.approx(-0.5)
    assert [s["d"] for s in rest["stops"]] == [pytest.approx(2.75, abs=1e-9)]
    text = (tmp_path / "out" / cmd_verify.MARKDOWN_NAME).read_text(encoding="utf-8")
    assert "## 5. The closed loop of" in text and "is NOT a rest point" in text


def test_closed_loop_of_a_bicycle_in_the_table(tmp_path):
    fis = _speed_fis(tmp_path)
    argv = ["verify-derivation", "--fis", str(fis), "--plant", "bicycle", "--wheelbase", "0.5"]
    rc, stdout = _run([*argv, "--steer-kind", "wheel_angle", "--out", str(tmp_path / "out")])
    assert rc == 0
    assert "CLOSED LOOP OF" in stdout and "bicycle, wheel-angle steering" in stdout
    assert "phidot = (sin(phi)/d - tan(gamma_F(d, phi))/L)*V_F(d, phi) + w_t/d" in stdout
    assert "Wherever V_F(d, phi) = 0 the same holds" in " ".join(stdout.split())


def test_the_default_has_no_closed_loop_and_roles_need_a_controller(tmp_path):
    from fuzzytrack.controller.errors import ConfigError

    rc, stdout = _run(["verify-derivation", "--out", str(tmp_path / "out")])
    assert rc == 0 and "CLOSED LOOP" not in stdout
    with pytest.raises(ConfigError, match="apply to a controller given by --fis"):
        _run(["verify-derivation", "--plant", "bicycle", "--out", str(tmp_path / "out")])
