"""Figures of closed-loop simulations, in the style of the paper's Figures 7-14.

Each function takes a :class:`fuzzytrack.analysis.simulation.simulate.Trajectories` (and the run
labels) and returns one matplotlib Figure; :mod:`fuzzytrack.reports.plots.simulation` writes
them to files.  Batches larger than :data:`MAX_LINES` runs show the first runs as lines and the
whole batch as a 5-95 % band.  Colours are :mod:`fuzzytrack.analysis.palette`'s: each
controller its own, the runs of one controller shades of its colour
(:func:`~fuzzytrack.analysis.palette.run_colours`), the target and ``d_s`` the target's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from fuzzytrack.analysis import palette
from fuzzytrack.analysis.simulation.simulate import Trajectories
from matplotlib.figure import Figure

__all__ = [
    "MAX_GREY",
    "MAX_LINES",
    "N_INSTANTS",
    "compare_figure",
    "noise_figure",
    "time_histories_figure",
    "xy_figure",
]

#: Runs drawn individually; the rest of a batch is summarised.
MAX_LINES = 8
#: Further runs drawn as thin grey paths in the XY plot.
MAX_GREY = 200
#: Instants at which the XY plot marks the target, its safe-distance circle and the robots.
N_INSTANTS = 4


def _instants(result: Trajectories, count: int = N_INSTANTS) -> np.ndarray:
    return np.linspace(0, len(result.t) - 1, count).round().astype(int)


def xy_figure(
    result: Trajectories, labels: Sequence[str], title: str, controller: str | None = None
) -> Figure:
    """Robot and target trajectories in the plane (Figures 7, 9-12, 14).

    Start markers (circles, with an arrow for the initial heading), end markers
    (squares), and at :data:`N_INSTANTS` instants the target, its safe-distance
    circle and each robot's position.

    Parameters
    ----------
    result : Trajectories
        ``N`` runs: ``state`` (K+1, N, 3) [m, m, rad], ``target`` (K+1, 2) [m].
    labels : sequence of str
        One per run, at least the first ``min(N, MAX_LINES)``.
    title : str
    controller : str, optional
        The controller of every run: the runs are shades of its colour
        (:func:`fuzzytrack.analysis.palette.run_colours`); None: neutral greys.

    Returns
    -------
    matplotlib.figure.Figure
        Its legend lies outside the axes (save it cropped).
    """
    d_s = result.params.d_s
    fig, ax = plt.subplots(figsize=(10.5, 7.0))
    ax.plot(*result.target.T, "--", color=palette.TARGET, lw=1.5, label="target path", zorder=3)
    n = result.n_runs
    shown = min(n, MAX_LINES)
    colors = palette.run_colours(controller, shown)
    if n > shown:
        grey = range(shown, min(n, shown + MAX_GREY))
        for i in grey:
            ax.plot(
                *result.state[:, i, :2].T,
                color=palette.NEUTRAL_LIGHT,
                lw=0.4,
                alpha=0.35,
                zorder=1,
            )
        ax.plot(
            [],
            [],
            color=palette.NEUTRAL_LIGHT,
            lw=0.8,
            label=f"{len(grey)} of {n - shown} further runs",
        )
    instants = _instants(result)
    for i in range(shown):
        xy = result.state[:, i, :2]
        ax.plot(*xy.T, color=colors[i], lw=1.4, label=f"robot: {labels[i]}", zorder=2)
        ax.plot(*xy[0], "o", color=colors[i], ms=7, mec="k", zorder=4)
        ax.plot(*xy[-1], "s", color=colors[i], ms=6, mec="k", zorder=4)
        theta0 = result.state[0, i, 2]
        ax.annotate(
            "",
            xy=xy[0] + 0.8 * d_s * np.array([np.cos(theta0), np.sin(theta0)]),
            xytext=xy[0],
            arrowprops={"arrowstyle": "->", "color": colors[i], "lw": 1.5},
        )
        ax.plot(*result.state[instants[1:-1], i, :2].T, "x", color=colors[i], ms=6, zorder=4)
    at_rest = np.ptp(result.target, axis=0).max() == 0.0
    for j, k in enumerate(instants[:1] if at_rest else instants):
        tx, ty = result.target[k]
        circle = plt.Circle((tx, ty), d_s, fill=False, ls=":", color=palette.TARGET, lw=1.2)
        ax.add_patch(circle)
        ax.plot(tx, ty, "*", color=palette.TARGET, ms=11, mec="k", zorder=5)
        ax.annotate(
            "target at rest" if at_rest else f"t={result.t[k]:.0f} s",
            (tx, ty),
            xytext=(6, 6),
            textcoords="offset points",
            fontsize=8,
            color=palette.TARGET,
        )
        if j == 0:
            circle.set_label(f"safe distance d_s = {d_s:g} m (target at marked instants)")
    ax.plot([], [], "ko", mfc="w", label="start (arrow: heading)")
    ax.plot([], [], "ks", mfc="w", label="end")
    marked = ", ".join(f"{result.t[k]:.0f}" for k in instants[1:-1])
    ax.plot([], [], "kx", label=f"robot at t = {marked} s")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.set_layout_engine("constrained")  # the legend outside the axes stays on the figure
    return fig


def _band(ax, t: np.ndarray, values: np.ndarray, legend: bool) -> None:
    lo, mid, hi = np.percentile(values, [5, 50, 95], axis=1)
    ax.fill_between(t, lo, hi, color="0.8", label="5-95 % of all runs" if legend else None)
    ax.plot(t, mid, "k-.", lw=1.2, label="median of all runs" if legend else None)


def time_histories_figure(
    result: Trajectories, labels: Sequence[str], title: str, controller: str | None = None
) -> Figure:
    """Time histories of d [m], phi [deg], V [m/s] and Omega [rad/s] (the paper's Figure 8).

    Parameters
    ----------
    result : Trajectories
        ``d``, ``phi`` (K+1, N); ``V``, ``Omega`` (K, N).
    labels : sequence of str
        One per run.
    title : str
    controller : str, optional
        The controller of every run: the runs are shades of its colour
        (:func:`fuzzytrack.analysis.palette.run_colours`); None: neutral greys.

    Returns
    -------
    matplotlib.figure.Figure
        Four rows sharing the time axis [s]; batches over :data:`MAX_LINES` runs add a
        5-95 % band.
    """
    p = result.params
    t, tc = result.t, result.t[:-1]
    series = (
        (t, result.d, "distance d [m]"),
        (t, np.degrees(result.phi), "LOS angle phi [deg]"),
        (tc, result.V, "linear velocity V [m/s]"),
        (tc, result.Omega, "angular velocity Omega [rad/s]"),
    )
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    n = result.n_runs
    shown = min(n, MAX_LINES)
    colors = palette.run_colours(controller, shown)
    for row, (ax, (time, values, ylabel)) in enumerate(zip(axes, series, strict=True)):
        if n > shown:
            _band(ax, time, values, row == 0)
        for i in range(shown):
            ax.plot(
                time, values[:, i], color=colors[i], lw=1.2, label=labels[i] if row == 0 else None
            )
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].axhline(p.d_s, color=palette.TARGET, ls="--", lw=1.2, label=f"d_s = {p.d_s:g} m")
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[2].axhline(
        p.nu_R, color=palette.LIMIT, ls=":", lw=1.0, label=f"+/- nu_R = {p.nu_R:g} m/s"
    )
    axes[2].axhline(-p.nu_R, color=palette.LIMIT, ls=":", lw=1.0)
    axes[1].set_yticks(np.arange(-180, 181, 45))
    axes[0].legend(fontsize=8, ncol=2, loc="upper right")
    axes[2].legend(fontsize=8, loc="lower right")
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def noise_figure(
    result: Trajectories, run: int, label: str, title: str, controller: str | None = None
) -> Figure:
    """True and noise-contaminated inputs of one run (the paper's Figure 13).

    Parameters
    ----------
    result : Trajectories
        ``d``, ``phi`` (K+1, N) and ``d_measured``, ``phi_measured`` (K, N).
    run : int
        Index of the run, ``0 <= run < N``.
    label, title : str
    controller : str, optional
        The controller of the run: the true inputs are drawn in its colour
        (:func:`fuzzytrack.analysis.palette.controller_colour`; None: a neutral grey),
        the measured ones in the grey :data:`fuzzytrack.analysis.palette.MEASURED`.

    Returns
    -------
    matplotlib.figure.Figure
        Distance [m] and line-of-sight angle [deg] against time [s].
    """
    tc = result.t[:-1]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    pairs = (
        (result.d_measured[:, run], result.d[:-1, run], "distance d [m]", 1.0),
        (result.phi_measured[:, run], result.phi[:-1, run], "LOS angle phi [deg]", 180 / np.pi),
    )
    for ax, (measured, true, ylabel, scale) in zip(axes, pairs, strict=True):
        ax.plot(tc, scale * measured, color=palette.MEASURED, lw=0.7, alpha=0.8, label="measured")
        ax.plot(
            tc, scale * true, color=palette.controller_colour(controller), lw=1.4, label="true"
        )
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[0].axhline(result.params.d_s, color=palette.TARGET, ls="--", lw=1.0)
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(f"{title}\nrun: {label}")
    fig.tight_layout()
    return fig


def compare_figure(
    results: Mapping[str, Trajectories], labels: Sequence[str], title: str
) -> Figure:
    """Distance and LOS angle of each controller on the same starts (one row per start).

    Parameters
    ----------
    results : mapping of str to Trajectories
        Controller name -> its runs, all from the same starts.
    labels : sequence of str
        One per start (the first four are drawn).
    title : str

    Returns
    -------
    matplotlib.figure.Figure
        ``d`` [m] and ``phi`` [deg] against time [s], one colour per controller.
    """
    names = list(results)
    first = results[names[0]]
    rows = min(first.n_runs, 4)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 2.6 * rows + 0.8), sharex=True, squeeze=False)
    for i in range(rows):
        for name in names:
            r = results[name]
            color = palette.controller_colour(name)
            axes[i, 0].plot(r.t, r.d[:, i], color=color, lw=1.2, label=name)
            axes[i, 1].plot(r.t, np.degrees(r.phi[:, i]), color=color, lw=1.2, label=name)
        axes[i, 0].axhline(first.params.d_s, color=palette.TARGET, ls="--", lw=1.0, label="d_s")
        axes[i, 0].set_ylabel(f"{labels[i]}\nd [m]")
        axes[i, 1].set_ylabel("phi [deg]")
        for ax in axes[i]:
            ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("time t [s]")
    axes[-1, 1].set_xlabel("time t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig
