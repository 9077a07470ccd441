"""``fuzzytrack sweep``: a parameter sweep, locally or on a Dask cluster.

Reads a sweep specification (:mod:`fuzzytrack.analysis.sweeps.spec`), computes every point
that ``--out`` (default ``out/sweep``) has no row for, on local processes or,
with ``--scheduler tcp://HOST:PORT``, on a running Dask cluster (one code path,
:mod:`fuzzytrack.analysis.sweeps.runner`), and writes to ``--out``:

* ``rows.jsonl``: one JSON row per point, appended as points finish (resume state);
* ``table.csv``: the tidy table, one row per point, in grid order;
* ``figures/*.png``: heat maps over two parameters, the safe-distance
  violation rate against noise, the ultimate bound against ``nu_T`` (region or
  gain task), and ``question.png``, the answer
  (:func:`fuzzytrack.reports.plots.sweep.sweep_figures`);
* ``summary.json``: the document ``--json`` prints (counts, timing, the answer
  of the spec's ``[question]``, the paths).

The folder is the sweep's alone while it runs: a second sweep on it is
refused, naming the process that holds it (:func:`fuzzytrack.reports.output.lock_folder`).

Exit status 0 when every point has a row (failed points included: their
errors are results), 1 when the executor lost points (run the command again
to compute them), 2 on a bad spec or option.
"""

from __future__ import annotations

import argparse
import sys

from fuzzytrack.analysis import speeds

SUMMARY_FILE = "summary.json"
FIGURES = "figures"


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "sweep",
        help="run a parameter sweep (local processes or a Dask cluster)",
        description=(
            "Run the sweep SPEC.toml: every point of its parameter grid as an independent, "
            "deterministic task, on local processes or an existing Dask cluster. Results are "
            "written as they arrive; a re-run skips the points already computed."
        ),
        epilog=speeds.HELP,
    )
    parser.add_argument(
        "spec", metavar="SPEC.toml",
        help="the sweep specification: a file, or the name of a shipped one (speed_noise)",
    )  # fmt: skip
    parser.add_argument(
        "--out", metavar="DIR", default="out/sweep", help="output folder (default: out/sweep)"
    )
    parser.add_argument(
        "--scheduler", metavar="ADDRESS",
        help=(
            "a running Dask scheduler you trust (Dask unpickles what it sends), tcp://HOST:PORT "
            "(default: local processes)"
        ),
    )  # fmt: skip
    parser.add_argument(
        "--workers", type=int, metavar="N",
        help="local worker processes (default: the number of CPUs; at most 4 per CPU)",
    )  # fmt: skip
    parser.add_argument(
        "--json", action="store_true", help="print the summary as one JSON document"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fuzzytrack.analysis.sweeps.pipeline import run_sweep
    from fuzzytrack.reports.jsondoc import json_document, json_text
    from fuzzytrack.reports.output import write_text
    from fuzzytrack.reports.plots.figures import figure_files
    from fuzzytrack.reports.plots.sweep import sweep_figures
    from fuzzytrack.reports.progress import progress_printer

    progress = progress_printer("sweep", estimate=False)  # its lines carry their ETA
    try:
        result = run_sweep(
            args.spec, args.out, workers=args.workers, scheduler=args.scheduler,
            progress=progress,
        )  # fmt: skip
    finally:
        progress.clear()
    summary, out = result.summary, result.out
    if result.faster:
        first = result.faster[0]
        consequence = (
            f"{len(result.faster)} of {len(result.points)} points have nu_T >= nu_R (this is "
            "the first); they are computed, and their rows say which results do not apply"
        )
        warning = speeds.speed_warning(first["nu_R"], first["nu_T"], consequence)
        print(f"fuzzytrack sweep: {warning}", file=sys.stderr)
    figures = sweep_figures(result.spec, result.points, result.rows, result.answer, out / FIGURES)
    files = {
        "summary_json": out / SUMMARY_FILE,
        "table_csv": summary["table_csv"],
        "rows_jsonl": summary["rows_jsonl"],
        **figure_files(figures),
    }
    document = json_document("sweep", {"spec": str(args.spec), **result.to_dict()}, files=files)
    text = json_text(document)
    write_text(out / SUMMARY_FILE, text + "\n")
    if args.json:
        print(text)
    else:
        print(
            f"{result.spec.title}: {summary['points']} points, {summary['computed']} computed "
            f"now, {summary['skipped']} already there, {summary['failed']} failed, "
            f"{summary['lost']} lost"
        )
        if result.answer is not None:
            print(f"answer: {result.answer['statement']}")
        for f in [summary["table_csv"], summary["rows_jsonl"], *map(str, figures)]:
            print(f"  {f}")
    if result.lost:
        first = summary["lost_errors"][0]["error"]
        print(
            f"fuzzytrack sweep: {result.lost} points were not computed (executor failure, "
            f"first: {first}); run the same command again to compute them",
            file=sys.stderr,
        )
        return 1
    return 0
