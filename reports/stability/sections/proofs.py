"""Report sections: the derivation check (equations (1)-(20)) and the proof of Theorem 1.

Both come from :func:`fuzzytrack.proofs.check.verify_derivation`, the same call as
``fuzzytrack verify-derivation``; the proof section also puts the
theorem's hypotheses beside the actual controller (``ctx.results["surface"]``) and,
for a controller other than the shipped default, shows its closed loop
(:func:`fuzzytrack.proofs.closed_loop.closed_loop`: its laws, (12), (16) and ``dW/dt``
in them, and the rest-point check at ``(d_s, 0)``).
The notes of :mod:`proofs` are plain text with sympy expressions (``k*phi**2``):
they enter the document through :func:`fuzzytrack.reports.stability.assembly.document.literal`, so
that
``**`` and ``*`` in them are not read as emphasis.
"""

from __future__ import annotations

from typing import Any

from fuzzytrack.proofs.check import verify_derivation
from fuzzytrack.reports.stability.assembly.builder import ReportContext, collect, submit
from fuzzytrack.reports.stability.assembly.document import Math, Paragraph, Section, Table, literal
from fuzzytrack.reports.stability.sections.system import is_paper_system, system_name
from fuzzytrack.reports.text import num4


def _first_sentence(note: str, limit: int = 260) -> str:
    """The first sentence of a note (at most ``limit`` characters), as document text."""
    head = note.split(". ")[0].rstrip(".") + "."
    return literal(head if len(head) <= limit else head[: limit - 3] + "...")


def _counts(items: dict[str, dict[str, str]]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for item in items.values():
        counts[item["verdict"]] = counts.get(item["verdict"], 0) + 1
    return counts


def _count_text(counts: dict[str, int]) -> str:
    order = ("holds", "fails", "convention", "undecided")
    return ", ".join(f"{counts[v]} {v}" for v in order if counts.get(v))


def verification_document() -> dict[str, Any]:
    """The proofs document of ``fuzzytrack verify-derivation`` (JSON-ready)."""
    return verify_derivation().to_dict()


def closed_loop_document(controller: Any) -> dict[str, Any]:
    """The closed loop of ``controller`` (a ``TrackingController``), JSON-ready."""
    from fuzzytrack.proofs.closed_loop import closed_loop

    return closed_loop(controller).to_dict()


def prepare(ctx: ReportContext) -> None:
    """Start the symbolic checks (and a user's controller's closed loop) in worker processes."""
    submit(ctx, "derivation", verification_document)
    if not ctx.config.is_default:
        submit(ctx, "closed_loop", closed_loop_document, ctx.config.controller)


def _closed_loop(ctx: ReportContext) -> dict[str, Any]:
    """The closed loop of the analysed controller, from its worker (or computed here)."""
    if "closed_loop" not in ctx.work:
        return closed_loop_document(ctx.config.controller)
    return collect(ctx, "closed_loop")


_LOOP_ROWS = (
    ("V", "speed"),
    ("Omega", "turn rate"),
    ("ddot", "distance, (12)"),
    ("phidot", "line-of-sight angle, (16)"),
    ("Wdot", "dW/dt, W = phi^2/2 + lambda/2 (d - d_s)^2"),
    ("Wdot_worst_box", "worst case over |w_r|, |w_t| <= nu_T"),
)


def _loop_blocks(loop: dict[str, Any]) -> list:
    """The closed loop's table, its rest-point check and, for a bicycle, its note."""
    speed = "the velocity rule" if loop["speed_source"] == "rule" else "a fuzzy speed output"
    kind = f"{loop['plant']}, {loop['steer_kind'].replace('_', '-')} steering, {speed}"
    formulas, rest = loop["formulas"], loop["rest_point"]
    blocks: list = [
        Paragraph(
            f"**The closed loop of the analysed controller** ({literal(kind)}): its laws "
            "substituted into the error dynamics derived from (4) and (11)"
            + (", V standing for the velocity rule." if loop["speed_source"] == "rule" else ".")
        ),
        Table(
            ("quantity", "derived"),
            tuple((literal(what), literal(formulas[key]["text"])) for key, what in _LOOP_ROWS),
            "The analysed controller's closed loop (LaTeX of each, and the disc worst case, "
            "in report.json).",
        ),
    ]
    checks = []
    for cond in ("speed", "turn"):
        unit = "m/s" if cond == "speed" else "rad/s"
        built = rest[f"{cond}_by_construction"]
        value = "0 (identically)" if built else f"{rest[f'{cond}_value'] + 0.0:.6g} {unit}"
        state = "holds" if rest[f"{cond}_zero"] else "fails"
        tol = f"{rest[f'{cond}_tolerance']:.2g} {unit}"
        checks.append((literal(rest[cond]["text"]), value, tol, state))
    stops = ", ".join(f"{s['d']:.6g} m" for s in rest["stops"]) or "nowhere"
    checks.append((literal("V(d, 0) = 0"), f"at d = {stops}", "", "where the robot stops"))
    blocks += [
        Table(
            ("rest-point condition", "at the controller", "tolerance", "verdict"),
            tuple(checks),
            literal("The tracking point (d_s, 0) as a rest point of the loop."),
        ),
        Paragraph(literal(rest["note"])),
    ]
    if loop["turn_with_speed"] is not None:
        blocks.append(Paragraph(literal(loop["turn_with_speed"]["note"])))
    return blocks


def verification(ctx: ReportContext) -> dict[str, Any]:
    """The proofs document, from the worker :func:`prepare` started (or computed here)."""
    if "derivation" not in ctx.work:
        return verification_document()
    return collect(ctx, "derivation")


def build_derivation(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The equation-by-equation verdicts and the corrected equations."""
    doc = verification(ctx)
    equations, relations = doc["equations"], doc["relations"]
    eq_counts, rel_counts = _counts(equations), _counts(relations)
    failing = [k for k, v in equations.items() if v["verdict"] != "holds"]
    verdict = (
        f"Derived from the kinematics (4), the target model (7) and the definitions (11) "
        f"with sympy, nothing else assumed: of the paper's {len(equations)} numbered "
        f"equations, {_count_text(eq_counts)}; of the {len(relations)} relations used between "
        f"them, {_count_text(rel_counts)}. Not as printed: {', '.join(failing) or 'none'}."
    )
    rows = tuple(
        (key, item["verdict"], _first_sentence(item["note"]))
        for key, item in list(equations.items()) + list(relations.items())
    )
    blocks: list = [
        Table(
            ("equation / relation", "verdict", "why"),
            rows,
            "Verdicts (full notes in report.json).",
        )
    ]
    for key in failing:
        item = equations[key]
        blocks += [
            Paragraph(f"**{key} {item['verdict']}.** As printed:"),
            Math(item["printed"]),
            Paragraph("Derived from first principles:"),
            Math(item["derived"]),
        ]
    status = "pass" if not failing else "fail"
    data = {"equations": equations, "relations": relations}
    return Section("derivation", "The derivation check", verdict, status, blocks), data


def _actual(ctx: ReportContext) -> str:
    """``"the actual controller"``, or the user's system by name (``"'gappy'"``)."""
    return "the actual controller" if is_paper_system(ctx.config) else system_name(ctx.config)


def build_proof(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Theorem 1 step by step, its hypotheses against the actual controller, the fix."""
    theorem = verification(ctx)["theorem1"]
    corrected = verification(ctx)["corrected"]
    surface = ctx.results.get("surface")
    steps, hypotheses = theorem["steps"], theorem["hypotheses"]
    failed_steps = [s["name"] for s in steps if s["verdict"] == "fails"]
    actual = []
    if surface:
        positive = "holds" if surface["k_positive_everywhere"] else "FAILS"
        actual.append(
            f"on {_actual(ctx)} k > 0 {positive}"
            f" (k <= 0 on {100 * surface['sector_violation_fraction']:.1f} % of the domain)"
        )
        gain = surface["paper_condition"]
        actual.append(
            f"the proof's gain bound holds on {100 * gain['fraction']:.1f} %"
            if gain["applies"]
            else f"the proof's gain bound {gain['reason']}"
        )
    else:
        actual.append(f"the hypotheses on {_actual(ctx)}: {literal(ctx.missing('surface'))}")
    verdict = (
        f"Theorem 1's conclusion {theorem['conclusion']['verdict']}: "
        f"{_first_sentence(theorem['conclusion']['note'])} "
        f"{len(failed_steps)} of {len(steps)} proof steps fail "
        f"({literal(', '.join(failed_steps))}); "
        f"{sum(h['verdict'] == 'fails' for h in hypotheses)} of {len(hypotheses)} hypotheses "
        "fail" + (f"; {'; '.join(actual)}" if actual else "") + ". "
        f"Corrected statement: {corrected['verdict']}."
    )
    blocks: list = [
        Table(
            ("hypothesis", "verdict", "why"),
            tuple(
                (literal(h["name"]), h["verdict"], _first_sentence(h["note"])) for h in hypotheses
            ),
            "The theorem's hypotheses.",
        ),
        Table(
            ("proof step", "verdict", "why"),
            tuple((literal(s["name"]), s["verdict"], _first_sentence(s["note"])) for s in steps),
            "Theorem 1's proof, step by step.",
        ),
        Paragraph(f"**Conclusion ({theorem['conclusion']['verdict']}).** "
                  f"{literal(theorem['conclusion']['note'])}"),
        Paragraph(f"**Corrected statement ({corrected['verdict']}).** "
                  f"{literal(corrected['note'])}"),
    ]  # fmt: skip
    for key in ("candidate", "wdot", "k_required"):
        value = corrected.get(key)
        if isinstance(value, str) and value:
            blocks += [Paragraph(f"{key.replace('_', ' ')}:"), Math(value)]
    status = "fail" if theorem["conclusion"]["verdict"] == "fails" else "pass"
    data = {"theorem1": theorem, "corrected": corrected}
    if not ctx.config.is_default:
        loop = _closed_loop(ctx)
        rest = loop["rest_point"]
        where = ", ".join(f"{num4(stop['d'])} m" for stop in rest["stops"])
        verdict += literal(
            f" The analysed controller's closed loop: (d_s, 0) "
            f"{'is' if rest['holds'] else 'is NOT'} a rest point; on the line of sight it "
            + (f"stops at d = {where}." if where else "never stops.")
        )
        blocks += _loop_blocks(loop)
        data["closed_loop"] = loop
    return Section("proof", "The proof of Theorem 1", verdict, status, blocks), data
