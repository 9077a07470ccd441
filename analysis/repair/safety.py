"""The repair's safety check in simulation: the safe distance ``d_s`` where the paper's
controller breaks it.

:func:`safety_check` runs one configuration's fuzzy controller alone
(:func:`fuzzytrack.analysis.simulation.pipeline.simulate`: the exact engine, the paper's
Euler map (20)) from the full stability report's starts
(:data:`~fuzzytrack.analysis.simulation.names.REPORT_STARTS`, the same seed) in the
scenarios of :data:`SAFETY_SCENARIOS`: scenario 2's sudden 135-degree turns and the
spiral of scenario 3 at the noise study's largest amplitude
(:data:`~fuzzytrack.analysis.simulation.names.NOISE_LEVELS`).  Each scenario's smallest
distance and its runs below ``d_s`` make a :class:`SafetyCheck`.

:func:`closing_distance` is why no design of the repair's space (rules, breakpoints,
``K_omega``, ``b``) keeps ``d >= d_s`` against a target that closes in: the velocity
rule stops the robot at ``d = d_s``, so the target's own approach takes ``d`` below,
down to ``d_s - b nu_T / nu_R``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from fuzzytrack.analysis.simulation.names import NOISE_LEVELS, REPORT_STARTS
from fuzzytrack.analysis.simulation.pipeline import simulate
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.tracking import TrackingController

__all__ = [
    "SAFETY_SCENARIOS",
    "SafetyCheck",
    "ScenarioSafety",
    "closing_distance",
    "safety_check",
]

#: The scenarios of the check: (scenario, noise amplitude, name in sentences).
SAFETY_SCENARIOS: tuple[tuple[str, float, str], ...] = (
    ("sudden", 0.0, "sudden turns"),
    ("spiral", NOISE_LEVELS[-1], "spiral"),
)


@dataclass(frozen=True)
class ScenarioSafety:
    """One scenario's runs of one controller, as far as the safe distance goes.

    Attributes
    ----------
    scenario : str
        The scenario's key (``"sudden"``, ``"spiral"``).
    label : str
        Its name in sentences (``"spiral with 50 % noise"``).
    noise : float
        Measurement noise amplitude, a fraction of the true ``d`` and ``|phi|``.
    n_runs : int
        Runs.
    below : int
        Runs whose distance went below ``d_s`` (the metric ``safe_distance_violated``).
    min_distance : float or None
        Smallest distance of the runs that started outside ``d_s`` [m]; None if none did
        (the starts do not depend on the controller, so two checks agree on which).
    """

    scenario: str
    label: str
    noise: float
    n_runs: int
    below: int
    min_distance: float | None

    def to_dict(self) -> dict[str, Any]:
        """Plain data: the attributes, ``below`` as ``below_d_s``."""
        return {
            "scenario": self.scenario,
            "label": self.label,
            "noise": self.noise,
            "n_runs": self.n_runs,
            "below_d_s": self.below,
            "min_distance": self.min_distance,
        }


@dataclass(frozen=True)
class SafetyCheck:
    """The safety check of one controller (module docstring).

    Attributes
    ----------
    d_s : float
        The safe distance [m].
    b : float
        The velocity band of the tracking law [m].
    closing : float or None
        :func:`closing_distance` [m]; None for a fuzzy speed output.
    scenarios : tuple of ScenarioSafety
        One per scenario of :data:`SAFETY_SCENARIOS`, in that order.
    seconds : float
        The simulations' wall time [s].
    """

    d_s: float
    b: float
    closing: float | None
    scenarios: tuple[ScenarioSafety, ...]
    seconds: float

    @property
    def broken(self) -> tuple[ScenarioSafety, ...]:
        """The scenarios with a run below ``d_s``."""
        return tuple(s for s in self.scenarios if s.below > 0)

    def worse_than(self, other: SafetyCheck) -> tuple[ScenarioSafety, ...]:
        """The scenarios whose smallest distance is smaller than in ``other``.

        Parameters
        ----------
        other : SafetyCheck
            Of the same scenarios (another controller's).

        Returns
        -------
        tuple of ScenarioSafety
            This check's; empty when safety is no worse than ``other``'s anywhere.
        """
        return tuple(
            mine
            for mine, theirs in zip(self.scenarios, other.scenarios, strict=True)
            if mine.min_distance is not None
            and theirs.min_distance is not None
            and mine.min_distance < theirs.min_distance
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``d_s``, ``b``, ``closing_distance``, ``scenarios``, ``seconds``."""
        return to_jsonable(
            {
                "d_s": self.d_s,
                "b": self.b,
                "closing_distance": self.closing,
                "scenarios": [s.to_dict() for s in self.scenarios],
                "seconds": self.seconds,
            }
        )


def closing_distance(controller: TrackingController) -> float | None:
    """Where a target driving straight at the robot at ``nu_T`` holds it [m].

    With the velocity rule ``V = nu_R sat((d - d_s) / b)``, ``V(d_s) = 0``, so at
    ``d = d_s`` the distance rate (12), ``d' = -V cos(phi) + nu_T_hat``, is the target's
    radial velocity ``nu_T_hat`` alone: a target that closes in (``nu_T_hat < 0``) takes
    ``d`` below ``d_s`` whatever the steering, the rules, the membership functions,
    ``K_omega`` or ``b``.  A robot facing the target (``|phi| <= pi/2``, where a steering
    gain ``k > 0`` turns it) has ``V >= 0`` and ``d' <= nu_T_hat < 0`` for every
    ``d >= d_s``.  Against a target closing along the line of sight at ``v_c < nu_R``
    (``phi = 0``, ``Omega_T = 0`` in (16)) the robot backs off and settles where
    ``V = -v_c``, at ``d = d_s - b v_c / nu_R``; the Euler map (20) has the same fixed
    point.  At the target's top speed ``v_c = nu_T`` of (13) that is the most any design
    with this ``b`` can keep: ``d_s - b nu_T / nu_R``.

    Parameters
    ----------
    controller : TrackingController
        Its ``params``: ``d_s`` [m], ``b`` [m], ``nu_R``, ``nu_T`` [m/s], and the wheel
        limit ``r_w wheel_speed_max`` [m/s] on the reverse speed.

    Returns
    -------
    float or None
        ``d_s - b nu_T / nu_R``, at least 0 [m]; 0 when the robot cannot reverse at
        ``nu_T`` (``nu_T >= nu_R`` or above the wheel limit: the target reaches it);
        None for a fuzzy speed output, which the velocity rule does not set.
    """
    if not controller.uses_speed_rule:
        return None
    p = controller.params
    if p.nu_T >= min(p.nu_R, p.r_w * p.wheel_speed_max):
        return 0.0
    return max(0.0, p.d_s - p.b * p.nu_T / p.nu_R)


def _label(name: str, noise: float) -> str:
    return f"{name} with {100 * noise:.0f} % noise" if noise > 0 else name


def _scenario(config: Config, scenario: str, noise: float, name: str, seed: int) -> ScenarioSafety:
    """One scenario of the check: the fuzzy controller's runs and their metrics."""
    result = simulate(
        config, scenario, controllers=("fuzzy",), starts=REPORT_STARTS, seed=seed, noise=noise
    )
    metrics = result.metrics["fuzzy"]
    return ScenarioSafety(
        scenario,
        _label(name, noise),
        noise,
        int(metrics["min_distance"].size),
        int(metrics["safe_distance_violated"].sum()),
        result.aggregates["fuzzy"]["min_distance"]["min_outside"],
    )


def safety_check(config: Config, seed: int = 0) -> SafetyCheck:
    """Simulate ``config``'s fuzzy controller in :data:`SAFETY_SCENARIOS` (module docstring).

    Parameters
    ----------
    config : Config
        The controller and its tracking parameters.
    seed : int
        Seed of the random starts and of the noise (the stability report's ``seed``
        gives the full report's runs).

    Returns
    -------
    SafetyCheck
    """
    start = time.perf_counter()
    scenarios = tuple(
        _scenario(config, scenario, noise, name, seed)
        for scenario, noise, name in SAFETY_SCENARIOS
    )
    params = config.params
    return SafetyCheck(
        params.d_s,
        params.b,
        closing_distance(config.controller),
        scenarios,
        time.perf_counter() - start,
    )
