"""``fuzzytrack bench``: benchmarks (timings, not tests), one section each.

Sections (``--only NAME[,NAME]``; default: all of them, in this order):

``engine``
    :func:`fuzzytrack.reports.bench.engine.bench_engine`: the controller's fuzzy system on
    the 41 x 73 grid in fuzzytrack (exact and ``resolution=R``) and, where
    installed, pyfuzzylite, scikit-fuzzy and the C++ FuzzyLite tool: time per
    evaluation, ratio to fuzzytrack's exact mode, deviation from the exact centroid.
``simulation``
    :func:`fuzzytrack.reports.bench.simulation.bench_simulation`: robot-steps per second of
    the batch simulator, exact engine and sampled-surface fast path.

Adding a section: write ``analysis/bench_<name>.py`` with a function returning a
JSON-ready dict, then add a :class:`Section` to :data:`SECTIONS` below (its
``run(args, config) -> dict`` and ``table(result) -> str``) and, if it needs
options, a few ``--<name>-...`` arguments in :func:`register`.  ``--json``
prints ``{"command": "bench", "sections": {name: result, ...}}`` on stdout.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args


@dataclass(frozen=True)
class Section:
    """One benchmark section: what it times, how to run it and how to print it."""

    name: str
    help: str
    run: Callable[[argparse.Namespace, Any], dict]
    table: Callable[[dict], str]


def _engine(args: argparse.Namespace, config) -> dict:
    from fuzzytrack.reports.bench.engine import bench_engine

    engines = ("fuzzytrack-exact", "fuzzytrack-sampled", *args.peers)
    return bench_engine(
        config.fis,
        grid=tuple(args.grid),
        resolution=args.resolution,
        repeats=args.repeats,
        budget=args.budget,
        min_seconds=args.min_seconds,
        engines=engines,
    )


def _engine_table(result: dict) -> str:
    from fuzzytrack.reports.bench.engine import format_engine_table

    return format_engine_table(result)


def _simulation(args: argparse.Namespace, config) -> dict:
    try:
        from fuzzytrack.reports.bench.simulation import bench_simulation
    except ImportError as exc:
        return {"section": "simulation", "status": "not available", "note": str(exc)}
    out = bench_simulation(
        config.controller,
        n_starts=args.sim_starts,
        duration=args.sim_duration,
        exact=not args.sim_no_exact,
    )
    return {"section": "simulation", "status": "ok", **out}


def _simulation_table(result: dict) -> str:
    if result.get("status") != "ok":
        return f"simulation benchmark: {result.get('status')}: {result.get('note', '')}"
    lines = [
        f"simulation benchmark: {result['n_starts']} starts x {result['duration']:g} s at "
        f"T = {result['T']:g} s = {result['robot_steps']} robot-steps",
        "",
        f"{'engine':<12} {'seconds':>9} {'robot-steps/s':>14}",
    ]
    for engine in ("exact", "lookup"):
        if engine in result:
            row = result[engine]
            lines.append(
                f"{engine:<12} {row['seconds']:>9.3f} {row['robot_steps_per_second']:>14.4g}"
            )
    err = result.get("lookup_interpolation_error", {})
    if err:
        lines.append("")
        lines.append(
            f"  lookup grid {result.get('lookup_grid')}, built in "
            f"{result.get('lookup_build_seconds', float('nan')):.3f} s; interpolation error "
            + ", ".join(f"{k} {v:.3g}" for k, v in err.items() if isinstance(v, int | float))
        )
    gap = result.get("lookup_vs_exact_final_distance")
    if gap:
        lines.append(
            f"  final distance, lookup vs exact: max {gap['max']:.3g} m, "
            f"median {gap['median']:.3g} m"
        )
    return "\n".join(lines)


def _check_gains(args: argparse.Namespace, config) -> dict:
    from fuzzytrack.reports.bench.check_gains import bench_check_gains

    return bench_check_gains(config)


def _check_gains_table(result: dict) -> str:
    from fuzzytrack.reports.bench.check_gains import format_bench

    return format_bench(result)


def _regions(args: argparse.Namespace, config) -> dict:
    from fuzzytrack.reports.bench.regions import bench_regions

    return bench_regions(config.controller)


def _regions_table(result: dict) -> str:
    from fuzzytrack.reports.bench.regions import format_regions_table

    return format_regions_table(result)


def _report(args: argparse.Namespace, config) -> dict:
    from fuzzytrack.reports.bench.report import bench_report

    return bench_report(quick_repeats=args.repeats)


def _report_table(result: dict) -> str:
    from fuzzytrack.reports.bench.report import format_report_table

    return format_report_table(result)


def _sweep(args: argparse.Namespace, config) -> dict:
    from fuzzytrack.reports.bench.sweep import bench_sweep

    return bench_sweep()


def _sweep_table(result: dict) -> str:
    lines = [
        f"sweep benchmark: {result['sweep']['points']} points x {result['sweep']['starts']} "
        f"starts ({result['sweep']['scenario']}, {result['sweep']['engine']} engine); "
        f"work per point {result['work_per_point_s']:.3f} s",
        "",
        f"{'workers':>7} {'points/s':>10} {'speed-up':>9}",
    ]
    for run in result["runs"]:
        lines.append(
            f"{run['workers']:>7} {run['points_per_second']:>10.3g} {run['speedup']:>9.2f}"
        )
    over = result["overhead"]
    lines.append(
        f"overhead per point {over['per_point_s'] * 1e3:.2f} ms = "
        f"{100 * over['per_point_fraction_of_work']:.2g} % of a point's work"
    )
    return "\n".join(lines)


#: The sections, in the order they run and print.
SECTIONS: dict[str, Section] = {
    s.name: s
    for s in (
        Section("engine", "the fuzzy engine against its peers", _engine, _engine_table),
        Section("simulation", "the batch simulator", _simulation, _simulation_table),
        Section(
            "check-gains", "fuzzytrack check-gains, 201 x 361", _check_gains, _check_gains_table
        ),
        Section("regions", "optimised and certified tiers", _regions, _regions_table),
        Section("report", "fuzzytrack report, quick and full, cold", _report, _report_table),
        Section("sweep", "a 100-point sweep, 1 and 2 workers (minutes)", _sweep, _sweep_table),
    )
}
#: Sections run when --only is not given (the sweep takes minutes: ask for it).
DEFAULT_SECTIONS = ("engine", "simulation", "check-gains", "regions", "report")


def _sections(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in SECTIONS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown section(s) {unknown or text!r} (choose from {', '.join(SECTIONS)})"
        )
    return names


def _peers(text: str) -> tuple[str, ...]:
    from_cli = ("pyfuzzylite", "scikit-fuzzy", "fuzzylite-cli")
    names = tuple(n.strip() for n in text.split(",") if n.strip() and n.strip() != "none")
    unknown = [n for n in names if n not in from_cli]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown peer(s) {unknown} (choose from {', '.join(from_cli)} or none)"
        )
    return names


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "bench",
        help="time the engine against FuzzyLite and scikit-fuzzy, and the simulator",
        description=(
            "Benchmarks (timings, not tests). Sections: "
            + "; ".join(f"{s.name}: {s.help}" for s in SECTIONS.values())
            + ". Without --config/--fis the paper's controller is used."
        ),
    )
    add_source_arguments(parser)
    parser.add_argument(
        "--only",
        type=_sections,
        metavar="SECTION[,SECTION]",
        default=list(DEFAULT_SECTIONS),
        help=f"run only these sections ({', '.join(SECTIONS)}; default all but sweep)",
    )
    parser.add_argument(
        "--repeats",
        type=_positive_int,
        default=5,
        help="runs per measurement (5): the engine takes the best, the quick report the median",
    )
    engine = parser.add_argument_group("engine section")
    engine.add_argument(
        "--grid",
        nargs=2,
        type=_positive_int,
        metavar=("ND", "NPHI"),
        default=[41, 73],
        help="nodes along the two inputs (default 41 73)",
    )
    engine.add_argument(
        "--resolution",
        type=_positive_int,
        default=1000,
        help="centroid resolution of the sampled engines (1000)",
    )
    engine.add_argument(
        "--peers",
        type=_peers,
        default=("pyfuzzylite", "scikit-fuzzy", "fuzzylite-cli"),
        metavar="LIST",
        help="peers to compare with: pyfuzzylite,scikit-fuzzy,fuzzylite-cli (all) or none",
    )
    engine.add_argument(
        "--min-seconds",
        type=float,
        default=1.0,
        help="a fast engine repeats until its runs took this long, up to 200 runs (1)",
    )
    engine.add_argument(
        "--budget",
        type=float,
        default=20.0,
        help="seconds after which a slow engine stops repeating (20)",
    )
    sim = parser.add_argument_group("simulation section")
    sim.add_argument("--sim-starts", type=_positive_int, default=1000, help="batch size (1000)")
    sim.add_argument("--sim-duration", type=float, default=60.0, help="horizon [s] (60)")
    sim.add_argument(
        "--sim-no-exact", action="store_true", help="time only the sampled-surface fast path"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def check_sizes(args: argparse.Namespace, config) -> None:
    """Refuse a ``--grid`` or a simulation batch over the limits of
    :mod:`fuzzytrack.analysis.limits`.

    Checked for the sections asked for, before the first one starts.
    """
    from fuzzytrack.analysis.limits import check_grid_nodes, check_robot_steps

    if "engine" in args.only:
        nd, nphi = args.grid
        check_grid_nodes(nd, nphi, f"--grid {nd} {nphi}", "fewer nodes along either input")
    if "simulation" in args.only and args.sim_starts > 0 and args.sim_duration > 0:
        check_robot_steps(
            args.sim_starts,
            args.sim_duration,
            config.params.T,
            f"--sim-starts {args.sim_starts}",
            "fewer --sim-starts or a shorter --sim-duration",
        )


def run(args: argparse.Namespace) -> int:
    from fuzzytrack.reports.jsondoc import json_document, json_text

    config = config_from_args(args)
    check_sizes(args, config)
    results: dict[str, dict] = {}
    for name in args.only:
        print(f"fuzzytrack bench: {name} ...", file=sys.stderr)
        results[name] = SECTIONS[name].run(args, config)
    if args.json:
        body = {"config": config.source, "sections": results}
        print(json_text(json_document("bench", body, config_hash=config.hash())))
    else:
        print("\n\n".join(SECTIONS[name].table(results[name]) for name in args.only))
    return 0
