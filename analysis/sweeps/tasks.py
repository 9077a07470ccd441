"""What a sweep computes at one point: one row, from the spec and the point alone.

:func:`evaluate_point` is the function every executor runs (local processes
or Dask workers).  It is deterministic: the same spec and point give the same
row, bit for bit, wherever and whenever it runs.  It never raises for a
failing point: the row's ``status`` is ``"error"`` and ``error`` says which
task failed and why; results of the tasks before it are kept.

A row (JSON-ready)::

    {"point_id": "9c1e...", "params": {"nu_T_ratio": 0.5, "noise": 0.3},
     "seed": 4711..., "status": "ok", "error": null, "warnings": [],
     "config": {"d_s": 2.0, "nu_R": 1.0, "nu_T": 0.5, "K_omega": 2.0, "b": 1.0, "T": 0.05},
     "simulate": {"n_runs": 16, "safe_distance_violated": {"fraction": 0.0}, ...},
     "gains": {...}, "region": {...}}

``config`` holds the point's resolved tracking parameters (SI units).  The
task blocks hold what the simulation, gain-check and region functions return:

``simulate``
    :func:`fuzzytrack.analysis.simulation.pipeline.aggregate_runs` over the runs of
    :func:`fuzzytrack.analysis.simulation.scenarios.run_scenario` (``starts * seeds`` runs; noise
    from
    the point's seed, starts from the sweep's seed so they are the same at
    every point).
``gains``
    The gain check of ``fuzzytrack check-gains`` (:func:`gains_point`): ``k``,
    the sector condition, the paper's and the corrected gain conditions and the
    corrected statement's sampled ultimate bound.
``region``
    The region of ``fuzzytrack region`` at the task's tier (:func:`region_point`):
    lambda (given or searched), ``c*``, ``b*``, the guaranteed bands, the tier
    label (nothing is a proof unless the tier is ``certified``).

Surfaces (the lookup table, the gain grid) depend only on the fuzzy system and
``K_omega``; each process keeps the last few, so a sweep over speeds, noise or
``lambda`` samples the surface once per worker.  The gain check's modules
(scipy, sympy through :mod:`fuzzytrack.proofs.callables`) are imported on its first use,
so a simulation-only sweep does not pay for them in every worker.
"""

from __future__ import annotations

import hashlib
import math
import warnings
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
from fuzzytrack.analysis.simulation.baselines import make_controllers
from fuzzytrack.analysis.simulation.lookup import SampledSurface
from fuzzytrack.analysis.simulation.metrics import MetricOptions
from fuzzytrack.analysis.simulation.pipeline import aggregate_runs
from fuzzytrack.analysis.simulation.scenarios import build_scenario, run_scenario
from fuzzytrack.analysis.simulation.sensing import NoiseModel
from fuzzytrack.analysis.simulation.simulate import Controller, TrackingConditionWarning
from fuzzytrack.analysis.sweeps.spec import (
    TRACKING_PARAMETERS,
    GainsTask,
    Point,
    RegionTask,
    SimulateTask,
    SweepSpec,
    canonical,
    point_config,
)
from fuzzytrack.analysis.sweeps.store import ROW_KEYS
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.fis import format_fis
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.tracking import TrackingController

if TYPE_CHECKING:
    from fuzzytrack.analysis.surface.pipeline import GainSurface

#: Surfaces kept per process, keyed by what they depend on (:func:`surface_key`).
_SURFACES: dict[str, Any] = {}
_SURFACES_MAX = 8


def surface_key(controller: TrackingController, *extra: object) -> str:
    """What ``Omega_F(d, phi)`` depends on: the fuzzy system, its wiring, the plant, the law.

    ``K_omega`` scales a heading correction; a bicycle's ``Omega = V tan(gamma) / L``
    also depends on the speed law, so all parameters count.
    """
    ctl = controller
    law = repr(ctl.params) if ctl.plant == "bicycle" else repr(ctl.params.K_omega)
    parts = (format_fis(ctl.fis), law, repr(ctl.wiring), ctl.plant, repr(ctl.wheelbase))
    text = "|".join((*parts, *map(repr, extra)))
    return hashlib.sha256(text.encode()).hexdigest()


def _cached(key: str, build: Callable[[], Any]) -> Any:
    if key not in _SURFACES:
        if len(_SURFACES) >= _SURFACES_MAX:
            _SURFACES.clear()
        _SURFACES[key] = build()
    return _SURFACES[key]


def sampled_surface(controller: TrackingController) -> SampledSurface:
    """:meth:`SampledSurface.build` of ``controller``, cached in this process.

    The table depends only on :func:`surface_key`, so points that differ in
    other parameters (``nu_T``, ``d_s``, noise, ...) share one table; the
    returned surface carries ``controller``'s parameters.
    """
    key = surface_key(controller, "lookup")
    surface = _cached(key, lambda: SampledSurface.build(controller))
    return replace(surface, exact=controller)


def gain_grid_of(controller: TrackingController, grid: tuple[int, int]) -> GainSurface:
    """:func:`fuzzytrack.analysis.surface.pipeline.gain_surface` of ``controller``, cached in
    this process (the sampled surface, its ``phi -> 0`` slopes and ``k(d, phi)``, as
    ``fuzzytrack check-gains`` computes them).
    """
    from fuzzytrack.analysis.surface.pipeline import gain_surface

    return _cached(surface_key(controller, "gains", grid), lambda: gain_surface(controller, grid))


def gains_point(task: GainsTask, config: Config, lam: float) -> dict[str, Any]:
    """The gain check of one point, as ``fuzzytrack check-gains`` reports it.

    The surface stage is cached (:func:`gain_grid_of`); the gain conditions are
    :func:`fuzzytrack.analysis.surface.pipeline.gain_conditions`, the stage of
    :func:`fuzzytrack.analysis.surface.pipeline.check_gains`.

    Parameters
    ----------
    task : GainsTask
    config : Config
        The point's configuration (``nu_R``, ``nu_T``, ``d_s``, ``b`` from it).
    lam : float
        lambda of the candidates.

    Returns
    -------
    dict
        ``lambda``; ``k_min``, ``k_max`` [1/s], ``k_positive_everywhere``,
        ``sector_violation_fraction`` (area where ``k <= 0``); for
        ``paper_condition`` and ``corrected_condition``: ``applies`` and
        ``reason`` (false, and why, for ``nu_T >= nu_R``: :mod:`fuzzytrack.analysis.speeds`),
        ``fraction``, ``fraction_in_scope``, ``holds_everywhere``,
        ``n_failing_boxes``; and the corrected statement's ``annulus``
        (:func:`fuzzytrack.analysis.surface.gain_bounds.sampled_annulus`: ``found``, ``c_in``,
        ``c_max``, ``phi_bound`` [rad], ``d_bound`` [m], ``reason``).
        Non-finite numbers are the strings ``"inf"``, ``"-inf"``, ``"nan"``.

    Raises
    ------
    ConfigError
        ``lambda <= 0`` (:func:`fuzzytrack.analysis.surface.gain_bounds.check_speeds`).
    """
    from fuzzytrack.analysis.surface.dead_zone import dead_zone
    from fuzzytrack.analysis.surface.gain_bounds import check_speeds
    from fuzzytrack.analysis.surface.pipeline import gain_conditions
    from fuzzytrack.analysis.surface.sector import sector_check

    p = config.params
    check_speeds(p.nu_R, p.nu_T, lam)
    gains = gain_grid_of(config.controller, task.grid)
    sector = sector_check(gains.surface, gains.k, gains.slope, 0.0)
    zone = dead_zone(config.controller, gains.surface, sector.flagged, sector.violations)
    conditions = gain_conditions(gains, config, lam, task.disturbance)

    def condition(c) -> dict[str, Any]:
        full = c.as_dict()
        return {
            key: full[key]
            for key in ("applies", "reason", "fraction", "fraction_in_scope", "holds_everywhere")
        } | {"n_failing_boxes": len(full["failing_boxes"])}

    return to_jsonable(
        {
            "lambda": lam,
            "k_min": sector.k_min,
            "k_max": sector.k_max,
            "k_positive_everywhere": sector.holds_everywhere,
            "sector_violation_fraction": zone.share,
            "paper_condition": condition(conditions.paper),
            "corrected_condition": condition(conditions.corrected)
            | {"annulus": conditions.annulus},
        }
    )


def region_surfaces(controller: TrackingController, domain, spacing, tier: str):
    """The region tier's sampled surface (and surrogate), cached in this process.

    :func:`fuzzytrack.analysis.regions.pipeline.region_surfaces`, as ``fuzzytrack region``
    builds them.  The grid depends on ``d_s`` through the domain.
    """
    from fuzzytrack.analysis.regions import pipeline

    surrogate = tier != "sampled"
    key = surface_key(controller, "region", domain.as_dict(), spacing, surrogate)
    return _cached(key, lambda: pipeline.region_surfaces(controller, domain, spacing, tier))


def region_settings(task: RegionTask, seed: int):
    """The region settings of the task: :meth:`RegionSettings.full` with the task's grid,
    lambdas, boxes and disturbance set, and the point's seed."""
    from fuzzytrack.analysis.regions.settings import RegionSettings

    full = RegionSettings.full()
    return RegionSettings.full(
        grid=full.grid if task.grid is None else task.grid,
        lambdas=full.lambdas if task.lambdas is None else task.lambdas,
        min_width=full.min_width if task.min_width is None else task.min_width,
        disturbance=task.disturbance,
        seed=seed,
    )


def region_point(task: RegionTask, config: Config, lam: float | None, seed: int) -> dict[str, Any]:
    """The region of the corrected candidate at one point, at the task's tier.

    The steps of :func:`fuzzytrack.analysis.regions.pipeline.find_region` that give the
    region (surfaces, lambda search, the tier's region), without its counterexample
    search, simulation check and gain curves.

    Parameters
    ----------
    task : RegionTask
    config : Config
        The point's configuration.
    lam : float or None
        lambda; None: the tier's lambda search picks the smallest guaranteed band.
    seed : int
        Seed of the optimised tier's multi-start search (the point's seed).

    Returns
    -------
    dict
        ``tier``, ``tier_label``, ``is_proof``, ``applies`` and ``reason`` (false,
        and why, for ``nu_T >= nu_R``: :mod:`fuzzytrack.analysis.speeds`), ``lambda``,
        ``lambda_choice``;
        ``roa_level`` (``c*``) and ``ultimate_bound`` (``b*``), None when no annulus
        of decrease exists; ``distance_band`` [m] and ``phi_band`` [rad] (the
        guaranteed ``|d - d_s|`` and ``|phi|`` at ``b*``), ``roa_distance`` [m] and
        ``roa_phi`` [rad] (at ``c*``), ``roa_area``, ``n_limiting_points`` and
        ``n_undecided_boxes``.
    """
    from fuzzytrack.analysis.regions import pipeline
    from fuzzytrack.analysis.regions import tiers as regions
    from fuzzytrack.analysis.regions.candidates import Candidate
    from fuzzytrack.analysis.regions.enclosure import check_controller
    from fuzzytrack.analysis.regions.levels import default_domain

    controller, settings = config.controller, region_settings(task, seed)
    if task.tier == "certified":
        check_controller(controller)
    domain = default_domain(controller)
    surface, surrogate = region_surfaces(controller, domain, settings.spacing, task.tier)
    base = Candidate("corrected", 1.0, config.params, settings.disturbance)
    search = None
    if lam is None:
        lambdas = settings.lambda_values()
        search = regions.search(task.tier, base, domain, surface, surrogate, lambdas)
    lam, choice = pipeline.choose_lambda(lam, search)
    result, _ = pipeline.corrected_region(
        controller, base.with_lam(lam), domain, surface, surrogate, task.tier,
        seed=settings.seed, min_width=settings.min_width,
    )  # fmt: skip
    full = result.as_dict()
    ultimate, roa = full["distance_band"], full["roa_band"]
    return to_jsonable(
        {
            "tier": full["tier"],
            "tier_label": full["tier_label"],
            "is_proof": full["is_proof"],
            "applies": full["applies"],
            "reason": full["reason"],
            "lambda": lam,
            "lambda_choice": choice,
            "roa_level": full["roa_level"],
            "ultimate_bound": full["ultimate_bound"],
            "distance_band": None if ultimate is None else ultimate["distance_error"],
            "phi_band": None if ultimate is None else ultimate["phi"][1],
            "roa_distance": None if roa is None else roa["distance_error"],
            "roa_phi": None if roa is None else roa["phi"][1],
            "roa_area": full["roa_area"],
            "n_limiting_points": len(full["limiting_points"]),
            "n_undecided_boxes": len(full["undecided_boxes"]),
        }
    )


def simulation_controller(task: SimulateTask, controller: TrackingController) -> Controller:
    """The controller the simulation task runs: fuzzy (exact or lookup) or a baseline."""
    if task.engine == "lookup":
        return sampled_surface(controller)
    return make_controllers(controller, (task.controller,))[task.controller]


def simulate_point(task: SimulateTask, config: Config, noise: float, seed: int, starts_seed: int):
    """Aggregated simulation metrics of one point.

    Parameters
    ----------
    task : SimulateTask
    config : Config
        The point's configuration.
    noise : float
        Noise fraction of ``d`` and ``phi``.
    seed : int
        The point's seed (noise streams, one per run).
    starts_seed : int
        Seed of the scenario's random starts (the sweep's seed).

    Returns
    -------
    metrics : dict
        :func:`fuzzytrack.analysis.simulation.pipeline.aggregate_runs` of the ``starts * seeds``
        runs (as ``fuzzytrack simulate``: with the closest approach of the starts outside
        ``d_s``).
    failed : tuple of str
        The paper's conditions that failed (e.g. ``nu_T >= nu_R``).
    """
    params = config.params
    scenario = build_scenario(task.scenario, params, task.starts, starts_seed, task.duration)
    if task.seeds > 1:
        scenario = replace(
            scenario,
            starts=np.tile(scenario.starts, (task.seeds, 1)),
            labels=scenario.labels * task.seeds,
        )
    options = MetricOptions(
        window=scenario.window, settle_tol=task.settle_tol, violation_tol=task.violation_tol
    )
    controllers = {task.controller: simulation_controller(task, config.controller)}
    runs = run_scenario(
        scenario, controllers, noise=NoiseModel.relative(noise, task.noise_distribution),
        seed=seed, method=task.integrator, options=options,
    )  # fmt: skip
    run = runs[task.controller]
    return aggregate_runs(run.metrics), run.result.warnings


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def evaluate_point(spec: SweepSpec, point: Point) -> dict[str, Any]:
    """The row of ``point`` (see the module docstring); never raises for a failing point.

    Parameters
    ----------
    spec : SweepSpec
    point : Point

    Returns
    -------
    dict
        JSON-ready row.
    """
    row: dict[str, Any] = {
        "point_id": point.point_id,
        "params": dict(point.params),
        "seed": point.seed,
        "status": "ok",
        "error": None,
        "warnings": [],
    }
    step = "config"
    try:
        config = point_config(spec, point.params)
        row["config"] = {k: _number(getattr(config.params, k)) for k in TRACKING_PARAMETERS}
        if spec.simulate is not None:
            step = "simulate"
            noise = point.params.get("noise", spec.simulate.noise)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", TrackingConditionWarning)
                row["simulate"], failed = simulate_point(
                    spec.simulate, config, noise, point.seed, spec.seed
                )
            row["warnings"].extend(failed)
        if spec.gains is not None:
            step = "gains"
            row["gains"] = gains_point(
                spec.gains, config, point.params.get("lambda", spec.gains.lam)
            )
        if spec.region is not None:
            step = "region"
            lam = point.params.get("lambda", spec.region.lam)
            row["region"] = region_point(spec.region, config, lam, point.seed)
        step = "row"
        canonical(row)  # JSON-ready, or a ValueError (NaN) / TypeError names the problem
    except Exception as exc:  # a failing point is a result: record it, go on
        if step == "row":  # drop the results that cannot be written
            row = {k: row[k] for k in ROW_KEYS}
        row["status"] = "error"
        row["error"] = f"{step}: {type(exc).__name__}: {exc}"
    return row
