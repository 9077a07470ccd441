"""Progress on stderr, one printer for the report and the long commands.

A :class:`ProgressLine` writes permanent lines and the progress of long work: on
a terminal one bar line updated in place (``\\r``, cut to the terminal's width,
cleared before the next permanent line), in a log (stderr not a terminal) plain
lines, at most one every :data:`LOG_INTERVAL_S` seconds and every :data:`LOG_STEP`
of the work.  :class:`StepProgress` is the report's: one line per step in order, and an
estimate of the time left.  :func:`progress_printer` is the commands' (``region``,
``simulate``, ``sweep``), and what the analyses' ``progress(fraction, message)``
callbacks are given; inside a worker process (:class:`fuzzytrack.controller.background.
Background`) it sends the progress to the parent, which shows it.
"""

from __future__ import annotations

import math
import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from typing import TextIO

from fuzzytrack.controller.background import report_progress

__all__ = [
    "BAR_CELLS",
    "LOG_INTERVAL_S",
    "LOG_STEP",
    "LONG_SHARE",
    "MAX_WIDTH",
    "CommandProgress",
    "ProgressLine",
    "StepProgress",
    "bar_text",
    "progress_printer",
]

#: Longest interval between two progress lines in a log [s].
LOG_INTERVAL_S = 10.0
#: A progress line in a log at least every this fraction of the work.
LOG_STEP = 0.1
#: Widest bar line, whatever the terminal's width [characters].
MAX_WIDTH = 100
#: Cells of the bar itself.
BAR_CELLS = 20
#: A report step expected to take at least this share of the run gets a line when it starts.
LONG_SHARE = 0.1
#: Fractions of the work below which no time left is estimated from it.
MIN_FRACTION = 0.05


def bar_text(prefix: str, fraction: float, message: str, width: int) -> str:
    """One bar line: ``prefix [#####.....]  45 % message``, at most ``width`` characters.

    Parameters
    ----------
    prefix : str
        What the work is (``"[7/12] Regions and bounds"``).
    fraction : float
        Fraction done, in [0, 1]; NaN: unknown (no bar, only the message).
    message : str
        What the work is doing now.
    width : int
        Longest line [characters].

    Returns
    -------
    str
        The line, cut to ``width``.
    """
    if math.isnan(fraction):
        text = f"{prefix}: {message}"
    else:
        f = min(max(fraction, 0.0), 1.0)
        filled = int(f * BAR_CELLS)
        bar = "#" * filled + "." * (BAR_CELLS - filled)
        text = f"{prefix} [{bar}] {100 * f:3.0f} % {message}"
    return text[:width]


def _log_text(prefix: str, fraction: float, message: str) -> str:
    """A plain progress line for a log: ``prefix: 45 % message``."""
    if math.isnan(fraction):
        return f"{prefix}: {message}"
    return f"{prefix}: {100 * min(max(fraction, 0.0), 1.0):.0f} % {message}"


class ProgressLine:
    """Permanent lines and the progress of long work on one stream.

    Parameters
    ----------
    stream : text stream, optional
        Where the lines go; default ``sys.stderr`` at the time of each line.
    clock : callable
        Seconds now (the log's interval between lines is measured with it) [s].

    Attributes
    ----------
    shown : int
        Characters of the bar now on the terminal (0: none).
    """

    def __init__(
        self, stream: TextIO | None = None, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self._stream = stream
        self.clock = clock
        self.shown = 0
        self._last: tuple[float, float] | None = None  # (time, fraction) of the last log line

    @property
    def stream(self) -> TextIO:
        """The stream the lines go to."""
        return sys.stderr if self._stream is None else self._stream

    @property
    def tty(self) -> bool:
        """Whether the stream is a terminal (a bar) or not (plain lines)."""
        isatty = getattr(self.stream, "isatty", None)
        return bool(isatty and isatty())

    def width(self) -> int:
        """The widest bar line: the terminal's width less one, at most :data:`MAX_WIDTH`."""
        try:
            columns = os.get_terminal_size(self.stream.fileno()).columns
        except (AttributeError, OSError, ValueError):
            columns = 0
        if columns <= 0:  # not known (a pseudo-terminal without a size): $COLUMNS, or 80
            columns = shutil.get_terminal_size().columns
        return max(20, min(columns - 1, MAX_WIDTH))

    def line(self, text: str) -> None:
        """Write ``text`` as a permanent line (after clearing the bar)."""
        self.clear()
        self.stream.write(text + "\n")
        self.stream.flush()
        self._last = None

    def update(self, prefix: str, fraction: float, message: str, force: bool = False) -> None:
        """Show the progress of long work: the bar on a terminal, else a plain line if due.

        In a log a line is due when :data:`LOG_INTERVAL_S` have passed since the last one
        (or since the work started being shown) and the work has advanced by
        :data:`LOG_STEP` (or its fraction is unknown): short work shows no line.

        Parameters
        ----------
        prefix : str
            What the work is.
        fraction : float
            Fraction done, in [0, 1]; NaN when unknown.
        message : str
            What it is doing now.
        force : bool
            In a log, write the line whether it is due or not.
        """
        if self.tty:
            text = bar_text(prefix, fraction, message, self.width())
            self.stream.write("\r" + text.ljust(self.shown))
            self.shown = len(text)
            self.stream.flush()
            return
        now, f = self.clock(), (0.0 if math.isnan(fraction) else fraction)
        if not force:
            if self._last is None:  # the work starts being shown: its first line comes later
                self._last = (now, f)
                return
            since, before = self._last
            advanced = math.isnan(fraction) or f >= before + LOG_STEP
            if now - since < LOG_INTERVAL_S or not advanced:
                return
        self.stream.write(_log_text(prefix, fraction, message) + "\n")
        self.stream.flush()
        self._last = (now, f)

    def clear(self) -> None:
        """Remove the bar from the terminal (nothing to do in a log)."""
        if self.shown:
            self.stream.write("\r" + " " * self.shown + "\r")
            self.stream.flush()
            self.shown = 0


def _seconds_left(seconds: float) -> str:
    """``~ 40 s left`` (``~ 3 min left`` from 2 minutes on)."""
    if seconds >= 120:
        return f"~ {seconds / 60:.0f} min left"
    return f"~ {max(seconds, 0.0):.0f} s left"


def _with_estimate(message: str, left: float | None) -> str:
    """``~ 40 s left: message`` (first, so that a bar cut to the terminal keeps it), without
    a trailing ``...`` (the line says the work goes on)."""
    message = message.removesuffix("...").rstrip()
    return message if left is None else f"{_seconds_left(left)}: {message}"


class CommandProgress:
    """A command's progress: ``fuzzytrack <command>: ...`` lines and its bar.

    Called as ``progress(fraction, message)`` (the analyses' progress callback): in a
    worker process the report goes to the parent
    (:func:`fuzzytrack.controller.background.report_progress`), which shows it; else it
    is shown here (in a log: the first report, the last, and those due between,
    :meth:`ProgressLine.update`), with an estimate of the time left from the fraction
    done and the time since the first report (an estimate: work seldom advances
    evenly).

    Parameters
    ----------
    command : str
        The command's name.
    line : ProgressLine, optional
        Where it goes; default stderr.
    estimate : bool
        Add the estimate of the time left (False when the messages carry their own).
    """

    def __init__(
        self, command: str, line: ProgressLine | None = None, estimate: bool = True
    ) -> None:
        self.prefix = f"fuzzytrack {command}"
        self.out = ProgressLine() if line is None else line
        self.estimate = estimate
        self._first: float | None = None

    def __call__(self, fraction: float, message: str) -> None:
        """Show the progress of the command's work.

        Parameters
        ----------
        fraction : float
            Fraction done, in [0, 1]; NaN when unknown.
        message : str
            What the work is doing now.
        """
        if report_progress(fraction, message):
            return
        now, left, first = self.out.clock(), None, self._first is None
        if first:
            self._first = now
        elif self.estimate and not math.isnan(fraction) and MIN_FRACTION <= fraction < 1.0:
            left = (now - self._first) * (1 - fraction) / fraction
        self.out.update(
            self.prefix, fraction, _with_estimate(message, left), force=first or fraction >= 1.0
        )

    def note(self, message: str) -> None:
        """A permanent line ``fuzzytrack <command>: message`` (a warning, a result).

        Parameters
        ----------
        message : str
            The line's text.
        """
        self.out.line(f"{self.prefix}: {message}")

    def clear(self) -> None:
        """Remove the bar (call it when the work is over)."""
        self.out.clear()


def progress_printer(command: str, estimate: bool = True) -> CommandProgress:
    """The progress printer of ``fuzzytrack <command>`` on stderr.

    Parameters
    ----------
    command : str
        The command the lines are from.
    estimate : bool
        Add an estimate of the time left to its lines.

    Returns
    -------
    CommandProgress
        ``progress(fraction, message)``; ``.note(message)`` for a permanent line,
        ``.clear()`` at the end.
    """
    return CommandProgress(command, estimate=estimate)


class StepProgress:
    """The progress of a run of numbered steps: one line per step, in order.

    ``[k/N] <title> ... done in x.x s, ~ N s left`` when a step is done,
    ``[k/N] <title>: not computed (<status>): <reason>`` when it is not, a line
    ``[k/N] <title> ...`` when a long one starts (on a terminal, the bar), and the
    progress its long work reports (:meth:`work`).  The time left is an estimate:
    the expected relative cost of each step (``weights``), scaled by the time the
    steps done so far took, and for the current step by the progress its work has
    reported; none is given before the first step is done.

    Parameters
    ----------
    titles : sequence of str
        The steps' titles, in order.
    weights : sequence of float
        Each step's expected cost, in any unit (only their ratios matter).
    setup : float
        Expected cost of the work before the first step, in the same unit.
    finish : float
        Expected cost of the work after the last step, in the same unit.
    line : ProgressLine, optional
        Where the lines go; default stderr.
    """

    def __init__(
        self,
        titles: Sequence[str],
        weights: Sequence[float],
        *,
        setup: float = 0.0,
        finish: float = 0.0,
        line: ProgressLine | None = None,
    ) -> None:
        if len(titles) != len(weights):
            raise ValueError(f"{len(titles)} step titles but {len(weights)} weights")
        self.titles, self.weights = list(titles), [max(float(w), 0.0) for w in weights]
        self.setup, self.finish = setup, finish
        self.out = ProgressLine() if line is None else line
        self.started = self.out.clock()
        self.finished = 0  # steps done or not computed (they come in order)
        self._mark = self.started  # when the last of them ended
        self._work: tuple[float, float | None] = (math.nan, None)  # the current step's

    def _prefix(self, number: int) -> str:
        return f"[{number}/{len(self.titles)}] {self.titles[number - 1]}"

    def background(self, count: int) -> None:
        """Say that ``count`` steps have started work in the background (nothing for 0).

        Parameters
        ----------
        count : int
            Steps whose work runs in worker processes.
        """
        if count:
            self.out.line(f"started {count} step{'s' * (count != 1)} in the background")

    def long(self, number: int) -> bool:
        """Whether step ``number`` is expected to take :data:`LONG_SHARE` of the run or more.

        Parameters
        ----------
        number : int
            The step, from 1.

        Returns
        -------
        bool
        """
        total = self.setup + sum(self.weights) + self.finish
        return total > 0 and self.weights[number - 1] >= LONG_SHARE * total

    def start(self, number: int) -> None:
        """Step ``number`` starts: a line ``[k/N] <title> ...`` if it may take long.

        Parameters
        ----------
        number : int
            The step, from 1.
        """
        self._work = (math.nan, None)
        if not self.long(number):
            return
        if self.out.tty:
            self.out.update(self._prefix(number), math.nan, "...")
        else:
            self.out.line(f"{self._prefix(number)} ...")

    def work(self, fraction: float, message: str, ran: float | None = None) -> None:
        """The current step's long work reports its progress.

        Parameters
        ----------
        fraction : float
            Fraction of its work done, in [0, 1]; NaN when unknown.
        message : str
            What the work is doing now.
        ran : float, optional
            How long the work has run [s] (with ``fraction``, the time it has left).
        """
        self._work = (fraction, ran)
        self.out.update(
            self._prefix(self.finished + 1), fraction, _with_estimate(message, self.left())
        )

    def done(self, number: int, seconds: float) -> None:
        """Step ``number`` is done: ``[k/N] <title> ... done in x.x s, ~ N s left``.

        Parameters
        ----------
        number : int
            The step, from 1.
        seconds : float
            The time it took [s].
        """
        self.finished, self._mark, self._work = number, self.out.clock(), (math.nan, None)
        left = self.left()
        estimate = f", {_seconds_left(left)}" if left is not None else ""
        self.out.line(f"{self._prefix(number)} ... done in {seconds:.1f} s{estimate}")

    def not_computed(self, number: int, status: str, reason: str) -> None:
        """Step ``number`` is not computed: ``[k/N] <title>: not computed (<status>): <reason>``.

        Parameters
        ----------
        number : int
            The step, from 1.
        status : str
            Its badge (``"fail"``, ``"undecided"``).
        reason : str
            Why.
        """
        self.finished, self._mark, self._work = number, self.out.clock(), (math.nan, None)
        self.out.line(f"{self._prefix(number)}: not computed ({status}): {reason}")

    def left(self) -> float | None:
        """The estimated time left [s]; None before the first step is done and after the last.

        Returns
        -------
        float or None
        """
        if not 0 < self.finished < len(self.titles):
            return None
        done_weight = self.setup + sum(self.weights[: self.finished])
        elapsed = self._mark - self.started
        if done_weight <= 0 or elapsed <= 0:
            return None
        rate = elapsed / done_weight  # seconds per unit of weight
        current = self.weights[self.finished] * rate
        f, ran = self._work
        if ran is not None and not math.isnan(f) and MIN_FRACTION <= f <= 1.0:
            current_left = ran * (1.0 - f) / f
        else:
            current_left = max(current - (self.out.clock() - self._mark), 0.0)
        return current_left + rate * (sum(self.weights[self.finished + 1 :]) + self.finish)
