"""Progress lines: one per report step in order, a bar on a terminal, plain lines in a log."""

from __future__ import annotations

import io
import math
import re
import sys
from itertools import pairwise
from pathlib import Path

import pytest
from fuzzytrack.controller.background import report_progress
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.reports.cli.report import final_line
from fuzzytrack.reports.progress import (
    LOG_INTERVAL_S,
    MAX_WIDTH,
    CommandProgress,
    ProgressLine,
    StepProgress,
    bar_text,
)
from fuzzytrack.reports.stability.assembly.builder import Step, collect, submit, write_report
from fuzzytrack.reports.stability.assembly.document import Section


class Terminal(io.StringIO):
    """A stream that says it is a terminal (``isatty``), 60 columns wide."""

    def isatty(self) -> bool:
        return True

    def fileno(self) -> int:
        raise OSError("no file")


class Clock:
    """A clock the test moves by hand [s]."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def screen(text: str) -> list[str]:
    """The lines a terminal shows for ``text``: a ``\\r`` returns to the line's start."""
    shown = []
    for line in text.split("\n"):
        cells: list[str] = []
        column = 0
        for part in re.split(r"(\r)", line):
            if part == "\r":
                column = 0
                continue
            cells[column : column + len(part)] = part
            column += len(part)
        shown.append("".join(cells).rstrip())
    return [s for s in shown if s]


def _steps(line: ProgressLine, weights=(1.0, 10.0, 1.0)) -> StepProgress:
    return StepProgress(["One", "Two", "Three"], list(weights), line=line)


def test_bar_text_is_cut_to_the_width_and_says_when_the_fraction_is_unknown():
    assert bar_text("[2/3] Two", 0.5, "half", 80) == "[2/3] Two [##########..........]  50 % half"
    assert len(bar_text("[2/3] Two", 0.5, "x" * 200, 40)) == 40
    assert bar_text("[2/3] Two", math.nan, "starting", 80) == "[2/3] Two: starting"


def test_on_a_terminal_one_bar_line_is_updated_in_place_and_cleared():
    stream, clock = Terminal(), Clock()
    steps = _steps(ProgressLine(stream, clock))
    steps.start(1)
    clock.now = 1.0
    steps.done(1, 1.0)
    steps.start(2)  # a long step: the bar shows it at once
    for k in range(1, 10):
        clock.now = 1.0 + k
        steps.work(k / 10, f"part {k}", ran=float(k))
    clock.now = 11.0
    steps.done(2, 10.0)
    steps.start(3)
    steps.done(3, 0.0)
    text = stream.getvalue()
    assert "\r[2/3] Two [#" in text  # the bar was drawn
    assert all(len(part) <= MAX_WIDTH for part in re.split(r"[\r\n]", text))
    assert screen(text) == [  # and nothing of it is left on the screen
        "[1/3] One ... done in 1.0 s, ~ 11 s left",
        "[2/3] Two ... done in 10.0 s, ~ 1 s left",
        "[3/3] Three ... done in 0.0 s",
    ]


def test_in_a_log_the_lines_are_plain_and_at_most_every_interval_and_step():
    stream, clock = io.StringIO(), Clock()
    steps = _steps(ProgressLine(stream, clock))
    steps.done(1, 0.0)
    steps.start(2)
    for k in range(1, 301):  # 300 s of work reporting every second
        clock.now = float(k)
        steps.work(k / 300, f"second {k}", ran=float(k))
    steps.done(2, 300.0)
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue()
    progress = [line for line in lines if line.startswith("[2/3] Two: ")]
    assert 0 < len(progress) <= 300 / LOG_INTERVAL_S
    assert lines[1] == "[2/3] Two ..." and lines[-1].startswith("[2/3] Two ... done in 300.0 s")
    percents = [int(re.search(r": (\d+) %", line).group(1)) for line in progress]
    assert all(b - a >= 10 for a, b in pairwise(percents))


def test_no_estimate_comes_before_the_first_measurement():
    stream, clock = io.StringIO(), Clock()
    steps = StepProgress(["A", "B", "C"], [1.0, 1.0, 2.0], line=ProgressLine(stream, clock))
    assert steps.left() is None
    steps.start(1)
    steps.work(0.5, "half of A", ran=1.0)
    clock.now = 2.0
    steps.done(1, 2.0)  # 2 s for a weight of 1: 2 s per unit
    steps.not_computed(2, "undecided", "needs 'A', which failed: boom")
    steps.start(3)
    steps.done(3, 4.0)
    assert stream.getvalue().splitlines() == [
        "[1/3] A ...",  # a long step (a quarter of the run) says when it starts
        "[1/3] A ... done in 2.0 s, ~ 6 s left",  # (1 + 2) units at 2 s each
        "[2/3] B: not computed (undecided): needs 'A', which failed: boom",
        "[3/3] C ...",
        "[3/3] C ... done in 4.0 s",
    ]


def test_the_estimate_follows_the_progress_the_long_work_reports():
    steps = StepProgress(["A", "B"], [1.0, 1.0], line=ProgressLine(io.StringIO(), Clock()))
    steps.out.clock.now = 1.0
    steps.done(1, 1.0)
    steps.start(2)
    steps.work(0.25, "a quarter", ran=30.0)  # far slower than the weights expected
    assert steps.left() == pytest.approx(90.0)


def test_a_command_in_a_log_shows_its_first_and_last_report_and_few_between():
    stream, clock = io.StringIO(), Clock()
    say = CommandProgress("simulate", ProgressLine(stream, clock))
    for k in range(101):
        clock.now = k * 0.5
        say(k / 100, f"period {k}/100")
    lines = stream.getvalue().splitlines()
    assert lines[0] == "fuzzytrack simulate: 0 % period 0/100"
    assert lines[-1] == "fuzzytrack simulate: 100 % period 100/100"
    assert len(lines) <= 2 + 50 / LOG_INTERVAL_S
    assert "~ " in lines[1] and "s left: period" in lines[1]  # an estimate, once measured


def test_a_command_on_a_terminal_draws_a_bar_and_clears_it():
    stream = Terminal()
    say = CommandProgress("region", ProgressLine(stream, Clock()))
    say(0.5, "searching lambda ...")
    say.clear()
    say.note("done")
    assert "\rfuzzytrack region [##########" in stream.getvalue()
    assert screen(stream.getvalue()) == ["fuzzytrack region: done"]


def _reporting_work() -> str:
    report_progress(0.5, "halfway")
    report_progress(1.0, "all done")
    return "value"


def _prepare(ctx):
    submit(ctx, "work", _reporting_work)


def _build(ctx):
    return Section("work", "Work", collect(ctx, "work"), "info"), {}


def _quick(ctx):
    return Section("quick", "Quick", "quick", "info"), {}


def _failing_prepare(ctx):
    raise ConfigError("cannot start")


def _never(ctx):
    raise AssertionError("a step that did not start is not built")


STEPS = [
    Step("quick", "Quick", _quick),
    Step("unstarted", "Unstarted", _never, prepare=_failing_prepare, priority=5),
    Step("work", "Work", _build, prepare=_prepare),
    Step("after", "After", _quick, needs=("unstarted",)),
    Step("last", "Last", _quick),
]


def test_report_lines_come_one_per_step_in_order(tmp_path, capsys):
    write_report(default_config(), tmp_path / "r", STEPS)
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert "\r" not in captured.err  # not a terminal
    assert lines[0] == "started 1 step in the background"
    numbered = [line for line in lines if line.startswith("[")]
    numbers = [int(re.match(r"\[(\d+)/5\]", line).group(1)) for line in numbered]
    assert numbers == sorted(numbers)  # in order, the failed start included
    final = [line for line in numbered if " ... done in " in line or ": not computed" in line]
    assert [int(line[1]) for line in final] == [1, 2, 3, 4, 5]
    assert final[1] == "[2/5] Unstarted: not computed (undecided): cannot start"
    assert final[3] == (
        "[4/5] After: not computed (undecided): needs 'Unstarted', which failed: cannot start"
    )
    assert final[-1].startswith("[5/5] Last ... done in ") and lines[-1] == final[-1]


def test_a_report_step_shows_the_progress_of_its_worker_on_a_terminal(tmp_path, monkeypatch):
    stream = Terminal()
    monkeypatch.setattr(sys, "stderr", stream)
    write_report(default_config(), tmp_path / "r", [STEPS[2]])
    text = stream.getvalue()
    assert "\r[1/1] Work [####################] 100 % all done" in text
    shown = screen(text)
    assert len(shown) == 2 and shown[0] == "started 1 step in the background"
    assert shown[1].startswith("[1/1] Work ... done in ")


def test_the_final_line_names_the_file_and_the_counts():
    html = Path("out/report/report.html")
    assert final_line(html, 12, [], 71.2) == (
        "fuzzytrack report: wrote out/report/report.html (12 sections computed, 0 not "
        "computed) in 71 s"
    )
    missing = [{"key": "regions"}, {"key": "summary"}]
    assert final_line(html, 12, missing, 9.6) == (
        "fuzzytrack report: wrote out/report/report.html (10 sections computed, 2 not "
        "computed: regions, summary, see not_computed in report.json) in 10 s"
    )
