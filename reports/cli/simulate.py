"""``fuzzytrack simulate``: the paper's scenarios in closed loop, with baselines and metrics.

Runs one scenario (:mod:`fuzzytrack.analysis.simulation.scenarios`) from its named starts (far,
near,
behind, facing away) and, with ``--starts N > 4``, random ones; writes to
``--out`` (default ``out/simulate``):

* ``<tag>_<controller>_xy.png``: trajectories, start markers, safe-distance
  circles at a few instants (Figures 7, 9-12, 14);
* ``<tag>_<controller>_time.png``: d, phi, V, Omega against time (Figure 8);
* ``<tag>_<controller>_noise.png`` with ``--noise``: true and measured inputs
  (Figure 13);
* ``<tag>_compare.png`` and ``<tag>_compare.md`` with ``--controller all``:
  the three controllers on the same starts and noise;
* ``<tag>_<controller>.gif`` with ``--animate``: one run;
* ``<tag>.json``: the document ``--json`` prints.

``<tag>`` is the scenario name, with ``_noise<percent>`` when noise is on.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from fuzzytrack.analysis import speeds

#: Kept equal to fuzzytrack.analysis.simulation.scenarios.SCENARIOS (a test checks), so --help
#: needs no numpy.
SCENARIO_CHOICES = ("stationary", "circle", "sudden", "spiral")
#: Kept equal to fuzzytrack.analysis.simulation.baselines.CONTROLLERS (a test checks).
CONTROLLER_CHOICES = ("fuzzy", "proportional", "aicardi")

#: Columns of the comparison table: (metric, statistic, header, scale).
COMPARE_COLUMNS = (
    ("final_distance_error", "mean", "final abs(d-d_s) [m]", 1.0),
    ("rms_distance_error", "mean", "RMS abs(d-d_s) [m]", 1.0),
    ("mean_distance_offset", "mean", "offset d-d_s [m]", 1.0),
    ("settling_time_steady", "median", "settling to steady [s] (settled/runs)", 1.0),
    ("min_distance", "min_outside", "min d, starts outside d_s [m]", 1.0),
    ("safe_distance_violated", "fraction", "violated [%]", 100.0),
    ("violation_depth", "max", "violation depth [m]", 1.0),
    ("violation_time", "mean", "violation time [s]", 1.0),
    ("steady_state_abs_phi", "mean", "steady abs(phi) [deg]", 57.29577951308232),
    ("effort_omega", "mean", "int abs(Omega) [rad]", 1.0),
    ("effort_wheels", "mean", "int wheel speeds [rad]", 1.0),
    ("time_saturated", "mean", "wheel-saturated [s]", 1.0),
)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "simulate",
        help="simulate the paper's scenarios in closed loop (plots, metrics, baselines)",
        description=(
            "Simulate a scenario of the paper (stationary target, circle = scenario 1, "
            "sudden heading changes = scenario 2, expanding spiral = scenario 3) from the "
            "paper's kinds of starts, with the fuzzy controller and/or the baselines, and "
            "write trajectory and time-history plots and the metrics."
        ),
        epilog=speeds.HELP,
    )
    parser.add_argument("--scenario", required=True, choices=SCENARIO_CHOICES)
    parser.add_argument(
        "--noise",
        type=float,
        default=0.0,
        metavar="FRACTION",
        help="measurement noise amplitude as a fraction of the true d and phi (0.5 = 50%%)",
    )
    parser.add_argument(
        "--starts",
        type=int,
        default=4,
        metavar="N",
        help="number of starts: far, near, behind, facing away, then random ones (4)",
    )
    parser.add_argument(
        "--controller",
        default="fuzzy",
        choices=(*CONTROLLER_CHOICES, "all"),
        help="fuzzy (the paper's), proportional (Remark 3: Omega = k phi), aicardi "
        "(Aicardi et al. 1995), or all three on the same runs (default: fuzzy)",
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument(
        "--config", metavar="FILE", help="a fuzzytrack TOML configuration (or a .fis file)"
    )
    source.add_argument("--fis", metavar="FILE", help="a two-input MATLAB .fis as the fuzzy part")
    parser.add_argument(
        "--out", metavar="DIR", default="out/simulate", help="output folder (out/simulate)"
    )
    parser.add_argument("--json", action="store_true", help="print the metrics as one JSON")
    parser.add_argument("--animate", action="store_true", help="also write a GIF of one run")
    parser.add_argument("--seed", type=int, default=0, help="seed of random starts and noise (0)")
    parser.add_argument(
        "--duration", type=float, metavar="SECONDS", help="horizon (default: the scenario's)"
    )
    parser.add_argument(
        "--integrator",
        choices=("euler", "rk4"),
        default="euler",
        help="plant integration: the paper's Euler map (20) or RK4 (default: euler)",
    )
    parser.add_argument(
        "--gain",
        type=float,
        metavar="K",
        help="gain k [1/s] of the baselines (default: least-squares fit to the fuzzy surface)",
    )
    parser.add_argument(
        "--lookup",
        action="store_true",
        help="fast path: interpolate a precomputed fuzzy surface instead of the exact engine",
    )
    parser.set_defaults(func=run)


def _config(args: argparse.Namespace):
    from fuzzytrack.controller.config import resolve_config

    if args.config and args.config.lower().endswith(".fis"):
        return resolve_config(None, args.config)
    return resolve_config(args.config, args.fis)


def _check_size(args: argparse.Namespace, params, n_controllers: int) -> None:
    """Refuse a batch over :data:`fuzzytrack.analysis.limits.MAX_ROBOT_STEPS`, before the starts
    are drawn.

    A horizon or a number of starts that is invalid in itself is left to the scenario,
    which names the reason.
    """
    import math

    from fuzzytrack.analysis.limits import check_robot_steps
    from fuzzytrack.analysis.simulation.scenarios import build_scenario

    if args.duration is None:
        horizon = build_scenario(args.scenario, params, 1).duration
    else:
        horizon = args.duration
    if args.starts < 1 or not (math.isfinite(horizon) and horizon > 0):
        return
    plural = "s" if n_controllers > 1 else ""
    check_robot_steps(
        args.starts * n_controllers,
        horizon,
        params.T,
        f"--starts {args.starts} x {n_controllers} controller{plural}",
        "fewer --starts, a shorter --duration, or a larger tracking.T in --config",
    )


def _warn(messages: list[str], faster_target: str | None) -> None:
    """The failed conditions on stderr: the ``nu_T >= nu_R`` line as it is, others loudly."""
    for message in messages:
        if message == faster_target:
            print(f"fuzzytrack simulate: {message}", file=sys.stderr)
            continue
        bar = "!" * 78
        print(f"{bar}\nfuzzytrack simulate: WARNING: {message}\n{bar}", file=sys.stderr)


def compare_rows(aggregates: dict) -> list[dict]:
    """One row per controller with the statistics of :data:`COMPARE_COLUMNS`."""
    rows = []
    for name, agg in aggregates.items():
        row = {"controller": name, "n_runs": agg["n_runs"]}
        for metric, stat, _, _ in COMPARE_COLUMNS:
            row[f"{stat}_{metric}"] = agg[metric].get(stat)
            if metric.startswith("settling"):
                row[f"n_finite_{metric}"] = agg[metric]["n_finite"]
        rows.append(row)
    return rows


def compare_cells(row: dict) -> list[str]:
    """The cells of one comparison row, in :data:`COMPARE_COLUMNS` order (``-`` if missing)."""
    cells = []
    for metric, stat, _, scale in COMPARE_COLUMNS:
        value = row[f"{stat}_{metric}"]
        cell = "-" if value is None else f"{scale * value:.3g}"
        if metric.startswith("settling"):
            cell += f" ({row[f'n_finite_{metric}']}/{row['n_runs']})"
        cells.append(cell)
    return cells


def compare_markdown(rows: list[dict], caption: str) -> str:
    """The comparison as a Markdown table (``-`` for a value that does not exist)."""
    header = ["controller", *[h for _, _, h, _ in COMPARE_COLUMNS]]
    lines = [caption, "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join([row["controller"], *compare_cells(row)]) + " |")
    return "\n".join(lines) + "\n"


def aggregate_runs(metrics: dict) -> dict:
    """:func:`fuzzytrack.analysis.simulation.metrics.aggregate` plus the smallest distance of the
    runs that
    started outside the safe distance (``min_outside``; None if none did)."""
    from fuzzytrack.analysis.simulation.metrics import aggregate

    agg = aggregate(metrics)
    outside = metrics["min_distance"][~metrics["started_inside"]]
    agg["min_distance"]["min_outside"] = float(outside.min()) if outside.size else None
    return agg


def run(args: argparse.Namespace) -> int:
    import json
    import warnings

    import numpy as np
    from fuzzytrack.analysis.simulation.baselines import make_controllers
    from fuzzytrack.analysis.simulation.metrics import MetricOptions, records
    from fuzzytrack.analysis.simulation.scenarios import build_scenario, run_scenario
    from fuzzytrack.analysis.simulation.sensing import NoiseModel
    from fuzzytrack.analysis.simulation.simulate import FASTER_TARGET
    from fuzzytrack.reports.output import atomic_write, claim_folder, write_text
    from fuzzytrack.reports.plots import simulation as plots

    config = _config(args)
    params = config.params
    names = CONTROLLER_CHOICES if args.controller == "all" else (args.controller,)
    _check_size(args, params, len(names))
    scenario = build_scenario(args.scenario, params, args.starts, args.seed, args.duration)
    noise = NoiseModel.relative(args.noise)
    controllers = make_controllers(config.controller, names, args.gain, args.lookup)
    options = MetricOptions(window=scenario.window)
    out = claim_folder(args.out, "simulate")

    started = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        runs = run_scenario(
            scenario,
            controllers,
            noise=noise,
            seed=args.seed,
            method=args.integrator,
            options=options,
        )
    elapsed = time.perf_counter() - started
    failed = list(dict.fromkeys(str(w.message) for w in caught))
    _warn(failed, speeds.speed_warning(params.nu_R, params.nu_T, FASTER_TARGET))

    tag = args.scenario + (f"_noise{round(100 * args.noise)}" if args.noise > 0 else "")
    noise_text = f", noise {100 * args.noise:.0f} %" if args.noise > 0 else ""
    files: list[Path] = []
    for name, sr in runs.items():
        title = f"{scenario.title} - {name} controller{noise_text}"
        files.append(
            plots.plot_xy(sr.result, scenario.labels, title, out / f"{tag}_{name}_xy.png")
        )
        files.append(
            plots.plot_time_histories(
                sr.result, scenario.labels, title, out / f"{tag}_{name}_time.png"
            )
        )
        if args.noise > 0:
            files.append(
                plots.plot_noise(
                    sr.result, 0, scenario.labels[0], title, out / f"{tag}_{name}_noise.png"
                )
            )
    if len(runs) > 1:
        results = {name: sr.result for name, sr in runs.items()}
        title = f"{scenario.title}: controllers on the same starts{noise_text}"
        files.append(
            plots.plot_compare(results, scenario.labels, title, out / f"{tag}_compare.png")
        )
    if args.animate:
        name, sr = next(iter(runs.items()))
        title = f"{scenario.title} - {name}{noise_text}"
        files.append(
            atomic_write(
                out / f"{tag}_{name}.gif",
                lambda tmp: plots.animate(sr.result, 0, scenario.labels[0], title, tmp),
            )
        )

    run_records = []
    for name, sr in runs.items():
        for i, rec in enumerate(records(sr.metrics)):
            x0, y0, theta0 = scenario.starts[i]
            start = {"start": i, "label": scenario.labels[i], "x0": x0, "y0": y0, "theta0": theta0}
            run_records.append({"controller": name, **start, **rec})
    aggregates = {name: aggregate_runs(sr.metrics) for name, sr in runs.items()}
    rows = compare_rows(aggregates)
    caption = (
        f"{scenario.title} ({scenario.paper}), {scenario.starts.shape[0]} starts, "
        f"{scenario.duration:g} s{noise_text}; steady state = t >= {scenario.window:g} s"
    )
    table = compare_markdown(rows, caption)
    if len(runs) > 1:
        files.append(write_text(out / f"{tag}_compare.md", table))
    first = next(iter(runs.values())).metrics
    baselines = {n: c for n, c in controllers.items() if n != "fuzzy"}
    document = {
        "scenario": args.scenario,
        "controller": args.controller,
        "controllers": list(names),
        "title": scenario.title,
        "paper": scenario.paper,
        "n_starts": int(scenario.starts.shape[0]),
        "duration": scenario.duration,
        "noise": args.noise,
        "seed": args.seed,
        "integrator": args.integrator,
        "fuzzy_engine": "lookup" if args.lookup else "exact",
        "config_source": config.source,
        "params": config.describe()["params"],
        "baseline_gains": {
            n: {k: float(getattr(c, k)) for k in ("k", "gamma") if hasattr(c, k)}
            for n, c in baselines.items()
        },
        speeds.FLAG: speeds.target_not_slower(params.nu_R, params.nu_T),
        "warnings": failed,
        "metric_options": {
            "window": first["window"],
            "settle_tol": first["settle_tol"],
            "violation_tol": options.violation_tol,
        },
        "runs": run_records,
        "aggregates": aggregates,
        "compare": rows,
        "elapsed_seconds": elapsed,
        "files": [str(f) for f in files] + [str(out / f"{tag}.json")],
    }
    text = json.dumps(
        document, indent=2, default=lambda v: v.item() if isinstance(v, np.generic) else str(v)
    )
    write_text(out / f"{tag}.json", text + "\n")
    if args.json:
        print(text)
    else:
        print(table)
        print(f"simulated in {elapsed:.1f} s; wrote:")
        for f in document["files"]:
            print(f"  {f}")
    return 0
