"""Benchmark of ``fuzzytrack report``: quick and full, cold start, step by step.

Each run is a fresh ``python -m fuzzytrack.reports.cli.main report`` process (imports included),
timed from outside; the per-step timings come from the ``run`` field of the
``report.json`` it writes: the time each step took in the report's own process
(``timings_s``; ``*.prepare`` is the start of its work) and the time its work
took in a worker process (``worker_s``).  Targets: full under 60 s,
quick under 15 s on the 2-core machine.  The machine's speed varies from run to
run, so the quick report is run several times and the median is compared.
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from fuzzytrack.controller.lifetime import run_bound

#: Wall-time targets [s] on the 2-core machine.
TARGETS = {"quick": 15.0, "full": 60.0}


def time_report(quick: bool) -> dict:
    """Run the report once in a new process; wall time and the per-step timings."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        command = [
            sys.executable,
            "-m",
            "fuzzytrack",
            "report",
            "--out",
            str(out),
        ]
        if quick:
            command.append("--quick")
        started = time.perf_counter()
        run_bound(command, check=True, capture_output=True, text=True)
        wall = time.perf_counter() - started
        run = json.loads((out / "report.json").read_text())["run"]
    return {
        "wall_s": wall,
        "inside_s": run["total_s"],
        "steps_s": run["timings_s"],
        "workers_s": run.get("worker_s", {}),
    }


def time_mode(quick: bool, repeats: int) -> dict:
    """``repeats`` cold runs of one mode; the median run's step timings."""
    mode = "quick" if quick else "full"
    runs = [time_report(quick) for _ in range(repeats)]
    walls = [r["wall_s"] for r in runs]
    median = statistics.median(walls)
    typical = min(runs, key=lambda r: abs(r["wall_s"] - median))
    return {
        "mode": mode,
        "walls_s": walls,
        "median_s": median,
        "target_s": TARGETS[mode],
        "under_target": median < TARGETS[mode],
        "median_run": typical,
    }


def bench_report(quick_repeats: int = 5, full_repeats: int = 1) -> dict:
    """Both modes, quick first."""
    return {"runs": [time_mode(True, quick_repeats), time_mode(False, full_repeats)]}


def format_report_table(result: dict) -> str:
    """The runs as a table: wall times against the target, then the median run's steps."""
    lines = ["report benchmark (cold start, new process each)", ""]
    for run in result["runs"]:
        verdict = "under" if run["under_target"] else "OVER"
        walls = ", ".join(f"{w:.1f}" for w in run["walls_s"])
        lines.append(
            f"{run['mode']:<6} median {run['median_s']:6.1f} s ({verdict} the "
            f"{run['target_s']:g} s target); runs: {walls} s"
        )
        typical = run["median_run"]
        steps = sorted(typical["steps_s"].items(), key=lambda kv: -kv[1])
        lines.append(
            f"        in the report's process ({typical['inside_s']:.1f} s after start-up): "
            + ", ".join(f"{k} {v:.1f} s" for k, v in steps if v >= 0.05)
        )
        if typical["workers_s"]:
            work = sorted(typical["workers_s"].items(), key=lambda kv: -kv[1])
            lines.append(
                "        in worker processes: " + ", ".join(f"{k} {v:.1f} s" for k, v in work)
            )
    return "\n".join(lines)
