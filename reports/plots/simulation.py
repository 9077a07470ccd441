"""Figure files of closed-loop simulations, in the style of the paper's Figures 7-14.

Each function takes a :class:`fuzzytrack.analysis.simulation.simulate.Trajectories` (and the run
labels), draws one figure with :mod:`fuzzytrack.analysis.simulation.figures` and writes it to
``path`` with :func:`fuzzytrack.reports.plots.figures.save_figure`; :func:`animate` writes a GIF.
Each controller and the target have their colours of :mod:`fuzzytrack.reports.plots.palette`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from fuzzytrack.analysis.simulation import figures
from fuzzytrack.analysis.simulation.simulate import Trajectories
from fuzzytrack.reports.plots import palette
from fuzzytrack.reports.plots.figures import save_figure
from matplotlib.animation import FuncAnimation, PillowWriter

__all__ = [
    "CONTROLLER_COLORS",
    "animate",
    "plot_compare",
    "plot_noise",
    "plot_time_histories",
    "plot_xy",
]

#: Colour of each controller (:data:`fuzzytrack.reports.plots.palette.CONTROLLER`).
CONTROLLER_COLORS = palette.CONTROLLER


def plot_xy(result: Trajectories, labels: Sequence[str], title: str, path: Path) -> Path:
    """Write :func:`fuzzytrack.analysis.simulation.figures.xy_figure` to ``path`` (PNG, cropped).

    Parameters
    ----------
    result : Trajectories
    labels : sequence of str
        One per run.
    title : str
    path : Path
        Destination PNG.

    Returns
    -------
    Path
        ``path``.
    """
    return save_figure(figures.xy_figure(result, labels, title), path, crop=True)


def plot_time_histories(
    result: Trajectories, labels: Sequence[str], title: str, path: Path
) -> Path:
    """Write :func:`fuzzytrack.analysis.simulation.figures.time_histories_figure` (Figure 8).

    Parameters
    ----------
    result : Trajectories
    labels : sequence of str
        One per run.
    title : str
    path : Path
        Destination PNG.

    Returns
    -------
    Path
        ``path``.
    """
    return save_figure(figures.time_histories_figure(result, labels, title), path)


def plot_noise(result: Trajectories, run: int, label: str, title: str, path: Path) -> Path:
    """Write :func:`fuzzytrack.analysis.simulation.figures.noise_figure` (Figure 13).

    Parameters
    ----------
    result : Trajectories
    run : int
        Index of the run shown.
    label, title : str
    path : Path
        Destination PNG.

    Returns
    -------
    Path
        ``path``.
    """
    return save_figure(figures.noise_figure(result, run, label, title), path)


def plot_compare(
    results: Mapping[str, Trajectories], labels: Sequence[str], title: str, path: Path
) -> Path:
    """Write :func:`fuzzytrack.analysis.simulation.figures.compare_figure` to ``path``.

    Parameters
    ----------
    results : mapping of str to Trajectories
        Controller name -> its runs from the same starts.
    labels : sequence of str
        One per start.
    title : str
    path : Path
        Destination PNG.

    Returns
    -------
    Path
        ``path``.
    """
    return save_figure(figures.compare_figure(results, labels, title), path)


def animate(
    result: Trajectories,
    run: int,
    label: str,
    title: str,
    path: Path,
    frames: int = 120,
    controller: str | None = None,
) -> Path:
    """A GIF of one run: the robot (with its heading), the target and its safe circle.

    Parameters
    ----------
    result : Trajectories
        The simulated batch (times [s], states ``[x, y, theta]`` [m, m, rad] per run,
        target positions [m], ``d_s`` [m] from its parameters).
    run : int
        Index of the run in the batch to animate.
    label : str
        The run's name in the legend (``"far"``, ``"near"``, ...).
    title : str
        First line of every frame's title; the second gives ``t`` [s] and ``d`` [m].
    path : Path
        Destination GIF (15 frames per second); its folder is created if missing.
    frames : int, optional
        Roughly how many frames: every ``max(1, len(t) // frames)``-th sample is one.
    controller : str, optional
        The controller that drove the robot, which gives the robot its colour
        (:func:`fuzzytrack.reports.plots.palette.controller_colour`; a neutral grey
        when not given).

    Returns
    -------
    Path
        ``path``, as given.
    """
    d_s = result.params.d_s
    xy = result.state[:, run, :2]
    every = max(1, len(result.t) // frames)
    ks = np.arange(0, len(result.t), every)
    pts = np.vstack([xy, result.target])
    lo, hi = pts.min(axis=0) - d_s, pts.max(axis=0) + d_s
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    colour = palette.controller_colour(controller)
    ax.plot(*result.target.T, "--", color=palette.TARGET, lw=0.8, alpha=0.5)
    (robot_path,) = ax.plot([], [], color=colour, lw=1.4, label=f"robot ({label})")
    (robot,) = ax.plot([], [], "o", color=colour, ms=8, mec="k")
    (heading,) = ax.plot([], [], color="k", lw=2)
    (target,) = ax.plot([], [], "*", color=palette.TARGET, ms=13, mec="k", label="target")
    circle = plt.Circle(
        (0, 0), d_s, fill=False, ls=":", color=palette.TARGET, label="safe distance"
    )
    ax.add_patch(circle)
    ax.legend(fontsize=8, loc="upper right")

    def draw(k: int):
        x, y, theta = result.state[k, run]
        robot_path.set_data(xy[: k + 1, 0], xy[: k + 1, 1])
        robot.set_data([x], [y])
        heading.set_data([x, x + 0.5 * d_s * np.cos(theta)], [y, y + 0.5 * d_s * np.sin(theta)])
        target.set_data([result.target[k, 0]], [result.target[k, 1]])
        circle.center = tuple(result.target[k])
        ax.set_title(f"{title}\nt = {result.t[k]:.1f} s, d = {result.d[k, run]:.2f} m")
        return robot_path, robot, heading, target, circle

    anim = FuncAnimation(fig, draw, frames=ks, blit=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim.save(path, writer=PillowWriter(fps=15))
    plt.close(fig)
    return path
