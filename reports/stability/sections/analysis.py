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
    Paragraph,
    Section,
    Table,
    literal,
)
from fuzzytrack.reports.stability.assembly.settings import ReportSettings
from fuzzytrack.reports.stability.sections.system import (
    is_paper_system,
    system_name,
    variables_text,
)
from fuzzytrack.reports.text import num, num3, num4


def _complex(re: float | str, im: float | str) -> str:
    """A complex number of a result for text (its parts may be JSON's "inf" or "nan")."""
    if isinstance(im, str) or im:
        sign = "" if isinstance(im, str) or im < 0 else "+"
        return f"{num3(re)}{sign}{num3(im)}j"
    return num3(re)


def _deg(rad: float) -> str:
    return f"{num3(math.degrees(rad))}"


def _boxes_table(boxes: list[dict], caption: str, limit: int = 8) -> Table:
    rows = tuple(
        (f"[{num3(b['d'][0])}, {num3(b['d'][1])}]", f"[{_deg(b['phi'][0])}, {_deg(b['phi'][1])}]")
        for b in largest_boxes(boxes, limit)
    )
    more = f" ({len(boxes) - limit} smaller boxes in report.json)" if len(boxes) > limit else ""
    return Table(("d [m]", "phi [deg]"), rows, caption + more)


def prepare_surface(ctx: ReportContext) -> None:
    """Start the surface analysis in a worker process.

    It is prepared last, so that the worker inherits the proofs' callables built
    for the region analysis (:func:`fuzzytrack.reports.stability.sections.regions.prepare`).
    """
    submit(ctx, "surface", surface_analysis, ctx.config, ctx.quick, ctx.figures)


def surface_analysis(config: Config, quick: bool, figures: Path) -> dict[str, Any]:
    """The document of ``fuzzytrack check-gains`` on the report's grid, and the surface plots."""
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


def build_surface(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The surface section: Omega_F, k(d, phi), k <= 0, epsilon, Lemma 1."""
    doc = collect(ctx, "surface")
    grid = ReportSettings.of(ctx.quick).gains_grid
    fit, lemma = doc["fit"], doc["lemma1"]
    positive = doc["k_positive_everywhere"]
    verdict = (
        f"Writing the fuzzy law as Omega_F = k(d, phi) phi (k > 0 steers towards the target "
        f"under fuzzytrack's sign convention), k ranges over [{num3(float(doc['k_min']))}, "
        f"{num3(float(doc['k_max']))}] 1/s on a {grid[0]} x {grid[1]} grid (sampled). "
        + (
            "k > 0 at every node."
            if positive
            else f"The hypothesis k > 0 of (19) FAILS: k <= 0 on "
            f"{100 * doc['sector_violation_fraction']:.1f} % of the domain "
            f"({len(doc['sector_violations'])} box(es))."
        )
        + (
            f" The spline model of k reproduces Omega_F to epsilon = {num3(fit['epsilon'])} rad/s "
            "(Remark 3's approximation error, held-out nodes)."
            if fit["epsilon"] is not None
            else ""
        )
        + f" Lemma 1's conditions {'hold' if lemma['holds'] else 'do not all hold'} on the "
        f"grid (smallest centroid denominator {num3(lemma['centroid_denominator']['min_area'])})."
    )
    pole = doc["k_zero_limit"]["omega0_nonzero_at_d"]
    if pole:
        verdict += (
            f" Omega_F(d, 0) != 0 at {len(pole)} distance node(s) in [{num3(min(pole))}, "
            f"{num3(max(pole))}] m: the law is not of the form k phi there (k(d, 0) = -inf)."
        )
    cover = doc["coverage"]
    if not cover["complete"]:
        verdict += " " + _uncovered_text(cover, ctx.config)
    verdict = _system_prefix(ctx.config) + verdict
    cont = lemma["continuity"]
    blocks: list = [
        *_coverage_blocks(cover, ctx.config),
        *([] if ctx.quick else [Figure("surface_3d.png", "The control surface Omega_F(d, phi).")]),
        Figure("surface_map.png", "The control surface as a heat map."),
        Figure("gain_map.png", "k(d, phi) = Omega_F / phi with the set k <= 0 outlined."),
        Table(
            ("quantity", "value"),
            (
                (
                    "k_min [1/s]",
                    f"{num4(float(doc['k_min']))} at d = {num3(doc['k_min_at'][0])} m, "
                    f"phi = {_deg(doc['k_min_at'][1])} deg",
                ),
                (
                    "k_max [1/s]",
                    f"{num4(float(doc['k_max']))} at d = {num3(doc['k_max_at'][0])} m, "
                    f"phi = {_deg(doc['k_max_at'][1])} deg",
                ),
                (
                    "k(d, 0) = dOmega_F/dphi at phi = 0 [1/s]",
                    f"[{num4(float(doc['k_zero_limit']['k0_min']))}, "
                    f"{num4(float(doc['k_zero_limit']['k0_max']))}] "
                    "(one-sided slopes of the engine)",
                ),
                (
                    "fraction of the domain with k <= 0",
                    f"{100 * doc['sector_violation_fraction']:.2f} %",
                ),
                (
                    "epsilon of Remark 3 [rad/s]",
                    f"{num4(fit['epsilon'])} (RMS {num3(fit['epsilon_rms'])}), {fit['n_holdout']} "
                    "held-out nodes"
                    if fit["epsilon"] is not None
                    else str(fit["note"]),
                ),
                ("model of k", str(fit["model"])),
                (
                    "largest |Omega_F| [rad/s]",
                    f"{num4(doc['output_range']['max_abs_omega'])} = "
                    f"{100 * doc['output_range']['ratio']:.0f} % of K_omega x the output range",
                ),
                (
                    "Lipschitz estimates [rad/s per m, per rad]",
                    f"{num3(cont['lipschitz_d'])}, {num3(cont['lipschitz_phi'])}",
                ),
                (
                    "jump at phi = +-180 deg [rad/s]",
                    f"{num3(cont['wrap_jump'])} (the wrap of phi)",
                ),
            ),
            "Sampled evidence on the analysis grid.",
        ),
    ]
    if doc["sector_violations"]:
        blocks.append(_boxes_table(doc["sector_violations"], "Boxes where k <= 0."))
    blocks.append(
        Table(
            ("Lemma 1 condition", "holds", "detail"),
            tuple(
                (key, "yes" if c["holds"] else "NO", str(c["detail"]))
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


def build_gains(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The gain-bound section: the proof's k_min(d) and the corrected condition, where met."""
    doc = ctx.results["surface"]
    paper, corrected = doc["paper_condition"], doc["corrected_condition"]
    p = doc["params"]
    if not paper["applies"]:
        verdict = (
            f"The gain the paper's proof requires (k > k_min(d)) {paper['reason']}. Neither "
            f"does the corrected condition on W = phi^2/2 + lambda (d - d_s)^2/2 (lambda = "
            f"{num(p['lambda'])}) apply."
        )
        blocks = [
            Figure("required_gain.png", "The controller's gains (no gain is required)."),
            Paragraph(f"Paper's condition: {paper['statement']}; {paper['reason']}."),
            Paragraph(f"Corrected condition: {corrected['statement']}; {corrected['reason']}."),
        ]
        data = {"paper_condition": paper, "corrected_condition": corrected, "params": p}
        return Section("gains", "Gain bounds of the proof", verdict, "fail", blocks), data
    verdict = (
        f"With nu_R = {num(p['nu_R'])} m/s, nu_T = {num(p['nu_T'])} m/s and "
        f"lambda = {num(p['lambda'])}, "
        f"the gain the paper's proof requires (k > k_min(d), the inequality before the end of "
        f"Theorem 1's proof) holds on {100 * paper['fraction']:.1f} % of the domain "
        f"(k_min(d_s) = {num3(paper['k_min_required_at_d_s'])} 1/s). The corrected condition "
        f"(worst-case derivative of W = phi^2/2 + lambda (d - d_s)^2/2 negative) holds on "
        f"{100 * corrected['fraction']:.1f} %. Both are sampled: evidence, not proof."
    )
    blocks = [
        Figure("required_gain.png", "Required gains against the controller's gains."),
        Paragraph(f"Paper's condition: {paper['statement']}"),
        _boxes_table(paper["failing_boxes"], "Largest boxes where the paper's condition fails."),
        Paragraph(f"Corrected condition: {corrected['statement']}"),
        _boxes_table(
            corrected["failing_boxes"], "Largest boxes where the corrected condition fails."
        ),
    ]
    status = "pass" if paper["holds_everywhere"] else "fail"
    data = {"paper_condition": paper, "corrected_condition": corrected, "params": p}
    return Section("gains", "Gain bounds of the proof", verdict, status, blocks), data


def build_local(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Local and sampled-time analysis: poles at the rest point, the largest stable T."""
    local = ctx.results["surface"]["local"]
    if "poles" not in local:
        verdict = f"No rest point to linearise about: {'; '.join(local.get('notes', []))}."
        return Section("local", "Local and sampled-time analysis", verdict, "fail", []), local
    poles = ", ".join(_complex(re, im) for re, im in local["poles"])
    eig = ", ".join(_complex(re, im) for re, im in local["discrete_eigenvalues"])
    t_max = local.get("largest_stable_T")
    verdict = (
        f"For a stationary target the closed loop has a rest point at d = "
        f"{num3(local['equilibrium']['d'])} m, phi = {num3(local['equilibrium']['phi'])}; "
        f"linearised (python-control) its poles are {poles}: {local['verdict']}. The paper's "
        f"Euler-discretised loop (20) at T = {num(local['T'])} s has eigenvalues {eig}"
        + (f" and stays stable for T < {num3(t_max)} s." if t_max is not None else ".")
    )
    rows = (
        ("A (continuous, states d, phi)", str(local["A"])),
        ("B (inputs: target radial and lateral speed)", str(local["B"])),
        ("poles", poles),
        ("damping", ", ".join(f"{num3(z)}" for z in local["damping"])),
        ("differentiable at the rest point", str(local["differentiable"])),
        ("discrete eigenvalues at T", eig),
        ("largest stable T [s]", f"{num4(t_max)}" if t_max is not None else "none"),
        ("notes", "; ".join(local["notes"])),
    )
    blocks = [Table(("quantity", "value"), rows, "Linearisation at the rest point.")]
    status = "pass" if local["verdict"] == "asymptotically stable" else "fail"
    return Section("local", "Local and sampled-time analysis", verdict, status, blocks), local


def build_lyapunov(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Lyapunov-derivative maps (tier: sampled) of the paper's V and the corrected W."""
    maps = ctx.results["surface"]["lyapunov"]
    paper, corrected = maps["paper"], maps["corrected"]
    verdict = (
        "Tier **sampled** (grid: evidence, not proof). With the worst-case target motion, "
        f"the paper's V = phi^2/2 + lambda d fails to decrease at nodes covering "
        f"{100 * paper['fractions']['nonnegative']:.1f} % of the domain, the corrected "
        f"W = phi^2/2 + lambda (d - d_s)^2/2 at {100 * corrected['fractions']['nonnegative']:.1f}"
        " % (a candidate must decrease only outside a set around the rest point)."
    )
    blocks: list = [
        Figure("vdot_paper.png", "Sign of the paper's worst-case V-dot (tier: sampled)."),
        Paragraph(paper["statement"]),
        Figure("vdot_corrected.png", "Sign of the corrected worst-case W-dot (tier: sampled)."),
        Paragraph(corrected["statement"]),
    ]
    data = {"tier": "sampled", "paper": paper, "corrected": corrected}
    status = "fail" if paper["fractions"]["nonnegative"] > 0 else "pass"
    return Section("lyapunov", "Lyapunov-derivative maps", verdict, status, blocks), data
