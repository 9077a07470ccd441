"""``fuzzytrack region``: where the closed loop provably converges, and how close it tracks.

For the corrected candidate ``W = phi^2/2 + lambda/2 (d - d_s)^2`` (the actual
fuzzy controller, its actual speed (the velocity rule or a fuzzy speed output),
the worst target motion with speed ``<= nu_T``) at the chosen tier
(:mod:`fuzzytrack.analysis.regions.tiers`):

* the lambda search (which lambda gives the smallest guaranteed band, which the
  largest region), the ROA level ``c*``, the ultimate bound ``b*`` and the
  guaranteed bands on ``d`` and ``phi``;
* the counterexamples to the paper's Theorem 1 (its ``V_L`` does not decrease),
  each re-evaluated with the exact engine;
* the simulation check from inside and just outside the region;
* the ISS-style gain curves (``b*`` and the band against ``nu_T``, and against the
  amplitude of bounded relative measurement noise; sampled tier).

Writes to ``--out`` (default ``out/region``): ``region_<tier>.json`` (what
``--json`` prints), ``region_<tier>_signmap.png`` (the corrected derivative's
sign with the regions and simulated trajectories), ``region_<tier>_paper.png``
(the paper's derivative with its counterexamples), ``region_<tier>_lambda.png``,
``region_<tier>_levels.png`` (W along the simulated runs),
``region_gain_curve.png``, ``region_noise_curve.png`` and, for the certified tier,
``region_certified_boxes.png`` (the branch-and-bound boxes by status).

``--sampled T`` adds the certificate of the sampled-data loop (20) at period ``T``
with the wheel limit (:func:`fuzzytrack.analysis.regions.sampled_sweep.sampled_point`,
at the lambda of the region analysis), printed beside the continuous-time statement
and kept in the document's ``sampled``; ``--sampled-sweep`` the band against ``T`` and
the largest certified ``T``
(:func:`fuzzytrack.analysis.regions.sampled_sweep.sampled_sweep`): the document's
``sampled_sweep``, ``region_sampled_sweep.png`` and ``region_sampled_sweep.json``.
Every statement names its model: ``continuous-time`` or ``sampled T = ... s``, with
or without wheel limits, and the target model.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.regions.settings import DISTURBANCES, TIERS
from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args
from fuzzytrack.reports.progress import progress_printer
from fuzzytrack.reports.text import num3

if TYPE_CHECKING:
    from fuzzytrack.analysis.regions.pipeline import RegionAnalysis
    from fuzzytrack.analysis.regions.sampled_sweep import SampledPoint, SampledSweep

__all__ = ["FASTER_TARGET", "register", "run"]

#: What region does when nu_T >= nu_R (:mod:`fuzzytrack.analysis.speeds`).
FASTER_TARGET = (
    "analysing anyway: the region and the tracking band do not apply (none is claimed); the "
    "counterexamples to Theorem 1 and the gain curves below nu_R are computed"
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``region`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommands of the ``fuzzytrack`` parser; ``region`` is added to them, its
        ``func`` default set to :func:`run`.
    """
    parser = sub.add_parser(
        "region",
        help="certified regions: ROA and ultimate-bound estimates, counterexamples",
        description=(
            "Region of attraction, ultimate bound and guaranteed tracking band of the "
            "corrected Lyapunov candidate, and counterexamples to the paper's Theorem 1, at "
            "the chosen tier: sampled (grid), optimised (CasADi/IPOPT on a surrogate) or "
            "certified (interval branch and bound on the actual fuzzy controller)."
        ),
        epilog=speeds.HELP,
    )
    add_source_arguments(parser)
    parser.add_argument("--tier", choices=TIERS, default="certified")
    parser.add_argument(
        "--disturbance",
        choices=DISTURBANCES,
        default="box",
        help="target-motion set: box |w_r|, |w_t| <= nu_T (the paper's bounds) or disc "
        "w_r^2 + w_t^2 <= nu_T^2 (exact for (7)); default box",
    )
    parser.add_argument(
        "--lambda",
        dest="lam",
        type=float,
        metavar="L",
        help="use this lambda instead of searching for the one with the smallest band",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the multi-start search (0)")
    parser.add_argument("--out", metavar="DIR", default="out/region", help="output folder")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="coarse settings (grid, lambda search, boxes, simulation) for a first look",
    )
    parser.add_argument(
        "--sampled",
        type=float,
        metavar="T",
        help="also certify the sampled-data loop (20) at period T [s], with the wheel limit",
    )
    parser.add_argument(
        "--sampled-sweep",
        action="store_true",
        help="the sampled-data certificate against T and the largest certified T",
    )
    parser.set_defaults(func=run)


def _check_sampled(T: float | None) -> float | None:
    """``--sampled``'s period [s] if given and positive (a ConfigError naming it if not)."""
    from fuzzytrack.analysis.regions.sampled_data import check_period
    from fuzzytrack.controller.errors import ConfigError

    if T is None:
        return None
    try:
        return check_period(T)
    except ConfigError as exc:
        raise ConfigError(f"--sampled: {exc}") from None


def _config(args: argparse.Namespace):
    return config_from_args(args)


def run(args: argparse.Namespace) -> int:
    """Find the region at the chosen tier, write its files, print the summary or the JSON.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (the options :func:`register` adds).

    Returns
    -------
    int
        The exit status, 0: a failure raises (``fuzzytrack``'s main gives its status).
    """
    import math

    from fuzzytrack.analysis.regions.pipeline import (
        check_lambda,
        check_region_sizes,
        find_region,
    )
    from fuzzytrack.analysis.regions.sampled_sweep import statement_label
    from fuzzytrack.analysis.regions.settings import RegionSettings
    from fuzzytrack.controller.kernel import use_kernel
    from fuzzytrack.reports.jsondoc import json_text
    from fuzzytrack.reports.output import claim_folder
    from fuzzytrack.reports.plots.region import write_region_files

    check_lambda(args.lam, "--lambda")
    sampled_T = _check_sampled(args.sampled)
    settings = RegionSettings.of(args.quick, disturbance=args.disturbance, seed=args.seed)
    config = _config(args)
    check_region_sizes(config, settings)
    claim_folder(args.out, "region")
    progress = progress_printer("region")
    warning = speeds.speed_warning(config.params.nu_R, config.params.nu_T, FASTER_TARGET)
    if warning:
        progress.note(warning)
    try:
        with use_kernel("auto"):  # the compiled engine kernel where numba is installed
            analysis = find_region(
                config, settings, tier=args.tier, lam=args.lam, given="given (--lambda)",
                progress=progress,
            )  # fmt: skip
            sampled, sweep = _sampled(analysis, sampled_T, args, progress)
    finally:
        progress.clear()
    document = write_region_files(analysis, Path(args.out), sampled=sampled, sweep=sweep)
    if args.json:
        print(json_text(document))
        return 0
    region, paper, sim = document["region"], document["paper_claim"], document["simulation"]
    continuous = statement_label(None, analysis.settings.disturbance, wheel_limit=False)
    print(f"[{analysis.tier_label}; {continuous}]\n  {region['statement']}")
    if sampled is not None:
        print(f"[{sampled.label}]\n  {sampled.statement}")
    if sweep is not None:
        print(_sweep_text(document["sampled_sweep"]))
    if paper["counterexamples"]:
        worst = max(paper["counterexamples"], key=lambda c: c["vdot"])
        print(
            f"Paper's Theorem 1 fails [{analysis.tier_label}]: dV_L/dt = {num3(worst['vdot'])} "
            f">= 0 at d = {num3(worst['d'])} m, phi = {num3(math.degrees(worst['phi']))} deg "
            f"({paper['count']} counterexample points/boxes found)."
        )
    for v in sim.get("violations", []):
        print(f"SIMULATION VIOLATION: {v}")
    if sim.get("checked") and not sim["violations"]:
        print("Simulation check: every statement held along the simulated runs.")
    print(f"done in {document['elapsed_seconds']:.1f} s; wrote:")
    for f in document["files"].values():
        print(f"  {f}")
    return 0


def _sampled(
    analysis: RegionAnalysis,
    T: float | None,
    args: argparse.Namespace,
    progress: Callable[[float, str], None],
) -> tuple[SampledPoint | None, SampledSweep | None]:
    """The sampled-data certificate at ``T`` and the sweep (``--sampled-sweep``), or None."""
    from fuzzytrack.analysis.regions.sampled_sweep import (
        DEFAULT_PERIODS,
        SampledSettings,
        sampled_point,
        sampled_sweep,
    )

    settings = SampledSettings.of(args.quick)
    controller = analysis.config.controller
    given = (controller, analysis.candidate, analysis.domain)
    if args.sampled_sweep:
        progress(1.0, "sampled-data certificate against T ...")
        periods = DEFAULT_PERIODS if T is None else (*DEFAULT_PERIODS, T)
        sweep = sampled_sweep(*given, settings, periods)
        return (None if T is None else sweep.at(T)), sweep
    if T is None:
        return None, None
    progress(1.0, f"sampled-data certificate at T = {T:g} s ...")
    return sampled_point(*given, T, settings), None


def _sweep_text(doc: dict) -> str:
    """The sweep's summary: the largest certified T and the continuous-time band."""
    from fuzzytrack.analysis.regions.sampled_sweep import statement_label

    cont = doc["continuous"]
    band = "none" if cont is None else f"{cont['distance_band']['distance_error']:.3g} m"
    if doc["largest_T"] is None:
        top = "no period tried is certified"
    elif doc["above_T"] is None:
        top = f"every period tried is certified (up to {doc['largest_T']:g} s)"
    else:
        top = (
            f"largest certified T = {doc['largest_T']:.3g} s (none at {doc['above_T']:.3g} s, "
            f"bisection to {100 * doc['tolerance']:g} %)"
        )
    rows = [
        f"  T = {p['T']:.3g} s: "
        + (
            f"band |d - d_s| <= {p['distance_band']['distance_error']:.3g} m"
            if p["exists"]
            else p["outcome"]
        )
        for p in doc["points"]
    ]
    continuous = statement_label(None, doc["disturbance"], wheel_limit=False)
    return "\n".join(
        [
            f"[{doc['label']}] {top}; band of the {continuous} certificate at the same box "
            f"widths: {band}.",
            *rows,
        ]
    )
