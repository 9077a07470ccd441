"""Work in a forked child process: start now, collect the value later.

:class:`Background` runs ``fn(*args)`` in a child forked at construction, so the
child inherits everything the parent has computed so far (imported modules, the
sympy derivations cached by :mod:`proofs`) instead of recomputing it.  Where
``fork`` is unavailable the work runs inline, with the same interface.
"""

from __future__ import annotations

import multiprocessing as mp
import sys
import time
from collections.abc import Callable
from typing import Any


class Background:
    """``fn(*args)`` computed in a forked child process (inline where fork is unavailable).

    :meth:`result` returns its value or re-raises its exception; :meth:`cancel`
    stops it (call it when giving up on the work: the child is not a daemon);
    :attr:`seconds` is the time the work took in the child (set once the result
    has been collected).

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
        self._proc = ctx.Process(target=_child, args=(send, fn, args))
        self._proc.start()
        send.close()

    def result(self) -> Any:
        """The value of ``fn(*args)``, waiting for the child if needed."""
        if self._proc is not None:
            try:
                self._value = self._recv.recv()
            except EOFError:
                raise RuntimeError(
                    f"background process exited with {self._proc.exitcode}"
                ) from None
            finally:
                self._proc.join()
                self._proc = None
        ok, value, self.seconds = self._value
        if not ok:
            raise value
        return value

    def cancel(self) -> None:
        """Stop the child (nothing to do once the result has been collected)."""
        if self._proc is not None:
            self._proc.terminate()
            self._proc.join()
            self._proc = None


def _timed(fn: Callable[..., Any], args: tuple) -> tuple[bool, Any, float]:
    """``(ok, value or exception, seconds)`` of ``fn(*args)``."""
    started = time.perf_counter()
    try:
        value = fn(*args)
    except Exception as exc:  # re-raised by Background.result()
        return False, exc, time.perf_counter() - started
    return True, value, time.perf_counter() - started


def _child(send, fn: Callable[..., Any], args: tuple) -> None:
    try:
        send.send(_timed(fn, args))
    except (KeyboardInterrupt, BrokenPipeError):  # the parent reports it, or has given up
        pass
    finally:
        send.close()
