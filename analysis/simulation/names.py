"""Names of the simulation's choices, importable without numpy (``fuzzytrack simulate --help``).

:data:`SCENARIOS` are built by :func:`fuzzytrack.analysis.simulation.scenarios.build_scenario`,
:data:`CONTROLLERS` by :func:`fuzzytrack.analysis.simulation.baselines.make_controllers`, and
:data:`INTEGRATORS` are the plant maps of :func:`fuzzytrack.analysis.simulation.simulate.simulate`.
"""

from __future__ import annotations

__all__ = ["ALL_CONTROLLERS", "CONTROLLERS", "INTEGRATORS", "SCENARIOS"]

#: Scenario names, in the order of the paper (section 4).
SCENARIOS = ("stationary", "circle", "sudden", "spiral")

#: Controller names: the paper's fuzzy law, Remark 3's ``Omega = k phi``, Aicardi et al.'s law.
CONTROLLERS = ("fuzzy", "proportional", "aicardi")

#: The selection that stands for every controller of :data:`CONTROLLERS`.
ALL_CONTROLLERS = "all"

#: Plant integrations: the paper's Euler map (20), or classical Runge-Kutta.
INTEGRATORS = ("euler", "rk4")
