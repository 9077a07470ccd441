"""Names of the simulation's choices, importable without numpy (``fuzzytrack simulate --help``).

:data:`SCENARIOS` are built by :func:`fuzzytrack.analysis.simulation.scenarios.build_scenario`,
:data:`CONTROLLERS` by :func:`fuzzytrack.analysis.simulation.baselines.make_controllers`, and
:data:`INTEGRATORS` are the plant maps of :func:`fuzzytrack.analysis.simulation.simulate.simulate`;
:data:`REPORT_STARTS` and :data:`NOISE_LEVELS` (and their quick forms) size the stability
report's simulations, and the repair's safety check runs the full report's.
"""

from __future__ import annotations

__all__ = [
    "ALL_CONTROLLERS",
    "CONTROLLERS",
    "INTEGRATORS",
    "NOISE_LEVELS",
    "QUICK_NOISE_LEVELS",
    "QUICK_REPORT_STARTS",
    "REPORT_STARTS",
    "SCENARIOS",
]

#: Scenario names, in the order of the paper (section 4).
SCENARIOS = ("stationary", "circle", "sudden", "spiral")

#: Controller names: the paper's fuzzy law, Remark 3's ``Omega = k phi``, Aicardi et al.'s law.
CONTROLLERS = ("fuzzy", "proportional", "aicardi")

#: The selection that stands for every controller of :data:`CONTROLLERS`.
ALL_CONTROLLERS = "all"

#: Plant integrations: the paper's Euler map (20), or classical Runge-Kutta.
INTEGRATORS = ("euler", "rk4")

#: Starts per scenario of the full and of the quick stability report: the four named
#: starts (far, near, behind, facing away), then random ones.
REPORT_STARTS = 12
QUICK_REPORT_STARTS = 4

#: Amplitudes of the noise study (fractions of the true ``d`` and ``|phi|``), up to the
#: paper's 50 % (scenario 3): the full and the quick stability report's.
NOISE_LEVELS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
QUICK_NOISE_LEVELS = (0.0, 0.25, 0.5)
