"""Figures of the control-surface analysis: Omega_F, k(d, phi), gain bounds, V-dot signs.

Every figure has ``d`` [m] on the horizontal axis and, where it is a map, the
line-of-sight angle ``phi`` on the vertical axis **in degrees** (the analysis
itself is in radians; degrees read better on a plot).  Figures are written
atomically (:func:`fuzzytrack.reports.plots.figures.save_figure`): a PNG either appears complete or
not at all.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.analysis.surface.sector import fraction
from fuzzytrack.reports.plots.figures import save_figure
from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm
from matplotlib.patches import Patch
from numpy.typing import NDArray

Array = NDArray[np.float64]

PHI_TICKS = np.arange(-180, 181, 45)


def _phi_axis(ax: plt.Axes, phi_deg: Array) -> None:
    ax.set_ylabel(r"line-of-sight angle $\varphi$ [deg]")
    ticks = PHI_TICKS[(PHI_TICKS >= phi_deg[0] - 1e-9) & (PHI_TICKS <= phi_deg[-1] + 1e-9)]
    ax.set_yticks(ticks)
    ax.set_ylim(phi_deg[0], phi_deg[-1])


def _d_axis(ax: plt.Axes, d: Array, d_s: float | None) -> None:
    ax.set_xlabel("distance $d$ [m]")
    ax.set_xlim(d[0], d[-1])
    if d_s is not None and d[0] <= d_s <= d[-1]:
        ax.axvline(d_s, color="k", ls="--", lw=1.0, alpha=0.7)
        ax.annotate(
            rf"$d_s$ = {d_s:g} m",
            (d_s, 0.0),
            xycoords=("data", "axes fraction"),
            xytext=(3, 4),
            textcoords="offset points",
            fontsize=8,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8},
        )


def _heat(ax: plt.Axes, d: Array, phi_deg: Array, values: Array, **style):
    """Draw ``values`` (``(nd, nphi)``) as cells centred on the nodes.

    A uniform grid is drawn as an image (fast for 201 x 361 grids), any other grid with
    ``pcolormesh``; both show each node's value over its cell.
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


def _symmetric_norm(values: Array) -> TwoSlopeNorm:
    vmax = float(np.nanmax(np.abs(values))) if np.isfinite(values).any() else 1.0
    vmax = vmax if vmax > 0 else 1.0
    return TwoSlopeNorm(vcenter=0.0, vmin=-vmax, vmax=vmax)


def plot_surface_3d(surface: Surface, path: Path, title: str) -> Path:
    """The control surface Omega_F(d, phi) [rad/s] as a 3-D surface."""
    D, P = surface.mesh()
    fig = plt.figure(figsize=(9.5, 7.0))
    ax = fig.add_subplot(projection="3d")
    art = ax.plot_surface(
        D,
        np.degrees(P),
        surface.omega,
        cmap="RdBu_r",
        norm=_symmetric_norm(surface.omega),
        rcount=min(120, surface.d.size),
        ccount=min(180, surface.phi.size),
        linewidth=0,
        antialiased=True,
    )
    ax.set_xlabel("distance $d$ [m]", labelpad=8)
    ax.set_ylabel(r"$\varphi$ [deg]", labelpad=8)
    ax.zaxis.set_rotate_label(False)
    ax.set_zlabel(r"$\Omega_F$ [rad/s]", labelpad=8, rotation=90)
    ax.set_yticks(PHI_TICKS[::2])
    ax.view_init(elev=28, azim=-128)
    ax.set_title(title, fontsize=12)
    cbar = fig.colorbar(art, ax=ax, shrink=0.6, pad=0.1)
    cbar.set_label(r"$\Omega_F$ [rad/s]  (> 0: turn left)")
    fig.tight_layout()
    return save_figure(fig, path)


def _surface_panel(ax: plt.Axes, surface: Surface, norm: TwoSlopeNorm, d_s: float | None):
    phi_deg = np.degrees(surface.phi)
    mesh = _heat(ax, surface.d, phi_deg, surface.omega, cmap="RdBu_r", norm=norm)
    if np.isfinite(surface.omega).all() and np.ptp(surface.omega) > 0:
        lines = ax.contour(
            surface.d, phi_deg, surface.omega.T, levels=12, colors="k", linewidths=0.5, alpha=0.6
        )
        ax.clabel(lines, fontsize=7, fmt="%.2f")
    _d_axis(ax, surface.d, d_s)
    _phi_axis(ax, phi_deg)
    return mesh


def plot_surface_map(surface: Surface, path: Path, title: str, d_s: float | None) -> Path:
    """Omega_F(d, phi) [rad/s] as a heat map with contour lines.

    When the safe distance lies in the first third of the distance range, a second
    panel zooms on ``d <= 3 d_s``, where the rule base changes most.
    """
    norm = _symmetric_norm(surface.omega)
    zoom = d_s is not None and 3.0 * d_s < surface.d[0] + (surface.d[-1] - surface.d[0]) / 3.0
    if zoom:
        fig, axes = plt.subplots(
            1,
            2,
            figsize=(13.0, 6.0),
            gridspec_kw={"width_ratios": [1.5, 1.0]},
            layout="constrained",
        )
        mesh = _surface_panel(axes[0], surface, norm, d_s)
        _surface_panel(axes[1], surface, norm, d_s)
        axes[1].set_xlim(surface.d[0], 3.0 * d_s)
        axes[1].set_title(r"zoom: $d \leq 3 d_s$", fontsize=10)
        axes[0].set_title("full distance range", fontsize=10)
    else:
        fig, axes = plt.subplots(figsize=(9.5, 6.0), layout="constrained")
        mesh = _surface_panel(axes, surface, norm, d_s)
    cbar = fig.colorbar(mesh, ax=axes)
    cbar.set_label(r"$\Omega_F$ [rad/s]  (> 0: turn left, towards $\varphi > 0$)")
    fig.suptitle(title, fontsize=12)
    return save_figure(fig, path)


def plot_gain_map(
    d: Array,
    phi: Array,
    k: Array,
    flagged: NDArray[np.bool_],
    bound: float,
    path: Path,
    title: str,
    d_s: float | None,
) -> Path:
    """k(d, phi) [1/s] as a heat map, the flagged set ``k <= bound`` hatched and outlined."""
    phi_deg = np.degrees(phi)
    finite = np.isfinite(k)
    shown = np.ma.masked_invalid(k)
    fig, ax = plt.subplots(figsize=(9.5, 6.0))
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.6")
    # Cap the colour scale at the 99.5th percentile: a sharp peak of k near phi = 0
    # would otherwise flatten the rest of the map.
    top = float(np.percentile(k[finite], 99.5)) if finite.any() else 1.0
    cap = top < float(np.max(k[finite], initial=-np.inf))
    mesh = _heat(ax, d, phi_deg, shown, cmap=cmap, vmax=top)
    if flagged.any() and not flagged.all():
        field = flagged.astype(float).T
        ax.contourf(d, phi_deg, field, levels=[0.5, 1.5], colors="none", hatches=["///"])
        ax.contour(d, phi_deg, field, levels=[0.5], colors="red", linewidths=1.6)
    _d_axis(ax, d, d_s)
    _phi_axis(ax, phi_deg)
    cbar = fig.colorbar(mesh, ax=ax, extend="max" if cap else "neither")
    cbar.set_label(r"$k = \Omega_F / \varphi$ [1/s]  (> 0: steers towards the target)")
    share = 100.0 * flagged.mean()
    handles = [
        Patch(
            facecolor="none",
            edgecolor="red",
            hatch="///",
            label=rf"$k \leq$ {bound:g} 1/s"
            + (f" ({share:.1f}% of nodes)" if flagged.any() else ": at no node"),
        )
    ]
    if not finite.all():
        handles.append(Patch(facecolor="0.6", label="k undefined / infinite"))
    ax.legend(handles=handles, loc="upper right", fontsize=9, framealpha=0.9)
    ax.set_title(title, fontsize=12)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_required_gain(
    d: Array,
    achieved: Mapping[str, Array],
    required: Mapping[str, Array],
    path: Path,
    title: str,
    d_s: float | None,
    band: tuple[float, float] | None = None,
    band_label: str = "",
) -> Path:
    """Required-gain curves against the gains the controller achieves, as functions of d.

    Parameters
    ----------
    d : ndarray, shape (n,)
        [m]
    achieved : mapping of label to ndarray (n,)
        The controller's gains (e.g. ``min over phi of k(d, phi)``) [1/s]; solid lines.
    required : mapping of label to ndarray (n,)
        Required gains [1/s]; dashed lines.
    band : (float, float), optional
        A distance interval [m] to shade (e.g. where no gain suffices near phi = 0).
    band_label : str
        Its legend label.
    """
    fig, ax = plt.subplots(figsize=(9.5, 6.5))
    if band is not None:
        ax.axvspan(*band, color="0.85", label=band_label, zorder=0)
    top = 0.0
    for label, values in achieved.items():
        ax.plot(d, values, lw=2.2, label=label)
        top = max(top, float(np.nanmax(np.where(np.isfinite(values), values, np.nan))))
    for label, values in required.items():
        ax.plot(d, values, lw=1.8, ls="--", label=label)
    top = max(top, 1e-3)
    ax.set_ylim(min(0.0, -0.05 * top), 1.6 * top)
    _d_axis(ax, d, d_s)
    ax.set_ylabel("gain [1/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    ax.set_title(title, fontsize=12)
    ax.annotate(
        "curves leaving the frame are cut off",
        (0.99, 0.98),
        xycoords="axes fraction",
        ha="right",
        va="top",
        fontsize=8,
        color="0.3",
    )
    fig.tight_layout()
    return save_figure(fig, path)


#: Classes of :func:`plot_vdot_sign`: value, colour, legend label (``{s}``: the candidate).
VDOT_CLASSES = (
    (0, "#1a9850", r"$\dot {s} < 0$ beyond the cell's estimated variation"),
    (1, "#fee08b", r"$\dot {s} < 0$ at the node, within that margin (undecided)"),
    (2, "#d73027", r"$\dot {s} \geq 0$ at the node"),
)


def plot_vdot_sign(
    d: Array,
    phi: Array,
    vdot: Array,
    margin: Array,
    path: Path,
    title: str,
    d_s: float | None,
    symbol: str = "V",
) -> Path:
    """Sign map of a Lyapunov derivative, with the sampled ``V-dot = 0`` contour.

    Parameters
    ----------
    d, phi : ndarray, (nd,), (nphi,)
        [m], [rad]
    vdot : ndarray, shape (nd, nphi)
        Worst-case V-dot at the nodes.
    margin : ndarray, shape (nd, nphi)
        Estimated variation of V-dot over each node's cell (same unit as V-dot).
    symbol : str
        The candidate's letter in the legend.
    """
    phi_deg = np.degrees(phi)
    cls = np.where(vdot >= 0, 2, np.where(vdot + margin < 0, 0, 1))
    cmap = ListedColormap([c for _, c, _ in VDOT_CLASSES])
    norm = BoundaryNorm([-0.5, 0.5, 1.5, 2.5], cmap.N)
    fig, ax = plt.subplots(figsize=(9.5, 6.0))
    _heat(ax, d, phi_deg, cls, cmap=cmap, norm=norm)
    if (vdot >= 0).any() and (vdot < 0).any():
        ax.contour(d, phi_deg, vdot.T, levels=[0.0], colors="k", linewidths=1.0)
    _d_axis(ax, d, d_s)
    _phi_axis(ax, phi_deg)
    shares = [fraction(cls == v, d, phi) for v, _, _ in VDOT_CLASSES]
    handles = [
        Patch(facecolor=c, edgecolor="k", label=f"{label.format(s=symbol)}: {100 * f:.1f} %")
        for (_, c, label), f in zip(VDOT_CLASSES, shares, strict=True)
    ]
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.12),
        ncol=1,
        fontsize=9,
        frameon=False,
    )
    ax.set_title(title, fontsize=12)
    fig.tight_layout()
    return save_figure(fig, path)
