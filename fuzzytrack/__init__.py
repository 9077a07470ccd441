"""fuzzytrack: is a fuzzy tracking controller really stable?

Stability analysis of Mamdani fuzzy controllers that make a differential-drive
robot follow a moving target at a safe distance: the control surface and its
gain, the error dynamics derived with sympy and compared with the paper's,
regions where the Lyapunov conditions provably hold, closed-loop simulations,
sweeps, and a stability report.

Use it as ``import fuzzytrack as ft``::

    import fuzzytrack as ft

    config = ft.default_config()            # the paper's controller
    gains = ft.check_gains(config)          # is Omega_F = k phi with k > 0, and where?
    gains.plot()                            # the gain map k(d, phi)

Every analysis returns a typed result with ``to_dict()`` (the command line's
JSON) and, where a figure is natural, ``plot()``.  The names below are imported
on first use, so ``import fuzzytrack`` itself is fast.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

#: Public name -> the module that defines it.
_API: dict[str, str] = {
    # fuzzy systems and configurations
    "Mamdani": "fuzzytrack.controller.engine",
    "Inference": "fuzzytrack.controller.engine",
    "Sugeno": "fuzzytrack.controller.sugeno",
    "Consequent": "fuzzytrack.controller.sugeno",
    "SugenoOutput": "fuzzytrack.controller.sugeno",
    "Variable": "fuzzytrack.controller.variable",
    "Term": "fuzzytrack.controller.variable",
    "Rule": "fuzzytrack.controller.rules",
    "read_fis": "fuzzytrack.controller.fis",
    "write_fis": "fuzzytrack.controller.fis",
    "format_fis": "fuzzytrack.controller.fis",
    "write_fll": "fuzzytrack.controller.fll",
    "Config": "fuzzytrack.controller.config",
    "default_config": "fuzzytrack.controller.config",
    "load_config": "fuzzytrack.controller.config",
    "load_fis_config": "fuzzytrack.controller.config",
    "TrackingController": "fuzzytrack.controller.tracking",
    "TrackingParams": "fuzzytrack.controller.tracking",
    "Wiring": "fuzzytrack.controller.roles",
    "infer_wiring": "fuzzytrack.controller.roles",
    # analyses
    "check_gains": "fuzzytrack.analysis.surface.pipeline",
    "GainCheck": "fuzzytrack.analysis.surface.pipeline",
    "verify_derivation": "fuzzytrack.proofs.check",
    "ClosedLoop": "fuzzytrack.proofs.closed_loop",
    "closed_loop": "fuzzytrack.proofs.closed_loop",
    "DerivationCheck": "fuzzytrack.proofs.check",
    "find_region": "fuzzytrack.analysis.regions.pipeline",
    "RegionAnalysis": "fuzzytrack.analysis.regions.pipeline",
    "RegionSettings": "fuzzytrack.analysis.regions.settings",
    "simulate": "fuzzytrack.analysis.simulation.pipeline",
    "SimulationResult": "fuzzytrack.analysis.simulation.pipeline",
    "describe_changes": "fuzzytrack.analysis.repair.changes",
    "run_sweep": "fuzzytrack.analysis.sweeps.pipeline",
    "SweepResult": "fuzzytrack.analysis.sweeps.pipeline",
    "load_spec": "fuzzytrack.analysis.sweeps.spec",
    "repair": "fuzzytrack.analysis.repair.pipeline",
    "RepairResult": "fuzzytrack.analysis.repair.pipeline",
    "RepairSpace": "fuzzytrack.analysis.repair.space",
    # the report
    "build_report": "fuzzytrack.reports.stability.report",
    "StabilityReport": "fuzzytrack.reports.stability.assembly.builder",
    "ReportSettings": "fuzzytrack.reports.stability.assembly.settings",
    # errors
    "FuzzyTrackError": "fuzzytrack.controller.errors",
    "ConfigError": "fuzzytrack.controller.errors",
    "FisError": "fuzzytrack.controller.errors",
    "InputError": "fuzzytrack.controller.errors",
    "OutputError": "fuzzytrack.controller.errors",
    "SimulationError": "fuzzytrack.analysis.simulation.simulate",
    "SweepError": "fuzzytrack.analysis.sweeps.store",
    "UnsupportedSystemError": "fuzzytrack.analysis.regions.enclosure",
    "ControllerFinding": "fuzzytrack.analysis.findings",
    "ReportError": "fuzzytrack.reports.stability.assembly.builder",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str) -> Any:
    """Import a public name from its module on first use (PEP 562)."""
    if name == "__version__":  # read from the installation's metadata, once
        from fuzzytrack.controller.outfiles import version

        value = globals()["__version__"] = version()
        return value
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module 'fuzzytrack' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later uses skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from fuzzytrack.analysis.findings import ControllerFinding
    from fuzzytrack.analysis.regions.enclosure import UnsupportedSystemError
    from fuzzytrack.analysis.regions.pipeline import RegionAnalysis, find_region
    from fuzzytrack.analysis.regions.settings import RegionSettings
    from fuzzytrack.analysis.repair.changes import describe_changes
    from fuzzytrack.analysis.repair.pipeline import RepairResult, repair
    from fuzzytrack.analysis.repair.space import RepairSpace
    from fuzzytrack.analysis.simulation.pipeline import SimulationResult, simulate
    from fuzzytrack.analysis.simulation.simulate import SimulationError
    from fuzzytrack.analysis.surface.pipeline import GainCheck, check_gains
    from fuzzytrack.analysis.sweeps.pipeline import SweepResult, run_sweep
    from fuzzytrack.analysis.sweeps.spec import load_spec
    from fuzzytrack.analysis.sweeps.store import SweepError
    from fuzzytrack.controller.config import (
        Config,
        default_config,
        load_config,
        load_fis_config,
    )
    from fuzzytrack.controller.engine import Inference, Mamdani
    from fuzzytrack.controller.errors import (
        ConfigError,
        FisError,
        FuzzyTrackError,
        InputError,
        OutputError,
    )
    from fuzzytrack.controller.fis import format_fis, read_fis, write_fis
    from fuzzytrack.controller.fll import write_fll
    from fuzzytrack.controller.roles import Wiring, infer_wiring
    from fuzzytrack.controller.rules import Rule
    from fuzzytrack.controller.sugeno import Consequent, Sugeno, SugenoOutput
    from fuzzytrack.controller.tracking import TrackingController, TrackingParams
    from fuzzytrack.controller.variable import Term, Variable
    from fuzzytrack.proofs.check import DerivationCheck, verify_derivation
    from fuzzytrack.proofs.closed_loop import ClosedLoop, closed_loop
    from fuzzytrack.reports.stability.assembly.builder import ReportError, StabilityReport
    from fuzzytrack.reports.stability.assembly.settings import ReportSettings
    from fuzzytrack.reports.stability.report import build_report
