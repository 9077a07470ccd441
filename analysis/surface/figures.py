"""Figures drawn from the control-surface analysis (no files: the caller saves them).

Every figure has ``d`` [m] on the horizontal axis and, where it is a map, the
line-of-sight angle ``phi`` on the vertical axis **in degrees** (the analysis
itself is in radians; degrees read better on a plot).  Figures are
:class:`matplotlib.figure.Figure` objects made without pyplot, so drawing needs no
backend; :func:`fuzzytrack.reports.plots.figures.save_figure` writes them.
"""

from __future__ import annotations

import matplotlib
import numpy as np
from fuzzytrack.analysis import palette
from fuzzytrack.analysis.surface.sector import fraction
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from numpy.typing import NDArray

__all__ = ["PHI_TICKS", "d_axis", "gain_map_figure", "heat_map", "phi_axis"]

Array = NDArray[np.float64]

#: Ticks of the ``phi`` axis [deg].
PHI_TICKS = np.arange(-180, 181, 45)


def phi_axis(ax: Axes, phi_deg: Array) -> None:
    """Label and limit the vertical axis to the angles ``phi_deg`` (nphi,) [deg].

    Parameters
    ----------
    ax : Axes
        The axes to label; ticks every 45 deg within the range.
    phi_deg : ndarray, (nphi,)
        Increasing angles of the grid [deg]; the axis spans its first to last.
    """
    ax.set_ylabel(r"line-of-sight angle $\varphi$ [deg]")
    ticks = PHI_TICKS[(PHI_TICKS >= phi_deg[0] - 1e-9) & (PHI_TICKS <= phi_deg[-1] + 1e-9)]
    ax.set_yticks(ticks)
    ax.set_ylim(phi_deg[0], phi_deg[-1])


def d_axis(ax: Axes, d: Array, d_s: float | None) -> None:
    """Label and limit the horizontal axis to ``d`` (nd,) [m]; mark ``d_s`` [m] if given.

    Parameters
    ----------
    ax : Axes
        The axes to label.
    d : ndarray, (nd,)
        Increasing distances of the grid [m]; the axis spans its first to last.
    d_s : float or None
        Desired distance [m], drawn as a dashed vertical line in the target's colour
        (:data:`fuzzytrack.analysis.palette.TARGET`) with a label when inside
        the range; None draws nothing.
    """
    ax.set_xlabel("distance $d$ [m]")
    ax.set_xlim(d[0], d[-1])
    if d_s is not None and d[0] <= d_s <= d[-1]:
        ax.axvline(d_s, color=palette.TARGET, ls="--", lw=1.0, alpha=0.7)
        ax.annotate(
            rf"$d_s$ = {d_s:g} m",
            (d_s, 0.0),
            xycoords=("data", "axes fraction"),
            xytext=(3, 4),
            textcoords="offset points",
            fontsize=8,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8},
        )


def heat_map(ax: Axes, d: Array, phi_deg: Array, values: Array, **style):
    """Draw ``values`` (nd, nphi) as cells centred on the nodes ``d`` [m], ``phi_deg`` [deg].

    A uniform grid is drawn as an image (fast for 201 x 361 grids), any other grid with
    ``pcolormesh``; both show each node's value over its cell.

    Parameters
    ----------
    ax : Axes
        The axes to draw on.
    d : ndarray, (nd,)
        Increasing distances of the nodes [m].
    phi_deg : ndarray, (nphi,)
        Increasing angles of the nodes [deg].
    values : ndarray, (nd, nphi)
        The value at each node (any unit).
    **style
        Passed to ``imshow`` / ``pcolormesh`` (``cmap``, ``norm``, ``vmin``, ...).

    Returns
    -------
    AxesImage or QuadMesh
        The artist drawn (for a colour bar).
    """
    uniform = all(np.allclose(np.diff(x), np.diff(x)[0], rtol=1e-9) for x in (d, phi_deg))
    if uniform:
        hd, hp = 0.5 * (d[1] - d[0]), 0.5 * (phi_deg[1] - phi_deg[0])
        return ax.imshow(
            values.T,
            origin="lower",
            aspect="auto",
            interpolation="nearest",
            extent=(d[0] - hd, d[-1] + hd, phi_deg[0] - hp, phi_deg[-1] + hp),
            **style,
        )
    return ax.pcolormesh(d, phi_deg, values.T, shading="nearest", rasterized=True, **style)


def gain_map_figure(
    d: Array,
    phi: Array,
    k: Array,
    flagged: NDArray[np.bool_],
    bound: float,
    title: str,
    d_s: float | None,
    share: float | None = None,
) -> Figure:
    """k(d, phi) [1/s] as a heat map, the flagged set ``k <= bound`` hatched and outlined.

    Parameters
    ----------
    d : ndarray, shape (nd,)
        Distances [m].
    phi : ndarray, shape (nphi,)
        Angles [rad] (drawn in degrees).
    k : ndarray, shape (nd, nphi)
        The gain [1/s]; non-finite values are drawn grey.
    flagged : ndarray of bool, shape (nd, nphi)
        The set ``k <= bound`` (or undefined).
    bound : float
        The bound [1/s], for the legend.
    title : str
        The figure's title (matplotlib text: escape a user's names).
    d_s : float or None
        Safe distance [m], marked by a dashed line.
    share : float, optional
        The flagged set's share of the domain for the legend (the gain check's
        :class:`~fuzzytrack.analysis.surface.dead_zone.DeadZone`); by default the share
        of the flagged nodes' cells.

    Returns
    -------
    matplotlib.figure.Figure
        One map axes and its colour bar.
    """
    phi_deg = np.degrees(phi)
    finite = np.isfinite(k)
    shown = np.ma.masked_invalid(k)
    fig = Figure(figsize=(9.5, 6.0))
    ax = fig.subplots()
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=palette.UNDEFINED)
    # Cap the colour scale at the 99.5th percentile: a sharp peak of k near phi = 0
    # would otherwise flatten the rest of the map.
    top = float(np.percentile(k[finite], 99.5)) if finite.any() else 1.0
    cap = top < float(np.max(k[finite], initial=-np.inf))
    mesh = heat_map(ax, d, phi_deg, shown, cmap=cmap, vmax=top)
    if flagged.any() and not flagged.all():
        field = flagged.astype(float).T
        ax.contourf(d, phi_deg, field, levels=[0.5, 1.5], colors="none", hatches=["///"])
        ax.contour(d, phi_deg, field, levels=[0.5], colors=palette.FAILING, linewidths=1.6)
    d_axis(ax, d, d_s)
    phi_axis(ax, phi_deg)
    cbar = fig.colorbar(mesh, ax=ax, extend="max" if cap else "neither")
    cbar.set_label(r"$k = \Omega_F / \varphi$ [1/s]  (> 0: steers towards the target)")
    share = 100.0 * (fraction(flagged, d, phi) if share is None else share)
    handles = [
        Patch(
            facecolor="none",
            edgecolor=palette.FAILING,
            hatch="///",
            label=rf"$k \leq$ {bound:g} 1/s"
            + (f" ({share:.3g} % of the domain)" if flagged.any() else ": at no node"),
        )
    ]
    if not finite.all():
        handles.append(Patch(facecolor=palette.UNDEFINED, label="k undefined / infinite"))
    ax.legend(handles=handles, loc="upper right", fontsize=9, framealpha=0.9)
    ax.set_title(title, fontsize=12)
    fig.tight_layout()
    return fig
