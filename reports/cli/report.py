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


#: Exit status of a report written with sections its system does not allow computed.
PARTIAL = 3

EXIT_HELP = (
    "Exit status: 0 when the report was written with every section computed; "
    f"{PARTIAL} when it was written but N sections were not computed, because the system "
    "does not allow their analysis (FAIL: a finding against the controller, e.g. a region "
    "where no rule fires; UNDECIDED: the analysis cannot decide, e.g. a membership shape "
    "the certified tier cannot bound) or because they need such a section: the last line "
    "on stderr names report.html and says how many, and report.json lists them under "
    "not_computed with their reasons; 2 for bad input or an error, with nothing written "
    "(an earlier report is left as it was)."
)


class _Paragraphs(argparse.HelpFormatter):
    """Fills each blank-line-separated paragraph of the epilog on its own."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return "\n\n".join(
            super(_Paragraphs, self)._fill_text(part, width, indent) for part in text.split("\n\n")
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
        epilog=EXIT_HELP + "\n\n" + speeds.HELP,
        formatter_class=_Paragraphs,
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
    parser.add_argument(
        "--pdf",
        action="store_true",
        help="also write DIR/report.pdf, report.html printed by headless Chromium (needs "
        "chromium, chromium-browser or google-chrome on PATH)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fuzzytrack.reports.browser import require_chromium
    from fuzzytrack.reports.jsondoc import framed, json_text
    from fuzzytrack.reports.stability.report import build_report

    if args.pdf:
        require_chromium("--pdf")  # before any work
    config = config_from_args(args)
    warning = speeds.speed_warning(config.params.nu_R, config.params.nu_T, FASTER_TARGET)
    if warning:
        print(f"fuzzytrack report: {warning}", file=sys.stderr)
    report = build_report(config, Path(args.out), quick=args.quick, seed=args.seed, pdf=args.pdf)
    if args.json:
        body = {k: v for k, v in report.to_dict().items() if k != "sections"}
        print(json_text(framed("report", body | {"summary": report.summary}, report.files)))
    missing = report.not_computed
    print(
        final_line(report.files["report_html"], report.n_sections, missing, report.seconds),
        file=sys.stderr,
    )
    return PARTIAL if missing else 0


def final_line(html: Path, n_sections: int, missing: list[dict], seconds: float) -> str:
    """The report's last line on stderr: the file to open, what it holds, how long it took.

    ``fuzzytrack report: wrote out/report/report.html (12 sections computed, 0 not
    computed) in 71 s``; the sections not computed are named, with where to read why.

    Parameters
    ----------
    html : Path
        ``report.html``.
    n_sections : int
        Sections of the report, computed or not.
    missing : list of dict
        The sections not computed (``report.json``'s ``not_computed``).
    seconds : float
        The time the report took [s].

    Returns
    -------
    str
    """
    counts = f"{n_sections - len(missing)} sections computed, {len(missing)} not computed"
    if missing:
        keys = ", ".join(f["key"] for f in missing)
        counts += f": {keys}, see not_computed in report.json"
    return f"fuzzytrack report: wrote {html} ({counts}) in {seconds:.0f} s"
