"""Work in a forked child process: start now, collect the value later.

:class:`Background` runs ``fn(*args)`` in a child forked at construction, so the
child inherits everything the parent has computed so far (imported modules, the
sympy derivations cached by :mod:`proofs`) instead of recomputing it.  Where
``fork`` is unavailable the work runs inline, with the same interface.

No child outlives its parent (:func:`fuzzytrack.controller.lifetime.bind_to_parent`), and
a child's own unfinished children are stopped when it ends.  A child keeps no
read end of any pipe, so it can never block writing to a pipe only it could
read: once the parent has gone, its write fails and it exits.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
import time
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

from fuzzytrack.controller.lifetime import bind_to_parent

__all__ = [
    "Background",
]

#: The children of this process still running, in the order they were started.
_running: list[Background] = []


class Background:
    """``fn(*args)`` computed in a forked child process (inline where fork is unavailable).

    :meth:`result` returns its value or re-raises its exception; :meth:`cancel`
    stops it (call it when giving up on the work); :attr:`seconds` is the time
    the work took in the child (set once the result has been collected).  The
    child ends with this process, and stops its own children when it ends.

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
        if "fork" not in mp.get_all_start_methods():
            self._value = _timed(fn, args)
            return
        ctx = mp.get_context("fork")
        sys.stdout.flush()  # a forked child must not repeat buffered output
        sys.stderr.flush()
        self._recv, send = ctx.Pipe(duplex=False)
        # not a daemon: the work may start background work of its own
        self._proc = ctx.Process(target=_child, args=(os.getpid(), self._recv, send, fn, args))
        self._proc.start()
        send.close()
        _running.append(self)

    def result(self) -> Any:
        """The value of ``fn(*args)``, waiting for the child if needed.

        The result is read before the child is joined (a result larger than the
        pipe's buffer is written only as it is read); if the wait is interrupted,
        the child is stopped.
        """
        if self._proc is not None:
            try:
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

    def cancel(self) -> None:
        """Stop the child (nothing to do once the result has been collected)."""
        if self._proc is not None:
            self._finish(self._proc.terminate)

    def _finish(self, end: Callable[[], None]) -> None:
        """``end()`` the child, wait for it, release the pipe and forget the child."""
        end()
        self._proc.join()
        self._proc = None
        self._recv.close()
        _running.remove(self)


def _timed(fn: Callable[..., Any], args: tuple) -> tuple[bool, Any, float]:
    """``(ok, value or exception, seconds)`` of ``fn(*args)``."""
    started = time.perf_counter()
    try:
        value = fn(*args)
    except Exception as exc:  # re-raised by Background.result()
        return False, exc, time.perf_counter() - started
    return True, value, time.perf_counter() - started


def _child(
    parent: int, recv: Connection, send: Connection, fn: Callable[..., Any], args: tuple
) -> None:
    """The forked child: bound to ``parent``, holding no read end, it sends ``fn(*args)``."""
    bind_to_parent(parent)
    recv.close()
    for sibling in _running:  # the parent's other children, and their pipes, are not ours
        sibling._recv.close()
    _running.clear()
    try:
        send.send(_timed(fn, args))
    except BrokenPipeError:  # the parent has given up on the work
        pass
    finally:
        send.close()
        for work in list(_running):  # work started here and never collected
            work.cancel()
