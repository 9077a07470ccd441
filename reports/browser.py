"""Headless Chromium: the report printed to PDF, and a page's DOM after its scripts ran.

:func:`find_chromium` looks for ``chromium``, ``chromium-browser`` or ``google-chrome``
on ``PATH``; :func:`require_chromium` refuses an option that needs it (before any
work) when there is none.  :func:`run_chromium` runs it headless with a fresh
profile in a temporary folder, in its own process group, with a timeout: on a
timeout or an interruption (Ctrl-C, a signal turned into an exception) the whole
group is killed, and in every case the group is killed and the profile removed
before it returns, so nothing Chromium started outlives the call.
:func:`print_pdf` prints a page to PDF (``fuzzytrack report --pdf``) and
:func:`dump_dom` returns the DOM of a page after its scripts ran (the report's
browser test).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

from fuzzytrack.controller.errors import ConfigError, OutputError

__all__ = [
    "CHROMIUM_NAMES",
    "TIMEOUT",
    "BrowserError",
    "dump_dom",
    "find_chromium",
    "print_pdf",
    "require_chromium",
    "run_chromium",
]

#: Program names tried, in order, on ``PATH``.
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
#: Longest a Chromium run may take [s] before its process group is killed.
TIMEOUT = 120.0
#: Options of every run: headless, no sandbox (containers, root), no GPU, and nothing
#: fetched from the network on its own (first-run tasks, updates, sync).
HEADLESS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
#: Last lines of Chromium's stderr quoted in an error.
STDERR_LINES = 5


class BrowserError(OutputError):
    """Chromium failed, timed out, or did not write what it was asked to."""


def find_chromium() -> str | None:
    """The first of :data:`CHROMIUM_NAMES` on ``PATH``.

    Returns
    -------
    str or None
        Its full path, or None when none is installed.
    """
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found is not None:
            return found
    return None


def require_chromium(option: str, purpose: str = "to print the report to PDF") -> str:
    """Chromium's path, or a clear error naming ``option`` when it is not installed.

    Parameters
    ----------
    option : str
        What asked for it, as the user wrote it (``"--pdf"``).
    purpose : str
        What it needs Chromium for, in the message.

    Returns
    -------
    str
        The full path of Chromium (:func:`find_chromium`).

    Raises
    ------
    ConfigError
        When none of :data:`CHROMIUM_NAMES` is on ``PATH``, saying what to install.
    """
    found = find_chromium()
    if found is None:
        raise ConfigError(
            f"{option}: needs Chromium {purpose}, and none of "
            f"{', '.join(CHROMIUM_NAMES)} is on PATH; install Chromium (Debian/Ubuntu: "
            f"apt-get install chromium) or leave out {option}"
        )
    return found


def _kill_group(process: subprocess.Popen) -> None:
    """Kill the process group ``process`` leads (Chromium's helpers with it) and reap it."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait()


def _tail(text: str) -> str:
    """The last :data:`STDERR_LINES` lines of ``text``, on one line."""
    return " | ".join(text.strip().splitlines()[-STDERR_LINES:]) or "(nothing on stderr)"


def run_chromium(
    arguments: Sequence[str], *, timeout: float = TIMEOUT, chromium: str | None = None
) -> str:
    """Run headless Chromium with ``arguments``; its standard output.

    Chromium runs with :data:`HEADLESS` and a new profile (``--user-data-dir``) in a
    temporary folder, as the leader of its own process group.  The group is killed
    on a timeout, on an interruption and after Chromium exits (its helper processes
    may linger), and the profile is removed, before this returns or raises.

    Parameters
    ----------
    arguments : sequence of str
        Further options and the page (a ``file://`` URL).
    timeout : float
        Longest the run may take [s].
    chromium : str, optional
        The program; default :func:`require_chromium`'s.

    Returns
    -------
    str
        What Chromium wrote on standard output (the DOM, with ``--dump-dom``).

    Raises
    ------
    ConfigError
        If Chromium is not installed.
    BrowserError
        On a timeout or a non-zero exit status, with the end of Chromium's stderr.
    """
    program = chromium or require_chromium("headless Chromium", "to run")
    with (
        tempfile.TemporaryDirectory(prefix="fuzzytrack-chromium-") as profile,
        subprocess.Popen(
            [program, *HEADLESS, f"--user-data-dir={profile}", *arguments],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            errors="replace",
            start_new_session=True,
        ) as process,
    ):
        try:
            out, err = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise BrowserError(
                f"{Path(program).name}: no answer in {timeout:g} s; stopped it"
            ) from None
        finally:
            _kill_group(process)
    if process.returncode != 0:
        raise BrowserError(
            f"{Path(program).name} exited with status {process.returncode}: {_tail(err)}"
        )
    return out


def print_pdf(
    page: Path, pdf: Path, *, timeout: float = TIMEOUT, chromium: str | None = None
) -> Path:
    """Print the HTML file ``page`` to ``pdf`` with headless Chromium (no header or footer).

    Parameters
    ----------
    page : Path
        The HTML file (its figures embedded, or beside it).
    pdf : Path
        The PDF to write (its folder exists).
    timeout : float
        Longest the print may take [s].
    chromium : str, optional
        The program; default :func:`require_chromium`'s.

    Returns
    -------
    Path
        ``pdf``.

    Raises
    ------
    BrowserError
        If Chromium fails, times out or writes no PDF.
    """
    run_chromium(
        ["--no-pdf-header-footer", f"--print-to-pdf={pdf}", Path(page).resolve().as_uri()],
        timeout=timeout,
        chromium=chromium,
    )
    with open(pdf, "rb") as written:
        if written.read(5) != b"%PDF-":
            raise BrowserError(f"{pdf}: Chromium wrote no PDF")
    return pdf


def dump_dom(
    page: Path,
    *,
    window: tuple[int, int] = (1400, 900),
    budget_ms: int = 10_000,
    timeout: float = TIMEOUT,
    chromium: str | None = None,
) -> str:
    """The DOM of the HTML file ``page`` after its scripts ran, as Chromium serialises it.

    Parameters
    ----------
    page : Path
        The HTML file.
    window : (int, int)
        Window width and height [CSS px].
    budget_ms : int
        Virtual time the page gets to load and run its scripts [ms].
    timeout : float
        Longest the run may take [s].
    chromium : str, optional
        The program; default :func:`require_chromium`'s.

    Returns
    -------
    str
        The serialised DOM (HTML).

    Raises
    ------
    BrowserError
        If Chromium fails or times out.
    """
    return run_chromium(
        [
            f"--window-size={window[0]},{window[1]}",
            f"--virtual-time-budget={budget_ms}",
            "--run-all-compositor-stages-before-draw",
            "--dump-dom",
            Path(page).resolve().as_uri(),
        ],
        timeout=timeout,
        chromium=chromium,
    )
