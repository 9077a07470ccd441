"""Figures of the region analysis: sign maps with the regions and simulated trajectories.

Every map has the distance ``d`` [m] on the horizontal axis and the
line-of-sight angle ``phi`` on the vertical axis in degrees (the analysis is in
radians).  The regions are drawn as level curves of the corrected candidate
``W``: the ultimate bound ``W = b*`` (dashed) and the region-of-attraction
level ``W = c*`` (solid); the excluded neighbourhood of the target set is
hatched.  Every title carries the tier label (``sampled``, ``optimised``,
``certified``).  Colours are :mod:`fuzzytrack.analysis.palette`'s: the level sets, the
boxes' status (passing, failing, undecided) and the simulated runs (shades of the fuzzy
controller's colour, outlined in white to stand out on any map).

Each function returns a :class:`matplotlib.figure.Figure` (not registered with
pyplot, so no backend is chosen here); the report layer writes it to a file.
"""

from __future__ import annotations

import math

import numpy as np
from fuzzytrack.analysis import palette
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import (
    COUNTEREXAMPLE,
    PROVEN,
    UNDECIDED,
    UNREFINED,
    Certificate,
)
from fuzzytrack.analysis.regions.levels import Domain, Levels
from fuzzytrack.analysis.surface.figures import PHI_TICKS
from matplotlib.collections import PolyCollection
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.patheffects import Normal, Stroke
from matplotlib.ticker import FuncFormatter, NullLocator
from numpy.typing import NDArray

__all__ = [
    "INSIDE_COLOUR",
    "OUTSIDE_COLOUR",
    "STATUS_COLOURS",
    "STATUS_LABELS",
    "certificate_figure",
    "gain_curve_figure",
    "lambda_search_figure",
    "level_traces_figure",
    "sign_map_figure",
    "zoom_range",
]

Array = NDArray[np.float64]

STATUS_COLOURS = {
    PROVEN: palette.PASSING,
    COUNTEREXAMPLE: palette.FAILING,
    UNDECIDED: palette.UNDECIDED,
    UNREFINED: palette.NOT_REFINED,
}
STATUS_LABELS = {
    PROVEN: "proven dW/dt < 0",
    COUNTEREXAMPLE: "counterexample (dW/dt >= 0 at a point)",
    UNDECIDED: "undecided at the minimum box size",
    UNREFINED: "not refined (levels outside the window, or they cannot change b*, c*)",
}
#: Runs of the fuzzy controller started inside the region (a dark shade of its colour)
#: and just outside (its colour).
INSIDE_COLOUR = palette.run_colours("fuzzy", 2)[0]
OUTSIDE_COLOUR = palette.controller_colour("fuzzy")
#: A white outline under each simulated run, so that it shows on the map's colours.
RUN_OUTLINE = (Stroke(linewidth=2.2, foreground="white"), Normal())


def zoom_range(candidate: Candidate, domain: Domain, levels: Levels) -> tuple[float, float]:
    """Distance range [m] of the maps: the domain's lower end to a little past the region.

    Parameters
    ----------
    candidate : Candidate
        The Lyapunov candidate (its ``d_s`` [m] and ``lambda`` [1/m^2] size the region).
    domain : Domain
        The analysed domain; the range never leaves its distance interval.
    levels : Levels
        ``(b*, c*)``; without a region the range ends at ``2 d_s + 0.5`` m.

    Returns
    -------
    (float, float)
        ``(d_lo, d_hi)`` [m]: ``domain.d[0]`` to 0.5 m past ``max(2 d_s, d_s + 1.3 r)``
        (``r = sqrt(2 c* / lambda)``, the region's half-width in ``d``), capped at
        ``domain.d[1]``.
    """
    d_s = candidate.params.d_s
    hi = 2.0 * d_s
    if levels.exists:
        hi = max(hi, d_s + 1.3 * math.sqrt(2.0 * levels.roa_level / candidate.lam))
    return domain.d[0], min(domain.d[1], hi + 0.5)


def _level_contours(ax, candidate: Candidate, levels: Levels, d_range) -> list:
    """Draw ``W = b*`` and ``W = c*`` and return legend handles."""
    handles = []
    if not levels.exists:
        return handles
    d = np.linspace(*d_range, 400)
    p = np.linspace(-math.pi, math.pi, 721)
    D, P = np.meshgrid(d, p, indexing="ij")
    W = candidate.value(D, P)
    for level, (colour, style), label in (
        (
            levels.ultimate_bound,
            palette.ULTIMATE_BOUND,
            f"ultimate bound W = b* = {levels.ultimate_bound:.3g}",
        ),
        (
            levels.roa_level,
            palette.CERTIFIED_REGION,
            f"region of attraction W = c* = {levels.roa_level:.3g}",
        ),
    ):
        ax.contour(
            D, np.degrees(P), W, levels=[level], colors=colour, linestyles=style, linewidths=1.6
        )
        handles.append(Line2D([], [], color=colour, linestyle=style, label=label))
    return handles


def _exclusion(ax, candidate: Candidate, domain: Domain) -> list:
    box = domain.excluded_box(candidate)
    if box is None:
        return []
    (d0, d1), (p0, p1) = box
    ax.add_patch(
        Rectangle(
            (d0, math.degrees(p0)),
            d1 - d0,
            math.degrees(p1 - p0),
            fill=False,
            hatch="////",
            edgecolor="k",
            linewidth=0.8,
        )
    )
    return [Patch(facecolor="none", edgecolor="k", hatch="////", label="excluded (target set)")]


def _unwrap_segments(d: Array, phi_deg: Array) -> tuple[Array, Array]:
    """Break a trajectory where phi wraps (a jump of more than 180 deg) with NaN."""
    jumps = np.flatnonzero(np.abs(np.diff(phi_deg)) > 180.0) + 1
    return np.insert(d, jumps, np.nan), np.insert(phi_deg, jumps, np.nan)


def _trajectories(ax, sim: dict | None, target: str) -> list:
    if not sim or not sim.get("checked") or target not in sim["trajectories"]:
        return []
    tr = sim["trajectories"][target]
    n_in = tr["inside"]
    for i, (d, phi) in enumerate(zip(tr["d"], tr["phi"], strict=True)):
        colour = INSIDE_COLOUR if i < n_in else OUTSIDE_COLOUR
        dd, pp = _unwrap_segments(np.asarray(d), np.degrees(np.asarray(phi)))
        ax.plot(dd, pp, color=colour, linewidth=0.9, path_effects=RUN_OUTLINE)
        ax.plot(d[0], math.degrees(phi[0]), "o", color=colour, markersize=4, mec="k", mew=0.4)
    return [
        Line2D([], [], color=INSIDE_COLOUR, marker="o", mec="k", label="simulated, start inside"),
        Line2D([], [], color=OUTSIDE_COLOUR, marker="o", mec="k", label="simulated, just outside"),
    ]


def _finish_map(ax, d_range, title: str, handles: list) -> None:
    ax.set_xlim(*d_range)
    ax.set_ylim(-180, 180)
    ax.set_yticks(PHI_TICKS)
    ax.set_xlabel("distance d [m]")
    ax.set_ylabel("line-of-sight angle phi [deg]")
    ax.set_title(title, fontsize=9)
    if handles:  # below the map, so that it hides nothing
        ax.legend(
            handles=handles,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.12),
            ncol=2,
            fontsize=7,
            frameon=False,
        )
    ax.figure.tight_layout()


def _colour_limits(v: Array) -> tuple[float, float]:
    """Colour limits from the 95th percentiles of each sign separately, so the (usually
    small) positive values stay visible next to large negative ones."""
    neg, pos = -v[v < 0], v[v > 0]
    lo = -float(np.quantile(neg, 0.95)) if neg.size else -1e-3
    hi = float(np.quantile(pos, 0.95)) if pos.size else 1e-3
    return min(lo, -1e-9), max(hi, 1e-9)


def sign_map_figure(
    d: Array,
    phi: Array,
    vdot: Array,
    candidate: Candidate,
    domain: Domain,
    levels: Levels,
    title: str,
    sim: dict | None = None,
    target: str = "circle",
    points: list[dict] | None = None,
) -> Figure:
    """The worst-case derivative on the grid, the region's level curves, trajectories.

    Parameters
    ----------
    d, phi : ndarray, (nd,), (nphi,)
        Grid [m], [rad].
    vdot : ndarray, (nd, nphi)
        Worst-case derivative of ``candidate`` [1/s].
    candidate, domain, levels
        The candidate (for the level curves), the domain, ``(b*, c*)``.
    title : str
        Must carry the tier label.
    sim : dict, optional
        :func:`fuzzytrack.analysis.regions.tiers.simulation_check` output; its ``target`` runs are
        drawn.
    target : str
        Which target's simulated runs of ``sim`` to draw (``"circle"`` by default).
    points : list of dict, optional
        Points ``{"d", "phi", ...}`` to mark (counterexamples) [m], [rad].

    Returns
    -------
    Figure
        One map of ``vdot`` over ``d`` [m] and ``phi`` [deg] (zoomed on the region for the
        corrected candidate), with its zero contour, the level curves, the excluded box,
        the trajectories and the points.
    """
    d_range = zoom_range(candidate, domain, levels) if candidate.name == "corrected" else domain.d
    fig = Figure(figsize=(8.2, 7.0))
    ax = fig.subplots()
    keep = (d >= d_range[0]) & (d <= d_range[1])
    v = vdot[keep]
    lo, hi = _colour_limits(v)
    norm = TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi)
    mesh = ax.pcolormesh(
        d[keep], np.degrees(phi), np.clip(v, lo, hi).T, cmap="RdBu_r", norm=norm, shading="nearest"
    )
    bar = fig.colorbar(mesh, ax=ax, pad=0.02, ticks=[lo, lo / 2, 0.0, hi / 2, hi])
    bar.ax.set_yticklabels([f"{t:.2g}" for t in (lo, lo / 2, 0.0, hi / 2, hi)])
    bar.set_label("worst-case dV/dt [1/s] (red: V increases for some target motion)")
    ax.contour(d[keep], np.degrees(phi), v.T, levels=[0.0], colors="#555555", linewidths=0.6)
    handles = [Line2D([], [], color="#555555", linewidth=0.6, label="dV/dt = 0 (grid)")]
    handles += _level_contours(ax, candidate, levels, d_range)
    handles += _exclusion(ax, candidate, domain)
    handles += _trajectories(ax, sim, target)
    if points:
        ax.plot(
            [p["d"] for p in points],
            [math.degrees(p["phi"]) for p in points],
            "x",
            color="k",
            markersize=6,
            mew=1.5,
        )
        handles.append(
            Line2D([], [], color="k", marker="x", linestyle="", label="counterexample (exact)")
        )
    _finish_map(ax, d_range, title, handles)
    return fig


def certificate_figure(
    cert: Certificate, levels: Levels, title: str, sim: dict | None = None
) -> Figure:
    """The branch-and-bound boxes coloured by status, with the region and trajectories.

    Parameters
    ----------
    cert : Certificate
        The branch-and-bound result: its boxes, their status, candidate and domain.
    levels : Levels
        ``(b*, c*)`` whose level curves are drawn.
    title : str
        Must carry the tier label.
    sim : dict, optional
        :func:`fuzzytrack.analysis.regions.tiers.simulation_check` output; its ``"circle"``
        runs are drawn.

    Returns
    -------
    Figure
        One map over ``d`` [m] and ``phi`` [deg], the boxes filled by status (the legend
        counts the boxes of each), zoomed on the region for the corrected candidate.
    """
    cand = cert.candidate
    d_range = zoom_range(cand, cert.domain, levels) if cand.name == "corrected" else cert.domain.d
    fig = Figure(figsize=(8.2, 7.0))
    ax = fig.subplots()
    b = cert.boxes
    visible = (b.d.hi >= d_range[0]) & (b.d.lo <= d_range[1])
    handles = []
    for status, colour in STATUS_COLOURS.items():
        m = visible & cert.mask(status)
        if not m.any():
            continue
        p0, p1 = np.degrees(b.phi.lo[m]), np.degrees(b.phi.hi[m])
        verts = np.stack(
            [
                np.stack([b.d.lo[m], p0], 1),
                np.stack([b.d.hi[m], p0], 1),
                np.stack([b.d.hi[m], p1], 1),
                np.stack([b.d.lo[m], p1], 1),
            ],
            axis=1,
        )
        ax.add_collection(PolyCollection(verts, facecolors=colour, edgecolors="none"))
        count = int(cert.mask(status).sum())
        handles.append(Patch(color=colour, label=f"{STATUS_LABELS[status]} ({count} boxes)"))
    handles += _level_contours(ax, cand, levels, d_range)
    handles += _exclusion(ax, cand, cert.domain)
    handles += _trajectories(ax, sim, "circle")
    _finish_map(ax, d_range, title, handles)
    return fig


def lambda_search_figure(search: dict, title: str) -> Figure:
    """Guaranteed distance band and region area against lambda (log axis).

    Parameters
    ----------
    search : dict
        The lambda search: ``"grid"``, a list of ``{"lambda" [1/m^2], "distance_band" [m]
        or None, "roa_area" [m rad] or None}``, and optionally ``"best_bound"`` and
        ``"best_region"`` (the lambdas marked by vertical lines).
    title : str
        Must carry the tier label.

    Returns
    -------
    Figure
        The distance band (left axis) and the area (right axis) against lambda; lambdas
        without a region are marked by crosses at zero.
    """
    grid = search["grid"]
    lam = np.array([r["lambda"] for r in grid])
    dist = np.array([np.nan if r["distance_band"] is None else r["distance_band"] for r in grid])
    area = np.array([np.nan if r["roa_area"] is None else r["roa_area"] for r in grid])
    fig = Figure(figsize=(7.0, 4.2))
    ax = fig.subplots()
    band, area_colour = palette.NEUTRAL, palette.NEUTRAL_LIGHT
    ax.semilogx(lam, dist, "o-", color=band, label="distance band |d - d_s| <= r [m]")
    ax.set_xlabel("lambda of W = phi^2/2 + lambda/2 (d - d_s)^2 [1/m^2]")
    ax.set_ylabel("guaranteed distance band r [m]", color=band)
    ax2 = ax.twinx()
    ax2.semilogx(lam, area, "s--", color=area_colour, label="region area [m rad]")
    ax2.set_ylabel("area of {W < c*} [m rad]", color=area_colour)
    for key, colour, text, height in (
        ("best_bound", band, "smallest band", 0.97),
        ("best_region", area_colour, "largest region", 0.84),
    ):
        if search.get(key) is not None:
            ax.axvline(search[key], color=colour, linestyle=":", linewidth=1.2)
            ax.annotate(
                f" {text}: lambda = {search[key]:.3g}",
                (search[key], height),
                xycoords=("data", "axes fraction"),
                fontsize=7,
                ha="left",
                va="top",
                color=colour,
                bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8},
            )
    missing = ~np.isfinite(dist)
    if missing.any():
        ax.plot(
            lam[missing], np.zeros(missing.sum()), "x", color=palette.FAILING, label="no region"
        )
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=7, loc="center right")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    return fig


def gain_curve_figure(
    curve: dict,
    title: str,
    x: str = "nu_T",
    x_label: str = "target speed bound nu_T [m/s]",
    limit: tuple[float, str] | None = None,
) -> Figure:
    """ISS-style gain: the guaranteed distance and angle bands against ``curve[x]``.

    Parameters
    ----------
    curve : dict
        :func:`fuzzytrack.analysis.regions.tiers.gain_curve` or
        :func:`fuzzytrack.analysis.regions.tiers.noise_gain_curve`.
    title : str
        Must carry the tier label.
    x, x_label : str
        The key of the abscissa and its axis label.
    limit : (float, str), optional
        A vertical line and its label (``nu_R`` for the speed curve).

    Returns
    -------
    Figure
        The distance band [m] (left axis) and the angle band [deg] (right axis) against
        ``curve[x]``; points without a region are marked by crosses at zero.
    """
    xs = np.array(curve[x])
    dist = np.array([np.nan if v is None else v for v in curve["distance_band"]])
    phi = np.array([np.nan if v is None else math.degrees(v) for v in curve["phi_band"]])
    fig = Figure(figsize=(7.0, 4.2))
    ax = fig.subplots()
    band, angle = palette.NEUTRAL, palette.NEUTRAL_LIGHT
    ax.plot(xs, dist, "o-", color=band, label="distance band |d - d_s| <= r [m]")
    ax.set_xlabel(x_label)
    ax.set_ylabel("guaranteed distance band r [m]", color=band)
    ax2 = ax.twinx()
    ax2.plot(xs, phi, "s--", color=angle, label="angle band |phi| <= a [deg]")
    ax2.set_ylabel("guaranteed angle band a [deg]", color=angle)
    right = float(np.max(xs)) if xs.size else 1.0
    if limit is not None:
        ax.axvline(limit[0], color=palette.LIMIT, linestyle=":", label=limit[1])
        right = max(right, limit[0])
    missing = ~np.isfinite(dist)
    if missing.any():
        ax.plot(
            xs[missing], np.zeros(missing.sum()), "x", color=palette.FAILING, label="no region"
        )
    span = right if right > 0 else 1.0
    ax.set_xlim(-0.03 * span, 1.05 * span)
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=7, loc="upper left")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    return fig


def level_traces_figure(sim: dict, candidate: Candidate, levels: Levels, title: str) -> Figure:
    """``W(t)`` along the simulated runs of every target, with ``b*`` and ``c*``.

    Parameters
    ----------
    sim : dict
        :func:`fuzzytrack.analysis.regions.tiers.simulation_check` output: per target, the
        times ``"t"`` [s], the runs' ``"d"`` [m] and ``"phi"`` [rad], and the number
        ``"inside"`` of runs started inside the region (listed first).
    candidate : Candidate
        The Lyapunov candidate ``W`` evaluated along the runs.
    levels : Levels
        ``(b*, c*)``, drawn as horizontal lines.
    title : str
        Must carry the tier label.

    Returns
    -------
    Figure
        One panel per target: ``W`` (log axis, floored at 1e-8) against time [s].
    """
    targets = list(sim["trajectories"])
    fig = Figure(figsize=(4.2 * len(targets), 3.8))
    axes = fig.subplots(1, len(targets), squeeze=False)
    for ax, name in zip(axes[0], targets, strict=True):
        tr = sim["trajectories"][name]
        t = np.asarray(tr["t"])
        for i, (d, phi) in enumerate(zip(tr["d"], tr["phi"], strict=True)):
            colour = INSIDE_COLOUR if i < tr["inside"] else OUTSIDE_COLOUR
            ax.semilogy(
                t,
                np.maximum(candidate.value(np.asarray(d), np.asarray(phi)), 1e-8),
                color=colour,
                lw=0.9,
            )
        for level, (colour, style) in (
            (levels.roa_level, palette.CERTIFIED_REGION),
            (levels.ultimate_bound, palette.ULTIMATE_BOUND),
        ):
            ax.axhline(level, color=colour, linestyle=style, lw=1.2)
        ax.set_title(f"target: {name}", fontsize=9)
        ax.set_xlabel("time t [s]")
        # decades only, labelled in plain numbers: minor ticks over eight decades and
        # mathtext labels would cost more than the rest of the figure
        ax.yaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.grid(True, alpha=0.3)
    axes[0][0].set_ylabel("W(d(t), phi(t))")
    axes[0][0].legend(
        handles=[
            Line2D([], [], color=colour, linestyle=style, label=label)
            for (colour, style), label in (
                (palette.CERTIFIED_REGION, "c* (region)"),
                (palette.ULTIMATE_BOUND, "b* (ultimate bound)"),
            )
        ]
        + [
            Line2D([], [], color=INSIDE_COLOUR, label="start inside"),
            Line2D([], [], color=OUTSIDE_COLOUR, label="start just outside"),
        ],
        fontsize=7,
    )
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig
