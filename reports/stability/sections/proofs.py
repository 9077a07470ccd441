"""Report sections: the derivation check (equations (1)-(20)) and the proof of Theorem 1.

Both come from :func:`fuzzytrack.proofs.check.verify_derivation`, the same call as
``fuzzytrack verify-derivation``; the proof section also puts the
theorem's hypotheses beside the actual controller (``ctx.results["surface"]``) and,
for a controller other than the shipped default, shows its closed loop
(:func:`fuzzytrack.proofs.closed_loop.closed_loop`: its laws, (12), (16) and ``dW/dt``
in them, and the rest-point check at ``(d_s, 0)``).
Every formula is the LaTeX :mod:`fuzzytrack.proofs` gives (sympy's ``latex()``), shown as
``$...$``; the tables give each note's one-sentence ``summary`` (formulas in LaTeX),
``report.json`` the full notes (plain text).
"""

from __future__ import annotations

import copy
import re
from typing import Any

from fuzzytrack.proofs.check import verify_derivation
from fuzzytrack.reports.stability.assembly.builder import ReportContext, collect, submit
from fuzzytrack.reports.stability.assembly.document import Math, Paragraph, Section, Table, literal
from fuzzytrack.reports.stability.assembly.tiers import tier_text
from fuzzytrack.reports.stability.sections.analysis import k_text
from fuzzytrack.reports.stability.sections.system import is_paper_system, system_name
from fuzzytrack.reports.text import num3, num4

#: A formula that is only words: ``\text{...}`` (a claim the paper makes in words).
_WORDS = re.compile(r"\\text\{([^{}]*)\}")


def formula_cell(latex: str) -> str:
    """A formula of :mod:`fuzzytrack.proofs` as inline text: ``$...$``.

    A claim in words (``\\text{...}`` alone) is shown as text.

    Parameters
    ----------
    latex : str
        LaTeX (the subset of the report's formulas).

    Returns
    -------
    str
        Inline document text.
    """
    words = _WORDS.fullmatch(latex.strip())
    return literal(words.group(1)) if words else f"${latex.strip()}$"


#: How a count of verdicts reads, singular and plural.
_VERDICT_WORDS = {
    "holds": ("holds", "hold"),
    "fails": ("fails", "fail"),
    "convention": ("depends on a convention", "depend on a convention"),
    "undecided": ("is undecided", "are undecided"),
}


def _counts(items: dict[str, dict[str, str]]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for item in items.values():
        counts[item["verdict"]] = counts.get(item["verdict"], 0) + 1
    return counts


def count_text(counts: dict[str, int]) -> str:
    """``"14 hold, 4 fail, 2 depend on a convention"``: verdicts counted, in order.

    Parameters
    ----------
    counts : dict of str to int
        Number of items per verdict (``holds``, ``fails``, ``convention``, ``undecided``).

    Returns
    -------
    str
        Each non-zero count with its verdict, singular for 1.
    """
    return ", ".join(
        f"{counts[v]} {words[0] if counts[v] == 1 else words[1]}"
        for v, words in _VERDICT_WORDS.items()
        if counts.get(v)
    )


def verification_document() -> dict[str, Any]:
    """The proofs document of ``fuzzytrack verify-derivation`` (JSON-ready)."""
    return verify_derivation().to_dict()


def closed_loop_document(controller: Any) -> dict[str, Any]:
    """The closed loop of ``controller`` (a ``TrackingController``), JSON-ready."""
    from fuzzytrack.proofs.closed_loop import closed_loop

    return closed_loop(controller).to_dict()


#: The proofs document once derived in this process: it depends on no configuration
#: (the paper's equations against the kinematics), so later reports reuse it.
_DERIVED: dict[str, dict[str, Any]] = {}


def prepare(ctx: ReportContext) -> None:
    """Start the symbolic checks (unless this process has them) and a user's controller's
    closed loop in worker processes."""
    if "document" not in _DERIVED:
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
    ("Wdot", r"$\dot{W}$, $W = \varphi^2/2 + \lambda (d - d_s)^2/2$"),
    ("Wdot_worst_box", r"worst case over $|w_r|, |w_t| \leq \nu_T$"),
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
            + (", $V$ standing for the velocity rule." if loop["speed_source"] == "rule" else ".")
        ),
        Table(
            ("quantity", "derived"),
            tuple((what, formula_cell(formulas[key]["latex"])) for key, what in _LOOP_ROWS),
            f"The analysed controller's closed loop ({tier_text('derived')}; the disc worst "
            "case, and each formula as plain text, in report.json).",
        ),
    ]
    checks = []
    for cond in ("speed", "turn"):
        unit = "m/s" if cond == "speed" else "rad/s"
        built = rest[f"{cond}_by_construction"]
        value = "0 (identically)" if built else f"{num4(rest[f'{cond}_value'] + 0.0)} {unit}"
        state = "holds" if rest[f"{cond}_zero"] else "fails"
        tol = f"{num3(rest[f'{cond}_tolerance'])} {unit}"
        checks.append((formula_cell(rest[cond]["latex"]), value, tol, state))
    stops = ", ".join(f"{num4(s['d'])} m" for s in rest["stops"]) or "nowhere"
    checks.append(("$V(d, 0) = 0$", f"at $d$ = {stops}", "", "where the robot stops"))
    blocks.append(
        Table(
            ("rest-point condition", "at the controller", "tolerance", "verdict"),
            tuple(checks),
            "The tracking point $(d_s, 0)$ as a rest point of the loop (the check in words "
            "in report.json).",
        )
    )
    if loop["turn_with_speed"] is not None:
        turn = loop["turn_with_speed"]
        blocks += [
            Paragraph(literal(turn["note"])),
            Math(f"{turn['gain']['latex']}, \\quad {turn['phidot_at_rest']['latex']}"),
        ]
    return blocks


def verification(ctx: ReportContext) -> dict[str, Any]:
    """The proofs document: derived earlier in this process, or from the worker
    :func:`prepare` started, or computed here; a copy the section may change."""
    if "document" not in _DERIVED:
        _DERIVED["document"] = (
            collect(ctx, "derivation") if "derivation" in ctx.work else verification_document()
        )
    return copy.deepcopy(_DERIVED["document"])


def derivation_rows(key: str, item: dict[str, Any]) -> tuple[tuple[str, ...], ...]:
    """The derivation table's rows of one item: as printed, derived, derived - printed.

    The first row holds the item and its verdict with the one-sentence why; the
    formulas are stacked in the last column, so that a long one has the page's width.

    Parameters
    ----------
    key : str
        ``"(12)"`` or a relation's name.
    item : dict
        Its entry in the proofs document (``printed``, ``derived``, ``difference``
        LaTeX; ``summary``).

    Returns
    -------
    tuple of tuple of str
        Three rows ``(item, verdict: why, form, formula)`` of inline text: formulas as
        ``$...$`` (:func:`formula_cell`), the difference ``-`` where nothing is compared.
    """
    difference = item["difference"]
    return (
        (item["label"] or literal(key), f"**{item['verdict']}**: {item['summary']}", "as printed",
         formula_cell(item["printed"])),
        ("", "", "derived", formula_cell(item["derived"])),
        ("", "", "derived - printed", "-" if difference is None else formula_cell(difference)),
    )  # fmt: skip


def _status(verdicts: list[str]) -> str:
    """``fail`` if one fails, ``mixed`` if one needs a convention or is undecided."""
    if "fails" in verdicts:
        return "fail"
    return "pass" if set(verdicts) <= {"holds"} else "mixed"


def build_derivation(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The equation-by-equation verdicts: printed, derived, their difference, why."""
    doc = verification(ctx)
    equations, relations = doc["equations"], doc["relations"]
    failing = [k for k, v in equations.items() if v["verdict"] == "fails"]
    convention = [k for k, v in equations.items() if v["verdict"] == "convention"]
    verdict = (
        f"Derived with sympy from the kinematics (4), the target model (7) and the "
        f"definitions (11), nothing else assumed, tier {tier_text('derived')}: of the paper's "
        f"{len(equations)} numbered equations, {count_text(_counts(equations))}; of the "
        f"{len(relations)} relations its text uses between them, "
        f"{count_text(_counts(relations))}. Wrong as printed: {', '.join(failing) or 'none'}"
        + (f"; depend on a sign convention: {', '.join(convention)}" if convention else "")
        + "."
    )
    rows = tuple(
        row for k, v in (*equations.items(), *relations.items()) for row in derivation_rows(k, v)
    )
    blocks: list = [
        Table(
            ("equation / relation", "verdict: why", "", "formula"),
            rows,
            "Each numbered equation, then each relation: its verdict and why, the formula as "
            "printed and as derived; "
            "derived - printed is the difference of the right-hand sides (of the bounds, for "
            "an inequality; row by row for several rows), simplified by sympy after the "
            r"identifications the notes name ($\nu = V$, $\hat{\nu}_T = w_r$, "
            r"$\Omega_T = w_t/d$): 0 where they agree, - where no expression is compared "
            "(a claim in words or a definition, decided by inspection; a range, a bound, a "
            "choice of reading). Full notes in report.json.",
        )
    ]
    status = _status([v["verdict"] for v in equations.values()])
    data = {"equations": equations, "relations": relations}
    return Section("derivation", "The derivation check", verdict, status, blocks), data


def _actual(ctx: ReportContext) -> str:
    """``"the actual controller"``, or the user's system by name (``"'gappy'"``)."""
    return "the actual controller" if is_paper_system(ctx.config) else system_name(ctx.config)


def _label(item: dict[str, Any]) -> str:
    """A hypothesis's or step's name as inline text (its LaTeX label where it has one)."""
    return item["label"] or literal(item["name"])


def _finding_table(items: list[dict[str, Any]], what: str, caption: str) -> Table:
    """Hypotheses or proof steps: label, verdict and why, then as printed and as checked."""
    rows = []
    for it in items:
        rows += [
            (_label(it), f"**{it['verdict']}**: {it['summary']}", "as printed",
             formula_cell(it["printed"])),
            ("", "", "as checked", formula_cell(it["derived"])),
        ]  # fmt: skip
    return Table((what, "verdict: why", "", "formula"), tuple(rows), caption)


def _on_controller(ctx: ReportContext) -> str:
    """What the surface analysis says about the theorem's hypotheses on the controller."""
    surface = ctx.results.get("surface")
    if not surface:
        return f"The hypotheses on {_actual(ctx)}: {literal(ctx.missing('surface'))}."
    positive = "holds" if surface["k_positive_everywhere"] else "fails"
    gain = surface["paper_condition"]
    bound = (
        f"the proof's gain bound holds on {num3(100 * gain['fraction'])} % of it"
        if gain["applies"]
        else f"the proof's gain bound {literal(gain['reason'])}"
    )
    return (
        f"On {_actual(ctx)} ({tier_text('sampled', meaning=False)} on the $(d, \\varphi)$ grid, "
        f"section 'Control surface'): $k > 0$ {positive} ({k_text(surface)}); {bound}."
    )


def _corrected_blocks(corrected: dict[str, Any]) -> list:
    """The corrected statement: candidate, hypotheses, claims, why regional, quantities."""
    blocks: list = [
        Paragraph(
            f"**Corrected statement** ({corrected['verdict']}; tier {tier_text('derived')}): "
            "regional ultimate boundedness about the safe distance, for the candidate"
        ),
        Math(corrected["candidate"]),
        Paragraph("with the controller's velocity rule"),
        Math(corrected["velocity_rule"]),
        Paragraph("Under the hypotheses"),
        *(Math(c) for c in corrected["conditions"]),
        Paragraph(
            "every solution, whatever the target's motion with speed at most $\\nu_T$, satisfies"
        ),
        *(Math(c) for c in corrected["claims"]),
        Paragraph(
            "It cannot hold globally with bounded steering, so the annulus must stay below "
            "$c_{max}$: with the target behind,"
        ),
        Math(corrected["obstruction_limit"]),
        Paragraph(
            "The derived quantities: the derivative along (12), (16), its worst case over "
            "the target's velocities, the gain it requires, the band where the gain cannot "
            "help, and the admissible levels of $W$."
        ),
    ]
    blocks += [
        Math(corrected[key])
        for key in (
            "wdot", "wdot_worst_box", "k_required", "distance_band", "level_min", "level_max"
        )
    ]  # fmt: skip
    return blocks


def build_proof(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """Theorem 1 step by step, its hypotheses against the actual controller, the fix."""
    doc = verification(ctx)
    theorem, corrected = doc["theorem1"], doc["corrected"]
    steps, hypotheses, conclusion = theorem["steps"], theorem["hypotheses"], theorem["conclusion"]
    failed_steps = [s for s in steps if s["verdict"] == "fails"]
    failed_hypotheses = [h for h in hypotheses if h["verdict"] == "fails"]
    verdict = (
        f"Theorem 1's conclusion {conclusion['label']} {conclusion['verdict']}, tier "
        f"{tier_text('derived')}. {conclusion['summary']} "
        f"{len(failed_steps)} of its {len(steps)} proof steps and "
        f"{len(failed_hypotheses)} of the {len(hypotheses)} hypotheses it uses fail "
        "(tables below). "
        f"Corrected statement ({corrected['verdict']}, tier "
        rf"{tier_text('derived', meaning=False)}): for $\nu_R > \nu_T$, the velocity rule "
        r"and any steering law $\Omega = k(d, \varphi)\, \varphi$ with "
        r"$k > k_{req}(d, \varphi)$ on an annulus $c_{in} \leq W \leq c_{out}$ of "
        r"$W = \varphi^2/2 + \lambda (d - d_s)^2/2$, every solution starting in "
        r"$W \leq c_{out}$ keeps $d > 0$ and ends in $W \leq c_{in}$, near $(d_s, 0)$; "
        r"whether a fuzzy surface meets $k > k_{req}$ is a numerical question. "
        + _on_controller(ctx)
    )
    blocks: list = [
        _finding_table(hypotheses, "hypothesis", "The theorem's hypotheses, stated and "
                       "used, as printed and as checked (full notes in report.json)."),
        _finding_table(steps, "proof step", "Theorem 1's proof, step by step, as printed and "
                       "as checked (full notes in report.json)."),
        Paragraph(
            f"**Conclusion** ({conclusion['verdict']}): as printed "
            f"{formula_cell(conclusion['printed'])}; as checked "
            f"{formula_cell(conclusion['derived'])} (the reasoning in report.json)."
        ),
        *_corrected_blocks(corrected),
    ]  # fmt: skip
    status = "fail" if conclusion["verdict"] == "fails" else "pass"
    data = {"theorem1": theorem, "corrected": corrected}
    if not ctx.config.is_default:
        loop = _closed_loop(ctx)
        rest = loop["rest_point"]
        where = ", ".join(f"{num4(stop['d'])} m" for stop in rest["stops"])
        verdict += (
            " The analysed controller's closed loop: $(d_s, 0)$ "
            f"{'is' if rest['holds'] else 'is NOT'} a rest point; on the line of sight it "
            + (f"stops at $d$ = {where}." if where else "never stops.")
        )
        blocks += _loop_blocks(loop)
        data["closed_loop"] = loop
    return Section("proof", "The proof of Theorem 1", verdict, status, blocks), data
