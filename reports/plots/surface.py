"""Figures of the control-surface analysis: Omega_F, k(d, phi), gain bounds, V-dot signs.

Every figure has ``d`` [m] on the horizontal axis and, where it is a map, the
line-of-sight angle ``phi`` on the vertical axis **in degrees** (the analysis
itself is in radians; degrees read better on a plot).  Figures are written
atomically (:func:`fuzzytrack.reports.plots.figures.save_figure`): a PNG either appears complete
or not at all.  :func:`plot_gain_check` writes the four figures of ``fuzzytrack check-gains``
from its result (the gain map is drawn by
:func:`fuzzytrack.analysis.surface.figures.gain_map_figure`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fuzzytrack.analysis.figures import plain_text
from fuzzytrack.analysis.surface.figures import (
    PHI_TICKS,
    d_axis,
    gain_map_figure,
    heat_map,
    phi_axis,
)
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.analysis.surface.sector import fraction
from fuzzytrack.reports.plots import palette
from fuzzytrack.reports.plots.figures import save_figure
from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm
from matplotlib.patches import Patch
from numpy.typing import NDArray

if TYPE_CHECKING:
    from fuzzytrack.analysis.surface.coverage import Coverage
    from fuzzytrack.analysis.surface.pipeline import GainCheck

Array = NDArray[np.float64]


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
    mesh = heat_map(ax, surface.d, phi_deg, surface.omega, cmap="RdBu_r", norm=norm)
    if np.isfinite(surface.omega).all() and np.ptp(surface.omega) > 0:
        lines = ax.contour(
            surface.d, phi_deg, surface.omega.T, levels=12, colors="k", linewidths=0.5, alpha=0.6
        )
        ax.clabel(lines, fontsize=7, fmt="%.2f")
    d_axis(ax, surface.d, d_s)
    phi_axis(ax, phi_deg)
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


#: Boxes labelled with their missing rules on the coverage figure (the largest ones).
LABELLED_BOXES = 6


def plot_coverage(
    coverage: Coverage, surface: Surface, path: Path, title: str, d_s: float | None
) -> Path:
    """Where no rule fires: the unfired cells shaded, each large box labelled with the
    antecedent combinations that would cover it.

    Parameters
    ----------
    coverage : Coverage
        :func:`fuzzytrack.analysis.surface.coverage.coverage` of ``surface``.
    surface : Surface
        The sampled surface (its grid: ``d`` [m], ``phi`` [rad]).
    path : Path
        The PNG to write.
    title : str
    d_s : float or None
        Safe distance [m], marked on the axis.

    Returns
    -------
    Path
    """
    phi_deg = np.degrees(surface.phi)
    fig, ax = plt.subplots(figsize=(9.5, 6.0), layout="constrained")
    heat_map(
        ax,
        surface.d,
        phi_deg,
        coverage.mask.astype(float),
        cmap=ListedColormap(["#f4f4f4", palette.FAILING]),
        vmin=0.0,
        vmax=1.0,
    )
    for box in coverage.boxes[:LABELLED_BOXES]:
        rules = box["rules"][:3] + (["..."] if len(box["rules"]) > 3 else [])
        ax.annotate(
            "\n".join(plain_text(r) for r in rules) or "no term non-zero",
            (0.5 * sum(box["d"]), math.degrees(0.5 * sum(box["phi"]))),
            ha="center",
            va="center",
            fontsize=8,
            bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": palette.FAILING, "alpha": 0.9},
        )
    d_axis(ax, surface.d, d_s)
    phi_axis(ax, phi_deg)
    ax.legend(
        handles=[Patch(color=palette.FAILING, label="no rule fires (labels: the rules it lacks)")],
        loc="upper right",
        fontsize=8,
    )
    ax.set_title(title, fontsize=12)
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
    """k(d, phi) [1/s] as a heat map, the flagged set ``k <= bound`` hatched and outlined
    (:func:`fuzzytrack.analysis.surface.figures.gain_map_figure`), written to ``path``."""
    return save_figure(gain_map_figure(d, phi, k, flagged, bound, title, d_s), path)


#: Line styles of the achieved-gain curves of :func:`plot_required_gain`, in order.
ACHIEVED_STYLES = ("-", "-.", ":")


def plot_required_gain(
    d: Array,
    achieved: Mapping[str, Array],
    required: Mapping[str, Array],
    path: Path,
    title: str,
    d_s: float | None,
    band: tuple[float, float] | None = None,
    band_label: str = "",
    colours: Mapping[str, str] | None = None,
) -> Path:
    """Required-gain curves against the gains the controller achieves, as functions of d.

    The achieved gains are drawn in the fuzzy controller's colour
    (:data:`fuzzytrack.reports.plots.palette.CONTROLLER`), solid then dash-dotted.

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
    colours : mapping of label to colour, optional
        The colour of each required-gain curve (of the condition it comes from, e.g.
        :data:`fuzzytrack.reports.plots.palette.PAPER_CONDITION`); a neutral grey for
        the others.

    Returns
    -------
    Path
        ``path``.
    """
    colours = colours or {}
    fig, ax = plt.subplots(figsize=(9.5, 6.5))
    if band is not None:
        ax.axvspan(*band, color="0.85", label=band_label, zorder=0)
    top = 0.0
    for (label, values), style in zip(achieved.items(), ACHIEVED_STYLES, strict=False):
        ax.plot(d, values, lw=2.2, ls=style, color=palette.CONTROLLER["fuzzy"], label=label)
        top = max(top, float(np.nanmax(np.where(np.isfinite(values), values, np.nan))))
    for label, values in required.items():
        ax.plot(d, values, lw=1.8, ls="--", color=colours.get(label, palette.NEUTRAL), label=label)
    top = max(top, 1e-3)
    ax.set_ylim(min(0.0, -0.05 * top), 1.6 * top)
    d_axis(ax, d, d_s)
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
    (0, palette.PASSING, r"$\dot {s} < 0$ beyond the cell's estimated variation"),
    (1, palette.UNDECIDED, r"$\dot {s} < 0$ at the node, within that margin (undecided)"),
    (2, palette.FAILING, r"$\dot {s} \geq 0$ at the node"),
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
    heat_map(ax, d, phi_deg, cls, cmap=cmap, norm=norm)
    if (vdot >= 0).any() and (vdot < 0).any():
        ax.contour(d, phi_deg, vdot.T, levels=[0.0], colors="k", linewidths=1.0)
    d_axis(ax, d, d_s)
    phi_axis(ax, phi_deg)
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


#: The figures of ``fuzzytrack check-gains`` (:func:`plot_gain_check`), written as ``NAME.png``.
GAIN_CHECK_FIGURES = ("gain_map", "required_gain", "vdot_paper", "vdot_corrected")


def gain_check_files(folder: Path) -> dict[str, Path]:
    """The PNG of each of :data:`GAIN_CHECK_FIGURES` in ``folder``."""
    return {name: folder / f"{name}.png" for name in GAIN_CHECK_FIGURES}


def plot_required(check: GainCheck, path: Path) -> Path:
    """The required-gain curves of ``check`` against the controller's k_min(d) and k_max(d).

    When the conditions do not apply (``nu_T >= nu_R``) only the controller's gains
    are drawn, and the title says why.
    """
    from fuzzytrack.analysis.surface.gain_bounds import achieved_gain
    from fuzzytrack.proofs import callables as pc

    config, lam = check.config, check.lam
    surface, k = check.gains.surface, check.gains.k
    paper, corrected = check.conditions.paper, check.conditions.corrected
    p = config.params
    k_pos = k[surface.d > 0]
    lateral = (np.abs(surface.phi) > 0) & (np.abs(surface.phi) < math.pi / 2)
    with np.errstate(invalid="ignore"):
        corrected_max = np.max(np.where(lateral[None, :], corrected.required, -np.inf), axis=1)
    band = pc.corrected_distance_band(nu_R=p.nu_R, nu_T=p.nu_T, b=p.b)
    applies = paper.reason is None and corrected.reason is None
    paper_label = r"paper: required $k_{min}(d)$ (proof of Theorem 1)"
    corrected_label = r"corrected: $\max_{0 < |\varphi| < 90°} k_{req}(d, \varphi)$ on the grid"
    required = (
        {paper_label: paper.required[:, 0], corrected_label: corrected_max} if applies else {}
    )
    title = (
        f"Required gains against the gains of '{plain_text(config.fis.name)}' "
        f"($\\nu_R$ = {p.nu_R:g} m/s, $\\nu_T$ = {p.nu_T:g} m/s, $\\lambda$ = {lam:g})"
    )
    if not applies:
        title += "\nno required gain: $\\nu_T \\geq \\nu_R$, the gain conditions do not apply"
    return plot_required_gain(
        paper.d,
        {
            r"controller: $\min_{|\varphi| < 90°} k(d, \varphi)$": achieved_gain(
                k_pos, surface.phi),
            r"controller: $\max_{|\varphi| < 90°} k(d, \varphi)$": -achieved_gain(
                -k_pos, surface.phi),
        },
        required,
        path,
        title,
        p.d_s,
        band=(p.d_s - band, p.d_s + band) if applies else None,
        band_label=r"$|d - d_s| \leq b \nu_T / \nu_R$: near $\varphi = 0$ no gain makes "
        r"$\dot W < 0$",
        colours={
            paper_label: palette.PAPER_CONDITION,
            corrected_label: palette.CERTIFIED_REGION[0],
        },
    )  # fmt: skip


def plot_vdot_maps(check: GainCheck, files: Mapping[str, Path]) -> None:
    """The sign maps of both candidates' worst-case derivatives, to ``files["vdot_KEY"]``."""
    labels = {
        "paper": ("V", r"the paper's $V = \varphi^2/2 + \lambda d$"),
        "corrected": ("W", r"the corrected $W = \varphi^2/2 + \lambda (d - d_s)^2/2$"),
    }
    name = plain_text(check.config.fis.name)
    for key, vmap in check.vdot.items():
        symbol, label = labels[key]
        plot_vdot_sign(
            vmap.d, vmap.phi, vmap.vdot, vmap.margin, files[f"vdot_{key}"],
            f"Worst-case $\\dot {symbol}$ of {label} for '{name}'\n(target velocity "
            f"at its bounds, worst sign; {vmap.disturbance} model)", check.config.params.d_s,
            symbol,
        )  # fmt: skip


def plot_gain_check(check: GainCheck, folder: Path) -> dict[str, Path]:
    """Write the four figures of ``fuzzytrack check-gains`` into ``folder``.

    The V-dot maps are drawn in a forked child
    (:class:`fuzzytrack.controller.background.Background`) while this process draws the
    gain map (:meth:`fuzzytrack.analysis.surface.pipeline.GainCheck.plot`) and the
    required gains.

    Returns
    -------
    dict of str to Path
        :func:`gain_check_files` of ``folder``.
    """
    from fuzzytrack.controller.background import Background

    files = gain_check_files(folder)
    maps = Background(plot_vdot_maps, check, files)
    try:
        save_figure(check.plot(), files["gain_map"])
        plot_required(check, files["required_gain"])
        maps.result()
    except BaseException:
        maps.cancel()
        raise
    return files
