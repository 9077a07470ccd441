"""One scenario of the paper in closed loop, with the baselines and the metrics: one call.

:func:`simulate` builds the scenario (:mod:`fuzzytrack.analysis.simulation.scenarios`), the
controllers (:mod:`fuzzytrack.analysis.simulation.baselines`), runs them from the same starts
with the same noise and returns a :class:`SimulationResult`: the time histories per controller,
the per-run metrics (:mod:`fuzzytrack.analysis.simulation.metrics`), their aggregates
(:func:`aggregate_runs`) and the comparison rows (:func:`compare_rows`).
:meth:`SimulationResult.to_dict` is the JSON document of ``fuzzytrack simulate --json`` (without
the ``files`` the command adds); :meth:`SimulationResult.plot` draws the trajectories.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.figures import plain_text
from fuzzytrack.analysis.limits import check_robot_steps
from fuzzytrack.analysis.simulation.baselines import make_controllers
from fuzzytrack.analysis.simulation.metrics import MetricOptions, aggregate, records
from fuzzytrack.analysis.simulation.names import ALL_CONTROLLERS, CONTROLLERS
from fuzzytrack.analysis.simulation.scenarios import Scenario, build_scenario, run_scenario
from fuzzytrack.analysis.simulation.sensing import NoiseModel
from fuzzytrack.analysis.simulation.simulate import Controller, Trajectories
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.tracking import TrackingParams

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "COMPARE_COLUMNS",
    "SimulationResult",
    "aggregate_runs",
    "check_batch",
    "compare_rows",
    "simulate",
]

#: Columns of the controller comparison: (metric, statistic, header with unit, display scale).
COMPARE_COLUMNS = (
    ("final_distance_error", "mean", "final abs(d-d_s) [m]", 1.0),
    ("rms_distance_error", "mean", "RMS abs(d-d_s) [m]", 1.0),
    ("mean_distance_offset", "mean", "offset d-d_s [m]", 1.0),
    ("settling_time_steady", "median", "settling to steady [s] (settled/runs)", 1.0),
    ("min_distance", "min_outside", "min d, starts outside d_s [m]", 1.0),
    ("safe_distance_violated", "fraction", "violated [%]", 100.0),
    ("violation_depth", "max", "violation depth [m]", 1.0),
    ("violation_time", "mean", "violation time [s]", 1.0),
    ("steady_state_abs_phi", "mean", "steady abs(phi) [deg]", 57.29577951308232),
    ("effort_omega", "mean", "int abs(Omega) [rad]", 1.0),
    ("effort_wheels", "mean", "int wheel speeds [rad]", 1.0),
    ("time_saturated", "mean", "wheel-saturated [s]", 1.0),
)


def aggregate_runs(metrics: dict) -> dict:
    """Statistics over the runs of one batch, with the closest approach of outside starts.

    Parameters
    ----------
    metrics : dict
        :func:`fuzzytrack.analysis.simulation.metrics.compute_metrics` of ``N`` runs.

    Returns
    -------
    dict
        :func:`fuzzytrack.analysis.simulation.metrics.aggregate`, plus
        ``min_distance["min_outside"]``: the smallest distance [m] of the runs that started
        outside the safe distance (None if none did).
    """
    agg = aggregate(metrics)
    outside = metrics["min_distance"][~metrics["started_inside"]]
    agg["min_distance"]["min_outside"] = float(outside.min()) if outside.size else None
    return agg


def compare_rows(aggregates: Mapping[str, dict]) -> list[dict]:
    """One row per controller with the statistics of :data:`COMPARE_COLUMNS`.

    Parameters
    ----------
    aggregates : mapping of str to dict
        Controller name -> :func:`aggregate_runs` of its batch.

    Returns
    -------
    list of dict
        ``{"controller", "n_runs", "<statistic>_<metric>": value or None, ...}`` with
        ``n_finite_<metric>`` beside the settling time, in the order of ``aggregates``.
    """
    rows = []
    for name, agg in aggregates.items():
        row = {"controller": name, "n_runs": agg["n_runs"]}
        for metric, stat, _, _ in COMPARE_COLUMNS:
            row[f"{stat}_{metric}"] = agg[metric].get(stat)
            if metric.startswith("settling"):
                row[f"n_finite_{metric}"] = agg[metric]["n_finite"]
        rows.append(row)
    return rows


def check_batch(
    scenario: str,
    params: TrackingParams,
    starts: int,
    duration: float | None,
    n_controllers: int,
    *,
    what: str | None = None,
    fix: str | None = None,
) -> None:
    """Refuse a batch over :data:`fuzzytrack.analysis.limits.MAX_ROBOT_STEPS`, before the
    starts are drawn.

    A horizon or a number of starts that is invalid in itself is left to
    :func:`fuzzytrack.analysis.simulation.scenarios.build_scenario`, which names the reason.

    Parameters
    ----------
    scenario : str
        One of :data:`fuzzytrack.analysis.simulation.names.SCENARIOS`.
    params : TrackingParams
        ``T`` [s] is the step.
    starts : int
        Starts of the batch.
    duration : float or None
        Horizon [s]; None for the scenario's.
    n_controllers : int
        Controllers run from every start.
    what, fix : str, optional
        The message's names of what sets the runs and of the remedy (a command names its
        options); default the names of :func:`simulate`'s parameters.

    Raises
    ------
    ConfigError
        If the batch is too large, or the scenario is unknown.
    """
    horizon = build_scenario(scenario, params, 1).duration if duration is None else duration
    if starts < 1 or not (math.isfinite(horizon) and horizon > 0):
        return
    plural = "s" if n_controllers > 1 else ""
    check_robot_steps(
        starts * n_controllers,
        horizon,
        params.T,
        what or f"starts = {starts} x {n_controllers} controller{plural}",
        fix or "fewer starts, a shorter duration, or a larger tracking.T",
    )


@dataclass(frozen=True)
class SimulationResult:
    """One scenario run by one or more controllers from the same starts, with the metrics.

    ``N`` is the number of starts and ``K`` the number of sampling periods ``T``
    (``K = ceil(duration / T)``).

    Attributes
    ----------
    scenario : Scenario
        The target, the horizon ``duration`` [s], the settling ``window`` [s], the
        ``starts`` (N, 3) ``[x0, y0, theta0]`` [m, m, rad] and their ``labels``.
    selection : str
        The controllers asked for: one name, or ``"all"``.
    controllers : tuple of str
        The controllers run, in order.
    trajectories : dict of str to Trajectories
        Controller -> its time histories: ``t`` (K+1,) [s], ``state`` (K+1, N, 3)
        [m, m, rad], ``target`` (K+1, 2) [m], ``d``, ``phi`` (K+1, N) [m, rad], ``V``,
        ``Omega`` (K, N) [m/s, rad/s], wheel speeds (K, N) [rad/s] (see
        :class:`fuzzytrack.analysis.simulation.simulate.Trajectories`).
    metrics : dict of str to dict
        Controller -> :func:`fuzzytrack.analysis.simulation.metrics.compute_metrics`: each
        metric an array (N,), plus the ``window`` and ``settle_tol`` used.
    aggregates : dict of str to dict
        Controller -> :func:`aggregate_runs` of its runs.
    config : Config
        The configuration simulated (controller and tracking parameters).
    noise : float
        Measurement noise amplitude, as a fraction of the true ``d`` and ``|phi|``.
    seed : int
        Seed of the random starts and of the noise.
    integrator : str
        ``"euler"`` (the paper's map (20)) or ``"rk4"``.
    lookup : bool
        Whether the fuzzy law was the sampled surface instead of the exact engine.
    baseline_gains : dict of str to dict
        Baseline -> its gains ``k`` [1/s] (and ``gamma`` [1/s] for Aicardi's law).
    options : MetricOptions
        The metrics' thresholds (``violation_tol`` [m]).
    warnings : tuple of str
        The failed conditions of Theorem 1 or of (7), once each, in order.
    elapsed_seconds : float
        Wall time of the runs [s].
    """

    scenario: Scenario
    selection: str
    controllers: tuple[str, ...]
    trajectories: dict[str, Trajectories]
    metrics: dict[str, dict]
    aggregates: dict[str, dict]
    config: Config
    noise: float
    seed: int
    integrator: str
    lookup: bool
    baseline_gains: dict[str, dict[str, float]]
    options: MetricOptions
    warnings: tuple[str, ...]
    elapsed_seconds: float

    def compare(self) -> list[dict]:
        """The comparison rows of the controllers (:func:`compare_rows`)."""
        return compare_rows(self.aggregates)

    def run_records(self) -> list[dict]:
        """One record per controller and start: the start and every metric (JSON-ready).

        Returns
        -------
        list of dict
            ``{"controller", "start", "label", "x0", "y0", "theta0", <metric>: ...}``,
            controllers in order, then starts; a metric that is not finite is None.
        """
        out = []
        for name in self.controllers:
            for i, rec in enumerate(records(self.metrics[name])):
                x0, y0, theta0 = self.scenario.starts[i]
                start = {
                    "start": i,
                    "label": self.scenario.labels[i],
                    "x0": x0,
                    "y0": y0,
                    "theta0": theta0,
                }
                out.append({"controller": name, **start, **rec})
        return out

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``fuzzytrack simulate --json`` without its ``files``.

        Returns
        -------
        dict
            JSON-ready (:func:`fuzzytrack.controller.jsonable.to_jsonable`): the scenario,
            the controllers and the settings, the configuration, the warnings, the metric
            thresholds, ``runs`` (:meth:`run_records`), ``aggregates``, ``compare``
            (:meth:`compare`) and ``elapsed_seconds``.
        """
        params = self.config.params
        first = self.metrics[self.controllers[0]]
        document = {
            "scenario": self.scenario.name,
            "controller": self.selection,
            "controllers": list(self.controllers),
            "title": self.scenario.title,
            "paper": self.scenario.paper,
            "n_starts": int(self.scenario.starts.shape[0]),
            "duration": self.scenario.duration,
            "noise": self.noise,
            "seed": self.seed,
            "integrator": self.integrator,
            "fuzzy_engine": "lookup" if self.lookup else "exact",
            "config_source": self.config.source,
            "params": self.config.describe()["params"],
            "baseline_gains": self.baseline_gains,
            speeds.FLAG: speeds.target_not_slower(params.nu_R, params.nu_T),
            "warnings": list(self.warnings),
            "metric_options": {
                "window": first["window"],
                "settle_tol": first["settle_tol"],
                "phi_tol": first["phi_tol"],
                "hold": first["hold"],
                "violation_tol": self.options.violation_tol,
            },
            "runs": self.run_records(),
            "aggregates": self.aggregates,
            "compare": self.compare(),
            "elapsed_seconds": self.elapsed_seconds,
        }
        return to_jsonable(document)

    def plot(self, controller: str | None = None) -> Figure:
        """The trajectories of one controller in the plane (Figures 7, 9-12, 14).

        Parameters
        ----------
        controller : str, optional
            One of :attr:`controllers`; default the first.

        Returns
        -------
        matplotlib.figure.Figure
            :func:`fuzzytrack.analysis.simulation.figures.xy_figure`.

        Raises
        ------
        ConfigError
            If ``controller`` was not run.
        """
        from fuzzytrack.analysis.simulation.figures import xy_figure

        name = self.controllers[0] if controller is None else controller
        if name not in self.trajectories:
            run = ", ".join(self.controllers)
            raise ConfigError(f"controller {name!r} was not simulated (choose from {run})")
        title = f"{self.scenario.title} - {self.controller_label(name)}{self.noise_text()}"
        return xy_figure(self.trajectories[name], self.scenario.labels, title)

    def controller_label(self, name: str) -> str:
        """How figures name a controller: the fuzzy one by its system's name and plant.

        Parameters
        ----------
        name : str
            One of :attr:`controllers`.

        Returns
        -------
        str
            ``"fuzzy controller"`` for the paper's; ``"fuzzy 'NAME' (bicycle)"`` for another.
        """
        ctl = self.config.controller
        if name != "fuzzy" or self.config.source == "default":
            return f"{name} controller"
        plant = "" if ctl.plant == "unicycle" else f" ({ctl.plant}, L = {ctl.wheelbase:g} m)"
        return f"fuzzy '{plain_text(ctl.fis.name)}'{plant}"

    def noise_text(self) -> str:
        """``", noise 30 %"`` when noise is on, else ``""`` (for titles and captions)."""
        return f", noise {100 * self.noise:.0f} %" if self.noise > 0 else ""


def _names(controllers: str | Sequence[str]) -> tuple[str, tuple[str, ...]]:
    """The selection's label and the controller names it stands for."""
    if isinstance(controllers, str):
        names = CONTROLLERS if controllers == ALL_CONTROLLERS else (controllers,)
        return controllers, names
    names = tuple(controllers)
    if not names:
        raise ConfigError(f"no controller given (choose from {', '.join(CONTROLLERS)})")
    if len(names) == 1:
        return names[0], names
    return (ALL_CONTROLLERS if names == CONTROLLERS else ",".join(names)), names


def _gains(built: Mapping[str, Controller]) -> dict[str, dict[str, float]]:
    return {
        n: {k: float(getattr(c, k)) for k in ("k", "gamma") if hasattr(c, k)}
        for n, c in built.items()
        if n != "fuzzy"
    }


def simulate(
    config: Config,
    scenario: str = "stationary",
    *,
    controllers: str | Sequence[str] = ("fuzzy",),
    starts: int = 4,
    duration: float | None = None,
    seed: int = 0,
    noise: float = 0.0,
    integrator: str = "euler",
    gain: float | None = None,
    lookup: bool = False,
    built: Mapping[str, Controller] | None = None,
    progress: Callable[[float, str], None] | None = None,
) -> SimulationResult:
    """Run one scenario of the paper with the controllers from the same starts and noise.

    The defaults are those of ``fuzzytrack simulate``.  The failed conditions of Theorem 1
    or of (7) (e.g. ``nu_T >= nu_R``) are recorded in the result's ``warnings`` and not
    issued.

    Parameters
    ----------
    config : Config
        The fuzzy controller and the tracking parameters
        (:func:`fuzzytrack.controller.config.resolve_config`).
    scenario : str
        One of :data:`fuzzytrack.analysis.simulation.names.SCENARIOS`.
    controllers : str or sequence of str
        Names of :data:`fuzzytrack.analysis.simulation.names.CONTROLLERS`, or one name, or
        ``"all"`` for every one.
    starts : int
        Number of starts, >= 1: far, near, behind, facing away, then random ones.
    duration : float, optional
        Horizon [s]; default the scenario's.
    seed : int
        Seed of the random starts and of the noise.
    noise : float
        Measurement noise amplitude as a fraction of the true ``d`` and ``|phi|`` (0.5 = 50 %).
    integrator : {"euler", "rk4"}
        The paper's Euler map (20) or classical Runge-Kutta.
    gain : float, optional
        Gain ``k`` [1/s] of the baselines; default the least-squares fit to the fuzzy surface.
    lookup : bool
        Evaluate the fuzzy law by interpolating its sampled surface instead of the exact
        engine.
    built : mapping of str to Controller, optional
        The controllers already built from ``config``, ``gain`` and ``lookup``
        (:func:`fuzzytrack.analysis.simulation.baselines.make_controllers`), to reuse them
        over several calls; it must hold every name of ``controllers``.
    progress : callable, optional
        ``progress(fraction, message)`` as the runs advance (see
        :func:`fuzzytrack.analysis.simulation.scenarios.run_scenario`); None (or False):
        quiet.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ConfigError
        An unknown scenario or controller, ``starts`` that is not a whole number >= 1, a
        bad horizon, noise or gain, or a batch over
        :data:`fuzzytrack.analysis.limits.MAX_ROBOT_STEPS` robot-steps (:func:`check_batch`).
    """
    if isinstance(starts, bool) or not isinstance(starts, int | np.integer):
        raise ConfigError(f"the number of starts must be a whole number >= 1, got {starts!r}")
    params = config.params
    selection, names = _names(controllers)
    check_batch(scenario, params, int(starts), duration, len(names))
    setup = build_scenario(scenario, params, int(starts), seed, duration)
    noise_model = NoiseModel.relative(noise)
    if built is None:
        chosen = make_controllers(config.controller, names, gain, lookup)
    else:
        missing = [n for n in names if n not in built]
        if missing:
            raise ConfigError(f"controller {missing[0]!r} is not among the built controllers")
        chosen = {n: built[n] for n in names}
    options = MetricOptions(window=setup.window)
    started = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        runs = run_scenario(
            setup,
            chosen,
            noise=noise_model,
            seed=seed,
            method=integrator,
            progress=progress,
            options=options,
        )
    elapsed = time.perf_counter() - started
    return SimulationResult(
        scenario=setup,
        selection=selection,
        controllers=names,
        trajectories={n: sr.result for n, sr in runs.items()},
        metrics={n: sr.metrics for n, sr in runs.items()},
        aggregates={n: aggregate_runs(sr.metrics) for n, sr in runs.items()},
        config=config,
        noise=noise,
        seed=seed,
        integrator=integrator,
        lookup=lookup,
        baseline_gains=_gains(chosen),
        options=options,
        warnings=tuple(dict.fromkeys(str(w.message) for w in caught)),
        elapsed_seconds=elapsed,
    )
