"""``fuzzytrack report``: the stability report, end to end."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fuzzytrack.analysis import speeds
from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args

#: What the report does when nu_T >= nu_R (:mod:`fuzzytrack.analysis.speeds`).
FASTER_TARGET = (
    "writing the report anyway: the sections on the gain bounds, the corrected statement "
    "and the regions say that they do not apply"
)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "report",
        help="build the stability report (Markdown, HTML, JSON, figures)",
        description=(
            "Analyse a fuzzy tracking controller end to end and write DIR/report.md, "
            "DIR/report.html (self-contained), DIR/report.json and DIR/figures/*.png. "
            "Without --config/--fis the paper's controller is analysed."
        ),
        epilog=speeds.HELP,
    )
    add_source_arguments(parser)
    parser.add_argument(
        "--out", metavar="DIR", default="out/report", help="output folder (default: out/report)"
    )
    parser.add_argument(
        "--quick", action="store_true", help="coarser grids and fewer starts, for a fast look"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice (0)")
    parser.add_argument(
        "--json", action="store_true", help="print the report's summary as one JSON document"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fuzzytrack.reports.jsondoc import framed, json_text
    from fuzzytrack.reports.stability.report import build_report

    config = config_from_args(args)
    warning = speeds.speed_warning(config.params.nu_R, config.params.nu_T, FASTER_TARGET)
    if warning:
        print(f"fuzzytrack report: {warning}", file=sys.stderr)
    report = build_report(config, Path(args.out), quick=args.quick, seed=args.seed)
    if args.json:
        body = {k: v for k, v in report.to_dict().items() if k != "sections"}
        print(json_text(framed("report", body | {"summary": report.summary}, report.files)))
    return 0
