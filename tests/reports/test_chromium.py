"""fuzzytrack.reports.browser: finding Chromium, its process hygiene, the report's --pdf."""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.outfiles import MANIFEST
from fuzzytrack.reports import browser
from fuzzytrack.reports.cli.main import main
from fuzzytrack.reports.stability.assembly.builder import Step, write_report
from fuzzytrack.reports.stability.assembly.document import Paragraph, Section

CHROMIUM = browser.find_chromium()
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="Chromium is not installed (Debian package 'chromium')"
)


def _fake_chromium(folder: Path, body: str) -> str:
    """An executable ``chromium`` in ``folder`` running the shell script ``body``."""
    program = folder / "chromium"
    program.write_text("#!/bin/sh\n" + body)
    program.chmod(0o755)
    return str(program)


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, killed and not yet reaped, does not)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _gone(pid: int) -> bool:
    """Whether ``pid`` has exited (a killed orphan is reaped by init soon after)."""
    for _ in range(200):
        if not _alive(pid):
            return True
        time.sleep(0.01)
    return False


def test_without_chromium_pdf_is_refused_before_any_work(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("PATH", str(tmp_path))  # no browser on it
    assert browser.find_chromium() is None
    with pytest.raises(ConfigError, match=r"--pdf: needs Chromium .*install Chromium"):
        browser.require_chromium("--pdf")
    out = tmp_path / "report"
    assert main(["report", "--quick", "--pdf", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--pdf: needs Chromium" in err and "chromium-browser" in err
    assert "[1/" not in err, "a step started"
    assert not out.exists()


def test_the_first_chromium_on_path_is_found(monkeypatch, tmp_path):
    fake = _fake_chromium(tmp_path, "exit 0\n")
    monkeypatch.setenv("PATH", str(tmp_path))
    assert browser.find_chromium() == fake


def test_a_hanging_chromium_is_killed_with_its_children_and_its_profile_removed(tmp_path):
    pids = tmp_path / "pids"
    profile_seen = tmp_path / "profile"
    body = (
        'for a in "$@"; do case "$a" in --user-data-dir=*) '
        f'echo "${{a#--user-data-dir=}}" > {profile_seen};; esac; done\n'
        f"sleep 300 & echo $! > {pids}\nsleep 300\n"
    )
    fake = _fake_chromium(tmp_path, body)
    with pytest.raises(browser.BrowserError, match="no answer in 1 s"):
        browser.run_chromium(["--dump-dom", "file:///nothing"], timeout=1.0, chromium=fake)
    child = int(pids.read_text())
    assert _gone(child), "a helper process outlived the call"
    profile = Path(profile_seen.read_text().strip())
    assert profile.name.startswith("fuzzytrack-chromium-") and not profile.exists()


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def test_an_interrupted_chromium_is_killed_with_its_children(tmp_path):
    pids = tmp_path / "pids"
    fake = _fake_chromium(tmp_path, f"sleep 300 & echo $! > {pids}\nsleep 300\n")
    previous = signal.signal(signal.SIGALRM, _interrupt)
    signal.setitimer(signal.ITIMER_REAL, 2.0)  # Ctrl-C while Chromium runs
    try:
        with pytest.raises(KeyboardInterrupt):
            browser.run_chromium(["file:///nothing"], timeout=60.0, chromium=fake)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    assert _gone(int(pids.read_text())), "a helper process outlived the interruption"


def test_a_failing_chromium_is_an_error_quoting_its_stderr(tmp_path):
    fake = _fake_chromium(tmp_path, "echo 'cannot open display' >&2\nexit 3\n")
    with pytest.raises(browser.BrowserError, match="status 3: cannot open display"):
        browser.run_chromium(["file:///nothing"], chromium=fake)


def test_a_print_that_writes_no_pdf_is_an_error(tmp_path):
    fake = _fake_chromium(tmp_path, 'for a in "$@"; do :; done\nexit 0\n')
    page = tmp_path / "page.html"
    page.write_text("<p>x</p>")
    (tmp_path / "out.pdf").write_text("not a pdf")
    with pytest.raises(browser.BrowserError, match="wrote no PDF"):
        browser.print_pdf(page, tmp_path / "out.pdf", chromium=fake)


def _step(ctx):
    return Section("demo", "Demo", "A verdict.", "pass", [Paragraph("Some text.")]), {"x": 1}


@needs_chromium
def test_write_report_prints_the_pdf_inside_the_atomic_report(tmp_path):
    out = tmp_path / "r"
    report = write_report(default_config(), out, [Step("demo", "Demo", _step)], pdf=True)
    pdf = out / "report.pdf"
    assert report.files["report_pdf"] == pdf
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 1000
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["files"]["report.pdf"] == "report"
    assert [p.name for p in tmp_path.iterdir()] == ["r"], "no temporary folder left"


@needs_chromium
def test_dump_dom_returns_the_dom_after_the_scripts_ran(tmp_path):
    page = tmp_path / "page.html"
    page.write_text(
        "<body><script>document.body.setAttribute('data-ran', String(innerWidth))</script>"
    )
    dom = browser.dump_dom(page, window=(1400, 900))
    assert 'data-ran="1400"' in dom
