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
from pathlib import Path

from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.simulation.names import (
    ALL_CONTROLLERS,
    CONTROLLERS,
    INTEGRATORS,
    SCENARIOS,
)
from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args
from fuzzytrack.reports.progress import progress_printer
from fuzzytrack.reports.text import compare_markdown, num

__all__ = [
    "CONTROLLER_CHOICES",
    "SCENARIO_CHOICES",
    "register",
    "run",
]

#: The choices of --scenario and --controller (without "all").
SCENARIO_CHOICES = SCENARIOS
CONTROLLER_CHOICES = CONTROLLERS


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommands of the ``fuzzytrack`` parser; ``simulate`` is added to them, its
        ``func`` default set to :func:`run`.
    """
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
        choices=(*CONTROLLER_CHOICES, ALL_CONTROLLERS),
        help="fuzzy (the paper's), proportional (Remark 3: Omega = k phi), aicardi "
        "(Aicardi et al. 1995), or all three on the same runs (default: fuzzy)",
    )
    add_source_arguments(parser)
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
        choices=INTEGRATORS,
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
    return config_from_args(args)


def _check_size(args: argparse.Namespace, params, n_controllers: int) -> None:
    """Refuse a batch over the robot-step limit before anything is written, naming the options.

    :func:`fuzzytrack.analysis.simulation.pipeline.check_batch` with this command's words.
    """
    from fuzzytrack.analysis.simulation.pipeline import check_batch

    plural = "s" if n_controllers > 1 else ""
    check_batch(
        args.scenario,
        params,
        args.starts,
        args.duration,
        n_controllers,
        what=f"--starts {args.starts} x {n_controllers} controller{plural}",
        fix="fewer --starts, a shorter --duration, or a larger tracking.T in --config",
    )


def _warn(messages: list[str], faster_target: str | None) -> None:
    """The failed conditions on stderr: the ``nu_T >= nu_R`` line as it is, others loudly."""
    for message in messages:
        if message == faster_target:
            print(f"fuzzytrack simulate: {message}", file=sys.stderr)
            continue
        bar = "!" * 78
        print(f"{bar}\nfuzzytrack simulate: WARNING: {message}\n{bar}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """Simulate, write the figures, the comparison and the JSON document, print one of them.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (the options :func:`register` adds).

    Returns
    -------
    int
        The exit status, 0: a failure raises (``fuzzytrack``'s main gives its status).
    """

    from fuzzytrack.analysis.simulation.pipeline import simulate
    from fuzzytrack.analysis.simulation.simulate import FASTER_TARGET
    from fuzzytrack.reports.jsondoc import framed, json_text
    from fuzzytrack.reports.output import atomic_write, claim_folder, write_text
    from fuzzytrack.reports.plots import simulation as plots
    from fuzzytrack.reports.plots.figures import figure_files

    config = _config(args)
    params = config.params
    n_controllers = len(CONTROLLERS) if args.controller == ALL_CONTROLLERS else 1
    _check_size(args, params, n_controllers)
    progress = progress_printer("simulate")
    try:
        result = simulate(
            config,
            args.scenario,
            controllers=args.controller,
            starts=args.starts,
            duration=args.duration,
            seed=args.seed,
            noise=args.noise,
            integrator=args.integrator,
            gain=args.gain,
            lookup=args.lookup,
            progress=progress,
        )
    finally:
        progress.clear()
    _warn(list(result.warnings), speeds.speed_warning(params.nu_R, params.nu_T, FASTER_TARGET))
    out = claim_folder(args.out, "simulate")  # after the arguments are known good

    scenario = result.scenario
    tag = args.scenario + (f"_noise{round(100 * args.noise)}" if args.noise > 0 else "")
    noise_text = result.noise_text()
    figures: list[Path] = []  # PNGs, each with its SVG copy
    files: list[Path] = []
    for name, trajectories in result.trajectories.items():
        title = f"{scenario.title} - {name} controller{noise_text}"
        figures.append(
            plots.plot_xy(trajectories, scenario.labels, title, out / f"{tag}_{name}_xy.png", name)
        )
        figures.append(
            plots.plot_time_histories(
                trajectories, scenario.labels, title, out / f"{tag}_{name}_time.png", name
            )
        )
        if args.noise > 0:
            figures.append(
                plots.plot_noise(
                    trajectories,
                    0,
                    scenario.labels[0],
                    title,
                    out / f"{tag}_{name}_noise.png",
                    name,
                )
            )
    if len(result.controllers) > 1:
        title = f"{scenario.title}: controllers on the same starts{noise_text}"
        figures.append(
            plots.plot_compare(
                result.trajectories, scenario.labels, title, out / f"{tag}_compare.png"
            )
        )
    if args.animate:
        name = result.controllers[0]
        title = f"{scenario.title} - {name}{noise_text}"
        files.append(
            atomic_write(
                out / f"{tag}_{name}.gif",
                lambda tmp: plots.animate(
                    result.trajectories[name], 0, scenario.labels[0], title, tmp, controller=name
                ),
            )
        )

    rows = result.compare()
    caption = (
        f"{scenario.title} ({scenario.paper}), {scenario.starts.shape[0]} starts, "
        f"{num(scenario.duration)} s{noise_text}; steady state = t >= {num(scenario.window)} s"
    )
    table = compare_markdown(rows, caption)
    tables = {}  # keyed NAME_md: the comparison figure is NAME.png
    if len(result.controllers) > 1:
        tables[f"{tag}_compare_md"] = write_text(out / f"{tag}_compare.md", table)
    written = {
        **figure_files(figures),
        **{Path(f).stem: f for f in [*files, out / f"{tag}.json"]},
        **tables,
    }
    document = framed("simulate", result.to_dict(), written)
    text = json_text(document)
    write_text(out / f"{tag}.json", text + "\n")
    if args.json:
        print(text)
    else:
        print(table)
        print(f"simulated in {result.elapsed_seconds:.1f} s; wrote:")
        for f in document["files"].values():
            print(f"  {f}")
    return 0
