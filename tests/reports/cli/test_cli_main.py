"""Tests of fuzzytrack.reports.cli.main: the entry point itself, and the --json frame."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest
from fuzzytrack.reports.cli.main import main
from fuzzytrack.reports.jsondoc import FRAME, json_document

import fuzzytrack


def test_version_is_the_installed_packages(capsys):
    try:
        main(["--version"])
    except SystemExit as exc:
        assert exc.code == 0
    assert capsys.readouterr().out.strip() == f"fuzzytrack {fuzzytrack.__version__}"
    assert fuzzytrack.__version__[0].isdigit()


def test_no_command_prints_the_help(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: fuzzytrack") and "check-gains" in out and "report" in out


def test_a_reader_that_goes_away_ends_the_command_quietly(tmp_path):
    read, write = os.pipe()
    os.close(read)  # ``fuzzytrack ... --json | head`` after head has exited
    argv = ["surface", "--json", "--grid", "11", "11", "--out", str(tmp_path / "s")]
    command = [sys.executable, "-m", "fuzzytrack", *argv]
    proc = subprocess.run(command, stdout=write, stderr=subprocess.PIPE, text=True)
    os.close(write)
    assert proc.returncode == 128 + signal.SIGPIPE, proc.stderr
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr


def test_json_document_starts_with_the_frame():
    tmp = "o/f.png"
    doc = json_document("x", {"a": float("inf")}, config_hash="h", files={"f": tmp})
    assert list(doc) == [*FRAME, "a"]
    assert doc == {
        "command": "x",
        "version": fuzzytrack.__version__,
        "config_hash": "h",
        "files": {"f": tmp},
        "a": "inf",
    }
    json.dumps(doc, allow_nan=False)


def test_json_document_refuses_a_key_of_the_frame():
    with pytest.raises(ValueError, match="files"):
        json_document("x", {"files": []})


def test_report_json_prints_the_frame_and_the_summary(monkeypatch, capsys, tmp_path):
    from fuzzytrack.reports.stability import report as steps
    from fuzzytrack.reports.stability.assembly.builder import Step
    from fuzzytrack.reports.stability.assembly.document import Paragraph, Section

    def build(ctx):
        section = Section("summary", "Summary", "A trivial summary.", "info", [Paragraph("x")])
        return section, {"claims": [["c", "holds", "why"]]}

    monkeypatch.setattr(steps, "report_steps", lambda: [Step("summary", "Summary", build)])
    out = tmp_path / "r"
    assert main(["report", "--quick", "--json", "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert list(doc)[:4] == list(FRAME)
    assert doc["command"] == "report" and doc["quick"] is True
    assert doc["summary"] == {"claims": [["c", "holds", "why"]]}
    assert doc["files"]["report_json"] == str(out / "report.json")
    assert json.loads((out / "report.json").read_text())["sections"]["summary"] == doc["summary"]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_whose_exception_was_lost_still_ends_the_command_as_signalled(
    monkeypatch, capsys, tmp_path, signum
):
    """An extension module interrupted in its initialisation turns the signal's exception
    into ``ImportError: initialization failed``: the command still ends as signalled."""
    from fuzzytrack.reports.cli import surface

    def interrupted_import(args):
        try:
            os.kill(os.getpid(), signum)
        except BaseException:  # what an extension's initialisation does with it
            raise ImportError("initialization failed") from None
        raise AssertionError("the signal was not delivered")

    monkeypatch.setattr(surface, "run", interrupted_import)
    status = main(["surface", "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert status == 128 + signum
    expected = "interrupted" if signum == signal.SIGINT else "terminated by SIGTERM"
    assert err == f"fuzzytrack surface: {expected}\n"


def test_an_error_without_a_signal_is_still_an_error(monkeypatch, capsys, tmp_path):
    from fuzzytrack.reports.cli import surface

    def broken(args):
        raise ImportError("initialization failed")

    monkeypatch.setattr(surface, "run", broken)
    with pytest.raises(ImportError, match="initialization failed"):
        main(["surface", "--out", str(tmp_path / "s")])
