"""Benchmark of the batch simulator: robot-steps per second (a benchmark, not a test).

:func:`bench_simulation` times a Monte Carlo of ``n_starts`` random starts
tracking the circle of scenario 1 for ``duration`` seconds at the
configuration's sampling period (by default 1,000 starts x 60 s at
T = 0.05 s: 1.2 million robot-steps), with the exact fuzzy engine and with
the sampled-surface fast path (:mod:`fuzzytrack.analysis.simulation.lookup`), and reports the
fast path's interpolation error against the exact engine and how far its
trajectories drift from the exact ones.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from fuzzytrack.analysis.simulation.lookup import SampledSurface, interpolation_error
from fuzzytrack.analysis.simulation.scenarios import build_scenario
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.controller.tracking import TrackingController


def bench_simulation(
    controller: TrackingController,
    n_starts: int = 1000,
    duration: float = 60.0,
    seed: int = 0,
    exact: bool = True,
    progress: Callable[[float, str], None] | None = None,
    d_step: float = 0.1,
    phi_step_deg: float = 1.0,
) -> dict:
    """Time the batch simulator on the circle scenario.

    Parameters
    ----------
    controller : TrackingController
        The fuzzy controller (its ``params.T`` is the sampling period).
    n_starts : int
        Batch size (4 named starts, the rest random).
    duration : float
        Horizon [s].
    seed : int
        Seed of the random starts.
    exact : bool
        Also time the exact engine (the slow part); the fast path always runs.
    progress : callable, optional
        ``progress(fraction, message)`` of each simulation
        (:func:`fuzzytrack.reports.progress.progress_printer`); None: quiet.
    d_step, phi_step_deg : float
        Grid of the fast path [m, deg]
        (:meth:`fuzzytrack.analysis.simulation.lookup.SampledSurface.build`).

    Returns
    -------
    dict
        ``robot_steps``; per engine (``"exact"``, ``"lookup"``) the wall time
        ``seconds`` and ``robot_steps_per_second``; ``lookup_build_seconds``;
        ``lookup_interpolation_error``
        (:func:`fuzzytrack.analysis.simulation.lookup.interpolation_error`,
        rad/s); with ``exact``, ``lookup_vs_exact_final_distance`` (max and
        median over the runs of ``|d_lookup - d_exact|`` at the end [m]).
    """
    scenario = build_scenario("circle", controller.params, n_starts, seed, duration)
    steps = None
    out: dict = {"n_starts": n_starts, "duration": duration, "T": controller.params.T}

    def timed(ctl) -> tuple[float, np.ndarray]:
        nonlocal steps
        start = time.perf_counter()
        result = simulate(ctl, scenario.target, scenario.starts, duration, progress=progress)
        seconds = time.perf_counter() - start
        steps = result.n_steps * result.n_runs
        return seconds, result.d[-1]

    start = time.perf_counter()
    surface = SampledSurface.build(controller, d_step, phi_step_deg)
    out["lookup_build_seconds"] = time.perf_counter() - start
    out["lookup_grid"] = list(surface.table.shape)
    out["lookup_interpolation_error"] = interpolation_error(surface)
    seconds, d_lookup = timed(surface)
    out["lookup"] = {"seconds": seconds, "robot_steps_per_second": steps / seconds}
    if exact:
        seconds, d_exact = timed(controller)
        out["exact"] = {"seconds": seconds, "robot_steps_per_second": steps / seconds}
        gap = np.abs(d_lookup - d_exact)
        out["lookup_vs_exact_final_distance"] = {
            "max": float(gap.max()),
            "median": float(np.median(gap)),
        }
    out["robot_steps"] = steps
    return out
