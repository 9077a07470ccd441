"""Benchmark of ``fuzzytrack report``: quick and full, cold start, step by step.

Each run is a fresh ``python -m reports.cli report`` process (imports included),
timed from outside; the per-step timings come from the ``run`` field of the
``report.json`` it writes.  Targets (issue 7): full under 60 s, quick under 15 s
on the 2-core machine.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Wall-time targets [s] on the 2-core machine.
TARGETS = {"quick": 15.0, "full": 60.0}


def time_report(quick: bool) -> dict:
    """Run the report once in a new process; wall time and the per-step timings."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        command = [sys.executable, "-m", "reports.cli", "report", "--out", str(out)]
        if quick:
            command.append("--quick")
        started = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, text=True)
        wall = time.perf_counter() - started
        run = json.loads((out / "report.json").read_text())["run"]
    mode = "quick" if quick else "full"
    return {
        "mode": mode,
        "wall_s": wall,
        "target_s": TARGETS[mode],
        "under_target": wall < TARGETS[mode],
        "steps_s": run["timings_s"],
    }


def bench_report() -> dict:
    """Both modes, quick first."""
    return {"runs": [time_report(True), time_report(False)]}


def format_report_table(result: dict) -> str:
    """The runs as a table: wall time against the target, then the slowest steps."""
    lines = ["report benchmark (cold start, new process each)", ""]
    for run in result["runs"]:
        verdict = "under" if run["under_target"] else "OVER"
        lines.append(
            f"{run['mode']:<6} {run['wall_s']:7.1f} s  "
            f"({verdict} the {run['target_s']:g} s target)"
        )
        steps = sorted(run["steps_s"].items(), key=lambda kv: -kv[1])
        lines.append("        " + ", ".join(f"{k} {v:.1f} s" for k, v in steps if v >= 0.05))
    return "\n".join(lines)
