"""Report sections: the control surface and k(d, phi), the gain bounds, local analysis.

All numbers come from :func:`fuzzytrack.analysis.surface.pipeline.check_gains` (the same code
as ``fuzzytrack check-gains``) run once; the later sections read its document
(:meth:`~fuzzytrack.analysis.surface.pipeline.GainCheck.to_dict`) from ``ctx.results["surface"]``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.surface.coverage import box_text, coverage
from fuzzytrack.analysis.surface.pipeline import check_gains
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.analysis.surface.sector import largest_boxes
from fuzzytrack.controller.config import Config
from fuzzytrack.reports.plots.figures import plain_text
from fuzzytrack.reports.plots.surface import (
    plot_coverage,
    plot_gain_check,
    plot_surface_3d,
    plot_surface_map,
)
from fuzzytrack.reports.stability.assembly.builder import ReportContext, collect, submit
from fuzzytrack.reports.stability.assembly.document import (
    Figure,
    Math,
    Paragraph,
    Section,
    Table,
    literal,
)
from fuzzytrack.reports.stability.assembly.settings import ReportSettings
from fuzzytrack.reports.stability.assembly.tiers import tier_text
from fuzzytrack.reports.stability.sections.system import (
    is_paper_system,
    system_name,
    variables_text,
)
from fuzzytrack.reports.text import num3, num4

__all__ = [
    "build_gains",
    "build_local",
    "build_lyapunov",
    "build_surface",
    "dead_zone_text",
    "k_text",
    "prepare_surface",
    "surface_analysis",
]


def _complex(re: float | str, im: float | str) -> str:
    """A complex number of a result for text (its parts may be JSON's "inf" or "nan")."""
    if isinstance(im, str) or im:
        sign = "" if isinstance(im, str) or im < 0 else "+"
        return f"{num3(re)}{sign}{num3(im)}j"
    return num3(re)


def _deg(rad: float) -> str:
    """An angle [rad] in degrees for text, 3 significant digits."""
    return f"{num3(math.degrees(rad))}"


def _matrix(rows: list[list[float]]) -> str:
    """A small matrix of a result for text, 4 significant digits."""
    return "[" + "; ".join(", ".join(num4(x) for x in row) for row in rows) + "]"


def _box_text(box: dict[str, list[float]]) -> str:
    """``d in [3.5, 20] m, phi in [-45, 45] deg`` (phi as ``|phi| < 45 deg`` if symmetric)."""
    (d0, d1), (p0, p1) = box["d"], box["phi"]
    phi = (
        f"$|\\varphi| <$ {_deg(p1)} deg"
        if math.isclose(p0, -p1)
        else f"$\\varphi$ in [{_deg(p0)}, {_deg(p1)}] deg"
    )
    return f"d in [{num3(d0)}, {num3(d1)}] m, {phi}"


def _domain_text(domain: dict[str, list[float]]) -> str:
    """The analysis domain, ``d in [0, 20] m x phi in [-180, 180] deg``."""
    (d0, d1), (p0, p1) = domain["d"], domain["phi"]
    return f"d in [{num3(d0)}, {num3(d1)}] m $\\times$ $\\varphi$ in [{_deg(p0)}, {_deg(p1)}] deg"


def _k_set(doc: dict[str, Any]) -> str:
    """The set where (19) fails, as the data say: ``$k = 0$`` or ``$k < 0$ (down to ...)``."""
    k_min = float(doc["k_min"])
    if k_min == 0.0:
        return "$k = 0$"
    return f"$k < 0$ (down to {num3(k_min)} 1/s)"


def dead_zone_text(doc: dict[str, Any]) -> str:
    """The share of the domain where (19) fails, with its domain and how it was found.

    Parameters
    ----------
    doc : dict
        The gain check's document (its ``dead_zone`` block).

    Returns
    -------
    str
        Inline report text: ``20.6 % of the domain d in [0, 20] m x ... (exact from the
        rule base: d in [3.5, 20] m, |phi| < 45 deg)`` or the sampled share with its grid.
    """
    zone = doc["dead_zone"]
    share = f"{num3(100 * zone['share'])} % of the domain {_domain_text(zone['domain'])}"
    if zone["exact"]:
        where = "; ".join(_box_text(b) for b in largest_boxes(zone["boxes"], 3))
        more = len(zone["boxes"]) - 3
        return (
            f"{share} (exact, from the rule base: every rule that fires there concludes a "
            f"term centred on 0; {where}"
            + (f" and {more} smaller boxes" if more > 0 else "")
            + ")"
        )
    grid = zone["grid"]
    return f"{share} (sampled on the {grid[0]} x {grid[1]} grid)"


def k_text(surface: dict[str, Any]) -> str:
    """Where the hypothesis ``k > 0`` of (19) fails, from the surface section's data.

    Parameters
    ----------
    surface : dict
        The surface section's data: ``k_min`` [1/s] and ``sector_violation_fraction``
        (the one share of the domain where ``k <= 0``; never recomputed here).

    Returns
    -------
    str
        ``"$k = 0$ on 20.9 % of the domain (a dead zone)"``, ``"$k < 0$ (down to
        -0.3 1/s) on ..."``, or ``"$k > 0$ everywhere"``; document text.
    """
    k_min = float(surface["k_min"])  # report.json writes -inf as "-inf"
    share = f"{num3(100 * surface['sector_violation_fraction'])} % of the domain"
    if surface["k_positive_everywhere"]:
        return f"$k > 0$ everywhere ($k \\ge$ {num3(k_min)} 1/s)"
    if k_min < 0:
        return f"$k < 0$ (down to {num3(k_min)} 1/s) on {share}, where the law turns away"
    return f"$k = 0$ on {share} (a dead zone: no turn there)"


def _boxes_table(boxes: list[dict], caption: str, limit: int = 8) -> Table:
    rows = tuple(
        (f"[{num3(b['d'][0])}, {num3(b['d'][1])}]", f"[{_deg(b['phi'][0])}, {_deg(b['phi'][1])}]")
        for b in largest_boxes(boxes, limit)
    )
    more = f" ({len(boxes) - limit} smaller boxes in report.json)" if len(boxes) > limit else ""
    return Table(("d [m]", "$\\varphi$ [deg]"), rows, caption + more)


def prepare_surface(ctx: ReportContext) -> None:
    """Start the surface analysis in a worker process.

    It is prepared last, so that the worker inherits the proofs' callables built
    for the region analysis (:func:`fuzzytrack.reports.stability.sections.regions.prepare`).

    Parameters
    ----------
    ctx : ReportContext
        The report being built; the work is submitted under the key ``"surface"``.
    """
    submit(ctx, "surface", surface_analysis, ctx.config, ctx.quick, ctx.figures)


def surface_analysis(config: Config, quick: bool, figures: Path) -> dict[str, Any]:
    """The document of ``fuzzytrack check-gains`` on the report's grid, and the surface plots.

    Parameters
    ----------
    config : Config
    quick : bool
        The quick report's grid, without the 3-D surface.
    figures : Path
        The report's figure folder.

    Returns
    -------
    dict
        :meth:`~fuzzytrack.analysis.surface.pipeline.GainCheck.to_dict` with ``coverage``.
    """
    settings = ReportSettings.of(quick)
    check = check_gains(config, grid=settings.gains_grid, lam=settings.lam)
    plot_gain_check(check, figures)
    doc = check.to_dict()
    surface = sample_surface(config.controller, *default_grid(config.controller, 61, 121))
    name = plain_text(config.fis.name)
    found = coverage(config.controller, check.gains.surface)
    doc["coverage"] = found.as_dict()
    if not found.complete:
        plot_coverage(
            found,
            check.gains.surface,
            figures / "coverage.png",
            f"Where no rule of '{name}' fires",
            config.params.d_s,
        )
    if not quick:
        plot_surface_3d(
            surface,
            figures / "surface_3d.png",
            f"Control surface $\\Omega_F(d, \\varphi)$ of '{name}'",
        )
    plot_surface_map(
        surface,
        figures / "surface_map.png",
        f"Control surface $\\Omega_F(d, \\varphi)$ of '{name}' [rad/s]",
        config.params.d_s,
    )
    return doc


def _remark3_text(doc: dict[str, Any]) -> str:
    """Remark 3's epsilon in a sentence (its reference law has a constant gain)."""
    r3 = doc["remark3"]
    if r3 is None:
        return ""
    paper = (
        "the paper states no $k$"
        if r3["paper_k"] is None
        else f"at the paper's $k$ = {num3(r3['paper_k'])} 1/s, "
        f"$\\epsilon$ = {num3(r3['epsilon_at_paper_k'])} rad/s"
    )
    return (
        f" Remark 3's $\\epsilon$: the law stays no closer than $\\epsilon$ = "
        f"{num3(r3['epsilon'])} rad/s to any reference law $\\Omega^* = k\\,\\varphi$ with a "
        f"constant $k$ (the best, $k$ = {num3(r3['k_best'])} 1/s, found exactly on the grid; "
        f"{paper}), so its $O(\\epsilon)$ neighbourhood is not small."
    )


def _surface_captions(doc: dict[str, Any]) -> dict[str, str]:
    """What to see in the surface figures, with the results' numbers."""
    zone, out = doc["dead_zone"], doc["output_range"]
    flat = (
        f"flat at $\\Omega_F = 0$ over the dead zone ({_box_text(zone['boxes'][0])})"
        if len(zone["boxes"]) == 1
        else f"flat at $\\Omega_F = 0$ over the dead zone ({len(zone['boxes'])} boxes)"
        if zone["boxes"]
        else "nowhere flat at 0"
    )
    peak = (
        f"largest $|\\Omega_F|$ = {num3(out['max_abs_omega'])} rad/s at d = "
        f"{num3(out['at'][0])} m, $\\varphi$ = {_deg(out['at'][1])} deg"
    )
    sign = (
        "it has the sign of $\\varphi$ (turns towards the target) wherever it is not 0"
        if float(doc["k_min"]) >= 0
        else "it turns away from the target where $k < 0$"
    )
    jump = doc["lemma1"]["continuity"]["wrap_jump"]
    return {
        "surface_3d.png": f"The control surface $\\Omega_F(d, \\varphi)$ [rad/s]: {flat}; {peak}.",
        "surface_map.png": f"$\\Omega_F$ [rad/s] as a heat map: {sign}; {flat}; it jumps by "
        f"{num3(jump)} rad/s at $\\varphi = \\pm 180$ deg (target straight behind).",
        "gain_map.png": (
            f"The set where {_k_set(doc)} (hatched, red outline) covers "
            f"{dead_zone_text(doc)}; elsewhere $k$ reaches {num3(float(doc['k_max']))} 1/s at "
            f"d = {num3(doc['k_max_at'][0])} m, $\\varphi$ = {_deg(doc['k_max_at'][1])} deg."
            if doc["sector_violations"]
            else f"$k = \\Omega_F/\\varphi$ is positive at every node, from "
            f"{num3(float(doc['k_min']))} to {num3(float(doc['k_max']))} 1/s."
        ),
    }


def build_surface(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The surface section: Omega_F, k(d, phi), the dead zone, Remark 3's epsilon, Lemma 1.

    Parameters
    ----------
    ctx : ReportContext
        The report being built (collects the surface worker's document).

    Returns
    -------
    (Section, dict)
        The section and the gain check's document.
    """
    doc = collect(ctx, "surface")
    grid = ReportSettings.of(ctx.quick).gains_grid
    fit, lemma, r3 = doc["fit"], doc["lemma1"], doc["remark3"]
    positive = doc["k_positive_everywhere"]
    verdict = (
        "Writing the fuzzy law as $\\Omega_F = k(d, \\varphi)\\,\\varphi$ ($k > 0$ steers "
        f"towards the target under fuzzytrack's sign convention), $k$ ranges over "
        f"[{num3(float(doc['k_min']))}, {num3(float(doc['k_max']))}] 1/s on a {grid[0]} x "
        f"{grid[1]} grid, tier {tier_text('sampled')}. "
        + (
            "$k > 0$ at every node."
            if positive
            else f"The hypothesis $k > 0$ of (19) FAILS: {_k_set(doc)} on {dead_zone_text(doc)}."
        )
        + _remark3_text(doc)
        + f" Lemma 1's conditions {'hold' if lemma['holds'] else 'do not all hold'} on the "
        f"grid (smallest centroid denominator {num3(lemma['centroid_denominator']['min_area'])})."
    )
    pole = doc["k_zero_limit"]["omega0_nonzero_at_d"]
    if pole:
        verdict += (
            f" $\\Omega_F(d, 0) \\ne 0$ at {len(pole)} distance node(s) in [{num3(min(pole))}, "
            f"{num3(max(pole))}] m: the law is not of the form $k\\,\\varphi$ there "
            "($k(d, 0) = -\\infty$)."
        )
    cover = doc["coverage"]
    if not cover["complete"]:
        verdict += " " + _uncovered_text(cover, ctx.config)
    verdict = _system_prefix(ctx.config) + verdict
    cont = lemma["continuity"]
    captions = _surface_captions(doc)
    zone = doc["dead_zone"]
    blocks: list = [
        *_coverage_blocks(cover, ctx.config),
        *([] if ctx.quick else [Figure("surface_3d.png", captions["surface_3d.png"])]),
        Figure("surface_map.png", captions["surface_map.png"]),
        Figure("gain_map.png", captions["gain_map.png"]),
        Table(
            ("quantity", "value"),
            (
                (
                    "$k_{\\min}$ [1/s]",
                    f"{num4(float(doc['k_min']))} at d = {num3(doc['k_min_at'][0])} m, "
                    f"$\\varphi$ = {_deg(doc['k_min_at'][1])} deg",
                ),
                (
                    "$k_{\\max}$ [1/s]",
                    f"{num4(float(doc['k_max']))} at d = {num3(doc['k_max_at'][0])} m, "
                    f"$\\varphi$ = {_deg(doc['k_max_at'][1])} deg",
                ),
                (
                    "$k(d, 0) = \\partial \\Omega_F/\\partial \\varphi$ at $\\varphi = 0$ [1/s]",
                    f"[{num4(float(doc['k_zero_limit']['k0_min']))}, "
                    f"{num4(float(doc['k_zero_limit']['k0_max']))}] "
                    "(one-sided slopes of the engine)",
                ),
                (
                    f"share of the domain where {_k_set(doc)}",
                    f"{num3(100 * doc['sector_violation_fraction'])} % "
                    + ("(exact, from the rule base)" if zone["exact"] else "(sampled)")
                    + f"; the grid's own cells give {num3(100 * zone['grid_share'])} %",
                ),
                (
                    "Remark 3's $\\epsilon$ [rad/s]",
                    f"{num3(r3['epsilon'])} at the best constant $k$ = {num3(r3['k_best'])} 1/s "
                    f"(largest at d = {num3(r3['epsilon_at'][0])} m, $\\varphi$ = "
                    f"{_deg(r3['epsilon_at'][1])} deg)"
                    if r3 is not None
                    else "none (no output at $\\varphi \\ne 0$)",
                ),
                (
                    "spline fit error [rad/s]",
                    f"{num3(fit['fit_error'])} (RMS {num3(fit['fit_error_rms'])}) on "
                    f"{fit['n_holdout']} held-out nodes: a smooth model "
                    "$k_{\\mathrm{fit}}(d, \\varphi)$ of the varying gain, not Remark 3's "
                    "$\\epsilon$"
                    if fit["fit_error"] is not None
                    else literal(str(fit["note"])),
                ),
                ("model of $k$", literal(str(fit["model"]))),
                (
                    "largest $|\\Omega_F|$ [rad/s]",
                    f"{num4(doc['output_range']['max_abs_omega'])} = "
                    f"{num3(100 * doc['output_range']['ratio'])} % of $K_\\omega$ times the "
                    "output range",
                ),
                (
                    "Lipschitz estimates of $\\Omega_F$",
                    f"{num3(cont['lipschitz_d'])} rad/s per m, {num3(cont['lipschitz_phi'])} "
                    "rad/s per rad",
                ),
                (
                    "jump at $\\varphi = \\pm 180$ deg [rad/s]",
                    f"{num3(cont['wrap_jump'])} (the wrap of $\\varphi$)",
                ),
            ),
            f"Evidence on the analysis grid, tier {tier_text('sampled')}; the dead-zone share is "
            "exact where so stated.",
        ),
    ]
    if doc["sector_violations"]:
        blocks.append(_boxes_table(doc["sector_violations"], f"Boxes where {_k_set(doc)}."))
    blocks.append(
        Table(
            ("Lemma 1 condition", "holds", "detail"),
            tuple(
                (key, "yes" if c["holds"] else "NO", literal(str(c["detail"])))
                for key, c in lemma["conditions"].items()
            ),
            "Lemma 1's structural conditions, checked on the system.",
        )
    )
    status = "pass" if positive and lemma["holds"] and cover["complete"] else "fail"
    return Section("surface", "Control surface and k(d, phi)", verdict, status, blocks), doc


def _system_prefix(config: Config) -> str:
    """``"For 'gappy' (d = input 'Distance' [m], ...): "`` before a user's system's verdict,
    nothing for the paper's."""
    if is_paper_system(config):
        return ""
    return f"For {system_name(config)} ({variables_text(config)}): "


def _uncovered_text(cover: dict[str, Any], config: Config) -> str:
    """The finding that no rule fires somewhere, where, and the rules that would cover it."""
    wiring = config.controller.wiring
    shown = "; ".join(box_text(b, wiring) for b in cover["boxes"][:3])
    more = len(cover["boxes"]) - 3
    rules = cover["missing_rules"]
    return literal(
        f"No rule fires on {100 * cover['fraction']:.2f} % of the domain "
        f"({cover['n_unfired_nodes']} nodes): {shown}"
        + (f" and {more} smaller box(es)" if more > 0 else "")
        + ". There the system has no output (Lemma 1 condition 5 fails); "
        + (
            "the rule base lacks "
            + "; ".join(f"'if {m['text']}'" for m in rules[:6])
            + (f" and {len(rules) - 6} more" if len(rules) > 6 else "")
            + "."
            if rules
            else "no AND rule can cover it: an input has no non-zero term there."
        )
    )


def _coverage_blocks(cover: dict[str, Any], config: Config) -> list:
    """The coverage figure and tables of a system with an unfired region (none otherwise)."""
    if cover["complete"]:
        return []
    wiring = config.controller.wiring
    blocks: list = [
        Figure(
            "coverage.png",
            "Where no rule fires (shaded), labelled with the antecedent combinations "
            "that would cover it.",
        ),
        Table(
            ("d [m]", "phi [deg]", "phi [rad]", "missing rules"),
            tuple(
                (
                    f"[{num4(b['d'][0])}, {num4(b['d'][1])}]",
                    f"[{_deg(b['phi'][0])}, {_deg(b['phi'][1])}]",
                    f"[{num4(b['phi'][0])}, {num4(b['phi'][1])}]",
                    literal("; ".join(b["rules"])) or "none (an input has no non-zero term)",
                )
                for b in cover["boxes"][:8]
            ),
            f"Boxes where no rule fires (cells of a grid of {num3(cover['resolution'][0])} m x "
            f"{_deg(cover['resolution'][1])} deg; {len(cover['boxes'])} in all, every one in "
            "report.json).",
        ),
    ]
    if cover["missing_rules"]:
        blocks.append(
            Table(
                ("if (no rule with a non-zero weight)", "unfired nodes"),
                tuple((literal(m["text"]), str(m["nodes"])) for m in cover["missing_rules"]),
                "The antecedent combinations the rule base lacks where no rule fires.",
            )
        )
    for name, gaps in cover["term_gaps"].items():
        blocks.append(
            Paragraph(
                literal(
                    f"No term of {name} is non-zero at "
                    + "; ".join(box_text(b, wiring) for b in gaps[:3])
                    + ": no rule can fire there until a term covers it."
                )
            )
        )
    return blocks


_PAPER_BOUND = (
    "\\dot V_L \\le \\left(\\frac{\\nu_R}{d} - k_{\\min} + \\frac{\\lambda \\nu_R}{2}\\right)"
    "\\varphi^2 + \\frac{\\nu_T}{d} |\\varphi| - \\lambda (\\nu_R - \\nu_T)"
)


def _grid_text(doc: dict[str, Any]) -> str:
    """The grid of the gain bounds and V-dot maps: ``the 201 x 361 grid, d in [0.1, 20] m``."""
    g = doc["grid"]
    excluded = "" if g["excluded"] == "none" else ", d = 0 excluded"
    return (
        f"the {g['nd']} x {g['nphi']} grid on d in [{num3(g['d'][0])}, {num3(g['d'][1])}] m"
        f"{excluded}"
    )


def _conditions_text(doc: dict[str, Any], speed_rule: bool) -> tuple[str, str]:
    """The paper's and the corrected gain conditions in words and formulas."""
    p = doc["params"]
    paper = (
        "Paper's condition: $k(d, \\varphi) > k_{\\min}(d)$, the least $k_{\\min}$ for which "
        "the proof's bound (below) is negative for $0 < |\\varphi| < \\pi/2$; "
        "$|\\varphi| \\ge \\pi/2$ lies outside the proof's range and counts as failing"
        + ("." if speed_rule else " (the bound assumes the velocity rule at full speed).")
    )
    band = p["b"] * p["nu_T"] / p["nu_R"]
    corrected = (
        "Corrected condition: $k(d, \\varphi) > k_{\\mathrm{req}}(d, \\varphi)$, where the "
        "worst-case $\\dot W < 0$ for $W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$ "
        f"({doc['lyapunov']['corrected']['disturbance']} disturbance model)"
        + (
            "; at $\\varphi = 0$ it holds outside the band $|d - d_s| \\le b\\,\\nu_T/\\nu_R$ "
            f"= {num3(band)} m whatever $k$ is."
            if speed_rule
            else " with the controller's fuzzy speed output."
        )
    )
    return paper, corrected


def build_gains(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The gain-bound section: the proof's k_min(d) and the corrected condition, where met.

    Parameters
    ----------
    ctx : ReportContext
        The report being built (reads the surface step's document).

    Returns
    -------
    (Section, dict)
        The section and its data (both conditions and the parameters).
    """
    doc = ctx.results["surface"]
    paper, corrected = doc["paper_condition"], doc["corrected_condition"]
    p = doc["params"]
    paper_text, corrected_text = _conditions_text(doc, ctx.config.controller.uses_speed_rule)
    data = {"paper_condition": paper, "corrected_condition": corrected, "params": p}
    if not paper["applies"]:
        verdict = (
            f"The gain the paper's proof requires ($k > k_{{\\min}}(d)$) "
            f"{literal(paper['reason'])}. Neither does the corrected condition on "
            f"$W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$ ($\\lambda$ = {num3(p['lambda'])}) "
            "apply."
        )
        blocks = [
            Figure(
                "required_gain.png",
                "The controller's gains $k_{\\min}(d)$ and $k_{\\max}(d)$ alone: no gain is "
                "required, since the conditions do not apply.",
            ),
            Paragraph(f"{paper_text} {literal(paper['reason'])}."),
            Paragraph(f"{corrected_text} {literal(corrected['reason'])}."),
        ]
        return Section("gains", "Gain bounds of the proof", verdict, "fail", blocks), data
    verdict = (
        f"Tier {tier_text('sampled')}, on {_grid_text(doc)}. With $\\nu_R$ = "
        f"{num3(p['nu_R'])} m/s, $\\nu_T$ = {num3(p['nu_T'])} m/s and $\\lambda$ = "
        f"{num3(p['lambda'])}, the gain the "
        "paper's proof requires ($k > k_{\\min}(d)$, the inequality before the end of Theorem "
        f"1's proof) holds on {num3(100 * paper['fraction'])} % of the grid's domain "
        f"($k_{{\\min}}(d_s)$ = {num3(paper['k_min_required_at_d_s'])} 1/s). The corrected "
        "condition (worst-case $\\dot W < 0$ for $W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$) "
        f"holds on {num3(100 * corrected['fraction'])} %."
    )
    blocks = [
        Figure(
            "required_gain.png",
            f"The gain the proof requires, $k_{{\\min}}(d)$, against the controller's range of "
            f"$k$: the controller reaches it on only {num3(100 * paper['fraction'])} % of the "
            f"domain ($k_{{\\min}}(d_s)$ = {num3(paper['k_min_required_at_d_s'])} 1/s); the "
            f"corrected condition holds on {num3(100 * corrected['fraction'])} %.",
        ),
        Paragraph(paper_text),
        Math(_PAPER_BOUND),
        _boxes_table(paper["failing_boxes"], "Largest boxes where the paper's condition fails."),
        Paragraph(corrected_text),
        _boxes_table(
            corrected["failing_boxes"], "Largest boxes where the corrected condition fails."
        ),
    ]
    status = "pass" if paper["holds_everywhere"] else "fail"
    return Section("gains", "Gain bounds of the proof", verdict, status, blocks), data


def build_local(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Local and sampled-time analysis: poles at the rest point, the largest stable T.

    Parameters
    ----------
    ctx : ReportContext
        The report being built (reads the surface step's document).

    Returns
    -------
    (Section, dict)
        The section and the ``local`` block of the gain check's document.
    """
    local = ctx.results["surface"]["local"]
    if "poles" not in local:
        verdict = literal(
            f"No rest point to linearise about: {'; '.join(local.get('notes', []))}."
        )
        return Section("local", "Local and sampled-time analysis", verdict, "fail", []), local
    poles = ", ".join(_complex(re, im) for re, im in local["poles"])
    eig = ", ".join(_complex(re, im) for re, im in local["discrete_eigenvalues"])
    t_max = local.get("largest_stable_T")
    eq = local["equilibrium"]
    verdict = (
        f"Tier {tier_text('linearised')}. For a still target the closed loop has a rest point at "
        f"d = {num3(eq['d'])} m, $\\varphi$ = {_deg(eq['phi'])} deg; linearised there "
        f"(python-control) its poles are {poles} 1/s: {local['verdict']} (locally). "
        "Linearised at the rest point for a still target: "
        + (
            f"the Euler map (20) is stable for $T <$ {num3(t_max)} s (at $T$ = "
            f"{num3(local['T'])} s its eigenvalues are {eig})"
            if t_max is not None
            else f"the Euler map (20) at $T$ = {num3(local['T'])} s has eigenvalues {eig}"
        )
        + "; this says nothing about a moving target or large errors."
    )
    rows = (
        ("$A$ (continuous; states d [m], $\\varphi$ [rad])", _matrix(local["A"])),
        ("$B$ (inputs: target radial and lateral speed [m/s])", _matrix(local["B"])),
        ("poles [1/s]", poles),
        ("damping", ", ".join(num3(z) for z in local["damping"])),
        ("differentiable at the rest point", "yes" if local["differentiable"] else "no"),
        (f"eigenvalues of (20) at $T$ = {num3(local['T'])} s", eig),
        ("largest stable $T$ [s]", num4(t_max) if t_max is not None else "none"),
        ("notes", literal("; ".join(local["notes"]))),
    )
    blocks = [
        Table(
            ("quantity", "value"),
            rows,
            f"Linearisation at the rest point, still target; tier {tier_text('linearised')}.",
        )
    ]
    status = "pass" if local["verdict"] == "asymptotically stable" else "fail"
    return Section("local", "Local and sampled-time analysis", verdict, status, blocks), local


def _vdot_text(m: dict[str, Any], symbol: str, formula: str, doc: dict[str, Any]) -> str:
    """What one worst-case V-dot map shows and does not show."""
    f = m["fractions"]
    return (
        f"${formula}$: worst-case ${symbol}$ ({m['disturbance']} disturbance model) on "
        f"{_grid_text(doc)}. ${symbol} \\ge 0$ (or undefined) at nodes covering "
        f"{num3(100 * f['nonnegative'])} % of the domain: there the candidate does not "
        f"decrease for some admissible target motion. ${symbol} < 0$ on "
        f"{num3(100 * f['negative'])} %, of which {num3(100 * f['robustly_negative'])} % by more "
        "than its estimated variation over the cell. The margin is estimated from the same "
        f"samples, not bounded: a set where ${symbol} \\ge 0$ narrower than the spacing can be "
        "missed (the regions section makes this rigorous)."
    )


def build_lyapunov(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Lyapunov-derivative maps (tier: sampled) of the paper's V and the corrected W.

    Parameters
    ----------
    ctx : ReportContext
        The report being built (reads the surface step's document).

    Returns
    -------
    (Section, dict)
        The section and its data (the tier and both maps).
    """
    doc = ctx.results["surface"]
    maps = doc["lyapunov"]
    paper, corrected = maps["paper"], maps["corrected"]
    fp, fc = paper["fractions"]["nonnegative"], corrected["fractions"]["nonnegative"]
    verdict = (
        f"Tier {tier_text('sampled')}, on {_grid_text(doc)}. With the worst-case target motion, "
        f"the paper's $V_L = \\varphi^2/2 + \\lambda d$ fails to decrease ($\\dot V_L \\ge 0$) "
        f"at nodes covering {num3(100 * fp)} % of the domain, the corrected "
        f"$W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$ ($\\dot W \\ge 0$) at {num3(100 * fc)} % "
        "(a candidate must decrease only outside a set around the rest point; the regions "
        "section finds where)."
    )
    lam = f"$\\lambda$ = {num3(doc['params']['lambda'])}"
    blocks: list = [
        Figure(
            "vdot_paper.png",
            f"Where the paper's $\\dot V_L \\ge 0$ (red), {num3(100 * fp)} % of the domain "
            f"({lam}): Theorem 1 needs $\\dot V_L < 0$ everywhere but at the origin.",
        ),
        Paragraph(_vdot_text(paper, "\\dot V_L", "V_L = \\varphi^2/2 + \\lambda d", doc)),
        Figure(
            "vdot_corrected.png",
            f"Where the corrected $\\dot W \\ge 0$ (red), {num3(100 * fc)} % of the domain "
            f"({lam}): $W$ need decrease only on an annulus $b^* < W < c^*$ around the "
            "tracking point.",
        ),
        Paragraph(
            _vdot_text(corrected, "\\dot W", "W = \\varphi^2/2 + \\lambda (d - d_s)^2/2", doc)
        ),
    ]
    data = {"tier": "sampled", "paper": paper, "corrected": corrected}
    status = "fail" if fp > 0 else "pass"
    return Section("lyapunov", "Lyapunov-derivative maps", verdict, status, blocks), data
