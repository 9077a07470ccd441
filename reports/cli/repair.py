"""``fuzzytrack repair``: search for a better controller, certify it, write it and compare.

Runs :func:`fuzzytrack.analysis.repair.pipeline.repair` on the controller the options
name, then :func:`fuzzytrack.reports.repair.output.write_repair`: the repaired
controller (``repaired.fis``, ``repaired.toml``), its changes, the front, both
controllers' full stability reports and the side-by-side page ``DIR/report/index.html``.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from fuzzytrack.analysis import speeds
from fuzzytrack.reports.cli.report import _Paragraphs
from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args

__all__ = ["DEFAULT_BUDGET", "NOT_IMPROVED", "OBJECTIVE_CHOICES", "final_line", "register", "run"]

#: The objectives (:data:`fuzzytrack.analysis.repair.score.OBJECTIVES`), here so that
#: ``--help`` does not import the analysis.
OBJECTIVE_CHOICES = ("band", "roa", "effort")
OBJECTIVE_HELP = (
    "what to improve, certified: band, the distance error of the ultimate bound max "
    "|d - d_s| (narrower); roa, the area of the region of attraction (larger); effort, the "
    "RMS steering output (smaller, with a band no wider). Default: band"
)
#: Exit status when everything was written but no design beat the original.
NOT_IMPROVED = 3
#: The default search budget [s] (:data:`fuzzytrack.analysis.repair.pipeline.DEFAULT_BUDGET`).
DEFAULT_BUDGET = 180.0

EPILOG = (
    "Writes into DIR: repaired.fis and repaired.toml (the repaired controller; "
    "`fuzzytrack report --config DIR/repaired.toml` analyses it), changes.md (the changes "
    "in words), repair.json (every number; what --json prints), front.png and front.svg "
    "(the certified front: band against region of attraction), report/index.html and "
    "report/index.md (the original and the repaired controller side by side) and each "
    "controller's full stability report in report/original/ and report/repaired/. DIR "
    "must be missing, empty or an earlier repair's output; it is replaced as a whole "
    "when everything has been written.\n\n"
    "The search space is the configuration's [repair] table (rules, k_lo, breakpoints, "
    "span, K_omega, b, max_wheel_speed); without one, the rules the analysis names, every "
    "breakpoint within 10 % of its universe, K_omega in [0.5, 4] 1/s and b in [0.2, 2] m.\n\n"
    f"Exit status: 0 when the repaired controller is better, certified; {NOT_IMPROVED} when "
    "everything was written but no design beat the original (the original is kept as the "
    "repaired controller, and the last line says so); 2 for bad input or an error, with "
    "nothing written (an earlier output is left as it was)."
)


def _budget(text: str) -> float:
    """``--budget``: a finite number of seconds, >= 0."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a number of seconds >= 0 (e.g. --budget 180)"
        )
    return value


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``repair`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommands of the ``fuzzytrack`` parser; ``repair`` is added to them, its
        ``func`` default set to :func:`run`.
    """
    parser = sub.add_parser(
        "repair",
        help="repair a failing controller: search rules, sets and gains, certify the result",
        description=(
            "Search the rule consequents, membership-function breakpoints and tracking "
            "gains (K_omega, b) of a fuzzy tracking controller for one whose improvement "
            "is certified (interval branch and bound), and write it with its changes in "
            "words and a side-by-side report. Without --config/--fis the paper's "
            "controller is repaired."
        ),
        epilog=EPILOG + "\n\n" + speeds.HELP,
        formatter_class=_Paragraphs,
    )
    add_source_arguments(parser)
    parser.add_argument(
        "--objective", choices=OBJECTIVE_CHOICES, default="band", help=OBJECTIVE_HELP
    )
    parser.add_argument(
        "--budget",
        metavar="SECONDS",
        type=_budget,
        default=DEFAULT_BUDGET,
        help=f"seconds the search may take ({DEFAULT_BUDGET:g}); the certification of the "
        "best designs and the two reports come after it",
    )
    parser.add_argument(
        "--front",
        action="store_true",
        help="also certify the sampled Pareto front (band, region, effort) for the front figure",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice (0)")
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="quick stability reports (coarser grids, fewer starts); the repair and its "
        "certificate are the same",
    )
    parser.add_argument(
        "--json", action="store_true", help="print repair.json's document on stdout"
    )
    parser.set_defaults(func=run)


#: Each objective's certified number: (words, attribute of DesignScore, unit).
_MEASURES = {
    "band": ("certified band", "band", "m"),
    "roa": ("certified region of attraction", "roa_area", "m rad"),
    "effort": ("effort", "effort", "rad/s"),
}


def final_line(index: object, result: Any, seconds: float) -> str:
    """The command's last line on stderr: the page to open, the result, the time.

    Parameters
    ----------
    index : path
        ``DIR/report/index.html``.
    result : RepairResult
        The repair.
    seconds : float
        The whole command [s].

    Returns
    -------
    str
        ``fuzzytrack repair: wrote out/repair/report/index.html (improved: certified band
        0.993 m -> 0.579 m) in 300 s``; ``not improved`` when the original is kept.
    """
    words, key, unit = _MEASURES[result.objective]
    old, new = getattr(result.before, key), getattr(result.after, key)

    def shown(x: float | None) -> str:
        return "none" if x is None else f"{x:.3g} {unit}"

    done = "improved" if result.improved else "not improved"
    return (
        f"fuzzytrack repair: wrote {index} ({done}: {words} {shown(old)} -> {shown(new)}) "
        f"in {seconds:.0f} s"
    )


def run(args: argparse.Namespace) -> int:
    """Repair the controller, write everything, print the last line (or the JSON too).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (the options :func:`register` adds).

    Returns
    -------
    int
        The exit status: 0 when the repaired controller is better (certified),
        :data:`NOT_IMPROVED` when it is the original; a failure raises (``fuzzytrack``'s
        main gives its status).
    """
    import time

    from fuzzytrack.analysis.repair.pipeline import repair
    from fuzzytrack.reports.jsondoc import json_text
    from fuzzytrack.reports.output import check_replaceable, whole_folder_target
    from fuzzytrack.reports.progress import progress_printer
    from fuzzytrack.reports.repair.output import COMMAND, write_repair

    started = time.perf_counter()
    config = config_from_args(args)
    check_replaceable(whole_folder_target(args.out), args.out, COMMAND)  # before the search
    progress = progress_printer(COMMAND)
    warning = speeds.speed_warning(config.params.nu_R, config.params.nu_T, "repairing anyway")
    if warning:
        progress.note(warning)
    try:
        result = repair(
            config,
            objective=args.objective,
            budget=args.budget,
            front=args.front,
            seed=args.seed,
            progress=progress,
        )
    finally:
        progress.clear()
    progress.note(result.goal)
    options = {"objective": args.objective, "budget": args.budget, "front": args.front}
    written = write_repair(result, args.out, quick=args.quick, seed=args.seed, options=options)
    if args.json:
        print(json_text(written.document))
    index = written.files["index_html"]
    print(
        final_line(index, result, time.perf_counter() - started),
        file=sys.stderr,
    )
    return 0 if result.improved else NOT_IMPROVED
