"""The stability report's steps: its sections in reading order, each imported when it runs."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from fuzzytrack.reports.stability.builder import Step

__all__ = ["report_steps"]


def _lazy(module: str, name: str) -> Callable:
    """``module.name``, imported on the first call.

    The report's steps import their modules only when they run, so the work
    started first (the simulations, which need little) is forked before the rest
    of the toolkit (sympy, CasADi, scipy.interpolate) has been imported.
    """

    def call(*args: Any) -> Any:
        return getattr(importlib.import_module(module), name)(*args)

    call.__qualname__ = call.__name__ = f"{module}.{name}"
    return call


def report_steps() -> list:
    """The report's sections, in reading order."""
    system = "fuzzytrack.reports.stability.sections.system"
    proofs = "fuzzytrack.reports.stability.sections.proofs"
    analysis = "fuzzytrack.reports.stability.sections.analysis"
    regions = "fuzzytrack.reports.stability.sections.regions"
    simulation = "fuzzytrack.reports.stability.sections.simulation"
    verdicts = "fuzzytrack.reports.stability.sections.verdicts"
    return [
        Step("system", "The system analysed", _lazy(system, "build")),
        Step(
            "derivation",
            "The derivation check",
            _lazy(proofs, "build_derivation"),
            _lazy(proofs, "prepare"),
        ),
        Step(
            "surface",
            "Control surface and k(d, phi)",
            _lazy(analysis, "build_surface"),
            _lazy(analysis, "prepare_surface"),
            priority=-1,
        ),
        Step("proof", "The proof of Theorem 1", _lazy(proofs, "build_proof")),
        Step("gains", "Gain bounds of the proof", _lazy(analysis, "build_gains")),
        Step("lyapunov", "Lyapunov-derivative maps", _lazy(analysis, "build_lyapunov")),
        Step(
            "regions",
            "Regions and bounds",
            _lazy(regions, "build"),
            _lazy(regions, "prepare"),
            priority=1,
        ),
        Step("local", "Local and sampled-time analysis", _lazy(analysis, "build_local")),
        Step(
            "simulation",
            "Closed-loop simulation",
            _lazy(simulation, "build"),
            _lazy(simulation, "prepare"),
            priority=2,
        ),
        Step("prediction", "Prediction versus simulation", _lazy(verdicts, "build_prediction")),
        Step(
            "noise",
            "Noise robustness",
            _lazy(simulation, "build_noise"),
            _lazy(simulation, "prepare_noise"),
            priority=2,
        ),
        Step("summary", "Summary", _lazy(verdicts, "build_summary")),
    ]
