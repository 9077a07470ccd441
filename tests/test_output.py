"""Output safety of every command: nothing replaced that fuzzytrack did not write.

The commands run through ``fuzzytrack.reports.cli.main.main`` (the report with two trivial steps
in place of the analysis), except the kill tests, which run ``fuzzytrack report
--quick`` as a process and kill it (the complete report after a killed one runs in the
test's process).
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from fis_text import DIMMER
from fuzzytrack.reports.cli import main as cli
from fuzzytrack.reports.stability import report as report_steps_module
from fuzzytrack.reports.stability.assembly.document import Paragraph, Section
from toml_text import sweep_spec

MANIFEST = ".fuzzytrack.json"

SPEC = sweep_spec(
    1,
    {"nu_T_ratio": [0.3]},
    {"scenario": "stationary", "starts": 1, "duration": 1.0},
    title="tiny output sweep",
)


def _trivial_steps() -> list:
    from fuzzytrack.reports.stability.assembly.builder import Step

    def build(ctx):
        return Section("only", "Only", "A trivial section.", "info", [Paragraph("x")]), {"x": 1}

    return [Step("only", "Only", build)]


@pytest.fixture
def inputs(tmp_path_factory) -> dict[str, Path]:
    """A sweep spec, a .fis model and an input table, outside every test's --out."""
    folder = tmp_path_factory.mktemp("inputs")
    (folder / "spec.toml").write_text(SPEC)
    (folder / "model.fis").write_text(DIMMER)
    (folder / "inputs.txt").write_text("Ambient\n0.25\n0.75\n")
    return {name: folder / name for name in ("spec.toml", "model.fis", "inputs.txt")}


#: Every command that writes, with arguments for a fast run (``--out`` appended).
def _argv(command: str, inputs: dict[str, Path]) -> list[str]:
    return {
        "report": ["report", "--quick"],
        "surface": ["surface", "--grid", "3", "3"],
        "check-gains": ["check-gains", "--grid", "5", "9"],
        "simulate": ["simulate", "--scenario", "stationary", "--starts", "1", "--duration", "1"],
        "region": ["region", "--tier", "sampled", "--quick"],
        "verify-derivation": ["verify-derivation"],
        "sweep": ["sweep", str(inputs["spec.toml"]), "--workers", "1"],
        "fis-eval": ["fis-eval", str(inputs["model.fis"]), str(inputs["inputs.txt"])],
    }[command]


COMMANDS = (
    "report",
    "surface",
    "check-gains",
    "simulate",
    "region",
    "verify-derivation",
    "sweep",
    "fis-eval",
)
#: Fast commands for the rules that do not depend on the command.
FAST = ("report", "surface", "fis-eval")


@pytest.fixture
def run(monkeypatch, capsys, inputs):
    """``run(command, out) -> (status, stderr)`` through ``fuzzytrack.reports.cli.main.main``."""
    monkeypatch.setattr(report_steps_module, "report_steps", _trivial_steps)

    def call(command: str, out: Path | str) -> tuple[int, str]:
        status = cli.main([*_argv(command, inputs), "--out", str(out)])
        return status, capsys.readouterr().err

    return call


def _one_line_error(err: str, command: str, *needles: str) -> None:
    """``err`` ends in one ``fuzzytrack CMD: error: ...`` line holding ``needles``."""
    assert "Traceback" not in err
    errors = [line for line in err.splitlines() if ": error: " in line]
    assert len(errors) == 1, err
    assert errors[0].startswith(f"fuzzytrack {command}: error: "), err
    for needle in needles:
        assert needle in errors[0], (needle, errors[0])


def _snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative path -> SHA-256)."""
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).digest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _fake_manifest(folder: Path, command: str, files: list[str]) -> None:
    (folder / MANIFEST).write_text(
        json.dumps(
            {
                "written_by": "fuzzytrack",
                "version": "0",
                "command": command,
                "files": dict.fromkeys(files, command),
            }
        )
    )


# --- refusals, for every command ------------------------------------------------------------


@pytest.mark.parametrize("command", COMMANDS)
def test_a_folder_of_the_users_is_refused_and_kept(command, run, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes")
    (out / "rows.jsonl").write_text('{"point_id": "a"}\n')
    before = _snapshot(out)
    status, err = run(command, out)
    assert status == 2
    _one_line_error(err, command, str(out), "--out")
    assert _snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_a_file_name_with_a_newline_keeps_the_refusal_on_one_line(run, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "two\nlines.txt").write_text("my notes")
    status, err = run("surface", out)
    assert status == 2
    _one_line_error(err, "surface", str(out), "two\\nlines.txt")


@pytest.mark.parametrize("command", COMMANDS)
def test_a_file_in_the_way_is_refused_and_kept(command, run, tmp_path):
    out = tmp_path / "afile.txt"
    out.write_text("my file")
    status, err = run(command, out)
    assert status == 2
    _one_line_error(err, command, str(out))
    assert out.read_text() == "my file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile.txt"]


@pytest.mark.parametrize("command", COMMANDS)
def test_dot_in_a_non_empty_folder_is_refused(command, run, tmp_path, monkeypatch):
    (tmp_path / "notes.txt").write_text("my notes")
    monkeypatch.chdir(tmp_path)
    status, err = run(command, ".")
    assert status == 2
    _one_line_error(err, command, "--out .")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("where", ["/proc/fuzzytrack-x", "/sys/fuzzytrack-x"])
def test_an_unwritable_place_is_a_one_line_error(command, where, run):
    status, err = run(command, where)
    assert status == 2
    _one_line_error(err, command, where)


@pytest.mark.parametrize("command", COMMANDS)
def test_another_commands_output_is_refused(command, run, tmp_path):
    other = "surface" if command == "sweep" else "sweep"
    out = tmp_path / "other"
    out.mkdir()
    (out / "table.csv").write_text("a,b\n")
    _fake_manifest(out, other, ["table.csv"])
    before = _snapshot(out)
    status, err = run(command, out / "result.fld" if command == "fis-eval" else out)
    if command == "fis-eval":  # a new file in a folder of fuzzytrack's is fine
        assert status == 0 and (out / "result.fld").is_file()
        return
    assert status == 2
    _one_line_error(err, command, str(out), f"fuzzytrack {other}")
    assert _snapshot(out) == before


@pytest.mark.parametrize("command", FAST)
def test_a_full_disk_is_a_one_line_error_and_leaves_the_old_output(command, run, tmp_path,
                                                                     monkeypatch):  # fmt: skip
    from fuzzytrack.controller import outfiles

    out = tmp_path / ("out.fld" if command == "fis-eval" else "out")
    assert run(command, out)[0] == 0
    before = _snapshot(tmp_path)

    def full(path, write):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(outfiles, "_replace_with", full)
    status, err = run(command, out)
    assert status == 2
    _one_line_error(err, command, os.strerror(errno.ENOSPC), "free some disk space")
    assert _snapshot(tmp_path) == before


# --- what a command may replace ---------------------------------------------------------------


def test_report_replaces_its_own_report_and_nothing_else(run, tmp_path):
    out = tmp_path / "r"
    assert run("report", out)[0] == 0
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["command"] == "report" and "report.json" in manifest["files"]
    assert run("report", out)[0] == 0  # its own earlier report
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
    (out / "notes.txt").write_text("my notes")
    status, err = run("report", out)
    assert status == 2
    _one_line_error(err, "report", "notes.txt")
    assert (out / "notes.txt").read_text() == "my notes" and (out / "report.json").is_file()


def test_report_over_an_empty_folder_and_into_a_new_one(run, tmp_path):
    (tmp_path / "empty").mkdir()
    assert run("report", tmp_path / "empty")[0] == 0
    assert run("report", tmp_path / "a" / "b")[0] == 0
    assert (tmp_path / "empty" / "report.json").is_file()
    assert (tmp_path / "a" / "b" / "report.json").is_file()


def test_a_folder_command_rewrites_its_output_and_keeps_the_users_files(run, tmp_path):
    out = tmp_path / "s"
    assert run("surface", out)[0] == 0
    (out / "notes.txt").write_text("my notes")
    first = (out / "surface.npz").stat().st_mtime_ns
    assert run("surface", out)[0] == 0
    assert (out / "notes.txt").read_text() == "my notes"
    assert (out / "surface.npz").stat().st_mtime_ns >= first
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["command"] == "surface"
    assert set(manifest["files"]) == {
        "surface.npz",
        "surface.json",
        "surface_3d.png",
        "surface_3d.svg",
        "surface_map.png",
        "surface_map.svg",
    }
    assert not [p for p in out.iterdir() if ".tmp" in p.name]


def test_a_single_file_output_in_a_users_folder(run, tmp_path):
    (tmp_path / "notes.txt").write_text("my notes")
    out = tmp_path / "results.fld"
    assert run("fis-eval", out)[0] == 0
    assert run("fis-eval", out)[0] == 0  # its own earlier output
    assert out.read_text().startswith("Ambient Power")
    other = tmp_path / "other.fld"
    other.write_text("mine")
    status, err = run("fis-eval", other)
    assert status == 2
    _one_line_error(err, "fis-eval", str(other), "not written by fuzzytrack")
    assert other.read_text() == "mine"
    assert (tmp_path / "notes.txt").read_text() == "my notes"


def test_a_listed_name_is_needed_to_replace_a_file_in_a_claimed_folder(tmp_path):
    from fuzzytrack.controller import outfiles
    from fuzzytrack.controller.errors import OutputError

    out = tmp_path / "o"
    outfiles.claim_folder(out, "surface")
    outfiles.write_text(out / "a.txt", "one")
    outfiles.write_text(out / "a.txt", "two")
    (out / "b.txt").write_text("the user's")  # put there between two writes
    with pytest.raises(OutputError, match=r"b\.txt: exists and was not written by"):
        outfiles.write_text(out / "b.txt", "three")
    assert (out / "a.txt").read_text() == "two" and (out / "b.txt").read_text() == "the user's"
    assert outfiles.read_manifest(out).files == {"a.txt": "surface"}


# --- the sweep folder -------------------------------------------------------------------------


def test_a_second_sweep_on_one_folder_is_refused_naming_the_holder(run, tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    with open(out / ".fuzzytrack.lock", "w") as held:
        fcntl.flock(held.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.write("4242\n")
        held.flush()
        status, err = run("sweep", out)
    assert status == 2
    _one_line_error(err, "sweep", str(out), "4242")
    assert not (out / "rows.jsonl").exists()
    assert run("sweep", out)[0] == 0  # once the lock is released


def test_concurrent_table_writes_do_not_collide(tmp_path):
    from fuzzytrack.analysis.sweeps.spec import Point
    from fuzzytrack.analysis.sweeps.store import write_table

    points = [Point(0, {"a": 1.0}, "p0", 0)]
    row = {"point_id": "p0", "params": {"a": 1.0}, "seed": 0, "status": "ok", "warnings": []}
    rows = {"p0": row}
    errors: list[BaseException] = []

    def write_many():
        try:
            for _ in range(200):
                write_table(tmp_path, ("a",), points, rows)
        except BaseException as exc:
            errors.append(exc)

    threads = [threading.Thread(target=write_many) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert (tmp_path / "table.csv").read_text().startswith("index,point_id,a")
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith(".")) == [
        "table.csv"
    ]


# --- the report's swap and recovery -----------------------------------------------------------


def _report_folder(target: Path, marker: str) -> None:
    """A complete sealed report at ``target`` holding ``marker``."""
    from fuzzytrack.reports import output

    tmp = output.stage(target, target, "report")
    (tmp / "figures").mkdir()
    (tmp / "figures" / "a.png").write_text(marker)
    (tmp / "report.json").write_text(marker)
    output.seal(tmp, "report")
    output.swap_in(tmp, target, target)


def _crash_in_child(action, patches: dict) -> None:
    """Run ``action()`` in a forked child that dies (``os._exit``) where ``patches`` say."""
    pid = os.fork()
    if pid == 0:  # the child: never returns to pytest
        try:
            for (obj, name), crash_after in patches.items():
                original = getattr(obj, name)
                calls = [0]

                def patched(*args, _original=original, _calls=calls, _after=crash_after, **kw):
                    if _calls[0] == _after:
                        os._exit(9)
                    _calls[0] += 1
                    return _original(*args, **kw)

                setattr(obj, name, patched)
            action()
        finally:
            os._exit(0)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 9, "the child did not crash where planned"


def _new_report(target: Path) -> Path:
    from fuzzytrack.reports import output

    tmp = output.stage(target, target, "report")
    (tmp / "report.json").write_text("new")
    output.seal(tmp, "report")
    return tmp


def test_swap_exchanges_old_and_new_in_one_step(tmp_path):
    from fuzzytrack.reports import output

    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "x").touch()
    if not output.exchange(tmp_path / "a", tmp_path / "b"):
        pytest.skip("this filesystem cannot exchange folders")
    assert (tmp_path / "b" / "x").exists() and not (tmp_path / "a" / "x").exists()
    shutil.rmtree(tmp_path / "a")
    shutil.rmtree(tmp_path / "b")
    target = tmp_path / "r"
    _report_folder(target, "old")
    output.swap_in(_new_report(target), target, target)
    assert (target / "report.json").read_text() == "new"
    assert not (target / "figures").exists()  # the old report went with all its files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


@pytest.mark.parametrize("exchange", [True, False], ids=["exchange", "two-renames"])
def test_a_crash_after_the_swap_leaves_the_new_report(exchange, tmp_path, monkeypatch):
    from fuzzytrack.reports import output

    target = tmp_path / "r"
    _report_folder(target, "old")
    if not exchange:
        monkeypatch.setattr(output, "exchange", lambda a, b: False)
    tmp = _new_report(target)
    _crash_in_child(lambda: output.swap_in(tmp, target, target), {(output, "remove_owned"): 0})
    assert (target / "report.json").read_text() == "new"
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "r"]
    assert len(leftovers) == 1 and re.fullmatch(r"\.r\.(tmp|old)-\d+", leftovers[0])
    line = output.recover(target, "r")
    assert line is not None and f"removed {leftovers[0]}" in line
    assert (target / "report.json").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_a_crash_between_the_two_renames_is_restored(tmp_path, monkeypatch):
    from fuzzytrack.reports import output

    target = tmp_path / "r"
    _report_folder(target, "old")
    monkeypatch.setattr(output, "exchange", lambda a, b: False)
    tmp = _new_report(target)
    _crash_in_child(lambda: output.swap_in(tmp, target, target), {(os, "rename"): 1})
    assert not target.exists()  # the moment two renames cannot avoid
    line = output.recover(target, "r")
    assert line is not None and "restored r from .r.old-" in line and "removed .r.tmp-" in line
    assert (target / "report.json").read_text() == "old"
    assert (target / "figures" / "a.png").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_a_removal_cut_short_is_finished_by_recovery(tmp_path):
    from fuzzytrack.reports import output

    target = tmp_path / "r"
    _report_folder(target, "old")
    tmp = _new_report(target)
    _crash_in_child(lambda: output.swap_in(tmp, target, target), {(os, "unlink"): 0})
    assert (target / "report.json").read_text() == "new"
    leftovers = [p for p in tmp_path.iterdir() if p.name != "r"]
    assert len(leftovers) == 1 and (leftovers[0] / MANIFEST).is_file()
    assert output.recover(target, "r") is not None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_recovery_leaves_live_runs_and_folders_without_the_manifest(tmp_path):
    from fuzzytrack.reports import output

    target = tmp_path / "r"
    _report_folder(target, "old")
    parent = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        live = tmp_path / f".r.tmp-{parent.pid}"
        live.mkdir()
        _fake_manifest(live, "report", [])
        dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                              capture_output=True, text=True, check=True)  # fmt: skip
        foreign = tmp_path / f".r.old-{dead.stdout.strip()}"
        foreign.mkdir()
        (foreign / "notes.txt").write_text("not fuzzytrack's")
        empty = tmp_path / f".r.tmp-{dead.stdout.strip()}"
        empty.mkdir()
        assert (
            output.recover(target, "r")
            == f"removed {empty.name} (left beside r by an interrupted run)"
        )
        assert live.is_dir() and (foreign / "notes.txt").is_file() and not empty.exists()
    finally:
        parent.kill()
        parent.wait()


# --- killing a real report --------------------------------------------------------------------


def _report_process(out: Path) -> subprocess.Popen:
    command = [
        sys.executable,
        "-m",
        "fuzzytrack",
        "report",
        "--quick",
        "--out",
        str(out),
    ]
    return subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: stray workers are killed after
        cwd=out.parent,
    )


def _kill_at(out: Path, pattern: str, count: int, sig: signal.Signals) -> int:
    """Run the report, send ``sig`` once ``pattern`` appeared ``count`` times; its pid."""
    proc = _report_process(out)
    seen = 0
    try:
        for line in proc.stderr:
            seen += bool(re.search(pattern, line))
            if seen >= count:
                break
        assert seen >= count, f"the report ended before {pattern!r} appeared {count} times"
        proc.send_signal(sig)
        proc.wait(timeout=120)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
        proc.stderr.close()
    return proc.pid


@pytest.mark.parametrize(
    ("sig", "pattern", "count"),
    [
        (signal.SIGKILL, r"^started \d+ steps? in the background", 1),
        (signal.SIGTERM, r"^started \d+ steps? in the background", 1),
        (signal.SIGTERM, r" \.\.\. done in ", 3),
    ],
    ids=["SIGKILL-at-start", "SIGTERM-at-start", "SIGTERM-mid-run"],
)
def test_a_killed_report_leaves_the_old_report(sig, pattern, count, tmp_path):
    from fuzzytrack.reports import output

    out = tmp_path / "r"
    _report_folder(out, "old")
    before = _snapshot(out)
    pid = _kill_at(out, pattern, count, sig)
    assert _snapshot(out) == before
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "r"]
    assert all(name == f".r.tmp-{pid}" for name in leftovers), leftovers
    output.recover(out, "r")  # what the next run does first
    assert _snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_the_run_after_a_killed_one_cleans_up_and_replaces_the_report(tmp_path, capsys):
    out = tmp_path / "r"
    _report_folder(out, "old")
    before = _snapshot(out)
    pid = _kill_at(out, r" \.\.\. done in ", 1, signal.SIGKILL)
    assert _snapshot(out) == before
    assert (tmp_path / f".r.tmp-{pid}").is_dir()
    # the next run, in this process (killing is what needs a process of its own)
    status = cli.main(["report", "--quick", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 0, err
    assert f"removed .r.tmp-{pid}" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["command"] == "report"
    written = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert written - {MANIFEST} == set(manifest["files"])
    assert json.loads((out / "report.json").read_text())["quick"] is True
