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

from pathlib import Path
from typing import Any

import numpy as np
from fuzzytrack.analysis.simulation.baselines import fitted_gain, make_controllers
from fuzzytrack.analysis.simulation.lookup import interpolation_error
from fuzzytrack.analysis.simulation.metrics import records
from fuzzytrack.analysis.simulation.names import CONTROLLERS, SCENARIOS
from fuzzytrack.analysis.simulation.pipeline import COMPARE_COLUMNS, SimulationResult, simulate
from fuzzytrack.controller.config import Config
from fuzzytrack.reports.plots import simulation as plots
from fuzzytrack.reports.plots.figures import save_figure
from fuzzytrack.reports.stability.assembly.builder import ReportContext, collect, submit
from fuzzytrack.reports.stability.assembly.document import Figure, Paragraph, Section, Table
from fuzzytrack.reports.stability.assembly.settings import ReportSettings
from fuzzytrack.reports.stability.sections.system import is_paper_system, system_name
from fuzzytrack.reports.text import compare_cells, num, num3


def _table_rows(rows: list[dict], scenario: str) -> list[tuple[str, ...]]:
    return [(scenario, row["controller"], *compare_cells(row)) for row in rows]


def controllers_for(config: Config, quick: bool) -> tuple[dict[str, Any], dict[str, Any]]:
    """The three controllers, and how the fuzzy one is evaluated.

    The baselines take the fuzzy surface's least-squares gain
    (:func:`~fuzzytrack.analysis.simulation.baselines.fitted_gain`); when it is not
    positive, only the fuzzy controller is run, and ``engine["baselines"]`` says why.

    The full report uses the exact engine; ``quick`` uses the sampled-surface fast
    path (:class:`fuzzytrack.analysis.simulation.lookup.SampledSurface`) and states its measured
    error.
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
            f"the baselines are not run: the least-squares gain of Omega_F ~ k phi is "
            f"k = {num3(gain)} 1/s, not positive (the fuzzy law turns away from the target "
            "on average), and both baselines need k > 0"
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


def _simulate(
    config: Config, name: str, quick: bool, seed: int, controllers: dict, noise: float = 0.0
) -> SimulationResult:
    """One scenario with the three controllers, from ``ReportSettings.starts`` (exact engine unless
    ``quick``).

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
        progress=False,
    )


def run_all(
    config: Config, quick: bool, seed: int, controllers: dict
) -> dict[str, SimulationResult]:
    """Simulate every scenario with the controllers: ``name -> result``."""
    return {name: _simulate(config, name, quick, seed, controllers) for name in SCENARIOS}


def prepare(ctx: ReportContext) -> None:
    """Start the scenario simulations (and their plots) in a worker process."""
    submit(ctx, "simulation", simulation_section, ctx.config, ctx.quick, ctx.seed, ctx.figures)


def build(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The simulation section, computed by the worker :func:`prepare` started."""
    return collect(ctx, "simulation")


def simulation_section(
    config: Config, quick: bool, seed: int, figures: Path
) -> tuple[Section, dict[str, Any]]:
    """One metrics table for all scenarios and controllers, and the paper's plots."""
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
        }
        plotted = ReportSettings.of(quick).plotted
        if plotted is not None and name not in plotted:
            continue
        fuzzy = result.trajectories["fuzzy"]
        xy = f"sim_{name}_xy.png"
        label = result.controller_label("fuzzy")
        plots.plot_xy(fuzzy, scenario.labels, f"{scenario.title} - {label}", figures / xy)
        blocks.append(
            Figure(xy, f"{scenario.title} ({scenario.paper}): fuzzy controller, named starts.")
        )
        if len(result.trajectories) > 1:
            compare = f"sim_{name}_compare.png"
            plots.plot_compare(
                result.trajectories,
                scenario.labels,
                f"{scenario.title}: the three controllers on the same starts",
                figures / compare,
            )
            blocks.append(
                Figure(compare, f"{scenario.title}: d and phi of each controller, same starts.")
            )
        if name == "circle":
            hist = "sim_circle_time.png"
            plots.plot_time_histories(
                fuzzy, scenario.labels, f"{scenario.title} - {label}", figures / hist
            )
            blocks.append(Figure(hist, "Circle: d, phi, V and Omega against time (Figure 8)."))
    header = ("scenario", "controller", *(h for _, _, h, _ in COMPARE_COLUMNS))
    blocks.insert(
        1,
        Table(
            header,
            tuple(table_rows),
            "Metrics per scenario and controller; steady state = second half of each run.",
        ),
    )
    verdict, status = _verdict(data, config)
    data["verdict"] = verdict
    return Section("simulation", "Closed-loop simulation", verdict, status, blocks), data


def _verdict(data: dict[str, Any], config: Config) -> tuple[str, str]:
    parts = []
    worst = "pass"
    for name, sc in data["scenarios"].items():
        agg = sc["aggregates"]["fuzzy"]
        settled = agg["settling_time_steady"]["n_finite"]
        offset = agg["mean_distance_offset"].get("mean")
        violated = agg["safe_distance_violated"]["fraction"]
        parts.append(
            f"{name}: {settled}/{agg['n_runs']} runs settled, mean offset "
            f"d - d_s = {offset:.2f} m, safe distance violated in {100 * violated:.0f} % of runs"
        )
        if violated > 0 or settled < agg["n_runs"]:
            worst = "mixed"
    text = (
        (
            "The paper's fuzzy controller"
            if is_paper_system(config)
            else f"The fuzzy controller {system_name(config)}"
        )
        + " against the reference law and Aicardi's law on the "
        "same starts (exact engine, Euler map (20)): " + "; ".join(parts) + "."
    )
    return text, worst


def prepare_noise(ctx: ReportContext) -> None:
    """Start the noise study in a worker process."""
    submit(ctx, "noise", noise_section, ctx.config, ctx.quick, ctx.seed, ctx.figures)


def build_noise(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The noise section, computed by the worker :func:`prepare_noise` started."""
    return collect(ctx, "noise")


def noise_section(
    config: Config, quick: bool, seed: int, figures: Path
) -> tuple[Section, dict[str, Any]]:
    """The spiral with noise of growing amplitude, fuzzy against the baselines."""
    params = config.params
    controllers, engine = controllers_for(config, quick)
    levels = ReportSettings.of(quick).noise_levels
    results: dict[str, dict[str, Any]] = {c: {} for c in controllers}
    for level in levels:
        last = _simulate(config, "spiral", quick, seed, controllers, level)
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
    )
    xy = "noise_spiral_xy.png"
    if not quick:
        plots.plot_xy(
            last.trajectories["fuzzy"],
            scenario.labels,
            f"{scenario.title}, noise {100 * levels[-1]:.0f} % - {last.controller_label('fuzzy')}",
            figures / xy,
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
                    f"{agg['rms_distance_error'].get('mean', float('nan')):.3f}",
                    f"{agg['mean_distance_offset'].get('mean', float('nan')):.3f}",
                    f"{agg['min_distance'].get('min_outside') or float('nan'):.2f}",
                    f"{100 * agg['safe_distance_violated']['fraction']:.0f}",
                    f"{np.degrees(agg['steady_state_abs_phi'].get('mean', float('nan'))):.1f}",
                    f"{agg['effort_omega'].get('mean', float('nan')):.2f}",
                )
            )
    fuzzy = results["fuzzy"]
    clean, noisy = fuzzy[f"{num(levels[0])}"], fuzzy[f"{num(levels[-1])}"]
    verdict = (
        f"On the spiral, noise of {100 * levels[-1]:.0f} % raises "
        + (
            "the fuzzy controller's RMS distance error"
            if is_paper_system(config)
            else f"the RMS distance error of the fuzzy controller {system_name(config)}"
        )
        + f" from {clean['rms_distance_error']['mean']:.3f} m to "
        f"{noisy['rms_distance_error']['mean']:.3f} m, and the share of runs that violate the "
        f"safe distance from {100 * clean['safe_distance_violated']['fraction']:.0f} % to "
        f"{100 * noisy['safe_distance_violated']['fraction']:.0f} % "
        f"(smallest distance {noisy['min_distance'].get('min_outside') or float('nan'):.2f} m "
        f"against d_s = {num(params.d_s)} m)."
    )
    status = "pass" if noisy["safe_distance_violated"]["fraction"] == 0 else "mixed"
    blocks = [
        Table(
            (
                "controller",
                "noise [%]",
                "RMS abs(d-d_s) [m]",
                "offset [m]",
                "min d [m]",
                "violated [%]",
                "steady abs(phi) [deg]",
                "int abs(Omega) [rad]",
            ),
            tuple(rows),
            "Spiral target with distance-dependent additive noise (uniform, amplitude = "
            "fraction of the true d and |phi|), same starts and noise for every controller.",
        ),
        Figure(metric_plot, "Metrics against the noise amplitude."),
        Figure(figure, "True and measured inputs at the largest noise (Figure 13)."),
        *([] if quick else [Figure(xy, "Trajectories at the largest noise (Figure 14).")]),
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


def plots_noise_metrics(results: dict[str, dict[str, Any]], levels, path) -> None:
    """RMS distance error and violation rate against the noise amplitude, per controller."""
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
