"""The ``fuzzytrack`` command-line interface.

Each subcommand lives in its own module ``reports/cmd_<name>.py`` exposing
``register(subparsers)``, which adds its parser and sets ``func`` to a function
``run(args) -> int``.  Modules import their heavy dependencies inside ``run`` so
that ``fuzzytrack --help`` stays fast.

Conventions every subcommand follows:

* ``--json`` prints exactly one JSON document to stdout and nothing else there;
  progress and messages go to stderr.
* A :class:`fuzzytrack.controller.errors.FuzzyTrackError` is printed as
  ``fuzzytrack <cmd>: error: <message>`` without a traceback, exit status 2.
* SIGINT (Ctrl-C), SIGTERM and SIGHUP end the command cleanly: its workers are
  stopped, temporary output is removed, one line goes to stderr and the exit
  status is 128 + the signal number (130 for SIGINT, 143 for SIGTERM).
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys

from fuzzytrack.controller.errors import FuzzyTrackError
from fuzzytrack.controller.lifetime import (
    Terminated,
    signal_received,
    signals_as_exceptions,
)
from fuzzytrack.controller.outfiles import version

#: Subcommand modules, in the order ``--help`` lists them.
COMMAND_MODULES = (
    "fuzzytrack.reports.cli.report",
    "fuzzytrack.reports.cli.surface",
    "fuzzytrack.reports.cli.check_gains",
    "fuzzytrack.reports.cli.fis_eval",
    "fuzzytrack.reports.cli.bench",
    "fuzzytrack.reports.cli.simulate",
    "fuzzytrack.reports.cli.sweep",
    "fuzzytrack.reports.cli.verify",
    "fuzzytrack.reports.cli.region",
    "fuzzytrack.reports.cli.repair",
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="fuzzytrack",
        description="Stability analysis of Mamdani fuzzy tracking controllers.",
    )
    parser.add_argument("--version", action="version", version=f"fuzzytrack {version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``fuzzytrack`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:  # ``fuzzytrack`` alone: what it can do
        parser.print_help()
        return 0
    try:
        with signals_as_exceptions():
            return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return _signalled(args.command, signal.SIGINT)
    except Terminated as exc:
        return _signalled(args.command, exc.signum)
    except BrokenPipeError:  # the reader went away (``fuzzytrack ... --json | head``)
        _quiet_stdout()
        return 128 + signal.SIGPIPE
    except Exception as exc:
        # a signal whose exception was lost on the way (an extension module interrupted
        # in its initialisation says "ImportError: initialization failed") still ends the
        # command as interrupted, not as an error of its own
        signum = signal_received()
        if signum is not None:
            return _signalled(args.command, signum)
        if not isinstance(exc, FuzzyTrackError):
            raise
        print(f"fuzzytrack {args.command}: error: {exc}", file=sys.stderr)
        return 2


def _signalled(command: str, signum: int) -> int:
    """Say that ``command`` ended on signal ``signum``; its exit status ``128 + signum``."""
    if signum == signal.SIGINT:
        print(f"fuzzytrack {command}: interrupted", file=sys.stderr)
    else:
        print(
            f"fuzzytrack {command}: terminated by {signal.Signals(signum).name}", file=sys.stderr
        )
    return 128 + signum


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's final flush stays silent."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


if __name__ == "__main__":
    sys.exit(main())
