"""Report sections that weigh the evidence: prediction against simulation, and the summary.

Every sentence is assembled from computed results of the earlier sections
(``ctx.results``); nothing here is a hand-written conclusion.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
from fuzzytrack.analysis.surface.local import steady_offset
from fuzzytrack.reports.stability.assembly.builder import ReportContext
from fuzzytrack.reports.stability.assembly.document import (
    Front,
    KeyFinding,
    Paragraph,
    Section,
    Table,
    literal,
)
from fuzzytrack.reports.stability.assembly.tiers import tier_text
from fuzzytrack.reports.stability.sections.analysis import k_text
from fuzzytrack.reports.stability.sections.regions import region_status
from fuzzytrack.reports.stability.sections.simulation import ends_text, flag_count, share_text
from fuzzytrack.reports.stability.sections.system import (
    is_paper_system,
    of_system,
    rule_text,
    system_name,
)
from fuzzytrack.reports.text import num, num3, num4

__all__ = [
    "BASES",
    "MOVING",
    "VELOCITY_RULE",
    "build_prediction",
    "build_summary",
    "dead_zone_rules",
    "front",
    "prediction_rows",
]

#: The scenarios with a moving target.
MOVING = ("circle", "sudden", "spiral")

#: Whose claim a statement is: the paper's (or, for a user's system, that system's), one
#: that holds or fails only through fuzzytrack's velocity rule (the paper gives no
#: velocity law), or fuzzytrack's own prediction or corrected statement.
BASES = ("paper", "velocity rule", "fuzzytrack")

#: fuzzytrack's velocity rule, as document text.
VELOCITY_RULE = "$V = \\nu_R \\operatorname{sat}((d - d_s)/b)$"


def _fuzzy(ctx: ReportContext, scenario: str) -> dict[str, Any]:
    return ctx.results["simulation"]["scenarios"][scenario]["aggregates"]["fuzzy"]


def _shown(text: str) -> str:
    """``text`` as document text: a "not computed: ..." reason (which quotes errors and
    the user's names) escaped (:func:`literal`), the sections' own text as it is."""
    return literal(text) if text.startswith("not computed:") else text


def _row(
    claim: str,
    source: str,
    prediction: str,
    evidence: str,
    agrees: bool | None,
    basis: str = "paper",
    key: str = "",
) -> dict:
    return {
        "key": key,
        "statement": claim,
        "source": source,
        "prediction": prediction,
        "simulation": evidence,
        "agrees": agrees,
        "basis": basis,
    }


#: The steady offset's law for the velocity rule and for a fuzzy speed output.
RULE_OFFSET = "$b \\nu_T / \\nu_R$"
FUZZY_OFFSET = "the $d - d_s$ where $V(d, 0) = \\nu_T$"
#: Where each law comes from, and what it needs of a target receding at nu_T.
_SOURCE = {
    RULE_OFFSET: ("velocity rule", "$d - d_s = b \\nu_T / \\nu_R$"),
    FUZZY_OFFSET: ("fuzzy speed output", "$V(d, 0) = \\nu_T$"),
}


def _offset(ctx: ReportContext) -> tuple[float | None, str]:
    """The predicted steady offset [m] (None: never reached) and its law."""
    controller = ctx.config.controller
    law = RULE_OFFSET if controller.uses_speed_rule else FUZZY_OFFSET
    return steady_offset(controller), law


def _speed_basis(ctx: ReportContext) -> str:
    """Whose the distance behaviour is: fuzzytrack's velocity rule, or the system's own
    fuzzy speed output."""
    return "velocity rule" if ctx.config.controller.uses_speed_rule else "paper"


def _rest_point(local: dict[str, Any], d_s: float) -> str:
    """``$(d_s, 0)$``, or the rest point a fuzzy speed output puts elsewhere."""
    eq = local.get("equilibrium", {"d": d_s, "phi": 0.0})
    if (eq["d"], eq["phi"]) == (d_s, 0.0):
        return "$(d_s, 0)$"
    return f"$(d^*, \\varphi^*)$ = ({num4(eq['d'])} m, {num3(np.degrees(eq['phi']))} deg)"


def _per_scenario(ctx: ReportContext, cell) -> str:
    """``"circle: ...; sudden: ...; spiral: ..."``: one cell per moving-target scenario."""
    return "; ".join(f"{name}: {cell(name)}" for name in MOVING)


def _offsets(ctx: ReportContext) -> dict[str, float | None]:
    """The median steady offset ``d - d_s`` [m] of each moving-target scenario."""
    return {n: _fuzzy(ctx, n)["mean_distance_offset"].get("median") for n in MOVING}


def _ends(ctx: ReportContext, name: str) -> dict[str, int]:
    return _fuzzy(ctx, name)["convergence"]


def _stationary_row(ctx: ReportContext, local: dict[str, Any]) -> dict[str, Any]:
    """The rest point's local stability against the stationary runs: where they end (the
    distance of the end state from the rest point) and how (settled, and when)."""
    p = ctx.config.params
    stationary = _fuzzy(ctx, "stationary")
    n, ends = stationary["n_runs"], stationary["convergence"]
    final = stationary["final_distance_error"]["max"]
    phi_end = np.degrees(stationary["final_abs_phi"]["max"])
    latest = stationary["settling_time_steady"].get("max")
    evidence = (
        f"stationary target: {share_text(ends['settled'], n, 'runs settled')}"
        + (f", the latest at {num3(latest)} s" if latest is not None else "")
        + (f", {ends['converging']} still converging" if ends["converging"] else "")
        + f"; every run ends within {num3(final)} m of $d_s$ and {num3(phi_end)} deg of "
        "$\\varphi = 0$"
    )
    stable = local["verdict"] == "asymptotically stable"
    slowest = max(re for re, _ in local["poles"])
    poles = f"poles {', '.join(num3(re) for re, _ in local['poles'])} 1/s"
    reached = ends["bounded"] + ends["diverging"] == 0 and final < 0.1 * p.d_s
    return _row(
        f"the rest point {_rest_point(local, p.d_s)} is locally asymptotically stable",
        f"linearisation ({tier_text('linearised')})",
        f"{poles}: stable, time constant {num3(-1 / slowest)} s"
        if stable
        else f"{poles}: {local['verdict']} (no prediction)",
        evidence,
        bool(reached) if stable else None,
        "fuzzytrack",
        "local",
    )


def prediction_rows(ctx: ReportContext) -> list[dict[str, Any]]:
    """Each predicted statement once, with the simulated evidence beside it.

    A statement checked on several scenarios is one row whose evidence gives each
    scenario; ``basis`` says whose statement it is (:data:`BASES`).

    Parameters
    ----------
    ctx : ReportContext
        The report being built (the simulation's results, and the surface's, the
        local analysis's when computed).

    Returns
    -------
    list of dict
        ``{"key", "statement", "source", "prediction", "simulation", "agrees", "basis"}``;
        ``key`` names the statement (``"theorem1"``, ``"local"``, ``"zero_error"``,
        ``"offset"``, ``"convergence"``, ``"safe_distance"``, ``"annulus"``).
    """
    p = ctx.config.params
    rows = []
    stationary = _fuzzy(ctx, "stationary")
    final = stationary["final_distance_error"]["max"]
    rows.append(
        _row(
            "$d \\to 0$ and $\\varphi \\to 0$ (Theorem 1)",
            "paper",
            "the distance converges to 0",
            f"stationary target: every run ends within {num3(final)} m of $d_s$, i.e. "
            f"$d \\to d_s$ = {num(p.d_s)} m, not 0",
            bool(p.d_s - final < 0.1 * p.d_s),
            key="theorem1",
        )
    )
    local = ctx.results.get("local", {})
    if "local" not in ctx.results:
        rows.append(
            _row(
                "the rest point $(d_s, 0)$ is locally asymptotically stable",
                f"linearisation ({tier_text('linearised')})",
                ctx.missing("local"),
                "-",
                None,
                "fuzzytrack",
                "local",
            )
        )
    if "poles" in local:
        rows.append(_stationary_row(ctx, local))
    band = ctx.results.get("surface", {}).get("corrected_condition", {}).get("annulus", {})
    half, law = _offset(ctx)
    offsets = _offsets(ctx)
    speed = _speed_basis(ctx)
    rows.append(
        _row(
            "tracking errors converge to zero for a moving target (Theorem 1, Figure 8)",
            "paper",
            "$|d - d_s| \\to 0$ for a moving target",
            "median steady offset $d - d_s$: "
            + _per_scenario(ctx, lambda n: f"{num3(offsets[n])} m"),
            all(o is not None and abs(o) < 0.05 * p.d_s for o in offsets.values()),
            speed,
            "zero_error",
        )
    )
    if half is not None:
        rows.append(
            _row(
                f"the steady offset is about {law} = {num3(half)} m",
                f"{_SOURCE[law][0]} (a target receding at $\\nu_T$ needs $V = \\nu_T$, "
                f"i.e. {_SOURCE[law][1]})",
                f"median steady offset within 25 % of {num3(half)} m on every moving target",
                "median steady offset: " + _per_scenario(ctx, lambda n: f"{num3(offsets[n])} m"),
                all(o is not None and abs(o - half) <= 0.25 * half for o in offsets.values()),
                "velocity rule" if speed == "velocity rule" else "fuzzytrack",
                "offset",
            )
        )
    scenarios = ctx.results["simulation"]["scenarios"]
    stalled = sum(_ends(ctx, n)["bounded"] + _ends(ctx, n)["diverging"] for n in MOVING)
    rows.append(
        _row(
            "convergence from every starting configuration (Figures 9-10)",
            "paper",
            "every run converges",
            _per_scenario(ctx, lambda n: ends_text(scenarios[n])),
            stalled == 0,
            key="convergence",
        )
    )
    violated = {n: flag_count(_fuzzy(ctx, n), "safe_distance_violated") for n in MOVING}

    def closest(name: str) -> str:
        agg = _fuzzy(ctx, name)
        return (
            f"{share_text(violated[name], agg['n_runs'])} come closer than $d_s$ "
            f"(min $d$ {num3(agg['min_distance'].get('min_outside'))} m)"
        )

    rows.append(
        _row(
            "the prescribed safe distance is maintained (section 4)",
            "paper",
            "$d \\ge d_s$ after the approach",
            _per_scenario(ctx, closest),
            not any(violated.values()),
            speed,
            "safe_distance",
        )
    )
    if band.get("found"):
        rows.append(
            _row(
                "trajectories are ultimately bounded in the sampled annulus of $W$",
                f"corrected condition ({tier_text('sampled')})",
                f"$W \\le$ {num3(band['c_out'])} eventually ($|d - d_s| \\le$ "
                f"{num3(band['d_bound'])} m)",
                "see the regions section for the trajectories checked against it",
                None,
                "fuzzytrack",
                "annulus",
            )
        )
    return rows


#: How a statement's basis is marked in the tables.
_BASIS_TEXT = {
    "paper": "the paper",
    "velocity rule": "depends on fuzzytrack's velocity rule",
    "fuzzytrack": "fuzzytrack",
}


def build_prediction(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Prediction against simulation, one row per predicted statement (each once).

    Parameters
    ----------
    ctx : ReportContext
        The report being built (the simulation's results; the regions' predictions in
        ``ctx.cache["region_predictions"]`` when computed).

    Returns
    -------
    (Section, dict)
        The section (its verdict keeps the statements that depend on fuzzytrack's
        velocity rule apart) and ``{"rows": ...}`` (:func:`prediction_rows`).
    """
    rows = prediction_rows(ctx) + [
        r | {"basis": "fuzzytrack", "key": "region"}
        for r in ctx.cache.get("region_predictions", [])
    ]
    if "regions" in ctx.not_computed:
        rows.append(
            _row(
                "runs started in the ROA estimate stay in it and enter the ultimate bound",
                "region analysis",
                ctx.missing("regions"),
                "-",
                None,
                "fuzzytrack",
                "region",
            )
        )
    decided = [r for r in rows if r["agrees"] is not None]
    agree = sum(bool(r["agrees"]) for r in decided)
    failing = [r for r in decided if not r["agrees"]]
    rule = [r["statement"] for r in failing if r["basis"] == "velocity rule"]
    other = [r["statement"] for r in failing if r["basis"] != "velocity rule"]
    verdict = (
        f"Tier {tier_text('simulated')}. Of {len(decided)} statements checked against the "
        f"simulations (each counted once, its scenarios in its row), {agree} agree and "
        f"{len(failing)} do not"
        + (f": {'; '.join(other)}" if other else "")
        + (
            f"{'; and' if other else ':'} with fuzzytrack's velocity rule {VELOCITY_RULE} "
            f"(the paper gives no velocity law): {'; '.join(rule)}"
            if rule
            else ""
        )
        + "."
    )
    table = Table(
        ("statement", "whose", "from", "prediction", "simulation", "agrees"),
        tuple(
            (
                r["statement"],
                _BASIS_TEXT[r["basis"]],
                r["source"],
                _shown(r["prediction"]),
                r["simulation"],
                {True: "yes", False: "NO", None: "-"}[r["agrees"]],
            )
            for r in rows
        ),
        "Each prediction once, beside the simulated evidence "
        + (
            "(fuzzy controller)."
            if is_paper_system(ctx.config)
            else f"(fuzzy controller {system_name(ctx.config)})."
        ),
    )
    status = "pass" if agree == len(decided) else "mixed"
    return (
        Section("prediction", "Prediction versus simulation", verdict, status, [table]),
        {"rows": rows},
    )


def dead_zone_rules(ctx: ReportContext) -> list[dict[str, Any]]:
    """The rules that fire most inside the largest box where ``k <= 0`` (computed).

    Parameters
    ----------
    ctx : ReportContext
        The report being built (the surface section's ``sector_violations``).

    Returns
    -------
    list of dict
        Up to four ``{"rule": number, "text": "if ... then ...", "mean_firing": ...}``,
        most firing first.
    """
    boxes = ctx.results["surface"]["sector_violations"]
    if not boxes:
        return []
    box = max(boxes, key=lambda b: (b["d"][1] - b["d"][0]) * (b["phi"][1] - b["phi"][0]))
    fis = ctx.config.fis
    d = np.linspace(box["d"][0], box["d"][1], 9)
    phi = np.linspace(box["phi"][0], box["phi"][1], 9)
    dd, pp = np.meshgrid(d, phi, indexing="ij")
    x = ctx.config.controller.wiring.fis_inputs(dd.ravel(), pp.ravel())
    firing = fis.infer(x).firing.mean(axis=0)
    out = []
    for index in np.argsort(-firing, kind="stable")[:4]:  # ties (mirror rules) in rule order
        if firing[index] <= 0:
            break
        when, then = rule_text(fis, fis.rules[index])
        out.append(
            {
                "rule": int(index) + 1,
                "text": f"if {when} then {then}",
                "mean_firing": float(firing[index]),
            }
        )
    return out


def _dead_box(surface: dict[str, Any]) -> str:
    """`` at d >= 3.45 m, |phi| <= 45.5 deg`` for the largest box where k <= 0, or ``""``."""
    boxes = surface.get("sector_violations") or []
    if not boxes:
        return ""
    box = max(boxes, key=lambda b: (b["d"][1] - b["d"][0]) * (b["phi"][1] - b["phi"][0]))
    return (
        f", largest at {num3(box['d'][0])} m $\\le d \\le$ {num3(box['d'][1])} m, "
        f"{num3(np.degrees(box['phi'][0]))} deg $\\le \\varphi \\le$ "
        f"{num3(np.degrees(box['phi'][1]))} deg"
    )


def _equation_number(label: str) -> tuple[int, str]:
    """``"(14)"`` -> ``(14, "(14)")``: equations in the paper's order, whatever the JSON's."""
    digits = re.match(r"\((\d+)", label)
    return (int(digits.group(1)) if digits else 10**6, label)


def _derivation_claim(ctx: ReportContext) -> tuple[str, str, str, str]:
    claim = "the modelling and the error dynamics, (1)-(20), hold as printed"
    if "derivation" not in ctx.results:
        return claim, "undecided", ctx.missing("derivation"), "paper"
    equations = ctx.results["derivation"]["equations"]
    order = sorted(equations, key=_equation_number)
    failing = [k for k in order if equations[k]["verdict"] == "fails"]
    convention = [k for k in order if equations[k]["verdict"] == "convention"]
    held = len(equations) - len(failing) - len(convention)
    evidence = (
        f"{held} of {len(equations)} numbered equations hold as printed"
        + (f"; not as printed: {', '.join(failing)}" if failing else "")
        + (f"; convention-dependent: {', '.join(convention)}" if convention else "")
    )
    return claim, "fails" if failing else "holds", evidence, "paper"


def _theorem_claim(ctx: ReportContext) -> tuple[str, str, str, str]:
    """Theorem 1, once: the proof's verdict, with the stationary runs' end beside it."""
    claim = "Theorem 1: asymptotic stability with $d \\to 0$, $\\varphi \\to 0$"
    r = ctx.results
    runs = ""
    if "simulation" in r:
        final = _fuzzy(ctx, "stationary")["final_distance_error"]["max"]
        runs = f"; the stationary runs end within {num3(final)} m of $d_s$, not at $d = 0$"
    if "proof" not in r:
        return claim, "undecided", ctx.missing("proof"), "paper"
    rest = _rest_point(r.get("local", {}), ctx.config.params.d_s)
    verdict = r["proof"]["theorem1"]["conclusion"]["verdict"]
    return claim, verdict, f"the rest point is {rest} (proof section){runs}", "paper"


def _surface_claims(ctx: ReportContext) -> list[tuple[str, str, str, str]]:
    law = (
        f"the fuzzy law{of_system(ctx.config)} can be written "
        "$\\Omega_F = -k \\varphi$ with $k > 0$, (19)"
    )
    bound = "the proof's gain bound can be met"
    surface = ctx.results.get("surface")
    if surface is None:
        return [(c, "undecided", ctx.missing("surface"), "paper") for c in (law, bound)]
    sign = "Table 1's sign" if is_paper_system(ctx.config) else "the sign of its rules"
    paper = surface["paper_condition"]
    return [
        (
            law,
            "holds" if surface["k_positive_everywhere"] else "fails",
            f"with {sign} the law is $+k \\varphi$; {k_text(surface)} "
            f"({tier_text('sampled', meaning=False)})",
            "paper",
        ),
        (
            bound,
            "holds" if paper["holds_everywhere"] else "fails",
            f"met on {num3(100 * paper['fraction'])} % of the domain "
            f"({tier_text('sampled', meaning=False)})"
            if paper["applies"]
            else paper["reason"],
            "paper",
        ),
    ]


def _corrected_claim(ctx: ReportContext) -> list[tuple[str, str, str, str]]:
    corrected = "corrected: ultimate boundedness about $(d_s, 0)$ under bounded target motion" + (
        f" (with {VELOCITY_RULE})" if ctx.config.controller.uses_speed_rule else ""
    )
    regions = ctx.results.get("regions")
    if regions is None:
        missing = "regions" in ctx.not_computed
        return [(corrected, "undecided", ctx.missing("regions"), "fuzzytrack")] if missing else []
    band = regions.get("distance_band")
    evidence = f"{tier_text(regions['tier'], meaning=False)}: " + (
        f"$|d - d_s| \\le$ {num3(band['distance_error'])} m eventually, from "
        f"$W < c^*$ = {num3(regions['roa_level'])}"
        if band
        else literal(regions["region"]["reason"] or "no region found")
    )
    verdict = "holds" if regions.get("ultimate_bound") is not None else "fails"
    return [(corrected, verdict, evidence, "fuzzytrack")]


def _claims(ctx: ReportContext) -> list[tuple[str, str, str, str]]:
    """The claims checked, each once: ``(claim, verdict, evidence, basis)``.

    ``basis`` (:data:`BASES`) separates the paper's claims on its own terms from those
    that hold or fail only through fuzzytrack's velocity rule and from fuzzytrack's
    corrected statement.  A claim checked on several scenarios is one claim whose
    evidence gives each.  A claim whose evidence was not computed is ``undecided`` and
    says why (:meth:`ReportContext.missing`).
    """
    claims = [_derivation_claim(ctx), _theorem_claim(ctx), *_surface_claims(ctx)]
    if "prediction" in ctx.results:
        claims += [
            (x["statement"], "holds" if x["agrees"] else "fails", x["simulation"], x["basis"])
            for x in ctx.results["prediction"]["rows"]
            if x["source"] == "paper" and x["agrees"] is not None and x["key"] != "theorem1"
        ]
    else:
        claims.append(
            (
                "the paper's claims checked in simulation",
                "undecided",
                ctx.missing("prediction"),
                "paper",
            )
        )
    return claims + _corrected_claim(ctx)


def _changes(ctx: ReportContext) -> tuple[list[str], list[dict[str, Any]]]:
    """What a designer should change, each item document text (the user's rule text
    escaped), and the dead-zone rules, from the results that were computed."""
    r = ctx.results
    p = ctx.config.params
    changes = []
    rules = dead_zone_rules(ctx) if "surface" in r else []
    if rules:
        which = "; ".join(f"rule {x['rule']} ({literal(x['text'])})" for x in rules)
        k_min = float(r["surface"]["k_min"])
        if k_min < 0:
            changes.append(
                "make the steering turn towards the target where $k < 0$ (down to "
                f"{num3(k_min)} 1/s: the controller turns away there): the steering comes "
                f"from {which}; give those cells the set of the other side (or, if the "
                "names of the sets mislead the inferred signs, declare `--bearing-sign` or "
                "`--steer-sign`)"
            )
        else:
            changes.append(
                f"remove the dead zone where $k = 0$ "
                f"({num3(100 * r['surface']['sector_violation_fraction'])} % of the domain): "
                f"there the steering comes from {which}, which command no turn; give those "
                "cells a turning set"
            )
    cover = r.get("surface", {}).get("coverage", {"complete": True})
    if not cover["complete"]:
        changes.append(
            "cover the region where no rule fires: add rules for "
            + "; ".join(f"'if {literal(m['text'])}'" for m in cover["missing_rules"])
            if cover["missing_rules"]
            else "cover the region where no rule fires: the inputs' terms leave a gap there"
        )
    if "simulation" in r:
        offsets = [o for o in _offsets(ctx).values() if o is not None]
        if any(abs(o) > 0.05 * p.d_s for o in offsets):
            half, law = _offset(ctx)
            speed_law = (
                f"the velocity rule {VELOCITY_RULE}"
                if law == RULE_OFFSET
                else "the fuzzy speed output"
            )
            predicted = "" if half is None else f", {law} = {num3(half)} m"
            changes.append(
                f"{speed_law} leaves a steady offset (up to {num3(max(offsets))} m here"
                f"{predicted}): add the target's radial speed as feed-forward or integral "
                "action"
            )
    if "proof" in r and r["proof"]["theorem1"]["conclusion"]["verdict"] == "fails":
        changes.append(
            "restate Theorem 1 for the safe distance: ultimate boundedness of "
            "$W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$ under the conditions of the proof "
            "section"
        )
    return changes, rules


def _theorem_part(ctx: ReportContext) -> tuple[str, str]:
    """Whether Theorem 1 holds as claimed, with why: ``(text, status)``."""
    r = ctx.results
    paper = is_paper_system(ctx.config)
    if "proof" not in r:
        return f"Theorem 1 was not checked ({literal(ctx.missing('proof'))}).", "undecided"
    holds = r["proof"]["theorem1"]["conclusion"]["verdict"] == "holds"
    lead = (
        ("As claimed" if holds else "Not as claimed")
        if paper
        else (
            "This controller meets Theorem 1's claims"
            if holds
            else "This controller is not stable as Theorem 1 claims"
        )
    )
    parts = []
    if not holds:
        rest = _rest_point(r.get("local", {}), ctx.config.params.d_s)
        parts.append(f"Theorem 1's $d \\to 0$ is wrong (the rest point is {rest})")
    surface = r.get("surface")
    if surface is None:
        parts.append(f"its hypothesis $k > 0$ was not checked ({literal(ctx.missing('surface'))})")
    elif not surface["k_positive_everywhere"]:
        parts.append(f"its hypothesis $k > 0$ fails: {k_text(surface)}")
    text = f"{lead}: " + " and ".join(parts) + "." if parts else f"{lead}."
    return text, "pass" if holds and surface and surface["k_positive_everywhere"] else "fail"


def _limit_text(limits: dict[str, Any] | None, regions: dict[str, Any]) -> str:
    """Up to which target speed and noise a region exists, from the regions' ``limits``."""
    if not limits:
        return " (the region analysis gives no limits on the target speed or the noise)"
    out = []
    for key, name, scale, unit, curve in (
        ("nu_T", ("$\\nu_T \\ge$", "$\\nu_T \\le$"), 1.0, " m/s", "gain_curve"),
        ("noise", ("measurement noise $\\ge$", "noise up to"), 100.0, " %", "noise_gain_curve"),
    ):
        limit = limits.get(key) or {}
        low, high = limit.get("largest_with_region"), limit.get("smallest_without")
        tier = (regions.get(curve) or {}).get("tier")
        how = f" ({tier_text(tier, meaning=False)})" if tier else ""
        if high is not None:
            out.append(f"no region for {name[0]} {num3(scale * high)}{unit}{how}")
        elif low is not None:
            out.append(f"a region for {name[1]} {num3(scale * low)}{unit}{how}")
    return "; " + "; ".join(out) if out else ""


def _holds_part(ctx: ReportContext, levels: bool = False) -> tuple[str, str]:
    """What holds instead, with its guarantee: ``(text, status)``.

    The status is the regions section's badge (:func:`region_status`); ``levels`` adds
    the level sets ``W < c*`` of the certificate (the key finding gives them, the
    overall verdict names only the region).
    """
    regions = ctx.results.get("regions")
    if regions is None:
        return (
            "What holds instead was not established: "
            + literal(ctx.missing("regions") or "the region analysis did not run")
            + ".",
            "undecided",
        )
    if regions.get("ultimate_bound") is None:
        reason = regions["region"].get("reason") or "none was found"
        return f"No region of attraction about $(d_s, 0)$: {literal(reason)}.", "fail"
    roa, band = regions.get("roa_band"), regions.get("distance_band")
    nu_T = ctx.config.params.nu_T
    start = f"$W < c^*$ = {num3(regions['roa_level'])}" if levels or not roa else "a small region"
    text = (
        f"What holds: ultimate boundedness about $(d_s, 0)$ "
        f"({tier_text(regions['tier'], meaning=False)}, "
        f"continuous time, {literal(regions['disturbance'])} model of the target's motion, "
        f"targets up to {num3(nu_T)} m/s): from {start}"
        + (
            f" (e.g. $|d - d_s| <$ {num3(roa['distance_error'])} m at $\\varphi = 0$, "
            f"$|\\varphi| <$ {num3(np.degrees(roa['phi'][1]))} deg at $d = d_s$)"
            if roa
            else ""
        )
        + (
            f" the state enters $|d - d_s| \\le$ {num3(band['distance_error'])} m, "
            f"$|\\varphi| \\le$ {num3(np.degrees(band['phi'][1]))} deg"
            if band
            else " the state enters $W \\le b^*$"
        )
        + _limit_text(regions.get("limits"), regions)
        + "."
    )
    return text, region_status(regions)


def _moving_summary(ctx: ReportContext) -> tuple[int, int, int]:
    """Over the moving-target scenarios: runs, runs still converging, runs stalled."""
    aggs = [_fuzzy(ctx, n) for n in MOVING]
    return (
        sum(a["n_runs"] for a in aggs),
        sum(a["convergence"]["converging"] for a in aggs),
        sum(a["convergence"]["bounded"] + a["convergence"]["diverging"] for a in aggs),
    )


def _simulation_part(ctx: ReportContext) -> tuple[str, str]:
    """What the closed-loop runs show, in one sentence: ``(text, status)``."""
    if "simulation" not in ctx.results:
        return f"Not simulated ({literal(ctx.missing('simulation'))}).", "undecided"
    stationary = _fuzzy(ctx, "stationary")
    n = stationary["n_runs"]
    total, converging, stalled = _moving_summary(ctx)
    text = (
        f"In simulation ({tier_text('simulated', meaning=False)}, {n} starts per scenario) "
        f"{share_text(stationary['convergence']['settled'], n, 'stationary runs')} settle "
        "at the rest point; on moving targets "
        + (f"{stalled} of {total} runs stall or diverge" if stalled else "no run diverges")
        + (
            f" and {converging} of {total} are still converging at the end of their run "
            "(slow, not divergent)"
            if converging
            else ""
        )
        + "."
    )
    return text, "fail" if stalled else ("mixed" if converging else "pass")


def _slowest(ctx: ReportContext) -> str:
    """The moving-target scenario with the most runs still converging, and why they are
    slow (the longest stretch of its slowest run at one line-of-sight angle)."""
    name = max(MOVING, key=lambda m: _ends(ctx, m)["converging"])
    ends = _ends(ctx, name)
    if not ends["converging"]:
        return "every moving-target run settles"
    scenario = ctx.results["simulation"]["scenarios"][name]
    runs = [
        (run, label)
        for run, label in zip(scenario["runs"]["fuzzy"], scenario["labels"], strict=True)
        if run["convergence"] == "converging"
    ]
    run, label = max(runs, key=lambda x: x[0]["phi_plateau_time"] or 0.0)
    return (
        f"in the {name} scenario {ends['settled']} of {sum(ends.values())} runs settle and "
        f"{ends['converging']} are still converging at the end of the "
        f"{num3(scenario['duration_s'])} s run (slow, not divergent: the {label} start holds "
        f"$\\varphi$ near {num3(np.degrees(run['phi_plateau']))} deg for "
        f"{num3(run['phi_plateau_time'])} s)"
    )


def _simulation_finding(ctx: ReportContext) -> tuple[str, str]:
    stationary = _fuzzy(ctx, "stationary")
    n = stationary["n_runs"]
    latest = stationary["settling_time_steady"].get("max")
    _, status = _simulation_part(ctx)
    return (
        f"{share_text(stationary['convergence']['settled'], n, 'stationary runs')} settle at "
        "the rest point"
        + (f" (the latest at {num3(latest)} s)" if latest is not None else "")
        + f", ending within {num3(stationary['final_distance_error']['max'])} m of $d_s$; "
        f"{_slowest(ctx)}.",
        status,
    )


def _finding(ctx: ReportContext, key: str, tier: str, make) -> KeyFinding:
    """``make()`` -> (text, status) as a finding of section ``key``, or why it is missing."""
    if key not in ctx.results:
        return KeyFinding(literal(f"{key}: {ctx.missing(key)}"), "undecided", tier, key)
    text, status = make()
    return KeyFinding(text, status, tier, key)


def _derivation_finding(ctx: ReportContext) -> tuple[str, str]:
    _, verdict, evidence, _ = _derivation_claim(ctx)
    return f"Derivation: {evidence}.", "fail" if verdict == "fails" else "pass"


def _proof_finding(ctx: ReportContext) -> tuple[str, str]:
    theorem = ctx.results["proof"]["theorem1"]
    steps = theorem["steps"]
    failed = sum(s["verdict"] == "fails" for s in steps)
    holds = theorem["conclusion"]["verdict"] == "holds"
    rest = _rest_point(ctx.results.get("local", {}), ctx.config.params.d_s)
    return (
        (
            "Theorem 1's conclusion holds"
            if holds
            else f"Theorem 1's conclusion $d \\to 0$ fails: the rest point is {rest}"
        )
        + f"; {failed} of {len(steps)} steps of its proof fail.",
        "pass" if holds else "fail",
    )


def _surface_finding(ctx: ReportContext) -> tuple[str, str]:
    surface = ctx.results["surface"]
    if surface["k_positive_everywhere"]:
        return f"The hypothesis of (19) holds: {k_text(surface)}.", "pass"
    return (
        f"The hypothesis $k > 0$ of (19) fails: {k_text(surface)}{_dead_box(surface)}.",
        "fail",
    )


def _worst_violation(ctx: ReportContext) -> str:
    """``"12/12 runs (...) on the sudden target"``: the scenario with the most violations."""
    name = max(MOVING, key=lambda m: flag_count(_fuzzy(ctx, m), "safe_distance_violated"))
    agg = _fuzzy(ctx, name)
    count = flag_count(agg, "safe_distance_violated")
    return f"{share_text(count, agg['n_runs'])} in the {name} scenario"


def _rule_finding(ctx: ReportContext) -> tuple[str, str]:
    rows = {r["key"]: r for r in ctx.results["prediction"]["rows"]}
    offset, safe = rows.get("offset"), rows.get("safe_distance")
    half, law = _offset(ctx)
    offsets = [o for o in _offsets(ctx).values() if o is not None]
    basis = (
        f"With fuzzytrack's velocity rule {VELOCITY_RULE} (the paper gives no velocity law, "
        "so this is not the paper's error)"
        if ctx.config.controller.uses_speed_rule
        else "With its fuzzy speed output"
    )
    text = (
        f"{basis}, the robot lags a moving target by a steady {num3(min(offsets))}-"
        f"{num3(max(offsets))} m"
        + (f" ({law} = {num3(half)} m predicted)" if half is not None else "")
        + (
            f" and comes closer than $d_s$ in {_worst_violation(ctx)}"
            if safe and not safe["agrees"]
            else ""
        )
        + "."
    )
    agree = all(r["agrees"] for r in (offset, safe) if r is not None)
    return text, "pass" if agree else "mixed"


def _regions_finding(ctx: ReportContext) -> tuple[str, str]:
    text, status = _holds_part(ctx, levels=True)
    return text.replace("What holds: ultimate", "Ultimate", 1), status


def front(ctx: ReportContext, changes: list[str]) -> Front:
    """The overall verdict shown first: is the controller stable as claimed, where, with
    which guarantee; the key findings; what a designer should change.

    Every number comes from ``ctx.results``; a part whose section was not computed
    says so.

    Parameters
    ----------
    ctx : ReportContext
        The report being built, with every earlier section's results.
    changes : list of str
        What a designer should change (document text), one item each.

    Returns
    -------
    Front
    """
    parts = [_theorem_part(ctx), _holds_part(ctx), _simulation_part(ctx)]
    theorem, holds = parts[0][1], parts[1][1]
    if theorem == "fail":
        status = "fail"
    elif "undecided" in (theorem, holds):
        status = "undecided"
    else:
        status = holds
    regions_tier = ctx.results.get("regions", {}).get("tier", "certified")
    findings = (
        _finding(ctx, "derivation", "derived", lambda: _derivation_finding(ctx)),
        _finding(ctx, "proof", "derived", lambda: _proof_finding(ctx)),
        _finding(ctx, "surface", "sampled", lambda: _surface_finding(ctx)),
        _finding(ctx, "regions", regions_tier, lambda: _regions_finding(ctx)),
        _finding(ctx, "simulation", "simulated", lambda: _simulation_finding(ctx)),
        _finding(ctx, "prediction", "simulated", lambda: _rule_finding(ctx)),
    )
    return Front(" ".join(text for text, _ in parts), status, findings, tuple(changes))


def build_summary(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """What the paper claims, what holds, what does not, what a designer should change;
    sets the overall verdict shown first (``ctx.front``, :func:`front`).

    Each claim is counted once; the paper's claims on its own terms are counted apart
    from the findings that depend on fuzzytrack's velocity rule (which the paper does
    not specify) and from fuzzytrack's corrected statement.  Every claim whose evidence
    was not computed is listed as ``undecided`` with the reason, and the verdict counts
    the sections not computed.

    Parameters
    ----------
    ctx : ReportContext
        The report being built, with every earlier section's results; its ``front``
        is set here.

    Returns
    -------
    (Section, dict)
        The section and ``{"claims": [(claim, verdict, evidence, basis), ...],
        "changes": [...], "dead_zone_rules": [...]}``.
    """
    claims = _claims(ctx)
    changes, rules = _changes(ctx)
    ctx.front = front(ctx, changes)
    own = [c for c in claims if c[3] == "paper"]
    rule = [c for c in claims if c[3] == "velocity rule"]
    ours = [c for c in claims if c[3] == "fuzzytrack"]
    held = [c for c in own if c[1] == "holds"]
    failed = [c for c in own if c[1] == "fails"]
    undecided = [c for c in own if c[1] == "undecided"]
    whose = "" if is_paper_system(ctx.config) else f" for {system_name(ctx.config)}"
    verdict = (
        f"Of the paper's {len(own)} claims checked{whose} on their own terms (each counted once), "
        f"{len(held)} {'holds' if len(held) == 1 else 'hold'} and {len(failed)} "
        f"{'fails' if len(failed) == 1 else 'fail'}"
        + (f". Failing: {'; '.join(c[0] for c in failed)}" if failed else "")
        + (f". Holding: {'; '.join(c[0] for c in held)}" if held else "")
        + (f"; {len(undecided)} undecided" if undecided else "")
        + "."
    )
    if rule:
        verdict += (
            f" {len(rule)} more depend on fuzzytrack's velocity rule {VELOCITY_RULE}, which "
            "the paper does not specify, and are not counted as its errors: "
            + "; ".join(f"{c[0]}: {c[1]}" for c in rule)
            + "."
        )
    for c in ours:
        verdict += (
            f" fuzzytrack's corrected statement, {c[0].removeprefix('corrected: ')}: {c[1]}."
        )
    if ctx.not_computed:
        verdict += (
            f" {len(ctx.not_computed)} section(s) not computed: "
            + "; ".join(f"{f.title} ({f.status})" for f in ctx.not_computed.values())
            + "."
        )
    caption = "Claims checked, each once: the paper's, those that depend on fuzzytrack's "
    caption += "velocity rule, and fuzzytrack's corrected statement" + (
        "." if is_paper_system(ctx.config) else f", for {system_name(ctx.config)}."
    )
    shown = tuple((c, _BASIS_TEXT[basis], v, _shown(evidence)) for c, v, evidence, basis in claims)
    blocks = [
        Table(("claim", "whose", "verdict", "evidence"), shown, caption),
        Paragraph(
            "Changes the evidence points to: " + ("; ".join(changes) if changes else "none") + "."
        ),
    ]
    status = "pass" if not failed and not undecided else ("fail" if failed else "undecided")
    data = {"claims": claims, "changes": changes, "dead_zone_rules": rules}
    return Section("summary", "Summary", verdict, status, blocks), data
