"""Benchmark of the control-surface analysis behind ``fuzzytrack check-gains`` (not a test).

:func:`bench_check_gains` times, in this process and one after the other, the
stages the command runs (CPU and wall time each), and then the command itself
end to end in a fresh interpreter (``python -m fuzzytrack check-gains --json``),
which is what a user waits for: imports, the sympy build of
:mod:`fuzzytrack.proofs.callables`, the engine on the grid, the checks, four figures.  The
target is under 10 s on the 201 x 361 grid with the default controller.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from fuzzytrack.analysis.surface.pipeline import DEFAULT_GRID, DEFAULT_LAMBDA, STAGES, check_gains
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.lifetime import run_bound


def bench_stages(
    config: Config, grid: tuple[int, int] = DEFAULT_GRID, lam: float = DEFAULT_LAMBDA
) -> dict:
    """Time each analysis stage of ``check-gains`` in this process.

    Runs :func:`fuzzytrack.analysis.surface.pipeline.check_gains` without overlap
    (``overlap=False``), timing each of its
    :data:`~fuzzytrack.analysis.surface.pipeline.STAGES`.

    Parameters
    ----------
    config : Config
        The controller (``Config.params`` gives the speeds).
    grid : (int, int)
        Nodes along d and phi.
    lam : float
        lambda of the Lyapunov candidates.

    Returns
    -------
    dict
        Per stage ``{"wall": s, "cpu": s}``; ``evaluations`` (engine points of the
        grid) and ``us_per_evaluation`` of the surface stage.
    """
    spent = {name: {"wall": 0.0, "cpu": 0.0} for name in STAGES}

    @contextmanager
    def timer(name: str) -> Iterator[None]:
        wall, cpu = time.perf_counter(), time.process_time()
        try:
            yield
        finally:
            spent[name]["wall"] += time.perf_counter() - wall
            spent[name]["cpu"] += time.process_time() - cpu

    check = check_gains(config, grid=grid, lam=lam, overlap=False, timer=timer)
    n = int(check.gains.surface.d.size * check.gains.surface.phi.size)
    return {
        "grid": list(grid),
        "stages": spent,
        "total": {key: sum(s[key] for s in spent.values()) for key in ("wall", "cpu")},
        "evaluations": n,
        "us_per_evaluation": 1e6 * spent["surface"]["wall"] / n,
    }


def bench_command(
    grid: tuple[int, int] = DEFAULT_GRID, args: tuple[str, ...] = (), repeat: int = 1
) -> dict:
    """Wall time of ``fuzzytrack check-gains --json`` in a fresh interpreter.

    Parameters
    ----------
    grid : (int, int)
        ``--grid``.
    args : tuple of str
        Further arguments (``("--fis", "model.fis")``).
    repeat : int
        Runs; the minimum and all times are reported.

    Returns
    -------
    dict
        ``seconds`` (list), ``min_seconds``, ``target_seconds`` (10), ``k_min`` and
        ``paper_fraction`` from the last run's JSON (a sanity check of the run).
    """
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable, "-m", "fuzzytrack", "check-gains", "--json",
            "--grid", str(grid[0]), str(grid[1]), "--out", str(Path(tmp) / "out"), *args,
        ]  # fmt: skip
        for _ in range(repeat):
            start = time.perf_counter()
            run = run_bound(cmd, capture_output=True, text=True, check=True)
            times.append(time.perf_counter() - start)
    doc = json.loads(run.stdout)
    return {
        "command": " ".join(["fuzzytrack", *cmd[3:]]),
        "seconds": times,
        "min_seconds": min(times),
        "target_seconds": 10.0,
        "k_min": doc["k_min"],
        "paper_fraction": doc["paper_condition"]["fraction"],
    }


def bench_check_gains(
    config: Config | None = None, grid: tuple[int, int] = DEFAULT_GRID, repeat: int = 1
) -> dict:
    """The stages in-process, then the command end to end (see the module docstring).

    Parameters
    ----------
    config : Config, optional
        Default: the shipped default configuration (the command is run on it too).
    grid : (int, int)
    repeat : int
        End-to-end runs.
    """
    from fuzzytrack.controller.config import default_config

    config = config or default_config()
    out = {"stages": bench_stages(config, grid), "command": bench_command(grid, repeat=repeat)}
    out["command"]["under_target"] = bool(out["command"]["min_seconds"] < 10.0)
    out["cpu_count"] = _cpu_count()
    return out


def _cpu_count() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def format_bench(result: dict) -> str:
    """A few lines for ``fuzzytrack bench``."""
    st, cmd = result["stages"], result["command"]
    lines = [
        f"check-gains on {st['grid'][0]} x {st['grid'][1]} nodes ({result['cpu_count']} CPUs):",
        f"  end to end: {cmd['min_seconds']:.2f} s (target < {cmd['target_seconds']:g} s: "
        f"{'met' if cmd['under_target'] else 'NOT met'})",
        f"  engine: {st['us_per_evaluation']:.2f} us per evaluation",
    ]
    lines += [
        f"  {name:<12} {t['wall']:6.2f} s wall, {t['cpu']:6.2f} s CPU"
        for name, t in st["stages"].items()
    ]
    lines.append(
        f"  stages total {st['total']['wall']:.2f} s wall, {st['total']['cpu']:.2f} s CPU "
        "(sequential, in-process, after the imports)"
    )
    return "\n".join(lines)
