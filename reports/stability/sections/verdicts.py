"""Report sections that weigh the evidence: prediction against simulation, and the summary.

Every sentence is assembled from computed results of the earlier sections
(``ctx.results``); nothing here is a hand-written conclusion.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from fuzzytrack.analysis.surface.local import steady_offset
from fuzzytrack.reports.stability.assembly.builder import ReportContext
from fuzzytrack.reports.stability.assembly.document import Paragraph, Section, Table, literal
from fuzzytrack.reports.stability.sections.system import (
    is_paper_system,
    of_system,
    rule_text,
    system_name,
)
from fuzzytrack.reports.text import num, num3

MOVING = ("circle", "sudden", "spiral")


def _fuzzy(ctx: ReportContext, scenario: str) -> dict[str, Any]:
    return ctx.results["simulation"]["scenarios"][scenario]["aggregates"]["fuzzy"]


def _shown(text: str) -> str:
    """``text`` as document text: a "not computed: ..." reason (which quotes errors and
    the user's names) escaped (:func:`literal`), the sections' own text as it is."""
    return literal(text) if text.startswith("not computed:") else text


def _row(claim: str, source: str, prediction: str, evidence: str, agrees: bool | None) -> dict:
    return {
        "statement": claim,
        "source": source,
        "prediction": prediction,
        "simulation": evidence,
        "agrees": agrees,
    }


#: The steady offset's law for the velocity rule and for a fuzzy speed output.
RULE_OFFSET, FUZZY_OFFSET = "b nu_T / nu_R", "the d - d_s where V(d, 0) = nu_T"
#: Where each law comes from, and what it needs of a target receding at nu_T.
_SOURCE = {
    RULE_OFFSET: ("velocity rule", "d - d_s = b nu_T / nu_R"),
    FUZZY_OFFSET: ("fuzzy speed output", "V(d, 0) = nu_T"),
}


def _offset(ctx: ReportContext) -> tuple[float | None, str]:
    """The predicted steady offset [m] (None: never reached) and its law."""
    controller = ctx.config.controller
    law = RULE_OFFSET if controller.uses_speed_rule else FUZZY_OFFSET
    return steady_offset(controller), law


def _rest_point(local: dict[str, Any], d_s: float) -> str:
    """``(d_s, 0)``, or the rest point a fuzzy speed output puts elsewhere."""
    eq = local.get("equilibrium", {"d": d_s, "phi": 0.0})
    if (eq["d"], eq["phi"]) == (d_s, 0.0):
        return "(d_s, 0)"
    return f"(d*, phi*) = ({eq['d']:.4g} m, {eq['phi']:.3g} rad)"


def prediction_rows(ctx: ReportContext) -> list[dict[str, Any]]:
    """Each predicted statement with the simulated evidence beside it."""
    p = ctx.config.params
    rows = []
    stationary = _fuzzy(ctx, "stationary")
    final = stationary["final_distance_error"]["max"]
    rows.append(
        _row(
            "d -> 0 and phi -> 0 (Theorem 1)",
            "paper",
            "the distance converges to 0",
            f"stationary target: every run ends at |d - d_s| <= {final:.2g} m, i.e. d -> "
            f"d_s = {num(p.d_s)} m, not 0",
            False,
        )
    )
    local = ctx.results.get("local", {})
    if "local" not in ctx.results:
        rows.append(
            _row(
                "the rest point (d_s, 0) is locally asymptotically stable",
                "linearisation (sampled derivative of the engine)",
                ctx.missing("local"),
                "-",
                None,
            )
        )
    if "poles" in local:
        slowest = max(re for re, _ in local["poles"])
        settled = stationary["settling_time_steady"]["n_finite"]
        poles = f"poles {', '.join(num3(re) for re, _ in local['poles'])}"
        stable = local["verdict"] == "asymptotically stable"
        rows.append(
            _row(
                f"the rest point {_rest_point(local, p.d_s)} is locally asymptotically stable",
                "linearisation (sampled derivative of the engine)",
                f"{poles}: stable, time constant {num3(-1 / slowest)} s"
                if stable
                else f"{poles}: {local['verdict']} (no prediction)",
                f"stationary target: {settled}/{stationary['n_runs']} runs settle, final "
                f"|d - d_s| <= {final:.2g} m",
                bool(settled == stationary["n_runs"] and final < 0.1 * p.d_s) if stable else None,
            )
        )
    band = ctx.results.get("surface", {}).get("corrected_condition", {}).get("annulus", {})
    half, law = _offset(ctx)
    for name in MOVING:
        agg = _fuzzy(ctx, name)
        offset = agg["mean_distance_offset"].get("median")
        rows.append(
            _row(
                f"{name}: tracking errors converge to zero (Theorem 1, Figure 8)",
                "paper",
                "|d - d_s| -> 0 for a moving target",
                f"median over runs of the steady offset d - d_s = {offset:.3f} m",
                bool(offset is not None and abs(offset) < 0.05 * p.d_s),
            )
        )
        if half is not None:
            rows.append(
                _row(
                    f"{name}: the steady offset is about {law} = {num3(half)} m",
                    f"{_SOURCE[law][0]} (a target receding at nu_T needs V = nu_T, i.e. "
                    f"{_SOURCE[law][1]})",
                    f"median steady offset within 25 % of {num3(half)} m",
                    f"median steady offset {offset:.3f} m",
                    bool(offset is not None and abs(offset - half) <= 0.25 * half),
                )
            )
        settled = agg["settling_time_steady"]["n_finite"]
        rows.append(
            _row(
                f"{name}: convergence from every starting configuration (Figures 9-10)",
                "paper",
                "every run settles",
                f"{settled}/{agg['n_runs']} runs settle within the horizon",
                bool(settled == agg["n_runs"]),
            )
        )
        violated = agg["safe_distance_violated"]["fraction"]
        rows.append(
            _row(
                f"{name}: the prescribed safe distance is maintained (section 4)",
                "paper",
                "d >= d_s after the approach",
                f"{100 * violated:.0f} % of runs come closer than d_s (min d "
                f"{agg['min_distance'].get('min_outside') or float('nan'):.2f} m)",
                bool(violated == 0),
            )
        )
    if band.get("found"):
        rows.append(
            _row(
                "trajectories are ultimately bounded in the sampled annulus of W",
                "corrected condition, sampled",
                f"W <= {num3(band['c_out'])} eventually (|d - d_s| <= {num3(band['d_bound'])} m)",
                "see the regions section for the trajectories checked against it",
                None,
            )
        )
    return rows


def build_prediction(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Prediction against simulation, one row per predicted statement."""
    rows = prediction_rows(ctx) + ctx.cache.get("region_predictions", [])
    if "regions" in ctx.not_computed:
        rows.append(
            _row(
                "runs started in the ROA estimate stay in it and enter the ultimate bound",
                "region analysis",
                ctx.missing("regions"),
                "-",
                None,
            )
        )
    decided = [r for r in rows if r["agrees"] is not None]
    agree = sum(bool(r["agrees"]) for r in decided)
    verdict = (
        f"{agree} of {len(decided)} checked statements agree with the simulations; "
        f"{len(decided) - agree} do not: "
        + "; ".join(r["statement"] for r in decided if not r["agrees"])
        + "."
    )
    table = Table(
        ("statement", "from", "prediction", "simulation", "agrees"),
        tuple(
            (
                r["statement"],
                r["source"],
                _shown(r["prediction"]),
                r["simulation"],
                {True: "yes", False: "NO", None: "-"}[r["agrees"]],
            )
            for r in rows
        ),
        "Each prediction beside the simulated evidence "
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
    """The rules that fire most inside the largest box where k <= 0 (computed)."""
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


def _claims(ctx: ReportContext) -> list[tuple[str, str, str]]:
    """The claims checked, each ``(claim, verdict, evidence)``; a claim whose evidence was
    not computed is ``undecided`` and says why (:meth:`ReportContext.missing`)."""
    r = ctx.results
    claims: list[tuple[str, str, str]] = []
    if "derivation" in r:
        derivation = r["derivation"]["equations"]
        failing = [k for k, v in derivation.items() if v["verdict"] == "fails"]
        convention = [k for k, v in derivation.items() if v["verdict"] == "convention"]
        held = len(derivation) - len(failing) - len(convention)
        claims += [
            (
                "the modelling and the error dynamics, (1)-(20), hold as printed",
                "fails" if failing else "holds",
                f"not as printed: {', '.join(failing)}; convention-dependent: "
                f"{', '.join(convention)}",
            ),
            (
                "the other numbered equations",
                "holds",
                f"{held} of {len(derivation)} hold as printed (see the derivation section)",
            ),
        ]
    else:
        claims.append(
            (
                "the modelling and the error dynamics, (1)-(20), hold as printed",
                "undecided",
                ctx.missing("derivation"),
            )
        )
    theorem = "Theorem 1: asymptotic stability with d -> 0, phi -> 0"
    if "proof" in r:
        claims.append(
            (
                theorem,
                r["proof"]["theorem1"]["conclusion"]["verdict"],
                "the rest point is (d_s, 0); see the proof section",
            )
        )
    else:
        claims.append((theorem, "undecided", ctx.missing("proof")))
    law = f"the fuzzy law{of_system(ctx.config)} can be written Omega_F = -k phi with k > 0, (19)"
    bound = "the proof's gain bound can be met"
    surface = r.get("surface")
    if surface is not None:
        sign = "Table 1's sign" if is_paper_system(ctx.config) else "the sign of its rules"
        claims += [
            (
                law,
                "holds" if surface["k_positive_everywhere"] else "fails",
                f"with {sign} the law is +k phi; k <= 0 on "
                f"{100 * surface['sector_violation_fraction']:.1f} % of the domain",
            ),
            (
                bound,
                "holds" if surface["paper_condition"]["holds_everywhere"] else "fails",
                f"met on {100 * surface['paper_condition']['fraction']:.1f} % of the domain"
                if surface["paper_condition"]["applies"]
                else surface["paper_condition"]["reason"],
            ),
        ]
    else:
        claims += [(c, "undecided", ctx.missing("surface")) for c in (law, bound)]
    corrected = "corrected: ultimate boundedness about (d_s, 0) under bounded target motion"
    regions = r.get("regions")
    if regions is not None:
        band = regions.get("distance_band")
        claims.append(
            (
                corrected,
                "holds" if regions.get("ultimate_bound") is not None else "fails",
                f"tier {regions['tier']}: "
                + (
                    f"|d - d_s| <= {num3(band['distance_error'])} m eventually, from W < "
                    f"{num3(regions['roa_level'])}"
                    if band
                    else regions["region"]["reason"] or "no region found"
                ),
            )
        )
    elif "regions" in ctx.not_computed:
        claims.append((corrected, "undecided", ctx.missing("regions")))
    if "prediction" in r:
        claims += [
            (x["statement"], "holds" if x["agrees"] else "fails", x["simulation"])
            for x in r["prediction"]["rows"]
            if x["source"] == "paper" and x["agrees"] is not None
        ]
    else:
        claims.append(
            ("the paper's claims checked in simulation", "undecided", ctx.missing("prediction"))
        )
    return claims


def _changes(ctx: ReportContext) -> tuple[list[str], list[dict[str, Any]], str]:
    """What a designer should change: ``(changes, dead-zone rules, the dead-zone change
    as document text)``, from the results that were computed."""
    r = ctx.results
    p = ctx.config.params
    changes = []
    rules = dead_zone_rules(ctx) if "surface" in r else []
    if rules:
        which = "; ".join(f"rule {x['rule']} ({x['text']})" for x in rules)
        k_min = r["surface"].get("k_min")
        if isinstance(k_min, float) and k_min < 0:
            changes.append(
                "make the steering turn towards the target where k < 0 (down to "
                f"{num3(k_min)} 1/s, the controller turns away there): the steering comes "
                f"from {which}; give those cells the set of the other side (or, if the "
                "names of the sets mislead the inferred signs, declare --bearing-sign or "
                "--steer-sign)"
            )
        else:
            changes.append(
                f"remove the dead zone where k <= 0: there the steering comes from {which}"
                ", which command no turn; give those cells a turning set"
            )
    cover = r.get("surface", {}).get("coverage", {"complete": True})
    if not cover["complete"]:
        changes.append(
            "cover the region where no rule fires: add rules for "
            + "; ".join(f"'if {m['text']}'" for m in cover["missing_rules"])
            if cover["missing_rules"]
            else "cover the region where no rule fires: the inputs' terms leave a gap there"
        )
    shown = "; ".join(literal(change) for change in changes)
    if "simulation" in r:
        offsets = [
            r["simulation"]["scenarios"][n]["aggregates"]["fuzzy"]["mean_distance_offset"].get(
                "median"
            )
            for n in MOVING
        ]
        if any(o is not None and abs(o) > 0.05 * p.d_s for o in offsets):
            half, law = _offset(ctx)
            speed_law = (
                "the distance rule V = nu_R sat((d - d_s)/b)"
                if law == RULE_OFFSET
                else "the fuzzy speed output"
            )
            predicted = "" if half is None else f", {law.replace(' / ', '/')} = {half:.2f} m"
            changes.append(
                f"{speed_law} leaves a steady offset (up to "
                f"{max(o for o in offsets if o is not None):.2f} m here{predicted}): add the "
                "target's radial speed as feed-forward or integral action"
            )
    if "proof" in r and r["proof"]["theorem1"]["conclusion"]["verdict"] == "fails":
        changes.append(
            "restate Theorem 1 for the safe distance: ultimate boundedness of "
            "W = phi^2/2 + lambda (d - d_s)^2/2 under the conditions of the proof section"
        )
    return changes, rules, shown


def build_summary(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """What the paper claims, what holds, what does not, what a designer should change.

    Every claim whose evidence was not computed is listed as ``undecided`` with the
    reason, and the verdict counts the sections not computed.
    """
    claims = _claims(ctx)
    changes, rules, shown = _changes(ctx)
    holds = [c for c in claims if c[1] == "holds"]
    verdict = (
        f"Of {len(claims)} claims checked"
        + ("" if is_paper_system(ctx.config) else f" for {system_name(ctx.config)}")
        + f", {len(holds)} hold and "
        f"{len(claims) - len(holds)} do not. A designer should: {shown or 'nothing'}."
    )
    if ctx.not_computed:
        verdict += (
            f" {len(ctx.not_computed)} section(s) not computed: "
            + "; ".join(f"{f.title} ({f.status})" for f in ctx.not_computed.values())
            + "."
        )
    caption = "Claims checked: the paper's, and fuzzytrack's corrected statement" + (
        "." if is_paper_system(ctx.config) else f", for {system_name(ctx.config)}."
    )
    shown_claims = tuple((c, v, _shown(evidence)) for c, v, evidence in claims)
    blocks = [
        Table(("claim", "verdict", "evidence"), shown_claims, caption),
        Paragraph(f"Changes the evidence points to: {shown or 'none'}."),
    ]
    status = "pass" if len(holds) == len(claims) else "fail"
    data = {"claims": claims, "changes": changes, "dead_zone_rules": rules}
    return Section("summary", "Summary", verdict, status, blocks), data
