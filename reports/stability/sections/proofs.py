"""Report sections: the derivation check (equations (1)-(20)) and the proof of Theorem 1.

Both come from :func:`fuzzytrack.proofs.check.verify_derivation`, the same call as
``fuzzytrack verify-derivation``; the proof section also puts the
theorem's hypotheses beside the actual controller (``ctx.results["surface"]``).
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


def prepare(ctx: ReportContext) -> None:
    """Start the symbolic checks in a worker process."""
    submit(ctx, "derivation", verification_document)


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
    return Section("proof", "The proof of Theorem 1", verdict, status, blocks), data
