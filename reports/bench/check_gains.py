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
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fuzzytrack.controller.config import Config
from fuzzytrack.controller.lifetime import run_bound


def _timed(fn: Callable[[], Any]) -> tuple[Any, dict[str, float]]:
    wall, cpu = time.perf_counter(), time.process_time()
    value = fn()
    return value, {"wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu}


def bench_stages(config: Config, grid: tuple[int, int] = (201, 361), lam: float = 1.0) -> dict:
    """Time each analysis stage of ``check-gains`` in this process.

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
    from fuzzytrack.analysis.surface import gain_bounds as gb
    from fuzzytrack.analysis.surface import lyapunov_maps as lm
    from fuzzytrack.analysis.surface import sector
    from fuzzytrack.analysis.surface.gain import fit_gain, fit_residuals, gain_grid, zero_slope
    from fuzzytrack.analysis.surface.local import linearise, sampled_analysis
    from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface

    ctl, p = config.controller, config.params
    d, phi = default_grid(ctl, *grid)
    stages: dict[str, dict[str, float]] = {}
    surface, stages["surface"] = _timed(lambda: sample_surface(ctl, d, phi))
    slope, stages["zero_slope"] = _timed(lambda: zero_slope(ctl, d))
    k = gain_grid(surface, slope)
    _, stages["sector"] = _timed(lambda: sector.sector_check(surface, k, slope))
    _, stages["continuity"] = _timed(lambda: sector.continuity(ctl, surface))
    _, stages["fit"] = _timed(lambda: fit_residuals(fit_gain(surface, k), surface, k))
    keep = d > 0
    _, stages["gain_bounds"] = _timed(
        lambda: (
            gb.paper_condition(k[keep], d[keep], phi, p.nu_R, p.nu_T, lam),
            gb.corrected_condition(k[keep], d[keep], phi, p.d_s, p.b, p.nu_R, p.nu_T, lam),
        )
    )
    _, stages["vdot_maps"] = _timed(
        lambda: (lm.paper_vdot_map(surface, ctl, lam), lm.corrected_vdot_map(surface, ctl, lam))
    )
    _, stages["local"] = _timed(lambda: sampled_analysis(ctl, linearise(ctl)))
    n = int(d.size * phi.size)
    return {
        "grid": list(grid),
        "stages": stages,
        "total": {key: sum(s[key] for s in stages.values()) for key in ("wall", "cpu")},
        "evaluations": n,
        "us_per_evaluation": 1e6 * stages["surface"]["wall"] / n,
    }


def bench_command(
    grid: tuple[int, int] = (201, 361), args: tuple[str, ...] = (), repeat: int = 1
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
    config: Config | None = None, grid: tuple[int, int] = (201, 361), repeat: int = 1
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
