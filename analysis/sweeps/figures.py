"""Figures of a parameter sweep, drawn from its tidy table
(:mod:`fuzzytrack.analysis.sweeps.store`); each function returns a matplotlib Figure
(:mod:`fuzzytrack.reports.plots.sweep` writes them as PNGs).

* :func:`heatmap_figure`: a metric over two swept parameters (other swept
  parameters averaged, and said so), failed or missing points hatched;
* :func:`against_figure`: a metric against one parameter, one line per value of
  another (colour bar), e.g. the safe-distance violation rate against noise,
  or the ultimate bound against ``nu_T``;
* :func:`question_figure`: the answer to the spec's ``[question]``: the metric
  along the scanned parameter, the criterion, and where it stops holding.

Inputs are the flat rows of :func:`fuzzytrack.analysis.sweeps.store.table` (parameter
names and ``<task>.<metric>.<statistic>`` columns); a missing value is NaN.
Fractions of runs are drawn in per cent.  Text from the spec (its title,
parameter keys, the question's statement) is drawn as written
(:func:`fuzzytrack.analysis.figures.plain_text`).  Points where a criterion holds,
fails or is unknown have the passing, failing and undecided colours of
:mod:`fuzzytrack.analysis.palette`.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from fuzzytrack.analysis import palette
from fuzzytrack.analysis.figures import plain_text
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator
from numpy.typing import NDArray

__all__ = ["DEFAULT_METRICS", "against_figure", "heatmap_figure", "question_figure"]

Array = NDArray[np.float64]

#: Axis labels of the named parameters (SI units).
PARAMETER_LABELS = {
    "nu_T_ratio": "target speed ratio nu_T / nu_R [-]",
    "noise": "measurement noise amplitude [% of the true d and phi]",
    "d_s": "safe distance d_s [m]",
    "nu_R": "robot speed nu_R [m/s]",
    "nu_T": "target speed nu_T [m/s]",
    "config.nu_T": "target speed nu_T [m/s]",
    "K_omega": "steering gain K_omega [1/s]",
    "b": "velocity band b [m]",
    "T": "sampling period T [s]",
    "lambda": "Lyapunov weight lambda [1/m in V, 1/m^2 in W]",
}
#: Units of the simulation metrics (:mod:`fuzzytrack.analysis.simulation.metrics`).
METRIC_UNITS = {
    "final_distance_error": "m",
    "rms_distance_error": "m",
    "max_distance_error": "m",
    "mean_distance_offset": "m",
    "settling_time": "s",
    "settling_time_steady": "s",
    "min_distance": "m",
    "violation_depth": "m",
    "violation_time": "s",
    "steady_state_abs_phi": "rad",
    "steady_state_abs_phi_max": "rad",
    "effort_omega": "rad",
    "effort_wheels": "rad",
    "time_saturated": "s",
    "time_at_max_speed": "s",
}
#: Labels of gain-check columns (:func:`fuzzytrack.analysis.sweeps.tasks.gains_point`).
GAINS_LABELS = {
    "gains.k_min": "k_min over the grid [1/s]",
    "gains.k_max": "k_max over the grid [1/s]",
    "gains.sector_violation_fraction": "k <= 0 on [% of the (d, phi) grid]",
    "gains.paper_condition.fraction": "paper's gain bound holds on [% of the (d, phi) grid]",
    "gains.corrected_condition.fraction": "corrected condition holds on [% of the (d, phi) grid]",
    "gains.corrected_condition.annulus.d_bound": (
        "ultimate bound on |d - d_s|, corrected candidate, sampled [m]"
    ),
    "gains.corrected_condition.annulus.phi_bound": (
        "ultimate bound on |phi|, corrected candidate, sampled [rad]"
    ),
}
#: Labels of region columns (:func:`fuzzytrack.analysis.sweeps.tasks.region_point`).
REGION_LABELS = {
    "region.ultimate_bound": "ultimate bound b* (level of W) [rad^2]",
    "region.roa_level": "region-of-attraction level c* of W [rad^2]",
    "region.distance_band": "guaranteed |d - d_s| in {W <= b*} [m]",
    "region.phi_band": "guaranteed |phi| in {W <= b*} [rad]",
    "region.lambda": "lambda of the region [1/m^2]",
}
#: Parameters shown in per cent.
PERCENT_PARAMETERS = ("noise",)
#: Cells annotated with their value when the heat map has at most this many.
MAX_ANNOTATED = 160


def is_fraction(column: str) -> bool:
    """Whether a result column is a fraction (of runs or of the grid: drawn in per cent)."""
    return column.endswith("fraction")


def parameter_label(name: str) -> str:
    """Axis label of a parameter with its unit (dotted keys: the key and its universe's unit)."""
    if name in PARAMETER_LABELS:
        return PARAMETER_LABELS[name]
    if ".inputs.d." in f".{name}":
        return f"{plain_text(name)} [m]"
    if ".inputs.phi." in f".{name}" or ".output." in f".{name}":
        return f"{plain_text(name)} [deg]"
    return plain_text(name)


def metric_label(column: str) -> str:
    """Label of a result column with its unit, e.g. ``violation_depth (max) [m]``."""
    parts = column.split(".")
    if column in GAINS_LABELS or column in REGION_LABELS:
        return {**GAINS_LABELS, **REGION_LABELS}[column]
    if is_fraction(column) and parts[0] == "simulate":
        return f"{plain_text(parts[-2].replace('_', ' '))} [% of runs]"
    if len(parts) >= 3 and parts[0] == "simulate":
        unit = METRIC_UNITS.get(parts[1])
        return f"{plain_text(parts[1])} ({plain_text(parts[2])})" + (f" [{unit}]" if unit else "")
    return plain_text(column)


def _scale(name: str) -> float:
    return 100.0 if name in PERCENT_PARAMETERS or is_fraction(name) else 1.0


def _value(row: dict[str, Any], column: str) -> float:
    """A cell as a float: NaN when missing; ``"inf"``-like strings as their float."""
    v = row.get(column)
    if isinstance(v, bool | int | float):
        return float(v)
    if v in ("inf", "-inf", "nan"):
        return float(v)
    return np.nan


def pivot(
    rows: Sequence[dict[str, Any]], x: str, y: str, metric: str
) -> tuple[Array, Array, Array]:
    """The mean of ``metric`` per ``(x, y)`` cell, over every other parameter.

    Returns
    -------
    xs : ndarray, shape (nx,)
        Sorted distinct values of ``x``.
    ys : ndarray, shape (ny,)
        Sorted distinct values of ``y``.
    z : ndarray, shape (ny, nx)
        Mean of the finite values; NaN where there is none (failed or missing).
    """
    xs = np.unique([_value(r, x) for r in rows])
    ys = np.unique([_value(r, y) for r in rows])
    total = np.zeros((ys.size, xs.size))
    count = np.zeros((ys.size, xs.size))
    for r in rows:
        v = _value(r, metric)
        if np.isfinite(v):
            i = np.searchsorted(ys, _value(r, y))
            j = np.searchsorted(xs, _value(r, x))
            total[i, j] += v
            count[i, j] += 1
    with np.errstate(invalid="ignore"):
        return xs, ys, np.where(count > 0, total / count, np.nan)


def cell_edges(values: Array) -> tuple[Array, bool]:
    """Cell edges around sorted centres, and whether the axis is logarithmic.

    Geometric spacing (all positive, constant ratio, at least 3 values) gets
    geometric midpoints and a log axis; otherwise arithmetic midpoints.
    """
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        half = 0.5 * abs(v[0]) or 0.5
        return np.array([v[0] - half, v[0] + half]), False
    log = bool(
        v.size >= 3 and (v > 0).all() and np.allclose(np.diff(np.log(v)), np.log(v[1] / v[0]))
    )
    u = np.log(v) if log else v
    mid = 0.5 * (u[1:] + u[:-1])
    edges = np.concatenate([[u[0] - (mid[0] - u[0])], mid, [u[-1] + (u[-1] - mid[-1])]])
    return (np.exp(edges) if log else edges), log


def _log_axis(ax: plt.Axes, axis, values: Array) -> None:
    """A logarithmic axis ticked at the grid's values, in plain numbers."""
    (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
    axis.set_major_locator(FixedLocator(values))
    axis.set_major_formatter(FixedFormatter([f"{v:.3g}" for v in values]))
    axis.set_minor_locator(NullLocator())


def _averaged(names: Sequence[str]) -> str:
    return f" (mean over {plain_text(', '.join(names))})" if names else ""


def heatmap_figure(
    rows: Sequence[dict[str, Any]],
    x: str,
    y: str,
    metric: str,
    title: str,
    averaged: Sequence[str] = (),
    mark: tuple[float, float] | None = None,
) -> Figure:
    """Heat map of ``metric`` over the parameters ``x`` and ``y``.

    Parameters
    ----------
    rows : sequence of dict
        Flat table rows.
    x, y : str
        Parameter columns.
    metric : str
        Result column.
    title : str
        The title's first line.
    averaged : sequence of str
        The swept parameters the cells average over (the title says so).
    mark : (float, float), optional
        A cell ``(x, y)`` to outline in white (e.g. the answer of the question).

    Returns
    -------
    Figure
    """
    xs, ys, z = pivot(rows, x, y, metric)
    sx, sy, sz = _scale(x), _scale(y), _scale(metric)
    ex, log_x = cell_edges(xs * sx)
    ey, log_y = cell_edges(ys * sy)
    fig, ax = plt.subplots(figsize=(9.0, 6.0))
    ax.add_patch(plt.Rectangle((ex[0], ey[0]), ex[-1] - ex[0], ey[-1] - ey[0], fill=False,
                               hatch="//", color=palette.UNDEFINED, lw=0, zorder=0))  # fmt: skip
    limits = {"vmin": 0.0, "vmax": 100.0} if is_fraction(metric) else {}
    mesh = ax.pcolormesh(
        ex, ey, np.ma.masked_invalid(z * sz), cmap="viridis", shading="flat", **limits
    )
    bar = fig.colorbar(mesh, ax=ax)
    bar.set_label(metric_label(metric))
    if z.size <= MAX_ANNOTATED:
        finite = z[np.isfinite(z)] * sz
        middle = 0.5 * (finite.min() + finite.max()) if finite.size else 0.0
        size, digits = (7, 3) if z.size <= 60 else (6, 2)
        for i, yv in enumerate(ys * sy):
            for j, xv in enumerate(xs * sx):
                if np.isfinite(z[i, j]):
                    color = "k" if z[i, j] * sz > middle else "w"
                    ax.text(xv, yv, f"{z[i, j] * sz:.{digits}g}", ha="center", va="center",
                            fontsize=size, color=color)  # fmt: skip
    if mark is not None:
        j, i = np.searchsorted(xs, mark[0]), np.searchsorted(ys, mark[1])
        ax.add_patch(plt.Rectangle((ex[j], ey[i]), ex[j + 1] - ex[j], ey[i + 1] - ey[i],
                                   fill=False, ec="white", lw=2.5, zorder=3))  # fmt: skip
    for axis, log, values in ((ax.xaxis, log_x, xs * sx), (ax.yaxis, log_y, ys * sy)):
        if log:
            _log_axis(ax, axis, values)
    ax.set_xlim(ex[0], ex[-1])
    ax.set_ylim(ey[0], ey[-1])
    ax.set_xlabel(parameter_label(x))
    ax.set_ylabel(parameter_label(y))
    missing = int(np.isnan(z).sum())
    note = f"; hatched: {missing} cells failed or missing" if missing else ""
    ax.set_title(f"{title}\n{metric_label(metric)}{_averaged(averaged)}{note}", fontsize=10)
    return fig


def against_figure(
    rows: Sequence[dict[str, Any]],
    x: str,
    metric: str,
    title: str,
    lines: str | None = None,
    averaged: Sequence[str] = (),
    reference: tuple[float, str] | None = None,
) -> Figure:
    """``metric`` against the parameter ``x``, one line per value of ``lines``.

    Parameters
    ----------
    rows : sequence of dict
        Flat table rows.
    x : str
        Parameter (or ``config.*``) column on the horizontal axis.
    metric : str
        Result column on the vertical axis.
    title : str
        The title's first line.
    lines : str, optional
        Parameter whose values give one line each, coloured by value (colour bar).
    averaged : sequence of str
        The swept parameters each point averages over (the title says so).
    reference : (float, str), optional
        A vertical line at ``x`` value with a label (e.g. ``nu_T = nu_R``).

    Returns
    -------
    Figure
    """
    fig, ax = plt.subplots(figsize=(9.0, 5.5))
    sx, sy = _scale(x), _scale(metric)
    if lines is None:
        xs, _, z = pivot([{**r, "_": 0.0} for r in rows], x, "_", metric)
        ax.plot(xs * sx, z[0] * sy, "o-", color=palette.NEUTRAL)
        missing = np.isnan(z[0])
        if missing.any():
            ax.plot(xs[missing] * sx, np.zeros(missing.sum()), "x", color=palette.FAILING, ms=8,
                    transform=ax.get_xaxis_transform(), clip_on=False,
                    label="no value (no result, or the point failed)")  # fmt: skip
            ax.legend(loc="best", fontsize=9)
    else:
        xs, vs, z = pivot(rows, x, lines, metric)
        norm = Normalize(vs.min(), vs.max() if vs.max() > vs.min() else vs.min() + 1.0)
        cmap = plt.get_cmap("plasma")
        for value, line in zip(vs, z, strict=True):
            ax.plot(xs * sx, line * sy, "o-", ms=3.5, lw=1.3, color=cmap(norm(value)))
        bar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax)
        bar.set_label(parameter_label(lines))
    if reference is not None:
        ax.axvline(reference[0] * sx, color=palette.LIMIT, ls=":", lw=1.2, label=reference[1])
        ax.legend(loc="best", fontsize=9)
    if is_fraction(metric):
        ax.set_ylim(-3.0, 103.0)
    ax.set_xlabel(parameter_label(x))
    ax.set_ylabel(metric_label(metric))
    ax.grid(alpha=0.3)
    ax.set_title(f"{title}\n{metric_label(metric)}{_averaged(averaged)}", fontsize=10)
    return fig


def question_figure(answer: dict[str, Any], title: str) -> Figure:
    """The answer of a sweep's question: the metric along the scanned parameter.

    Points where the criterion holds have the passing colour, where it fails the failing
    one, unknown the undecided one (:mod:`fuzzytrack.analysis.palette`);
    the criterion is a dashed line and the range where it holds is shaded.

    Parameters
    ----------
    answer : dict
        From :func:`fuzzytrack.analysis.sweeps.question.answer`.
    title : str
        The title's first line.

    Returns
    -------
    Figure
    """
    along, metric = answer["along"], answer["metric"]
    sx, sy = _scale(along), _scale(metric)
    xs = np.array([v[along] for v in answer["values"]]) * sx
    ys = np.array([np.nan if v["metric"] is None else v["metric"] for v in answer["values"]]) * sy
    fig, ax = plt.subplots(figsize=(9.0, 5.5))
    ax.plot(xs, ys, "-", color=palette.NEUTRAL_LIGHT, lw=1, zorder=1)
    for state, color, label in ((True, palette.PASSING, "holds"),
                                (False, palette.FAILING, "fails"),
                                (None, palette.UNDECIDED, "unknown")):  # fmt: skip
        sel = np.array([v["holds"] is state for v in answer["values"]], dtype=bool)
        if sel.any():
            shown = np.where(np.isnan(ys[sel]), 0.0, ys[sel])
            ax.plot(xs[sel], shown, "o", color=color, ms=7, mec="k", label=label, zorder=3)
    ax.axhline(answer["at_most"] * sy, color=palette.LIMIT, ls="--", lw=1.2,
               label=f"criterion: at most {answer['at_most'] * sy:g}")  # fmt: skip
    if answer["holds_up_to"] is not None:
        limit = f"holds up to {plain_text(along)} = {answer['holds_up_to'] * sx:g}"
        ax.axvspan(xs.min(), answer["holds_up_to"] * sx, color=palette.PASSING, alpha=0.12,
                   label=limit)  # fmt: skip
    ax.set_xlabel(parameter_label(along))
    ax.set_ylabel(metric_label(metric))
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    where = ", ".join(f"{k} = {v * _scale(k):g}{' %' if k in PERCENT_PARAMETERS else ''}"
                      for k, v in answer["where"].items())  # fmt: skip
    wrapped = plain_text(textwrap.fill(answer["statement"], 100))
    head = textwrap.fill(title + (f", at {plain_text(where)}" if where else ""), 100)
    ax.set_title(f"{head}\n{wrapped}", fontsize=9.5)
    return fig


#: Heat-map metrics drawn by default, per task present in the spec.
DEFAULT_METRICS = {
    "simulate": (
        "simulate.safe_distance_violated.fraction",
        "simulate.violation_depth.max",
        "simulate.rms_distance_error.mean",
    ),
    "gains": (
        "gains.paper_condition.fraction",
        "gains.corrected_condition.fraction",
        "gains.corrected_condition.annulus.d_bound",
    ),
    "region": ("region.ultimate_bound", "region.distance_band", "region.roa_level"),
}
