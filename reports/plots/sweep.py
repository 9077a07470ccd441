"""Figure files of a parameter sweep: every figure its spec calls for, as PNGs.

The figures are drawn by :mod:`fuzzytrack.analysis.sweeps.figures`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from fuzzytrack.analysis.figures import plain_text
from fuzzytrack.analysis.sweeps.figures import (
    DEFAULT_METRICS,
    against_figure,
    heatmap_figure,
    question_figure,
)
from fuzzytrack.reports.plots.figures import save_figure

__all__ = ["sweep_figures"]


#: The violation rate of the simulation task.
VIOLATION = "simulate.safe_distance_violated.fraction"
#: Ultimate-bound columns drawn against nu_T, per task.
BOUNDS = {
    "gains": ("gains.corrected_condition.annulus.d_bound",),
    "region": ("region.ultimate_bound", "region.distance_band"),
}
#: Parameters that set the target speed nu_T.
SPEED_PARAMETERS = ("nu_T_ratio", "nu_T", "nu_R")


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text).strip("_")


def _title(spec, flat: list[dict], column: str) -> str:
    """The spec's title (to draw), with the tier's label for a region column (never unlabelled)."""
    if not column.startswith("region."):
        return plain_text(spec.title)
    labels = {r["region.tier_label"] for r in flat if r.get("region.tier_label")}
    return (
        f"{plain_text(spec.title)}\n[{' / '.join(sorted(labels)) or spec.region.tier + ' tier'}]"
    )


def _others(swept: Sequence[str], *shown: str | None) -> list[str]:
    return [n for n in swept if n not in shown]


def _mark(question, reply: dict | None, x: str, y: str, metric: str):
    """The heat-map cell of the question's answer, if the map shows its slice and metric."""
    if not reply or reply["holds_up_to"] is None or question.metric != metric:
        return None
    fixed = {question.along: reply["holds_up_to"], **question.where}
    return (fixed[x], fixed[y]) if {x, y} <= set(fixed) else None


def sweep_figures(spec, points, rows: dict, reply: dict | None, folder: Path) -> list[Path]:
    """Every figure the spec calls for, written to ``folder``.

    * heat maps: ``[plots] heatmaps``, or by default the main metrics of each
      task over the first two swept parameters (against the one swept
      parameter if there is only one);
    * the safe-distance violation rate against noise, when noise is swept
      (one line per target speed);
    * the ultimate bound (and the guaranteed distance band) against ``nu_T``
      [m/s], when the region task or the gain check runs and a speed is swept
      (region figures carry the tier in their title);
    * the answer of ``[question]``, its cell outlined on the heat maps.

    Parameters
    ----------
    spec : fuzzytrack.analysis.sweeps.spec.SweepSpec
    points : list of fuzzytrack.analysis.sweeps.spec.Point
    rows : dict
        ``point_id -> row``.
    reply : dict or None
        From :func:`fuzzytrack.analysis.sweeps.question.answer`.
    folder : Path

    Returns
    -------
    list of Path
    """
    from fuzzytrack.analysis.sweeps.store import table

    flat = table(points, rows)
    swept = spec.swept
    if not flat or not swept:
        return []
    files = []
    tasks = [t for t in DEFAULT_METRICS if getattr(spec, t) is not None]
    metrics = [m for t in tasks for m in DEFAULT_METRICS[t]]
    maps = list(spec.heatmaps) or (
        [(swept[0], swept[1], m) for m in metrics] if len(swept) >= 2 else []
    )
    for x, y, metric in maps:
        name = folder / f"heatmap_{_slug(metric)}__{_slug(x)}__{_slug(y)}.png"
        mark = _mark(spec.question, reply, x, y, metric)
        title = _title(spec, flat, metric)
        figure = heatmap_figure(flat, x, y, metric, title, _others(swept, x, y), mark)
        files.append(save_figure(figure, name, crop=True))
    if len(swept) == 1:
        against_speed = {c for t in tasks for c in BOUNDS.get(t, ())}
        for metric in metrics:
            if swept[0] in SPEED_PARAMETERS and metric in against_speed:
                continue  # drawn against nu_T [m/s] below
            name = folder / f"{_slug(metric)}__{_slug(swept[0])}.png"
            figure = against_figure(flat, swept[0], metric, _title(spec, flat, metric))
            files.append(save_figure(figure, name, crop=True))
    if spec.simulate is not None and "noise" in swept:
        others = _others(swept, "noise")
        lines = next((n for n in SPEED_PARAMETERS if n in others), others[0] if others else None)
        name = folder / "violation_vs_noise.png"
        averaged = _others(others, lines)
        title = plain_text(spec.title)
        figure = against_figure(flat, "noise", VIOLATION, title, lines, averaged)
        files.append(save_figure(figure, name, crop=True))
    speeds = [n for n in SPEED_PARAMETERS if n in swept]
    if speeds:
        others = _others(swept, *speeds)
        lines = "lambda" if "lambda" in others else None
        nu_R = {r["config.nu_R"] for r in flat if r.get("config.nu_R") is not None}
        reference = (
            (nu_R.pop(), "nu_T = nu_R (Theorem 1 needs nu_T < nu_R)") if len(nu_R) == 1 else None
        )
        for task, columns in BOUNDS.items():
            if getattr(spec, task) is None:
                continue
            for column in columns:
                title = _title(spec, flat, column)
                name = folder / f"{_slug(column.split('.', 1)[1])}_vs_speed_{task}.png"
                figure = against_figure(
                    flat, "config.nu_T", column, title, lines, _others(others, lines), reference
                )
                files.append(save_figure(figure, name, crop=True))
    if reply is not None:
        runs = ""
        if spec.simulate is not None and spec.question.metric.startswith("simulate."):
            s = spec.simulate
            runs = f" ({s.starts} starts x {s.seeds} noise seeds per point)"
        figure = question_figure(reply, plain_text(spec.title) + runs)
        files.append(save_figure(figure, folder / "question.png", crop=True))
    return files
