"""Benchmark of the optimised and certified tiers (a benchmark, not a test).

:func:`bench_regions` times, on one configuration and its default domain
(:func:`fuzzytrack.analysis.regions.levels.default_domain`), the steps of the two tiers as
``fuzzytrack region`` runs them:

* the one-time sympy derivation of the Lyapunov derivatives (:mod:`proofs`,
  cached for the rest of the process; reported separately);
* the engine's first call (the compiled kernel loads its machine code once per
  process; reported separately, as ``fuzzytrack bench --only engine`` does);
* the exact-engine surface on the region grid and the surrogate;
* the **optimised tier**: surface + surrogate + lambda search + the polished
  levels and the worst-case search at the winning lambda (target: under 10 s);
* the **certified tier**: the optimised tier (it supplies lambda and the level
  window) + the interval branch and bound (target: under 1 s on the default, and
  the branch and bound alone, ``find_region``'s ``timings["certified"]``, too).

Everything runs under ``use_kernel(kernel)`` (default ``"auto"``, as ``fuzzytrack
region`` and ``report`` run: the compiled engine kernel where numba is installed);
the result names the engine path taken.  ``FUZZYTRACK_KERNEL=numpy fuzzytrack bench``
times the numpy path.

:func:`format_regions_table` prints the result as a small table.
"""

from __future__ import annotations

import time

import numpy as np
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.levels import default_domain
from fuzzytrack.analysis.regions.surrogate import build_surrogate, region_grid
from fuzzytrack.analysis.regions.tiers import certified_region, optimised_region, search
from fuzzytrack.analysis.surface.sampling import sample_surface
from fuzzytrack.controller.kernel import choose_kernel, use_kernel
from fuzzytrack.controller.tracking import TrackingController

#: The performance targets of the region analysis [s].
TARGETS = {"optimised": 10.0, "certified": 1.0, "branch_and_bound": 1.0}


def bench_regions(
    controller: TrackingController, disturbance: str = "box", seed: int = 0, kernel: str = "auto"
) -> dict:
    """Time the optimised and certified tiers on ``controller`` and its default domain.

    Parameters
    ----------
    controller : TrackingController
    disturbance : str
        The target model of the candidate (``"box"`` or ``"disc"``).
    seed : int
        Seed of the optimised tier's multi-start.
    kernel : {"auto", "numpy", "compiled"}
        The engine path (:func:`fuzzytrack.controller.kernel.use_kernel`).

    Returns
    -------
    dict
        ``derivation_seconds`` (one-time, proofs), ``first_call_seconds`` (one-time, the
        engine's first evaluation), ``steps`` (seconds per step),
        ``optimised_seconds`` and ``certified_seconds`` (sums of their steps),
        ``targets``, ``kernel`` (the engine path taken: ``"compiled"`` or ``"numpy"``),
        ``lambda``, the levels of each tier and the branch-and-bound
        statistics (``boxes_evaluated``, of which ``boxes_enclosed`` afresh, the
        ``boxes_skipped`` that could not change the levels, ``generations``,
        ``boxes_per_second``).
    """
    with use_kernel(kernel):
        return _bench_regions(controller, disturbance, seed)


def _bench_regions(controller: TrackingController, disturbance: str, seed: int) -> dict:
    """:func:`bench_regions` inside its kernel block."""
    steps: dict[str, float] = {}

    def timed(name: str, fn):
        start = time.perf_counter()
        out = fn()
        steps[name] = time.perf_counter() - start
        return out

    base = Candidate("corrected", 1.0, controller.params, disturbance)
    timed("derivation", lambda: base.vdot(np.array([controller.params.d_s]), 0.1, 0.0))
    d_s = np.array([controller.params.d_s])
    timed("first_call", lambda: controller.values(d_s, np.array([0.1])))
    domain = default_domain(controller)
    surface = timed(
        "surface", lambda: sample_surface(controller, *region_grid(controller, domain))
    )
    surrogate = timed("surrogate", lambda: build_surrogate(controller, surface))
    found = timed("lambda_search", lambda: search("optimised", base, domain, surface, surrogate))
    lam = found.best_bound if found.best_bound is not None else 1.0
    cand = base.with_lam(lam)
    opt = timed(
        "optimised_levels",
        lambda: optimised_region(controller, surrogate, cand, domain, seed=seed),
    )
    cert_result, cert = timed(
        "branch_and_bound", lambda: certified_region(controller, cand, domain, hint=opt.levels)
    )
    optimised = sum(
        steps[k] for k in ("surface", "surrogate", "lambda_search", "optimised_levels")
    )
    stats = cert.stats
    return {
        "derivation_seconds": steps["derivation"],
        "first_call_seconds": steps["first_call"],
        "steps": steps,
        "optimised_seconds": optimised,
        "certified_seconds": optimised + steps["branch_and_bound"],
        "targets": TARGETS,
        "kernel": choose_kernel(controller.fis, None, None),
        "disturbance": disturbance,
        "lambda": lam,
        "optimised": {
            "ultimate_bound": opt.levels.ultimate_bound,
            "roa_level": opt.levels.roa_level,
        },
        "certified": {
            "ultimate_bound": cert_result.levels.ultimate_bound,
            "roa_level": cert_result.levels.roa_level,
            "boxes_evaluated": stats["boxes_evaluated"],
            "boxes_enclosed": stats["boxes_enclosed"],
            "boxes_skipped": stats["boxes_skipped"],
            "generations": stats["generations"],
            "boxes_per_second": stats["boxes_evaluated"] / max(stats["seconds"], 1e-9),
            "undecided_boxes": int(cert.mask("undecided").sum()),
        },
    }


def format_regions_table(result: dict) -> str:
    """The timings of :func:`bench_regions` as a Markdown table."""
    rows = [
        ("derivation (proofs, once per process)", result["derivation_seconds"], None),
        ("the engine's first call (once per process)", result["first_call_seconds"], None),
        ("optimised tier", result["optimised_seconds"], result["targets"]["optimised"]),
        ("certified tier", result["certified_seconds"], result["targets"]["certified"]),
    ]
    lines = ["| step | seconds | target |", "|---|---|---|"]
    for name, secs, target in rows:
        lines.append(f"| {name} | {secs:.2f} | {'-' if target is None else f'< {target:g}'} |")
    for name, secs in result["steps"].items():
        if name not in ("derivation", "first_call"):
            target = result["targets"].get(name)
            lines.append(
                f"| &nbsp; {name} | {secs:.2f} | {'' if target is None else f'< {target:g}'} |"
            )
    c = result["certified"]
    lines.append(
        f"\nengine: {result['kernel']}; lambda = {result['lambda']:.4g}; "
        f"branch and bound: {c['boxes_evaluated']} boxes "
        f"({c['boxes_enclosed']} enclosed, {c['boxes_skipped']} skipped) in "
        f"{c['generations']} generations ({c['boxes_per_second']:.0f} boxes/s), "
        f"{c['undecided_boxes']} undecided"
    )
    return "\n".join(lines) + "\n"
