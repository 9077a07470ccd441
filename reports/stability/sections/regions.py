"""Report section: certified regions, the ultimate bound and the guaranteed band.

Runs the region analysis (:func:`fuzzytrack.analysis.regions.pipeline.find_region`) in a
worker process at the tier of its settings (:attr:`RegionSettings.report_tier`): the full
report at the **certified** tier (interval branch-and-bound, a proof), ``--quick`` at the
**optimised** tier (CasADi, local), or the **sampled** one for a controller the
optimised tier cannot take (a fuzzy speed output).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.regions.pipeline import find_region, usable_tier
from fuzzytrack.controller.config import Config
from fuzzytrack.reports.plots.region import write_region_files
from fuzzytrack.reports.progress import progress_printer
from fuzzytrack.reports.stability.assembly.builder import ReportContext, collect, submit
from fuzzytrack.reports.stability.assembly.document import (
    Figure,
    Paragraph,
    Section,
    Table,
    literal,
)
from fuzzytrack.reports.stability.assembly.settings import ReportSettings
from fuzzytrack.reports.stability.assembly.tiers import tier_text
from fuzzytrack.reports.text import num3, num4

__all__ = [
    "TIMING_KEYS",
    "build",
    "prepare",
    "region_analysis",
    "region_limits",
    "region_predictions",
    "region_status",
]


def region_analysis(config: Config, quick: bool, seed: int, figures: Path) -> dict[str, Any]:
    """The document of ``fuzzytrack region`` for the report's tier, figures in ``figures``.

    Parameters
    ----------
    config : Config
    quick : bool
        :meth:`RegionSettings.quick` (optimised tier, without the lambda-search and
        noise figures) or :meth:`RegionSettings.full` (certified tier).
    seed : int
    figures : Path
        The report's figure folder (the figures and ``region_<tier>.json`` go there).

    Returns
    -------
    dict
        The document without its timings, ``files`` as bare file names.
    """
    settings = ReportSettings.of(quick, seed).region
    tier = usable_tier(config.controller, settings.report_tier)
    analysis = find_region(config, settings, tier=tier, progress=progress_printer("region"))
    written = write_region_files(analysis, figures, all_figures=not quick)
    document = _without_timings(analysis.to_dict())
    document["files"] = [Path(f).name for f in written["files"].values()]
    return document


#: Keys that hold wall-clock times; the report keeps timings only in its ``run`` field.
TIMING_KEYS = ("timings", "elapsed_seconds", "seconds")


def _without_timings(value: Any) -> Any:
    """``value`` with every timing key removed, at any depth (report.json is reproducible)."""
    if isinstance(value, dict):
        return {k: _without_timings(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


def prepare(ctx: ReportContext) -> None:
    """Start the region analysis in a worker process.

    What it shares with the other steps is built here first: the modules it
    imports, the proofs' numerical callables and both candidates' symbolic
    derivatives.  The region worker and the derivation and surface workers
    (forked after it) inherit them instead of each re-deriving them with sympy.

    Parameters
    ----------
    ctx : ReportContext
        The report being built: its configuration, ``quick``, seed and figure folder;
        the work is submitted under the key ``"regions"``.
    """
    import numpy as np
    from fuzzytrack.analysis.regions import figures  # noqa: F401  (imported before the fork, for the worker)
    from fuzzytrack.analysis.regions.candidates import Candidate
    from fuzzytrack.proofs.callables import build_all
    from fuzzytrack.reports.plots import region  # noqa: F401  (imported before the fork, for the worker)

    build_all()
    params = ctx.config.params
    for name in ("corrected", "paper"):
        Candidate(name, 1.0, params, "box").vdot(np.array([params.d_s]), 0.1, 0.0)
    submit(ctx, "regions", region_analysis, ctx.config, ctx.quick, ctx.seed, ctx.figures)


def _deg(rad: float) -> str:
    """An angle [rad] as degrees for text, 3 significant digits."""
    return num3(math.degrees(rad))


def _band_text(band: dict | None) -> str:
    if not band:
        return "none"
    return (
        f"$|d - d_s| \\le {num3(band['distance_error'])}\\ \\mathrm{{m}}$ (d in "
        f"[{num3(band['d'][0])}, {num3(band['d'][1])}] m), "
        f"$|\\varphi| \\le$ {_deg(band['phi'][1])} deg"
    )


def region_limits(doc: dict[str, Any]) -> dict[str, dict[str, float | None]]:
    """Where the region analysis stops finding a region, from its two gain curves.

    Parameters
    ----------
    doc : dict
        What :func:`region_analysis` returns (``gain_curve``, ``noise_gain_curve``).

    Returns
    -------
    dict
        ``{"nu_T": {"largest_with_region", "smallest_without"}, "noise": {...}}``: target
        speed bounds [m/s] and relative noise amplitudes (fractions) from
        :func:`fuzzytrack.analysis.regions.tiers.curve_limits`; both None for a skipped
        noise curve.
    """
    from fuzzytrack.analysis.regions.tiers import curve_limits

    speed, noise = doc["gain_curve"], doc["noise_gain_curve"]
    return {
        "nu_T": curve_limits(speed["nu_T"], speed["ultimate_bound"]),
        "noise": (
            {"largest_with_region": None, "smallest_without": None}
            if "skipped" in noise
            else curve_limits(noise["fraction"], noise["ultimate_bound"])
        ),
    }


def region_status(doc: dict[str, Any]) -> str:
    """The regions section's badge: ``"mixed"`` when a region exists, else ``"fail"``.

    Theorem 1 claims that the errors converge to zero from every start (no region is
    named, so the claim is global, for every ``nu_T < nu_R``).  What the analysis can
    establish is weaker in kind, not only in degree: a bounded region ``W < c*`` that
    every run starting in it keeps, and an ultimate bound ``W <= b*`` (a band around
    ``d_s``, not convergence), for one speed bound of the target, in the
    continuous-time loop.  A PASS badge would read as "the paper's claim holds"; a
    region that exists but is local supports a smaller claim than the paper's, which
    is what MIXED says.  No region at all is a FAIL.

    Parameters
    ----------
    doc : dict
        What :func:`region_analysis` returns.

    Returns
    -------
    str
        ``"mixed"`` or ``"fail"``.
    """
    return "mixed" if doc["ultimate_bound"] is not None else "fail"


def _scope_text(doc: dict[str, Any]) -> str:
    """The verdict's first sentence: the model, tier and parameters the result is for."""
    p = doc["params"]
    nu_T = p["nu_T"]
    model = (
        "the box model (radial and lateral target speed each up to $\\nu_T$, so target "
        f"speeds up to $\\sqrt{{2}}\\,\\nu_T$ = {num3(math.sqrt(2) * nu_T)} m/s)"
        if doc["disturbance"] == "box"
        else "the disc model (target speed up to $\\nu_T$)"
    )
    return (
        f"Scope: {tier_text(doc['tier'])}, the corrected candidate "
        "$W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$ in the continuous-time loop only (the "
        f"Euler loop (20) is not covered), $\\nu_R$ = {num3(p['nu_R'])} m/s, target speed bound "
        f"$\\nu_T$ = {num3(nu_T)} m/s in {model}. "
    )


def _limits_text(limits: dict[str, dict[str, float | None]]) -> str:
    """No region beyond a target speed / noise level (tier sampled), as a sentence."""
    parts = []
    speed, noise = limits["nu_T"], limits["noise"]
    if speed["smallest_without"] is not None:
        parts.append(
            f"for $\\nu_T \\ge$ {num3(speed['smallest_without'])} m/s (largest speed bound "
            f"with a region: {num3(speed['largest_with_region'])} m/s)"
        )
    if noise["smallest_without"] is not None:
        top = noise["largest_with_region"]
        parts.append(
            f"with {num3(100 * noise['smallest_without'])} % relative measurement noise"
            + ("" if top is None else f" ({_noise_level(top)})")
        )
    if not parts:
        return ""
    return f"No region is found {' nor '.join(parts)}; tier {tier_text('sampled')}. "


def _claim_text(doc: dict[str, Any]) -> str:
    """What the region result says, with its numbers (none when no region was found)."""
    if doc["ultimate_bound"] is None:
        reason = doc["region"]["reason"]
        why = literal(reason) if reason else "no annulus $b^* < W < c^*$ of decrease was found"
        return f"No region and no tracking band are claimed: {why}. "
    b, c = doc["ultimate_bound"], doc["roa_level"]
    roa, band = doc["roa_band"], doc["distance_band"]
    verb = "proven" if doc["is_proof"] else "estimated (not proven)"
    return (
        f"With $\\lambda$ = {num3(doc['lambda'])}, $\\dot W < 0$ is {verb} on "
        f"$b^* < W < c^*$ ($b^*$ = {num3(b)}, $c^*$ = {num3(c)}). The region is small: a run "
        f"starting in $W < c^*$ (e.g. $|d - d_s| < {num3(roa['distance_error'])}\\ \\mathrm{{m}}$ "
        f"at $\\varphi = 0$, $|\\varphi| <$ {_deg(roa['phi'][1])} deg at $d = d_s$) stays there "
        f"and ends in $W \\le b^*$ ($|d - d_s| \\le {num3(band['distance_error'])}\\ "
        f"\\mathrm{{m}}$, $|\\varphi| \\le$ {_deg(band['phi'][1])} deg), "
        f"{'barely ' if b > 0.8 * c else ''}inside it ($b^*/c^*$ = {num3(100 * b / c)} %): far "
        "from Theorem 1's convergence from every start. "
    )


def region_predictions(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """The region's predictions with the simulated evidence (for the prediction section).

    Parameters
    ----------
    doc : dict
        What :func:`region_analysis` returns.

    Returns
    -------
    list of dict
        Empty when the simulation check did not run, else one row ``{"statement",
        "source", "prediction", "simulation", "agrees"}``: runs started in ``W <= c*``
        stay in it and enter ``W <= b*``; ``agrees`` is True when no run violated it.
    """
    sim = doc["simulation"]
    if not sim.get("checked"):
        return []
    rows = [
        {
            "statement": "runs started in the region $W < c^*$ stay in it and enter the "
            f"ultimate bound $W \\le b^*$ ({tier_text(doc['tier'], meaning=False)} region)",
            "source": f"region analysis, {tier_text(doc['tier'])}",
            "prediction": f"$W \\le c^*$ = {num4(doc['roa_level'])} along the run; then "
            f"$W \\le b^*$ = {num4(doc['ultimate_bound'])}",
            "simulation": f"targets {', '.join(map(str, sim.get('targets', [])))}; violations: "
            + (literal("; ".join(sim["violations"])) if sim["violations"] else "none"),
            "agrees": not sim["violations"],
        }
    ]
    return rows


def _noise_level(top: float) -> str:
    """``only without noise`` for 0, else ``largest with a region: 1 %``."""
    return (
        "a region exists only without noise"
        if top == 0
        else (f"largest with a region: {num3(100 * top)} %")
    )


def _noise_caption(noise: dict[str, float | None]) -> str:
    """What the noise curve shows: up to which relative noise a region exists."""
    top, first = noise["largest_with_region"], noise["smallest_without"]
    if first is None:
        text = "A region exists at every relative noise amplitude tried"
    elif top is None:
        text = f"No region exists at any noise amplitude tried (from {num3(100 * first)} %)"
    else:
        text = (
            f"Under bounded relative noise {_noise_level(top)}; none from {num3(100 * first)} % "
            "(crosses)"
        )
    return f"{text}. Tier {tier_text('sampled')}."


def _captions(doc: dict[str, Any], limits: dict[str, dict[str, float | None]]) -> dict[str, str]:
    """What to see in each figure of the section, with the results' numbers."""
    tier, b, c = doc["tier"], doc["ultimate_bound"], doc["roa_level"]
    paper = doc["paper_claim"]
    worst = max(paper["counterexamples"], key=lambda x: x["vdot"], default=None)
    speed, noise = limits["nu_T"], limits["noise"]
    sim = doc["simulation"]
    held = sim.get("checked") and not sim["violations"]
    inside = (
        " No simulated run from inside rose above $\\max(W(0), b^*)$ or ended above $b^*$."
        if held
        else ""
    )
    runs = (
        " Simulated runs of the fuzzy controller (blue lines, dark: started inside) stay inside."
        if held
        else f" {len(sim.get('violations', []))} simulated run(s) violated the region's "
        "statements (the prediction section lists them)."
        if sim.get("checked")
        else ""
    )
    if b is None:
        sign = "Worst-case $\\dot W$ (red: $W$ can increase for some target motion): no "
        sign += "annulus of decrease separates the tracking point from the red set, so no "
        sign += "region is drawn."
    else:
        near = "almost coincide" if b > 0.8 * c else "enclose the tracking point"
        sign = (
            "Worst-case $\\dot W$ (red: $W$ can increase for some target motion): the "
            f"ellipses $W = c^*$ = {num3(c)} (solid) and $W = b^*$ = {num3(b)} (dashed) "
            f"{near}. Between them $\\dot W < 0$; inside $W \\le b^*$ it can be positive, "
            "which is why only a band is guaranteed." + runs
        )
    return {
        f"region_{tier}_signmap.png": sign,
        f"region_{tier}_paper.png": "Where the paper's $V_L = \\varphi^2/2 + \\lambda d$ can "
        "increase (red), Theorem 1's claim that it decreases everywhere fails"
        + (
            f": {paper['count']} counterexamples (crosses), the largest $\\dot V_L$ = "
            f"{num3(worst['vdot'])} 1/s at d = {num3(worst['d'])} m, $\\varphi$ = "
            f"{_deg(worst['phi'])} deg."
            if worst
            else "."
        ),
        f"region_{tier}_levels.png": "$W$ along simulated runs from inside the region and "
        "just outside it, against the levels $c^*$ and $b^*$." + (inside if held else runs),
        "region_certified_boxes.png": "The branch-and-bound boxes by status: where $\\dot W < 0$ "
        f"was proven, refuted or left undecided ({doc['n_undecided_boxes']} undecided boxes).",
        f"region_{tier}_lambda.png": "The guaranteed distance band for each $\\lambda$ tried; "
        f"the one used is $\\lambda$ = {num3(doc['lambda'])} ({literal(doc['lambda_choice'])}).",
        "region_gain_curve.png": "The guaranteed band grows with the target speed bound "
        + (
            f"and no region exists from $\\nu_T$ = {num3(speed['smallest_without'])} m/s (crosses)"
            if speed["smallest_without"] is not None
            else "and a region exists at every speed tried"
        )
        + f". Tier {tier_text('sampled')}.",
        "region_noise_curve.png": _noise_caption(noise),
    }


def build(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The regions section: scope, region, bound, limits, counterexamples, plots.

    Collects the work :func:`prepare` started and keeps its predictions in
    ``ctx.cache["region_predictions"]`` (:func:`region_predictions`).

    Parameters
    ----------
    ctx : ReportContext
        The report being built.

    Returns
    -------
    (Section, dict)
        The section (status by :func:`region_status`) and its JSON data: the region
        document with ``undecided_boxes`` replaced by their count ``n_undecided_boxes``
        and the ``limits`` of :func:`region_limits`.
    """
    doc = collect(ctx, "regions")
    ctx.cache["region_predictions"] = region_predictions(doc)
    limits = region_limits(doc)
    paper = doc["paper_claim"]
    worst = max(paper["counterexamples"], key=lambda c: c["vdot"], default=None)
    verdict = (
        _scope_text(doc)
        + _claim_text(doc)
        + _limits_text(limits)
        + (
            "The paper's $V_L = \\varphi^2/2 + \\lambda d$ does not decrease everywhere: "
            f"{paper['count']} counterexample(s), the largest $\\dot V_L$ = "
            f"{num3(worst['vdot'])} 1/s at d = {num3(worst['d'])} m, $\\varphi$ = "
            f"{_deg(worst['phi'])} deg (re-evaluated with the exact engine)."
            if worst
            else ""
        )
    )
    files = set(doc["files"])
    n_undecided = len(doc["undecided_boxes"] or [])
    speed, noise = limits["nu_T"], limits["noise"]
    blocks: list = [
        Table(
            ("quantity", "value"),
            (
                ("tier", tier_text(doc["tier"])),
                ("$\\lambda$", f"{num4(doc['lambda'])} ({literal(doc['lambda_choice'])})"),
                ("region level $c^*$", num4(doc["roa_level"])),
                ("ultimate bound $b^*$", num4(doc["ultimate_bound"])),
                ("guaranteed band (at $b^*$)", _band_text(doc["distance_band"])),
                ("region (at $c^*$)", _band_text(doc.get("roa_band"))),
                ("undecided boxes", str(n_undecided)),
                ("disturbance model", doc["disturbance"]),
                (
                    "largest / smallest $\\nu_T$ with / without a region [m/s]",
                    f"{num3(speed['largest_with_region'])} / {num3(speed['smallest_without'])}",
                ),
                (
                    "largest / smallest noise with / without a region [%]",
                    " / ".join(
                        "n/a" if v is None else num3(100 * v)
                        for v in (noise["largest_with_region"], noise["smallest_without"])
                    ),
                ),
            ),
            "The corrected candidate $W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$: the region "
            "and the bound (full precision in report.json).",
        )
    ]
    doc_n = doc | {"n_undecided_boxes": n_undecided}
    captions = _captions(doc_n, limits)
    blocks += [Figure(name, text) for name, text in captions.items() if name in files]
    wheel = doc.get("wheel_saturation")
    if wheel:
        blocks.append(
            Paragraph(
                "The analysis ignores wheel saturation; "
                + (
                    "that is exact here: the wheel speeds are bounded by "
                    f"{num3(wheel['wheel_speed_bound'])} rad/s, below the limit "
                    f"{num3(wheel['wheel_speed_max'])} rad/s."
                    if wheel["never_saturates"]
                    else f"the wheel speeds can reach {num3(wheel['wheel_speed_bound'])} rad/s, "
                    f"above the limit {num3(wheel['wheel_speed_max'])} rad/s: where the limit "
                    "acts the analysis does not apply."
                )
            )
        )
    data = {k: v for k, v in doc.items() if k != "undecided_boxes"} | {
        "n_undecided_boxes": n_undecided,
        "limits": limits,
    }
    return Section("regions", "Regions and bounds", verdict, region_status(doc), blocks), data
