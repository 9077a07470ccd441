"""Report sections: closed-loop simulation of the paper's scenarios, and noise robustness.

Every scenario of the paper (stationary target, circle, sudden heading changes,
spiral) is run from the same starts with the three controllers of
:mod:`fuzzytrack.analysis.simulation.baselines` (the fuzzy controller, the reference law of Remark
3,
Aicardi et al.'s polar law), with the exact fuzzy engine and the paper's Euler
map (20).  The noise study repeats the spiral with distance-dependent noise up
to 50 % of the true values (the paper's scenario 3).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from fuzzytrack.analysis.simulation.baselines import fitted_gain, make_controllers
from fuzzytrack.analysis.simulation.lookup import interpolation_error
from fuzzytrack.analysis.simulation.metrics import records
from fuzzytrack.analysis.simulation.names import CONTROLLERS, SCENARIOS
from fuzzytrack.analysis.simulation.pipeline import COMPARE_COLUMNS, SimulationResult, simulate
from fuzzytrack.analysis.simulation.stats import wilson_interval
from fuzzytrack.controller.config import Config
from fuzzytrack.reports.plots import simulation as plots
from fuzzytrack.reports.plots.figures import save_figure
from fuzzytrack.reports.progress import progress_printer
from fuzzytrack.reports.stability.assembly.builder import ReportContext, collect, submit
from fuzzytrack.reports.stability.assembly.document import Figure, Paragraph, Section, Table
from fuzzytrack.reports.stability.assembly.settings import ReportSettings
from fuzzytrack.reports.stability.assembly.tiers import tier_text
from fuzzytrack.reports.stability.sections.system import is_paper_system, system_name
from fuzzytrack.reports.text import compare_cells, num, num3

__all__ = [
    "build",
    "build_noise",
    "compare_caption",
    "controllers_for",
    "ends_text",
    "flag_count",
    "history_caption",
    "noise_section",
    "plots_noise_metrics",
    "prepare",
    "prepare_noise",
    "run_all",
    "share_text",
    "simulation_section",
    "xy_caption",
]

#: Columns of the comparison whose cells are shares of runs, and their headers here.
_SHARES = {
    "settling_time_steady": "settling to steady [s] (runs settled)",
    "safe_distance_violated": "runs violating $d_s$",
}


def _cells(row: dict) -> list[str]:
    """:func:`compare_cells`, with each share of runs as a count and its 95 % interval."""
    cells = compare_cells(row)
    n = row["n_runs"]
    for i, (metric, stat, _, _) in enumerate(COMPARE_COLUMNS):
        if metric == "settling_time_steady":
            settled = row[f"n_finite_{metric}"]
            value = row[f"{stat}_{metric}"]
            cells[i] = f"{'-' if value is None else num3(value)} ({share_text(settled, n, '')})"
        elif metric == "safe_distance_violated":
            cells[i] = share_text(round(row[f"{stat}_{metric}"] * n), n, "")
    return cells


def _table_rows(rows: list[dict], scenario: str) -> list[tuple[str, ...]]:
    return [(scenario, row["controller"], *_cells(row)) for row in rows]


def controllers_for(config: Config, quick: bool) -> tuple[dict[str, Any], dict[str, Any]]:
    """The three controllers, and how the fuzzy one is evaluated.

    The baselines take the fuzzy surface's least-squares gain
    (:func:`~fuzzytrack.analysis.simulation.baselines.fitted_gain`); when it is not
    positive, only the fuzzy controller is run, and ``engine["baselines"]`` says why.

    The full report uses the exact engine; ``quick`` uses the sampled-surface fast
    path (:class:`fuzzytrack.analysis.simulation.lookup.SampledSurface`) and states its measured
    error.

    Parameters
    ----------
    config : Config
        The system simulated (controller and tracking parameters).
    quick : bool
        Evaluate the fuzzy law by its sampled surface.

    Returns
    -------
    (dict, dict)
        Controller name -> controller, and the engine note (``engine``, ``error`` when
        quick, ``baselines`` when they are not run).
    """
    gain = fitted_gain(config.controller)
    names = CONTROLLERS if gain > 0 else ("fuzzy",)
    controllers = make_controllers(config.controller, names, k=gain, lookup=quick)
    engine: dict[str, Any] = {"engine": "exact"}
    if quick:
        error = interpolation_error(controllers["fuzzy"])
        engine = {"engine": "lookup (bilinear, 0.1 m x 1 deg)", "error": error}
    if not gain > 0:
        engine["baselines"] = (
            "the baselines are not run: the least-squares gain of "
            f"$\\Omega_F \\approx k \\varphi$ is $k$ = {num3(gain)} 1/s, not positive (the "
            "fuzzy law turns away from the target on average), and both baselines need $k > 0$"
        )
    return controllers, engine


def _controller(config: Config) -> str:
    """``"the fuzzy controller"``, or ``"the fuzzy controller 'gappy'"`` for a user's."""
    return "the fuzzy controller" + ("" if is_paper_system(config) else f" {system_name(config)}")


def _engine_note(engine: dict[str, Any], config: Config) -> Paragraph:
    subject = _controller(config)
    subject = subject[0].upper() + subject[1:]
    baselines = f" Note: {engine['baselines']}." if "baselines" in engine else ""
    return Paragraph(_engine_text(engine, subject) + baselines)


def _engine_text(engine: dict[str, Any], subject: str) -> str:
    if engine["engine"] == "exact":
        return f"{subject} is evaluated with the exact engine."
    err = engine["error"]
    return (
        f"Quick report: {subject[0].lower() + subject[1:]} is evaluated by bilinear "
        f"interpolation of its sampled surface ({engine['engine']}), whose error against the "
        f"exact engine is at most {num3(err['max_abs'])} rad/s ({100 * err['max_rel']:.2g} % of "
        f"the largest |Omega_F|, RMS {err['rms']:.2g} rad/s) on 20,000 random inputs; the "
        "full report uses the exact engine."
    )


def _part(index: int, count: int, label: str) -> Callable[[float, str], None]:
    """The progress of part ``index`` of ``count`` of a step's runs, as the step's progress.

    The runs' progress goes to the report's progress line (through the worker's channel:
    :func:`fuzzytrack.reports.progress.progress_printer`), scaled so that the step's
    bar advances once over all its parts.
    """
    report = progress_printer("simulate", estimate=False)

    def progress(fraction: float, message: str) -> None:
        report((index + fraction) / count, f"{label}: {message}")

    return progress


def _simulate(
    config: Config,
    name: str,
    quick: bool,
    seed: int,
    controllers: dict,
    noise: float = 0.0,
    progress: Callable[[float, str], None] | None = None,
) -> SimulationResult:
    """One scenario with the three controllers, from ``ReportSettings.starts`` (exact engine unless
    ``quick``); ``progress(fraction, message)`` as the runs advance.

    Failed conditions of Theorem 1 (``nu_T >= nu_R``, which ``fuzzytrack report`` prints
    once, :mod:`fuzzytrack.analysis.speeds`) are recorded in the result, not printed again.
    """
    return simulate(
        config,
        name,
        controllers=tuple(controllers),
        starts=ReportSettings.of(quick).starts,
        seed=seed,
        noise=noise,
        lookup=quick,
        built=controllers,
        progress=progress,
    )


def run_all(
    config: Config, quick: bool, seed: int, controllers: dict
) -> dict[str, SimulationResult]:
    """Simulate every scenario with the controllers.

    Parameters
    ----------
    config : Config
        The system simulated (controller and tracking parameters).
    quick : bool
        The quick report's starts and sampled surface.
    seed : int
        Seed of the random starts.
    controllers : dict
        :func:`controllers_for`'s controllers.

    Returns
    -------
    dict of str to SimulationResult
        Scenario name -> its result.
    """
    return {
        name: _simulate(
            config, name, quick, seed, controllers, progress=_part(i, len(SCENARIOS), name)
        )
        for i, name in enumerate(SCENARIOS)
    }


def prepare(ctx: ReportContext) -> None:
    """Start the scenario simulations (and their plots) in a worker process.

    Parameters
    ----------
    ctx : ReportContext
        The report being built; the work is submitted under ``"simulation"``.
    """
    submit(ctx, "simulation", simulation_section, ctx.config, ctx.quick, ctx.seed, ctx.figures)


def build(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The simulation section, computed by the worker :func:`prepare` started.

    Parameters
    ----------
    ctx : ReportContext
        The report being built.

    Returns
    -------
    (Section, dict)
        :func:`simulation_section`'s section and data.
    """
    return collect(ctx, "simulation")


def simulation_section(
    config: Config, quick: bool, seed: int, figures: Path
) -> tuple[Section, dict[str, Any]]:
    """One metrics table for all scenarios and controllers, and the paper's plots.

    Parameters
    ----------
    config : Config
        The system simulated (controller and tracking parameters).
    quick : bool
        The quick report's starts, plots and sampled surface.
    seed : int
        Seed of the random starts.
    figures : Path
        Where the figures are written.

    Returns
    -------
    (Section, dict)
        The section (verdict: how each scenario's runs end, with the shares' 95 %
        intervals) and its data: per scenario the aggregates, the runs' records (with
        their ``convergence`` class) and the settling ``band``.
    """
    controllers, engine = controllers_for(config, quick)
    runs = run_all(config, quick, seed, controllers)
    data: dict[str, Any] = {"scenarios": {}, "fuzzy_engine": engine}
    table_rows: list[tuple[str, ...]] = []
    blocks: list = [_engine_note(engine, config)]
    for name, result in runs.items():
        scenario = result.scenario
        table_rows += _table_rows(result.compare(), name)
        data["scenarios"][name] = {
            "title": scenario.title,
            "paper": scenario.paper,
            "duration_s": scenario.duration,
            "window_s": scenario.window,
            "starts": scenario.starts,
            "labels": list(scenario.labels),
            "aggregates": result.aggregates,
            "runs": {c: records(m) for c, m in result.metrics.items()},
            "band": _band(result.metrics["fuzzy"]),
        }
        plotted = ReportSettings.of(quick).plotted
        if plotted is not None and name not in plotted:
            continue
        fuzzy = result.trajectories["fuzzy"]
        xy = f"sim_{name}_xy.png"
        label = result.controller_label("fuzzy")
        plots.plot_xy(
            fuzzy, scenario.labels, f"{scenario.title} - {label}", figures / xy, controller="fuzzy"
        )
        blocks.append(Figure(xy, xy_caption(data["scenarios"][name], config.params.d_s)))
        if len(result.trajectories) > 1:
            compare = f"sim_{name}_compare.png"
            plots.plot_compare(
                result.trajectories,
                scenario.labels,
                f"{scenario.title}: the three controllers on the same starts",
                figures / compare,
            )
            blocks.append(Figure(compare, compare_caption(data["scenarios"][name])))
        if name == "circle":
            hist = "sim_circle_time.png"
            plots.plot_time_histories(
                fuzzy,
                scenario.labels,
                f"{scenario.title} - {label}",
                figures / hist,
                controller="fuzzy",
            )
            blocks.append(Figure(hist, history_caption(data["scenarios"][name])))
    header = ("scenario", "controller", *(_SHARES.get(m, h) for m, _, h, _ in COMPARE_COLUMNS))
    blocks.insert(
        1,
        Table(
            header,
            tuple(table_rows),
            "Metrics per scenario and controller; steady state = second half of each run; "
            f"settled: {_band_text(data['scenarios'][name])}.",
        ),
    )
    verdict, status = _verdict(data, config)
    data["verdict"] = verdict
    return Section("simulation", "Closed-loop simulation", verdict, status, blocks), data


def _band(metrics: dict[str, Any]) -> dict[str, float]:
    """The settling band of a batch: ``d`` [m], ``phi`` [rad] and the ``hold`` [s]."""
    return {"d": metrics["settle_tol"], "phi": metrics["phi_tol"], "hold": metrics["hold"]}


def _band_text(scenario: dict[str, Any]) -> str:
    band = scenario["band"]
    return (
        f"the state stays within {num3(band['d'])} m and {num3(np.degrees(band['phi']))} deg "
        "of its end state, or of the runs' common steady state, for at least the last "
        f"{num3(100 * band['hold'] / scenario['duration_s'])} % of the run"
    )


def share_text(k: int, n: int, what: str = "runs") -> str:
    """A share of runs with its 95 % interval: ``"3/12 runs (25 %, 95 % CI 8.89-53.2 %)"``.

    Parameters
    ----------
    k : int
        Runs where the event happened.
    n : int
        Runs, >= 1.
    what : str
        What was counted (empty: nothing after the count).

    Returns
    -------
    str
        Document text, Wilson's score interval
        (:func:`~fuzzytrack.analysis.simulation.stats.wilson_interval`).
    """
    low, high = wilson_interval(k, n)
    counted = f"{k}/{n} {what}" if what else f"{k}/{n}"
    return f"{counted} ({num3(100 * k / n)} %, 95 % CI {num3(100 * low)}-{num3(100 * high)} %)"


def flag_count(agg: dict[str, Any], flag: str) -> int:
    """How many runs of an aggregate raise a flag (its ``fraction`` times ``n_runs``).

    Parameters
    ----------
    agg : dict
        :func:`~fuzzytrack.analysis.simulation.pipeline.aggregate_runs` of a batch.
    flag : str
        One of :data:`~fuzzytrack.analysis.simulation.metrics.FLAGS`.

    Returns
    -------
    int
        The count of runs.
    """
    return round(agg[flag]["fraction"] * agg["n_runs"])


def _plateau(run: dict[str, Any], label: str, band: dict[str, float]) -> str:
    return (
        f"{label} ends at $|d - d_s|$ = {num3(run['final_distance_error'])} m, its "
        f"$\\varphi$ held within {num3(np.degrees(band['phi']))} deg of "
        f"{num3(np.degrees(run['phi_plateau']))} deg for "
        f"{num3(run['phi_plateau_time'])} s"
        + (
            f", about {num3(run['time_to_band'])} s more at its rate "
            f"{num3(run['steady_rate'])} 1/s"
            if run["time_to_band"]
            else ", entering the band at the end"
        )
    )


def ends_text(scenario: dict[str, Any], controller: str = "fuzzy") -> str:
    """How the runs of one scenario end, each class counted, with its evidence.

    Parameters
    ----------
    scenario : dict
        One scenario of the simulation section's data (``aggregates``, ``runs``,
        ``labels``, ``duration_s``).
    controller : str
        Whose runs.

    Returns
    -------
    str
        E.g. ``"10/12 runs settled (...), the latest at 49.5 s; 2 still converging at the
        end of the 60 s run (slow, not divergent: far ends at ...)"``.
    """
    agg = scenario["aggregates"][controller]
    runs = scenario["runs"][controller]
    counts, n = agg["convergence"], agg["n_runs"]
    latest = agg["settling_time_steady"].get("max")
    parts = [
        share_text(counts["settled"], n, "runs settled")
        + (f", the latest at {num3(latest)} s" if latest is not None else "")
    ]
    converging = [
        (run, label)
        for run, label in zip(runs, scenario["labels"], strict=True)
        if run["convergence"] == "converging"
    ]
    if converging:
        shown = "; ".join(_plateau(run, label, scenario["band"]) for run, label in converging[:3])
        parts.append(
            f"{len(converging)} still converging at the end of the "
            f"{num3(scenario['duration_s'])} s run (slow, not divergent: {shown})"
        )
    for kind, words in (("bounded", "bounded but not settling"), ("diverging", "diverging")):
        if counts[kind]:
            which = ", ".join(
                label
                for run, label in zip(runs, scenario["labels"], strict=True)
                if run["convergence"] == kind
            )
            parts.append(f"{counts[kind]} {words} ({which})")
    return "; ".join(parts)


def _worst_status(scenarios: dict[str, Any]) -> str:
    """``"fail"`` if a fuzzy run diverges or stalls, ``"mixed"`` if one violates the safe
    distance or is still converging, else ``"pass"``."""
    aggs = [sc["aggregates"]["fuzzy"] for sc in scenarios.values()]
    if any(a["convergence"]["bounded"] + a["convergence"]["diverging"] for a in aggs):
        return "fail"
    if any(
        a["convergence"]["converging"] or flag_count(a, "safe_distance_violated") for a in aggs
    ):
        return "mixed"
    return "pass"


def _verdict(data: dict[str, Any], config: Config) -> tuple[str, str]:
    parts = []
    for name, sc in data["scenarios"].items():
        agg = sc["aggregates"]["fuzzy"]
        offset = agg["mean_distance_offset"].get("median")
        violated = flag_count(agg, "safe_distance_violated")
        parts.append(
            f"**{name}**: {ends_text(sc)}; median steady offset $d - d_s$ = {num3(offset)} m; "
            f"the safe distance is violated in {share_text(violated, agg['n_runs'])}"
        )
    subject = (
        "The paper's fuzzy controller"
        if is_paper_system(config)
        else f"The fuzzy controller {system_name(config)}"
    )
    engine = "exact engine" if data["fuzzy_engine"]["engine"] == "exact" else "sampled surface"
    text = (
        f"Tier {tier_text('simulated')}. {subject} against the reference law and Aicardi's "
        f"law on the same starts ({engine}, Euler map (20), $d_s$ = {num(config.params.d_s)} m, "
        f"$\\nu_T$ = {num(config.params.nu_T)} m/s): " + "; ".join(parts) + "."
    )
    return text, _worst_status(data["scenarios"])


def _latest(scenario: dict[str, Any], controller: str) -> str:
    latest = scenario["aggregates"][controller]["settling_time_steady"].get("max")
    counts = scenario["aggregates"][controller]["convergence"]
    n = scenario["aggregates"][controller]["n_runs"]
    when = f"the latest at {num3(latest)} s" if latest is not None else "none settled"
    return f"{controller} {counts['settled']}/{n} settled ({when})"


def xy_caption(scenario: dict[str, Any], d_s: float) -> str:
    """What to see in a scenario's trajectories of the fuzzy controller.

    Parameters
    ----------
    scenario : dict
        One scenario of the simulation section's data.
    d_s : float
        Safe distance [m].

    Returns
    -------
    str
        Document text.
    """
    agg = scenario["aggregates"]["fuzzy"]
    offset = agg["mean_distance_offset"].get("median")
    return (
        f"{scenario['title']} ({scenario['paper']}), fuzzy controller from the named starts "
        f"(circle: start, square: end; dotted circle: $d_s$ = {num(d_s)} m about the target): "
        f"the robots end {num3(offset)} m beyond the safe distance (median steady offset); "
        f"{_latest(scenario, 'fuzzy')}."
    )


def compare_caption(scenario: dict[str, Any]) -> str:
    """What to see when the three controllers run from the same starts.

    Parameters
    ----------
    scenario : dict
        One scenario of the simulation section's data.

    Returns
    -------
    str
        Document text.
    """
    offsets = ", ".join(
        f"{c} {num3(a['mean_distance_offset'].get('median'))} m"
        for c, a in scenario["aggregates"].items()
    )
    settled = "; ".join(_latest(scenario, c) for c in scenario["aggregates"])
    return (
        f"{scenario['title']}: $d$ and $\\varphi$ of each controller (legend) from the same "
        f"starts; dashed line: $d_s$. Median steady offsets $d - d_s$: {offsets}; {settled}."
    )


def history_caption(scenario: dict[str, Any]) -> str:
    """What to see in the time histories of the fuzzy controller (Figure 8).

    Parameters
    ----------
    scenario : dict
        One scenario of the simulation section's data.

    Returns
    -------
    str
        Document text.
    """
    agg = scenario["aggregates"]["fuzzy"]
    return (
        f"{scenario['title']}: $d$, $\\varphi$, $V$ and $\\Omega$ of the fuzzy controller "
        f"against time (Figure 8). $d$ levels off "
        f"{num3(agg['mean_distance_offset'].get('median'))} m above $d_s$ (the dashed line), "
        f"not at it; {ends_text(scenario)}."
    )


def prepare_noise(ctx: ReportContext) -> None:
    """Start the noise study in a worker process.

    Parameters
    ----------
    ctx : ReportContext
        The report being built; the work is submitted under ``"noise"``.
    """
    submit(ctx, "noise", noise_section, ctx.config, ctx.quick, ctx.seed, ctx.figures)


def build_noise(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The noise section, computed by the worker :func:`prepare_noise` started.

    Parameters
    ----------
    ctx : ReportContext
        The report being built.

    Returns
    -------
    (Section, dict)
        :func:`noise_section`'s section and data.
    """
    return collect(ctx, "noise")


def _violations_change(clean: int, noisy: int, n: int) -> str:
    """How the runs that violate the safe distance change with the noise, in words."""
    if clean == noisy:
        return f"the safe distance is violated in {share_text(noisy, n)} with and without noise"
    return (
        f"the runs that violate the safe distance go from {share_text(clean, n)} without "
        f"noise to {share_text(noisy, n)}"
    )


def noise_section(
    config: Config, quick: bool, seed: int, figures: Path
) -> tuple[Section, dict[str, Any]]:
    """The spiral with noise of growing amplitude, fuzzy against the baselines.

    Parameters
    ----------
    config : Config
        The system simulated (controller and tracking parameters).
    quick : bool
        The quick report's noise levels, starts and sampled surface.
    seed : int
        Seed of the starts and of the noise.
    figures : Path
        Where the figures are written.

    Returns
    -------
    (Section, dict)
        The section and its data: ``levels``, ``aggregates`` per controller and level,
        ``verdict``, ``fuzzy_engine``.
    """
    params = config.params
    controllers, engine = controllers_for(config, quick)
    levels = ReportSettings.of(quick).noise_levels
    results: dict[str, dict[str, Any]] = {c: {} for c in controllers}
    for i, level in enumerate(levels):
        part = _part(i, len(levels), f"spiral, noise {100 * level:.0f} %")
        last = _simulate(config, "spiral", quick, seed, controllers, level, part)
        for c, agg in last.aggregates.items():
            results[c][f"{num(level)}"] = agg
    scenario = last.scenario
    figure = "noise_spiral_inputs.png"
    plots.plot_noise(
        last.trajectories["fuzzy"],
        0,
        scenario.labels[0],
        f"{scenario.title}, noise {100 * levels[-1]:.0f} % - {last.controller_label('fuzzy')}",
        figures / figure,
        controller="fuzzy",
    )
    xy = "noise_spiral_xy.png"
    if not quick:
        plots.plot_xy(
            last.trajectories["fuzzy"],
            scenario.labels,
            f"{scenario.title}, noise {100 * levels[-1]:.0f} % - {last.controller_label('fuzzy')}",
            figures / xy,
            controller="fuzzy",
        )
    metric_plot = "noise_metrics.png"
    plots_noise_metrics(results, levels, figures / metric_plot)
    rows = []
    for c, by_level in results.items():
        for level in levels:
            agg = by_level[f"{num(level)}"]
            rows.append(
                (
                    c,
                    f"{100 * level:.0f}",
                    num3(agg["rms_distance_error"].get("mean")),
                    num3(agg["mean_distance_offset"].get("mean")),
                    num3(agg["min_distance"].get("min_outside")),
                    share_text(flag_count(agg, "safe_distance_violated"), agg["n_runs"], ""),
                    num3(np.degrees(agg["steady_state_abs_phi"].get("mean", np.nan))),
                    num3(agg["effort_omega"].get("mean")),
                )
            )
    fuzzy = results["fuzzy"]
    clean, noisy = fuzzy[f"{num(levels[0])}"], fuzzy[f"{num(levels[-1])}"]
    n = noisy["n_runs"]
    verdict = (
        f"Tier {tier_text('simulated')}. On the spiral, noise of {num3(100 * levels[-1])} % "
        "(of the true $d$ and $|\\varphi|$) changes "
        + (
            "the fuzzy controller's RMS distance error"
            if is_paper_system(config)
            else f"the RMS distance error of the fuzzy controller {system_name(config)}"
        )
        + f" from {num3(clean['rms_distance_error']['mean'])} m to "
        f"{num3(noisy['rms_distance_error']['mean'])} m; "
        + _violations_change(
            flag_count(clean, "safe_distance_violated"),
            flag_count(noisy, "safe_distance_violated"),
            n,
        )
        + " (smallest distance "
        f"{num3(noisy['min_distance'].get('min_outside'))} m against $d_s$ = {num(params.d_s)} m)"
        "."
    )
    status = "pass" if noisy["safe_distance_violated"]["fraction"] == 0 else "mixed"
    blocks = [
        Table(
            (
                "controller",
                "noise [%]",
                "RMS $|d - d_s|$ [m]",
                "offset $d - d_s$ [m]",
                "min $d$ [m]",
                "runs violating $d_s$",
                "steady $|\\varphi|$ [deg]",
                "$|\\Omega|$ integrated [rad]",
            ),
            tuple(rows),
            "Spiral target with distance-dependent additive noise (uniform, amplitude = "
            "fraction of the true d and |phi|), same starts and noise for every controller.",
        ),
        Figure(
            metric_plot,
            "RMS distance error and share of runs violating $d_s$ against the noise "
            "amplitude, one line per controller (legend): the fuzzy controller's error goes "
            f"from {num3(clean['rms_distance_error']['mean'])} m to "
            f"{num3(noisy['rms_distance_error']['mean'])} m.",
        ),
        Figure(
            figure,
            f"True and measured $d$ and $\\varphi$ of one run at {num3(100 * levels[-1])} % "
            "noise (Figure 13): the measurement scatters about the true value in proportion "
            "to it.",
        ),
        *(
            []
            if quick
            else [
                Figure(
                    xy,
                    f"Trajectories at {num3(100 * levels[-1])} % noise (Figure 14): the robots "
                    "still follow the spiral; the smallest distance is "
                    f"{num3(noisy['min_distance'].get('min_outside'))} m.",
                )
            ]
        ),
        _engine_note(engine, config),
        Paragraph(
            "The noise model is fuzzytrack's reading of the paper's 'distance-dependent "
            "additive noise': the paper gives no distribution."
        ),
    ]
    data = {
        "levels": list(levels),
        "aggregates": results,
        "verdict": verdict,
        "fuzzy_engine": engine,
    }
    return Section("noise", "Noise robustness", verdict, status, blocks), data


def plots_noise_metrics(
    results: dict[str, dict[str, Any]], levels: Sequence[float], path: Path
) -> None:
    """RMS distance error and violation rate against the noise amplitude, per controller.

    Parameters
    ----------
    results : dict
        Controller -> noise level (as text) -> aggregates.
    levels : sequence of float
        The noise amplitudes (fractions of the true values).
    path : Path
        Destination PNG.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    pct = 100 * np.asarray(levels)
    for c, by_level in results.items():
        rms = [by_level[f"{lv:g}"]["rms_distance_error"].get("mean", np.nan) for lv in levels]
        viol = [100 * by_level[f"{lv:g}"]["safe_distance_violated"]["fraction"] for lv in levels]
        color = plots.CONTROLLER_COLORS.get(c)
        axes[0].plot(pct, rms, "o-", color=color, label=c)
        axes[1].plot(pct, viol, "o-", color=color, label=c)
    axes[0].set_ylabel("mean RMS |d - d_s| [m]")
    axes[1].set_ylabel("runs violating d_s [%]")
    for ax in axes:
        ax.set_xlabel("noise amplitude [% of true value]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Spiral target: robustness to measurement noise")
    fig.tight_layout()
    save_figure(fig, path)
