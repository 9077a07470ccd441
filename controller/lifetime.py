"""Process lifetime: a child process ends with its parent; a termination signal is an exception.

Every place in fuzzytrack that starts a process calls :func:`bind_to_parent`
first thing in the child (:mod:`fuzzytrack.controller.background` right after the fork, the
sweep's pool workers from their initializer).  Then no child outlives the
process that started it, however that process ends, SIGKILL included: on Linux
the kernel sends the child SIGKILL when its parent dies
(``prctl(PR_SET_PDEATHSIG)``); elsewhere a daemon thread in the child watches
its parent pid.  A program that fuzzytrack runs (the benchmarks run the C++
FuzzyLite tool and fuzzytrack commands) is started with :func:`run_bound`,
which binds it between the fork and the exec.

:func:`signals_as_exceptions` turns SIGTERM and SIGHUP, received by the main
process, into :class:`Terminated`, raised like :class:`KeyboardInterrupt` for
SIGINT, so the same clean-up paths (stop the workers, remove temporary output)
run for all three; :func:`signal_received` says which of them arrived, even where
the exception it raised was lost (an extension module whose initialisation is
interrupted reports ``ImportError: initialization failed`` instead).
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from functools import partial
from typing import Any

__all__ = [
    "Terminated",
    "bind_to_parent",
    "interrupts_held",
    "run_bound",
    "signal_received",
    "signals_as_exceptions",
]

#: ``prctl`` option: the signal the kernel sends this process when its parent dies.
PR_SET_PDEATHSIG = 1
#: Signals that end the command cleanly, by raising :class:`Terminated`.
TERMINATING = (signal.SIGTERM, *((signal.SIGHUP,) if hasattr(signal, "SIGHUP") else ()))
#: Period of the parent watch where ``prctl`` is unavailable [s].
WATCH_PERIOD_S = 0.1
#: Exit status of a child whose parent has gone.
ORPHAN_EXIT = 1


class Terminated(BaseException):
    """A termination signal (SIGTERM, SIGHUP) received by the main process.

    A :class:`BaseException` like :class:`KeyboardInterrupt`, so that no
    ``except Exception`` mistakes it for a failed computation.

    Parameters
    ----------
    signum : int
        The signal received.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def bind_to_parent(parent: int) -> None:
    """Make this child process end when its parent ``parent`` does; leave signals to it.

    Call it first thing in a child (after a fork, or as a pool initializer).  The
    child ignores SIGINT (on Ctrl-C the parent stops its children) and takes the
    default action on SIGTERM and SIGHUP (a forked child inherits the parent's
    Python handlers).  It exits at once if ``parent`` has already gone.

    On Linux the child dies when the *thread* of ``parent`` that started it ends;
    fuzzytrack starts processes from the main thread only.

    Parameters
    ----------
    parent : int
        Process id of the parent, taken by the parent before starting the child.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for signum in TERMINATING:
        signal.signal(signum, signal.SIG_DFL)
    if not _kernel_kills_orphan():
        threading.Thread(
            target=_watch_parent, args=(parent,), name="watch-parent", daemon=True
        ).start()
    if os.getppid() != parent:  # it died before the kernel was told
        os._exit(ORPHAN_EXIT)


def run_bound(command: Sequence[str], **options: Any) -> subprocess.CompletedProcess:
    """:func:`subprocess.run` of a program that ends with this process, SIGKILL included.

    Between the fork and the exec the child asks the kernel for SIGKILL when this
    process dies (``prctl(PR_SET_PDEATHSIG)`` survives the exec of a program that is
    not set-user-id), and exits if this process has already gone.  Its signal
    handling is left to the program.  When this process ends by an exception
    (SIGINT, or SIGTERM and SIGHUP under :func:`signals_as_exceptions`),
    :func:`subprocess.run` kills the child itself.

    Where ``prctl`` is unavailable (not Linux) nothing survives the exec that could
    watch this process (a thread does not), so a child outlives a SIGKILL of
    this process there.

    Parameters
    ----------
    command : sequence of str
        The program and its arguments.
    **options
        Passed to :func:`subprocess.run` (``capture_output``, ``timeout``, ...).

    Returns
    -------
    subprocess.CompletedProcess
        What :func:`subprocess.run` returns.
    """
    if os.name == "posix":
        options["preexec_fn"] = partial(_bind_before_exec, os.getpid(), _prctl())
    return subprocess.run(command, **options)


def _bind_before_exec(parent: int, prctl: Callable[..., int] | None) -> None:
    """In the child, before the exec: SIGKILL when ``parent`` dies; exit if it has died."""
    if prctl is not None:
        prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(ORPHAN_EXIT)


def _prctl() -> Callable[..., int] | None:
    """The C library's ``prctl`` (Linux), looked up in the parent; None elsewhere."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


def _kernel_kills_orphan() -> bool:
    """Ask the kernel to SIGKILL this process when its parent dies (Linux); False elsewhere."""
    prctl = _prctl()
    return prctl is not None and prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0


def _watch_parent(parent: int) -> None:
    """Exit this process as soon as its parent is no longer ``parent`` (runs in a thread)."""
    while os.getppid() == parent:
        time.sleep(WATCH_PERIOD_S)
    os._exit(ORPHAN_EXIT)


@contextmanager
def interrupts_held() -> Iterator[None]:
    """Inside the block, SIGINT is held back (delivered after it, once, not lost).

    A process started inside the block starts with SIGINT blocked, so Ctrl-C in a
    terminal cannot interrupt it before :func:`bind_to_parent` makes it ignore
    SIGINT (a spawned interpreter takes a while to get there).  In the main thread
    the Python handler is held too: a SIGINT the kernel hands to another thread
    (blocking it in this one does not stop that) is recorded and raised again after
    the block, so that starting a process is never cut between the spawn and the
    data its interpreter waits for.
    """
    pending: list[int] = []
    main = threading.current_thread() is threading.main_thread()
    handler = (
        signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
        if main
        else None
    )
    masked = hasattr(signal, "pthread_sigmask")
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if masked else None
    try:
        yield
    finally:
        if masked:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)
        if main:
            signal.signal(signal.SIGINT, signal.SIG_DFL if handler is None else handler)
            if pending:
                signal.raise_signal(signal.SIGINT)


@contextmanager
def signals_as_exceptions() -> Iterator[None]:
    """Inside the block, SIGTERM and SIGHUP raise :class:`Terminated` in the main thread.

    The previous handlers are restored on exit.  Outside the main thread (where
    Python cannot set handlers) the block runs unchanged.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _RECEIVED.clear()
    handlers = {signum: _raise_terminated for signum in TERMINATING}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        handlers[signal.SIGINT] = _raise_interrupt
    previous = {signum: signal.signal(signum, h) for signum, h in handlers.items()}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def signal_received() -> int | None:
    """The first SIGINT, SIGTERM or SIGHUP the main process received in the latest
    :func:`signals_as_exceptions` block (None: none).

    Returns
    -------
    int or None
        The signal's number.
    """
    return _RECEIVED[0] if _RECEIVED else None


#: The signals received inside the current :func:`signals_as_exceptions` block.
_RECEIVED: list[int] = []


def _raise_interrupt(signum: int, frame: object) -> None:
    _RECEIVED.append(signum)
    signal.default_int_handler(signum, frame)


def _raise_terminated(signum: int, frame: object) -> None:
    _RECEIVED.append(signum)
    raise Terminated(signum)
