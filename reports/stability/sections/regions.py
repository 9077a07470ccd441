"""Report section: certified regions, the ultimate bound and the guaranteed band.

Runs the region analysis (:func:`fuzzytrack.analysis.regions.pipeline.find_region`) in a
worker process at the tier of its settings (:attr:`RegionSettings.report_tier`): the full
report at the **certified** tier (interval branch-and-bound, a proof), ``--quick`` at the
**optimised** tier (CasADi, local), or the **sampled** one for a controller the
optimised tier cannot take (a fuzzy speed output).  The same worker certifies the
sampled-data loop (20) at the configuration's ``T`` with the wheel limit, at the lambda
the region analysis chose (:func:`fuzzytrack.analysis.regions.sampled_sweep.sampled_point`),
and in the full report sweeps ``T`` for the band against it and the largest certified
``T`` (:func:`fuzzytrack.analysis.regions.sampled_sweep.sampled_sweep`); the section
sets them beside the linearisation's largest stable ``T``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.regions.enclosure import UnsupportedSystemError, check_controller
from fuzzytrack.analysis.regions.pipeline import RegionAnalysis, find_region, usable_tier
from fuzzytrack.analysis.regions.sampled_sweep import (
    SampledPoint,
    SampledSettings,
    SampledSweep,
    sampled_point,
    sampled_sweep,
    statement_label,
)
from fuzzytrack.controller.config import Config
from fuzzytrack.reports.plots.region import SWEEP_STEM, write_region_files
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
        The document without its timings, ``files`` as bare file names; ``sampled`` is
        the sampled-data certificate at the configuration's ``T`` (or ``{"skipped":
        why}``), ``sampled_sweep`` its sweep against ``T`` (full report only, else None).
    """
    settings = ReportSettings.of(quick, seed).region
    tier = usable_tier(config.controller, settings.report_tier)
    progress = progress_printer("region")
    analysis = find_region(config, settings, tier=tier, progress=progress)
    progress(1.0, "sampled-data certificate of (20) ...")
    point, sweep, skipped = _sampled(analysis, quick)
    written = write_region_files(
        analysis, figures, all_figures=not quick, sampled=point, sweep=sweep
    )
    document = _without_timings(analysis.to_dict())
    document["sampled"] = _without_timings(written.get("sampled", {"skipped": skipped}))
    document["sampled_sweep"] = _without_timings(written.get("sampled_sweep"))
    document["files"] = [Path(f).name for f in written["files"].values()]
    return document


def _sampled(
    analysis: RegionAnalysis, quick: bool
) -> tuple[SampledPoint | None, SampledSweep | None, str | None]:
    """The sampled-data certificate at the configuration's ``T`` and, if not ``quick``, the sweep.

    Returns
    -------
    (SampledPoint or None, SampledSweep or None, str or None)
        The certificate, the sweep and, when the controller cannot be enclosed
        (neither is computed), why.
    """
    controller = analysis.config.controller
    settings = SampledSettings.of(quick)
    given = (controller, analysis.candidate, analysis.domain)
    try:
        check_controller(controller)
    except UnsupportedSystemError as exc:
        return None, None, f"not computed: {exc}"
    if quick:
        return sampled_point(*given, analysis.config.params.T, settings), None, None
    sweep = sampled_sweep(*given, settings)
    return sweep.at(sweep.config_T), sweep, None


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
        "$W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$ in the continuous-time loop without "
        f"wheel limits, $\\nu_R$ = {num3(p['nu_R'])} m/s, target speed bound "
        f"$\\nu_T$ = {num3(nu_T)} m/s in {model}; the sampled-data loop (20) at the "
        f"configuration's $T$ = {num3(p['T'])} s, with the wheel limit, has its own "
        "certificate (below). "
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


def _label(T: float, disturbance: str) -> str:
    """``certified, sampled T = 0.05 s, with wheel limits, target model box`` as text."""
    return literal(f"certified, {statement_label(T, disturbance)}")


def _sampled_claim(sampled: dict[str, Any], doc: dict[str, Any]) -> str:
    """What the sampled-data certificate at the configuration's ``T`` says, as a sentence."""
    T = doc["params"]["T"]
    if "skipped" in sampled:
        return (
            f"The sampled-data loop (20) at $T$ = {num3(T)} s is not certified: "
            f"{literal(sampled['skipped'])}. "
        )
    head = (
        f"For the sampled-data loop ({_label(sampled['T'], sampled['disturbance'])}; tier "
        f"{tier_text('certified')}): "
    )
    if sampled["outcome"] == "undecided":
        return (
            head + "undecided: the branch and bound ran out of its box budget before the "
            "levels were settled, so nothing is claimed for (20) at this period. "
        )
    if not sampled["exists"]:
        return (
            head + "no certificate: no annulus where $W$ decreases over every period, with a "
            f"bounded one-period jump, was found at $\\lambda$ = {num3(sampled['lambda'])} with "
            f"boxes down to {num3(sampled['min_width'][0])} m by "
            f"{_deg(sampled['min_width'][1])} deg, so nothing is claimed for (20) at this "
            "period (which is not a proof that it fails). "
        )
    band, roa = sampled["distance_band"], sampled["roa_band"]
    cont = doc["distance_band"]
    versus = (
        ""
        if cont is None
        else f" (continuous-time: $|d - d_s| \\le {num3(cont['distance_error'])}\\ \\mathrm{{m}}$)"
    )
    return (
        head + f"with the same $\\lambda$ = {num3(sampled['lambda'])}, every run of (20) starting "
        f"in $W < c^*$ = {num3(sampled['roa_level'])} ($|d - d_s| < "
        f"{num3(roa['distance_error'])}\\ \\mathrm{{m}}$ at $\\varphi = 0$) reaches $W \\le m$ = "
        f"{num3(sampled['ultimate_bound'])} within finitely many periods and stays there: "
        f"$|d - d_s| \\le {num3(band['distance_error'])}\\ \\mathrm{{m}}$, $|\\varphi| \\le$ "
        f"{_deg(band['phi'][1])} deg{versus}. "
    )


def _largest_text(sweep: dict[str, Any] | None) -> str:
    """The largest certified ``T`` of the sweep, as a phrase (empty without a sweep)."""
    if sweep is None:
        return ""
    label = literal(sweep["label"])
    head = f"Over the periods tried ({label}): "
    if sweep["largest_T"] is None:
        return f"{head}none is certified, down to {num3(sweep['above_T'])} s. "
    if sweep["above_T"] is None:
        return f"{head}every one is certified, up to {num3(sweep['largest_T'])} s. "
    return (
        f"{head}the largest certified period is $T$ = {num4(sweep['largest_T'])} s (none at "
        f"{num4(sweep['above_T'])} s; bisection to {num3(100 * sweep['tolerance'])} %). "
    )


def _linearised_text(
    local: dict[str, Any] | None, missing: str | None, sampled: dict[str, Any]
) -> str:
    """The linearisation's largest stable ``T`` beside the sampled-data certificate."""
    if local is None:
        return f"The linearisation's largest stable $T$ is {literal(missing or 'not computed')}. "
    t_max = local.get("largest_stable_T")
    if t_max is None:
        return ""
    text = (
        f"For comparison, the linearisation's largest stable $T$ is {num4(t_max)} s "
        f"({tier_text('linearised')}, still target): a statement about small errors only"
    )
    if sampled.get("exists"):
        return text + "; the certificate above covers a moving target and its whole region. "
    return text + ", which the certificate does not confirm at this period. "


def _sampled_caption(sweep: dict[str, Any]) -> str:
    """What the band-against-T figure shows."""
    cont = sweep["continuous"]
    line = (
        "no continuous-time certificate exists at the sweep's box widths"
        if cont is None
        else "the continuous-time band at the same box widths (dashed, "
        f"{num3(cont['distance_band']['distance_error'])} m)"
    )
    return (
        "The certified band of the sampled-data loop (20) with wheel limits against the "
        f"period $T$ (target model {sweep['disturbance']}, $\\lambda$ = "
        f"{num3(sweep['lambda'])}; crosses: no certificate); {line}; the configuration's "
        f"$T$ = {num3(sweep['config_T'])} s (dotted). Tier {tier_text('certified')}."
    )


def _sampled_rows(
    sampled: dict[str, Any], sweep: dict[str, Any] | None, local: dict[str, Any] | None
) -> list[tuple[str, str]]:
    """The table's rows of the sampled-data certificate and the periods compared."""
    if "skipped" in sampled:
        return [("sampled-data loop (20)", literal(sampled["skipped"]))]
    name = _label(sampled["T"], sampled["disturbance"])
    value = _band_text(sampled["distance_band"]) if sampled["exists"] else sampled["outcome"]
    rows = [(f"band ({name})", value)]
    if sweep is not None:
        top = "none" if sweep["largest_T"] is None else num4(sweep["largest_T"])
        rows.append(("largest certified $T$ (sampled-data, with wheel limits) [s]", top))
    if local is not None and local.get("largest_stable_T") is not None:
        rows.append(
            (
                f"largest stable $T$ ({tier_text('linearised', meaning=False)}, still target) [s]",
                num4(local["largest_stable_T"]),
            )
        )
    return rows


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
    """The regions section: scope, region, bound, sampled-data certificate, limits, plots.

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
        document (with ``sampled`` and ``sampled_sweep``) with ``undecided_boxes``
        replaced by their count ``n_undecided_boxes`` and the ``limits`` of
        :func:`region_limits`.  The linearisation's largest stable ``T`` is read from
        the surface step's ``local`` where it was computed.
    """
    doc = collect(ctx, "regions")
    ctx.cache["region_predictions"] = region_predictions(doc)
    limits = region_limits(doc)
    paper = doc["paper_claim"]
    worst = max(paper["counterexamples"], key=lambda c: c["vdot"], default=None)
    surface = ctx.results.get("surface")
    local = None if surface is None else surface.get("local")
    verdict = (
        _scope_text(doc)
        + _claim_text(doc)
        + _sampled_claim(doc["sampled"], doc)
        + _largest_text(doc["sampled_sweep"])
        + _linearised_text(local, ctx.missing("surface"), doc["sampled"])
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
                *_sampled_rows(doc["sampled"], doc["sampled_sweep"], local),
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
    if doc["sampled_sweep"] is not None:
        captions[f"{SWEEP_STEM}.png"] = _sampled_caption(doc["sampled_sweep"])
    blocks += [Figure(name, text) for name, text in captions.items() if name in files]
    wheel = doc.get("wheel_saturation")
    if wheel:
        blocks.append(
            Paragraph(
                "The continuous-time analysis ignores wheel saturation; "
                + (
                    "that is exact here: the wheel speeds are bounded by "
                    f"{num3(wheel['wheel_speed_bound'])} rad/s, below the limit "
                    f"{num3(wheel['wheel_speed_max'])} rad/s."
                    if wheel["never_saturates"]
                    else f"the wheel speeds can reach {num3(wheel['wheel_speed_bound'])} rad/s, "
                    f"above the limit {num3(wheel['wheel_speed_max'])} rad/s: where the limit "
                    "acts its region does not apply."
                )
                + " The sampled-data certificate of (20) applies the limit as the robot does."
            )
        )
    data = {k: v for k, v in doc.items() if k != "undecided_boxes"} | {
        "n_undecided_boxes": n_undecided,
        "limits": limits,
    }
    return Section("regions", "Regions and bounds", verdict, region_status(doc), blocks), data
