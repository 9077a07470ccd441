"""The stability report: :func:`build_report`, its sections in reading order.

Each section is imported when its step runs (:func:`report_steps`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fuzzytrack.controller.config import Config, default_config
from fuzzytrack.reports.browser import require_chromium
from fuzzytrack.reports.stability.assembly.builder import StabilityReport, Step, write_report
from fuzzytrack.reports.stability.assembly.settings import ReportSettings, check_sizes

__all__ = ["DEFAULT_OUT", "build_report", "report_steps"]

#: Where the report goes when no folder is given.
DEFAULT_OUT = "out/report"


def build_report(
    config: Config | None = None,
    out: Path | str = DEFAULT_OUT,
    *,
    quick: bool = False,
    seed: int = 0,
    pdf: bool = False,
) -> StabilityReport:
    """The stability report of ``config``: ``report.md``, ``report.html``, ``report.json``,
    figures.

    Parameters
    ----------
    config : Config, optional
        The system to analyse; default the paper's controller
        (:func:`~fuzzytrack.controller.config.default_config`).
    out : Path or str
        Destination folder: missing, empty, or an earlier report; replaced only when
        every section has been built.
    quick : bool
        :meth:`ReportSettings.quick` instead of :meth:`ReportSettings.full`.
    seed : int
        Seed of every random choice.
    pdf : bool
        Also write ``report.pdf``, ``report.html`` printed by headless Chromium
        (:mod:`fuzzytrack.reports.browser`).

    Returns
    -------
    StabilityReport

    Raises
    ------
    ConfigError
        A configuration whose report would be over the size limits, or ``pdf`` without
        Chromium installed (before any work).
    OutputError
        If ``out`` holds anything but an earlier report, or cannot be written.
    ReportError
        Naming the section that failed with an error that is not the system's (a
        programming error); ``out`` is left as it was.  A section whose analysis the
        system does not allow is written as not computed instead
        (:attr:`StabilityReport.not_computed`).
    """
    if pdf:
        require_chromium("pdf=True")
    config = default_config() if config is None else config
    check_sizes(config, ReportSettings.of(quick, seed))
    return write_report(config, out, report_steps(), quick=quick, seed=seed, pdf=pdf)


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
    """The report's sections, in reading order.

    Returns
    -------
    list of Step
        One :class:`~fuzzytrack.reports.stability.assembly.builder.Step` per section, from
        "The system analysed" to "Summary", then the appendix (the ``.fis`` listing and
        the software's versions, from the system step's data); each step's ``build`` and
        ``prepare`` import their section module on their first call.  Each step names
        the earlier steps it ``needs`` (not computed without them) and ``uses``
        (computed partly without them, saying what is missing).
    """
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
        Step(
            "proof",
            "The proof of Theorem 1",
            _lazy(proofs, "build_proof"),
            needs=("derivation",),
            uses=("surface",),
        ),
        Step(
            "gains",
            "Gain bounds of the proof",
            _lazy(analysis, "build_gains"),
            needs=("surface",),
        ),
        Step(
            "lyapunov",
            "Lyapunov-derivative maps",
            _lazy(analysis, "build_lyapunov"),
            needs=("surface",),
        ),
        Step(
            "regions",
            "Regions and bounds",
            _lazy(regions, "build"),
            _lazy(regions, "prepare"),
            priority=1,
            uses=("surface",),
        ),
        Step(
            "local",
            "Local and sampled-time analysis",
            _lazy(analysis, "build_local"),
            needs=("surface",),
        ),
        Step(
            "simulation",
            "Closed-loop simulation",
            _lazy(simulation, "build"),
            _lazy(simulation, "prepare"),
            priority=2,
        ),
        Step(
            "prediction",
            "Prediction versus simulation",
            _lazy(verdicts, "build_prediction"),
            needs=("simulation",),
            uses=("surface", "regions", "local"),
        ),
        Step(
            "noise",
            "Noise robustness",
            _lazy(simulation, "build_noise"),
            _lazy(simulation, "prepare_noise"),
            priority=2,
        ),
        Step(
            "summary",
            "Summary",
            _lazy(verdicts, "build_summary"),
            uses=(
                "derivation",
                "proof",
                "surface",
                "regions",
                "local",
                "simulation",
                "prediction",
                "noise",
            ),
        ),
        Step(
            "appendix",
            "The fuzzy system as analysed, and the software",
            _lazy(system, "build_appendix"),
            needs=("system",),
        ),
    ]
