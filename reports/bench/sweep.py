"""Benchmark of sweeps (not a test): points per second, the speed-up, the sweep's own overhead.

Run ``python -m fuzzytrack.reports.bench.sweep`` (options: ``--points``, ``--starts``,
``--duration``, ``--engine``, ``--workers``); it prints one JSON document:

* ``work_per_point_s``: one point's simulation in this process (no executor);
* ``runs``: the whole sweep on local processes
(:func:`fuzzytrack.analysis.sweeps.runner.open_executor`)
  with each worker count, wall time from submitting the first point to the
  table written (worker start-up included), points per second, and the
  speed-up over the first worker count;
* ``overhead``: the same sweep with a no-op task (:func:`noop_point`), which
  costs everything the sweep adds to a point (pickling the spec and point,
  inter-process transfer, the JSON line and its fsync, progress, the table):
  ``per_point_s`` on a warm pool, its fraction of ``work_per_point_s``, and
  ``startup_s``, the once-per-sweep start of the worker processes.

The grid is ``nu_T_ratio`` x ``noise`` (as square as ``--points`` allows),
scenario 1 (circle) with ``--starts`` starts and the exact engine by default.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import tempfile
import time
from concurrent.futures import Executor
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from fuzzytrack.analysis.sweeps.runner import Evaluate, open_executor, run_points
from fuzzytrack.analysis.sweeps.spec import Point, SweepSpec, parse_spec
from fuzzytrack.analysis.sweeps.tasks import evaluate_point


def bench_spec(
    n_points: int = 100,
    starts: int = 100,
    duration: float | None = None,
    engine: str = "exact",
    scenario: str = "circle",
) -> SweepSpec:
    """A ``nu_T_ratio`` x ``noise`` simulation sweep of ``n_points`` points.

    Parameters
    ----------
    n_points : int
        Points of the grid: ``a x b`` with ``a = ceil(sqrt(n_points))``, ``b = n_points / a``
        (``n_points`` must factor so).
    starts : int
        Starts per point (one noise realisation each).
    duration : float, optional
        Horizon [s]; default the scenario's.
    engine : {"exact", "lookup"}
    scenario : str
    """
    a = math.ceil(math.sqrt(n_points))
    while n_points % a:
        a += 1
    simulate: dict[str, Any] = {"scenario": scenario, "starts": starts, "engine": engine}
    if duration is not None:
        simulate["duration"] = duration
    data = {
        "sweep": {"name": "bench", "seed": 0},
        "parameters": {
            "nu_T_ratio": {"linspace": [0.1, 0.9, a]},
            "noise": {"linspace": [0.0, 0.5, n_points // a]},
        },
        "simulate": simulate,
    }
    return parse_spec(data, "bench")


def noop_point(spec: SweepSpec, point: Point) -> dict[str, Any]:
    """A row with no computation: what the sweep machinery alone costs per point."""
    return {
        "point_id": point.point_id, "params": point.params, "seed": point.seed,
        "status": "ok", "error": None, "warnings": [],
    }  # fmt: skip


def _run(spec: SweepSpec, executor: Executor, evaluate: Evaluate) -> float:
    """Wall time [s] of ``spec`` on ``executor`` into a fresh folder."""
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        summary = run_points(spec, Path(folder), executor, evaluate=evaluate, progress=False)
        elapsed = time.perf_counter() - start
    if summary["computed"] != summary["points"]:
        raise RuntimeError(f"the benchmark sweep did not complete: {summary}")
    return elapsed


def time_sweep(spec: SweepSpec, workers: int) -> dict[str, Any]:
    """Run ``spec`` on ``workers`` fresh local processes; wall time (start-up included) and rate.

    Returns
    -------
    dict
        ``workers``, ``points``, ``elapsed_s``, ``points_per_second``;
        ``worker_cpu_s``, the CPU time the workers got, and ``cpu_share``, that
        over ``elapsed_s * workers`` (1: every worker had a core to itself); and
        the machine's 1-minute load average before and after.  On a shared
        machine (other processes, or a hypervisor's steal time) the speed-up is
        bounded by the CPU the workers get: read it with ``cpu_share``.
    """
    load = os.getloadavg()[0]
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    with open_executor(None, workers) as executor:
        _run(spec, executor, evaluate_point)
    elapsed = time.perf_counter() - start
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    worker_cpu = (used.ru_utime - cpu.ru_utime) + (used.ru_stime - cpu.ru_stime)
    return {
        "workers": workers,
        "points": spec.n_points,
        "elapsed_s": elapsed,
        "points_per_second": spec.n_points / elapsed,
        "worker_cpu_s": worker_cpu,
        "cpu_share": worker_cpu / (elapsed * workers),
        "load_average_1min": [load, os.getloadavg()[0]],
    }


def time_overhead(spec: SweepSpec, workers: int) -> dict[str, float]:
    """The sweep's own cost per point: :func:`noop_point` over ``spec`` on a warm pool.

    Returns
    -------
    dict
        ``startup_s``: a one-point no-op sweep on fresh processes (pool start,
        imports); ``per_point_s``: the whole no-op sweep on the now warm pool,
        divided by its points.
    """
    first, second = spec.parameters
    one = replace(
        spec,
        parameters=(
            replace(first, values=first.values[:1]),
            replace(second, values=second.values[:1]),
        ),
    )
    start = time.perf_counter()
    with open_executor(None, workers) as executor:
        _run(one, executor, noop_point)
        startup = time.perf_counter() - start
        per_point = _run(spec, executor, noop_point) / spec.n_points
    return {"startup_s": startup, "per_point_s": per_point}


def time_point(spec: SweepSpec, repeat: int = 3) -> float:
    """Median wall time [s] of :func:`evaluate_point` in this process over ``repeat`` points."""
    points = spec.points()
    times = []
    for point in points[:: max(1, len(points) // repeat)][:repeat]:
        start = time.perf_counter()
        evaluate_point(spec, point)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def bench_sweep(
    n_points: int = 100,
    starts: int = 100,
    workers: tuple[int, ...] = (1, 2),
    duration: float | None = None,
    engine: str = "exact",
) -> dict[str, Any]:
    """Points per second of a simulation sweep per worker count, and the sweep's overhead.

    Parameters
    ----------
    n_points, starts, duration, engine
        The sweep (:func:`bench_spec`).
    workers : tuple of int
        Local worker counts to time; the speed-up is against the first.

    Returns
    -------
    dict
        See the module docstring.
    """
    spec = bench_spec(n_points, starts, duration, engine)
    work = time_point(spec)
    runs = [time_sweep(spec, w) for w in workers]
    for run in runs:
        run["speedup"] = run["points_per_second"] / runs[0]["points_per_second"]
    overhead = time_overhead(spec, workers[0])
    return {
        "sweep": {
            "points": spec.n_points,
            "grid": {p.name: [p.values[0], p.values[-1], len(p.values)] for p in spec.parameters},
            "scenario": spec.simulate.scenario,
            "starts": starts,
            "duration_s": duration,
            "engine": engine,
        },
        "work_per_point_s": work,
        "runs": runs,
        "overhead": {
            "workers": workers[0],
            **overhead,
            "per_point_fraction_of_work": overhead["per_point_s"] / work,
        },
    }


def main(argv: list[str] | None = None) -> None:
    """Command line: print :func:`bench_sweep` as JSON."""
    parser = argparse.ArgumentParser(
        prog="python -m fuzzytrack.reports.bench.sweep", description=__doc__
    )
    parser.add_argument("--points", type=int, default=100)
    parser.add_argument("--starts", type=int, default=100)
    parser.add_argument("--duration", type=float, help="horizon [s] (default: the scenario's)")
    parser.add_argument("--engine", choices=("exact", "lookup"), default="exact")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args(argv)
    result = bench_sweep(args.points, args.starts, tuple(args.workers), args.duration, args.engine)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
