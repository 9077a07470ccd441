"""Work in a forked child process: start now, collect the value later.

:class:`Background` runs ``fn(*args)`` in a child forked at construction, so the
child inherits everything the parent has computed so far (imported modules, the
sympy derivations cached by :mod:`proofs`) instead of recomputing it.  Where
``fork`` is unavailable the work runs inline, with the same interface.

No child outlives its parent (:func:`fuzzytrack.controller.lifetime.bind_to_parent`), and
a child's own unfinished children are stopped when it ends.  A child keeps no
read end of any pipe, so it can never block writing to a pipe only it could
read: once the parent has gone, its write fails and it exits.

A child reports the progress of its work with :func:`report_progress` through a
second pipe, whose write end never blocks: a report the pipe has no room for is
dropped (progress is advisory), and one sent after the parent has stopped
reading is ignored.  The parent reads that pipe only while it waits in
:meth:`Background.result`, and hands the latest ``(fraction, message)`` of each read
to the callback given there; a child waiting for a child of its own passes that one's progress
on to its parent.  Progress of work run inline is dropped.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
import time
from collections.abc import Callable
from multiprocessing.connection import Connection, wait
from typing import Any

from fuzzytrack.controller.lifetime import bind_to_parent

__all__ = [
    "MAX_MESSAGE",
    "Background",
    "Progress",
    "report_progress",
]

#: ``progress(fraction, message)``: the fraction of the work done, in [0, 1] (NaN when
#: unknown), and what it is doing now.
Progress = Callable[[float, str], None]

#: Longest message sent through the progress pipe [characters]: a line of at most
#: ``PIPE_BUF`` (4096) bytes is written whole or not at all.
MAX_MESSAGE = 500
#: Bytes read from the progress pipe at a time.
_READ_SIZE = 65536

#: The children of this process still running, in the order they were started.
_running: list[Background] = []


class _Channel:
    """This process's progress pipe to its parent (a :class:`Background` child), if any.

    ``fd`` is the non-blocking write end, None when the parent has stopped reading;
    ``child`` says whether this process is a :class:`Background` child at all (its
    progress is the parent's to show); ``inline`` counts work run inline, whose
    progress is dropped; ``unsent`` is the latest report when it found the pipe full
    (sent, waiting for room, before the child's result: the last report arrives).
    """

    fd: int | None = None
    child = False
    inline = 0
    unsent: bytes | None = None


def report_progress(fraction: float, message: str) -> bool:
    """Send the progress of this child's work to its parent (never blocks).

    Parameters
    ----------
    fraction : float
        The fraction of the work done, in [0, 1]; NaN when unknown.
    message : str
        What the work is doing (one line; cut to :data:`MAX_MESSAGE` characters).

    Returns
    -------
    bool
        True in a :class:`Background` child, or inside work run inline (the report
        went to the parent, or was dropped: the pipe was full, though the latest report
        is sent before the child's result, or the parent has stopped reading); False
        elsewhere, where the caller shows its progress itself.
    """
    if _Channel.inline:
        return True
    if not _Channel.child:
        return False
    if _Channel.fd is not None:
        text = " ".join(str(message).split())[:MAX_MESSAGE]
        line = f"{float(fraction)!r}\t{text}\n".encode(errors="replace")
        try:
            os.write(_Channel.fd, line)
            _Channel.unsent = None
        except BlockingIOError:  # no room: dropped, unless it is the last one
            _Channel.unsent = line
        except OSError:  # the parent has stopped reading: report nothing more
            os.close(_Channel.fd)
            _Channel.fd = None
    return True


def _send_unsent() -> None:
    """Send the latest report if it found the pipe full, waiting for room (a child's
    last act before its result, so that the parent sees where the work ended)."""
    if _Channel.fd is None or _Channel.unsent is None:
        return
    os.set_blocking(_Channel.fd, True)
    with contextlib.suppress(OSError):  # the parent has stopped reading
        os.write(_Channel.fd, _Channel.unsent)
    _Channel.unsent = None


def _parse(lines: bytes) -> list[tuple[float, str]]:
    """The ``(fraction, message)`` reports in whole lines read from a progress pipe."""
    reports = []
    for line in lines.decode(errors="replace").splitlines():
        fraction, _, message = line.partition("\t")
        with contextlib.suppress(ValueError):
            reports.append((float(fraction), message))
    return reports


class Background:
    """``fn(*args)`` computed in a forked child process (inline where fork is unavailable).

    :meth:`result` returns its value or re-raises its exception, passing on the
    progress the child reports (:func:`report_progress`) while it waits;
    :meth:`cancel` stops it (call it when giving up on the work); :attr:`started`
    is when it started (:func:`time.perf_counter`, s) and :attr:`seconds` the time the
    work took in the child (set once the result has been collected).  The child
    ends with this process, and stops its own children when it ends.

    Parameters
    ----------
    fn : callable
        A function whose value (or exception) can be pickled.
    *args
        Its arguments (inherited by the child, not pickled).
    """

    def __init__(self, fn: Callable[..., Any], *args: Any) -> None:
        self._proc = None
        self.seconds: float | None = None
        self.started = time.perf_counter()
        if "fork" not in mp.get_all_start_methods():
            _Channel.inline += 1
            try:
                self._value = _timed(fn, args)
            finally:
                _Channel.inline -= 1
            return
        ctx = mp.get_context("fork")
        sys.stdout.flush()  # a forked child must not repeat buffered output
        sys.stderr.flush()
        self._recv, send = ctx.Pipe(duplex=False)
        self._progress, progress_send = os.pipe()
        self._pending = b""
        # not a daemon: the work may start background work of its own
        self._proc = ctx.Process(
            target=_child, args=(os.getpid(), self, send, progress_send, fn, args)
        )
        self._proc.start()
        send.close()
        os.close(progress_send)
        _running.append(self)

    def result(self, progress: Callable[[float, str], None] | None = None) -> Any:
        """The value of ``fn(*args)``, waiting for the child if needed.

        The result is read before the child is joined (a result larger than the
        pipe's buffer is written only as it is read); if the wait is interrupted,
        the child is stopped.

        Parameters
        ----------
        progress : callable, optional
            ``progress(fraction, message)``, called with the latest report the child has
            sent (:func:`report_progress`), each time this reads them while it waits;
            None: passed on to this process's own parent if it is a
            :class:`Background` child, else dropped.

        Returns
        -------
        object
            The value of ``fn(*args)``.

        Raises
        ------
        Exception
            What ``fn`` raised; RuntimeError if the child exited without a result.
        """
        if self._proc is not None:
            try:
                self._wait(progress or report_progress)
                self._value = self._recv.recv()
            except EOFError:
                proc = self._proc
                self._finish(proc.join)
                raise RuntimeError(f"background process exited with {proc.exitcode}") from None
            except BaseException:
                self.cancel()
                raise
            self._finish(self._proc.join)
        ok, value, self.seconds = self._value
        if not ok:
            raise value
        return value

    def _wait(self, progress: Callable[[float, str], None]) -> None:
        """Wait until the result (or the child's end) can be read, passing on its progress."""
        while True:
            ends = [self._recv] if self._progress is None else [self._recv, self._progress]
            ready = wait(ends)
            if self._progress in ready:
                self._read_progress(progress)
            if self._recv in ready:  # the child reported before it sent: read it all
                while self._progress is not None and wait([self._progress], timeout=0):
                    self._read_progress(progress)
                return

    def _read_progress(self, progress: Callable[[float, str], None]) -> None:
        """Read what the progress pipe holds; hand on the latest report in its whole lines."""
        data = os.read(self._progress, _READ_SIZE)
        if not data:  # the child has closed its end
            os.close(self._progress)
            self._progress = None
            return
        whole, _, self._pending = (self._pending + data).rpartition(b"\n")
        reports = _parse(whole)
        if reports:  # the latest: those before it are out of date
            progress(*reports[-1])

    def cancel(self) -> None:
        """Stop the child (nothing to do once the result has been collected)."""
        if self._proc is not None:
            self._finish(self._proc.terminate)

    def _finish(self, end: Callable[[], None]) -> None:
        """``end()`` the child, wait for it, release the pipes and forget the child."""
        end()
        self._proc.join()
        self._proc = None
        self._close_read_ends()
        _running.remove(self)

    def _close_read_ends(self) -> None:
        """Close this process's read ends of the child's pipes."""
        self._recv.close()
        if self._progress is not None:
            os.close(self._progress)
            self._progress = None


def _timed(fn: Callable[..., Any], args: tuple) -> tuple[bool, Any, float]:
    """``(ok, value or exception, seconds)`` of ``fn(*args)``."""
    started = time.perf_counter()
    try:
        value = fn(*args)
    except Exception as exc:  # re-raised by Background.result()
        return False, exc, time.perf_counter() - started
    return True, value, time.perf_counter() - started


def _child(
    parent: int,
    work: Background,
    send: Connection,
    progress: int,
    fn: Callable[..., Any],
    args: tuple,
) -> None:
    """The forked child: bound to ``parent``, holding no read end, it sends ``fn(*args)``.

    ``progress`` is the write end of the progress pipe: made non-blocking, it is this
    process's channel for :func:`report_progress`.
    """
    bind_to_parent(parent)
    for sibling in _running:  # the parent's other children, and their pipes, are not ours
        sibling._close_read_ends()
    _running.clear()
    work._close_read_ends()
    os.set_blocking(progress, False)
    if _Channel.fd is not None:  # the parent's own channel to its parent
        os.close(_Channel.fd)
    _Channel.fd, _Channel.child = progress, True
    try:
        outcome = _timed(fn, args)
        _send_unsent()
        send.send(outcome)
    except BrokenPipeError:  # the parent has given up on the work
        pass
    finally:
        send.close()
        if _Channel.fd is not None:
            os.close(_Channel.fd)
            _Channel.fd = None
        for work_here in list(_running):  # work started here and never collected
            work_here.cancel()
