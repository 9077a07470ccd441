"""``fuzzytrack report``: the stability report, end to end."""

from __future__ import annotations

import argparse
from pathlib import Path


def report_steps() -> list:
    """The report's sections, in reading order."""
    from reports import (
        section_analysis,
        section_proofs,
        section_regions,
        section_simulation,
        section_system,
        section_verdicts,
    )
    from reports.report import Step

    return [
        Step("system", "The system analysed", section_system.build),
        Step(
            "derivation",
            "The derivation check",
            section_proofs.build_derivation,
            section_proofs.prepare,
        ),
        Step("surface", "Control surface and k(d, phi)", section_analysis.build_surface),
        Step("proof", "The proof of Theorem 1", section_proofs.build_proof),
        Step("gains", "Gain bounds of the proof", section_analysis.build_gains),
        Step("lyapunov", "Lyapunov-derivative maps", section_analysis.build_lyapunov),
        Step(
            "regions",
            "Regions and bounds",
            section_regions.build,
            section_regions.prepare,
            priority=1,
        ),
        Step("local", "Local and sampled-time analysis", section_analysis.build_local),
        Step(
            "simulation",
            "Closed-loop simulation",
            section_simulation.build,
            section_simulation.prepare,
        ),
        Step("prediction", "Prediction versus simulation", section_verdicts.build_prediction),
        Step(
            "noise",
            "Noise robustness",
            section_simulation.build_noise,
            section_simulation.prepare_noise,
        ),
        Step("summary", "Summary", section_verdicts.build_summary),
    ]


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "report",
        help="build the stability report (Markdown, HTML, JSON, figures)",
        description=(
            "Analyse a fuzzy tracking controller end to end and write DIR/report.md, "
            "DIR/report.html (self-contained), DIR/report.json and DIR/figures/*.png. "
            "Without --config/--fis the paper's controller is analysed."
        ),
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--config", metavar="FILE", help="a fuzzytrack TOML configuration")
    source.add_argument("--fis", metavar="FILE", help="a two-input MATLAB .fis as the fuzzy part")
    parser.add_argument(
        "--out", metavar="DIR", default="out/report", help="output folder (default: out/report)"
    )
    parser.add_argument(
        "--quick", action="store_true", help="coarser grids and fewer starts, for a fast look"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice (0)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from controller.config import resolve_config
    from reports.report import build_report

    config = resolve_config(args.config, args.fis)
    build_report(config, Path(args.out), report_steps(), quick=args.quick, seed=args.seed)
    return 0
