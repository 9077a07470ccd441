"""The paper's simulation scenarios (section 4) and their starting configurations.

==============  ========================================================  =================
name            target                                                    paper
==============  ========================================================  =================
``stationary``  at rest at the origin (the set-point case)                (Theorem 1)
``circle``      circle of radius 5 m about the origin at ``nu_T``         scenario 1, Figs 7-10
``sudden``      15 s straight segments, heading jumps of 90 and 135 deg   scenario 2, Fig 11
``spiral``      expanding spiral from radius 2 m, at ``nu_T``             scenario 3, Figs 12-14
==============  ========================================================  =================

The paper's figures start the robot "far", "near" and from various headings;
the named starts are placed relative to the target's initial position ``p0``
and direction of motion ``psi0`` (``0`` for a target at rest), with the
robot's heading set so that ``phi`` has the value given:

===============  ===============  ===============================  ===========
label            distance         where                            phi(0)
===============  ===============  ===============================  ===========
``far``          ``6 d_s``        behind-left of the target        30 deg
``near``         ``d_s / 2``      left of the target (inside d_s)  -60 deg
``behind``       ``3 d_s``        in the target's wake             0 (chase)
``facing away``  ``2 d_s``        ahead of the target              180 deg
===============  ===============  ===============================  ===========

Further starts (``n_starts > 4``) are random: distance uniform on
``[d_s / 4, 8 d_s]``, bearing and ``phi`` uniform, from the given seed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from fuzzytrack.analysis.simulation.metrics import MetricOptions, compute_metrics
from fuzzytrack.analysis.simulation.names import SCENARIOS
from fuzzytrack.analysis.simulation.sensing import NoiseModel, Seed, wrap_angle
from fuzzytrack.analysis.simulation.simulate import Controller, Trajectories, simulate
from fuzzytrack.analysis.simulation.targets import Circle, Spiral, Stationary, Target, sudden_turns
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingParams
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: Named starts: (label, distance / d_s, polar angle of the robot about the
#: target relative to psi0 [deg], phi(0) [deg]).
NAMED_STARTS = (
    ("far", 6.0, 135.0, 30.0),
    ("near", 0.5, 90.0, -60.0),
    ("behind", 3.0, 180.0, 0.0),
    ("facing away", 2.0, 0.0, 180.0),
)


@dataclass(frozen=True)
class Scenario:
    """A target motion, a horizon and the starts to run it from.

    Attributes
    ----------
    name : str
        One of :data:`SCENARIOS`.
    title : str
        For plots.
    paper : str
        Where the paper shows it.
    target : Target
    duration : float
        Simulated time [s].
    window : float
        Settling window for the metrics [s].
    starts : ndarray, shape (N, 3)
        Initial ``[x, y, theta]``.
    labels : tuple of str
        One per start.
    """

    name: str
    title: str
    paper: str
    target: Target
    duration: float
    window: float
    starts: Array
    labels: tuple[str, ...]


def start_from(p0: Array, psi0: float, distance: float, bearing: Array, phi0: Array) -> Array:
    """Robot states at ``distance`` from ``p0``, placed at ``bearing`` and seeing ``phi0``.

    Parameters
    ----------
    p0 : ndarray, shape (2,)
        Target position [m].
    psi0 : float
        Reference direction [rad] (the target's heading).
    distance : float or ndarray, shape (N,)
        [m], > 0.
    bearing : ndarray, shape (N,)
        Polar angle of the robot about the target, from ``psi0`` [rad].
    phi0 : ndarray, shape (N,)
        Line-of-sight angle the robot starts with [rad].

    Returns
    -------
    ndarray, shape (N, 3)
        ``theta = wrap(los - phi0)`` with ``los`` the direction robot -> target.
    """
    angle = psi0 + bearing
    xy = p0 + np.stack([np.cos(angle), np.sin(angle)], axis=-1) * np.reshape(distance, (-1, 1))
    los = angle + np.pi
    return np.column_stack([xy, wrap_angle(los - phi0)])


def scenario_starts(
    target: Target, d_s: float, n_starts: int, seed: int = 0
) -> tuple[Array, tuple[str, ...]]:
    """The named starts (first ``min(n_starts, 4)``), then random ones.

    Raises
    ------
    ConfigError
        If ``n_starts < 1`` or ``d_s <= 0``.
    """
    if n_starts < 1:
        raise ConfigError(f"the number of starts must be >= 1, got {n_starts}")
    if not d_s > 0:
        raise ConfigError(f"d_s = {d_s} must be > 0 to place the starts")
    p0 = target.position(0.0)
    v0 = target.velocity(0.0)
    psi0 = float(np.arctan2(v0[1], v0[0])) if np.hypot(*v0) > 0 else 0.0
    named = NAMED_STARTS[:n_starts]
    states = [
        start_from(p0, psi0, k * d_s, np.radians([bearing]), np.radians([phi]))
        for _, k, bearing, phi in named
    ]
    labels = [label for label, *_ in named]
    extra = n_starts - len(named)
    if extra:
        rng = np.random.default_rng(seed)
        dist = rng.uniform(0.25 * d_s, 8.0 * d_s, extra)
        bearing = rng.uniform(-np.pi, np.pi, extra)
        phi = rng.uniform(-np.pi, np.pi, extra)
        states.append(start_from(p0, psi0, dist, bearing, phi))
        labels += [f"random {i}" for i in range(extra)]
    return np.vstack(states), tuple(labels)


def _target(name: str, nu_T: float) -> tuple[Target, float, str, str]:
    if name == "stationary":
        return Stationary((0.0, 0.0)), 40.0, "Stationary target", "set point (Theorem 1)"
    if name == "circle":
        circle = Circle((0.0, 0.0), 5.0, nu_T)
        return circle, 60.0, "Scenario 1: circular target path", "scenario 1, Figures 7-10"
    if name == "sudden":
        headings = np.radians([0.0, 90.0, -45.0, 45.0, -90.0])
        path = sudden_turns((0.0, 0.0), headings, 15.0, nu_T)
        return path, 75.0, "Scenario 2: sudden heading changes", "scenario 2, Figure 11"
    if name == "spiral":
        if not nu_T > 0:
            raise ConfigError(f"the spiral scenario needs nu_T > 0, got nu_T = {nu_T}")
        spiral = Spiral((0.0, 0.0), 2.0, 0.1 * nu_T, nu_T)
        return spiral, 90.0, "Scenario 3: expanding spiral", "scenario 3, Figures 12-14"
    raise ConfigError(f"scenario {name!r} is unknown (choose one of {', '.join(SCENARIOS)})")


def build_scenario(
    name: str,
    params: TrackingParams,
    n_starts: int = 4,
    seed: int = 0,
    duration: float | None = None,
) -> Scenario:
    """The scenario ``name`` for the parameters ``params`` (target speed ``nu_T``).

    Parameters
    ----------
    name : str
        One of :data:`SCENARIOS`.
    params : TrackingParams
        ``nu_T`` is the target's speed and ``d_s`` scales the starts.
    n_starts : int
        Number of starts (named first, then random).
    seed : int
        Seed of the random starts.
    duration : float, optional
        Horizon [s]; default the scenario's (40, 60, 75, 90 s).  The settling
        window is the second half of it.

    Raises
    ------
    ConfigError
        Unknown name, bad ``n_starts``, or a target parameter out of range.
    """
    target, default_duration, title, paper = _target(name, params.nu_T)
    horizon = default_duration if duration is None else float(duration)
    if not (np.isfinite(horizon) and horizon > 0):
        raise ConfigError(f"duration = {duration} must be a finite number of seconds > 0")
    starts, labels = scenario_starts(target, params.d_s, n_starts, seed)
    return Scenario(name, title, paper, target, horizon, horizon / 2.0, starts, labels)


@dataclass(frozen=True)
class ScenarioRun:
    """One controller's batch on a scenario: the trajectories and their metrics."""

    result: Trajectories
    metrics: dict


def _share(
    progress: Callable[[float, str], None] | None, number: int, count: int, what: str
) -> Callable[[float, str], None] | None:
    """The progress of part ``number`` of ``count`` as that of the whole (None: quiet)."""
    if not progress:
        return None

    def report(fraction: float, message: str) -> None:
        progress((number + fraction) / count, f"{what}: {message}")

    return report


def run_scenario(
    scenario: Scenario,
    controllers: Mapping[str, Controller],
    *,
    noise: NoiseModel | None = None,
    seed: Seed = 0,
    method: str = "euler",
    progress: Callable[[float, str], None] | None = None,
    options: MetricOptions | None = None,
) -> dict[str, ScenarioRun]:
    """Run every controller from the same starts with the same noise realisation.

    Parameters
    ----------
    scenario : Scenario
    controllers : mapping of str to Controller
        E.g. :func:`fuzzytrack.analysis.simulation.baselines.make_controllers`.
    noise, seed, method
        As for :func:`fuzzytrack.analysis.simulation.simulate.simulate`; every controller gets the
        same seed, so all see identical unit noise.
    progress : callable, optional
        ``progress(fraction, message)``: the fraction of the whole scenario (every
        controller) done, and which controller runs; None (or False): quiet.
    options : MetricOptions, optional
        Default: the scenario's settling window.

    Returns
    -------
    dict
        ``name -> ScenarioRun``, in the order of ``controllers``.
    """
    opts = options or MetricOptions(window=scenario.window)
    if isinstance(seed, np.random.Generator):
        # One draw, so that every controller sees the same noise.
        seed = np.random.SeedSequence(int(seed.integers(2**63)))
    runs = {}
    for number, (name, controller) in enumerate(controllers.items()):
        result = simulate(
            controller,
            scenario.target,
            scenario.starts,
            scenario.duration,
            noise=noise,
            seed=seed,
            method=method,
            progress=_share(progress, number, len(controllers), f"{name} controller"),
        )
        runs[name] = ScenarioRun(result, compute_metrics(result, opts))
    return runs
