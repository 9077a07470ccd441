"""``fuzzytrack verify-derivation``: check the paper's derivation and proof symbolically.

Prints a table (item, verdict, printed form, derived form, note) of every
numbered equation (1)-(20), every relation the text uses between them, the
hypotheses and steps of Theorem 1 and its conclusion, and the corrected
statement; writes the same as a Markdown appendix with LaTeX of each side to
``DIR/verify-derivation.md``.  With ``--json`` stdout carries one JSON document::

    {"equations": {"(1)": {"verdict", "printed", "derived", "note"}, ...},
     "relations": {...},
     "theorem1": {"hypotheses": [...], "steps": [...],
                  "conclusion": {"verdict", "note"}},
     "corrected": {...}}

``printed`` and ``derived`` are LaTeX strings; verdicts are ``holds``,
``fails``, ``convention`` or ``undecided``.  The computation is
:func:`fuzzytrack.proofs.check.verify_derivation`; this module only renders and writes it.

With ``--fis FILE`` or ``--config FILE`` (and the wiring options of
:mod:`fuzzytrack.reports.cli.source`) the closed loop of that controller follows:
its laws ``V`` and ``Omega``, the error dynamics (12), (16) and ``dW/dt`` in them, and
the rest-point check at ``(d_s, 0)`` (:func:`fuzzytrack.proofs.closed_loop.closed_loop`);
the JSON document then has ``"config_hash"`` and a ``"closed_loop"`` key
(``{"source", "plant", "steer_kind", "speed_source", "formulas", "rest_point",
"turn_with_speed"}``).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args

if TYPE_CHECKING:
    from fuzzytrack.proofs.check import CheckedItem, DerivationCheck
    from fuzzytrack.proofs.closed_loop import ClosedLoop

__all__ = ["DEFAULT_OUT", "MARKDOWN_NAME", "register", "render_markdown", "render_table", "run"]

MARKDOWN_NAME = "verify-derivation.md"
_VERDICTS = ("holds", "fails", "convention", "undecided")
DEFAULT_OUT = Path("out") / "verify"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``verify-derivation`` subcommand.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The subcommands of the ``fuzzytrack`` parser; ``verify-derivation`` is added to them, its
        ``func`` default set to :func:`run`.
    """
    parser = subparsers.add_parser(
        "verify-derivation",
        help="check the paper's equations (1)-(20) and the proof of Theorem 1 symbolically",
        description=(
            "Derive the error dynamics from the unicycle kinematics with sympy, compare them "
            "equation by equation with the paper, check the proof of Theorem 1 step by step "
            f"and write a Markdown appendix to DIR/{MARKDOWN_NAME}. With --fis or --config, "
            "also derive the closed loop of that controller in its own laws (speed, steering "
            "kind, robot) and check its rest point at the safe distance."
        ),
    )
    add_source_arguments(parser)
    parser.add_argument(
        "--json", action="store_true", help="print one JSON document on stdout, nothing else"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"folder for the Markdown appendix (default: {DEFAULT_OUT})",
    )
    parser.set_defaults(func=run)


# --- the terminal table ---------------------------------------------------------------


def _cells(row: list[str], widths: list[int]) -> list[str]:
    wrapped = [textwrap.wrap(text, width) or [""] for text, width in zip(row, widths, strict=True)]
    height = max(len(lines) for lines in wrapped)
    return [
        " | ".join(
            (lines[i] if i < len(lines) else "").ljust(width)
            for lines, width in zip(wrapped, widths, strict=True)
        ).rstrip()
        for i in range(height)
    ]


def render_table(
    check: DerivationCheck,
    width: int | None = None,
    loop: ClosedLoop | None = None,
    source: str = "",
) -> str:
    """The check as a plain-text table, wrapped to ``width`` columns.

    Parameters
    ----------
    check : DerivationCheck
        What :func:`fuzzytrack.proofs.check.verify_derivation` returns.
    width : int, optional
        Characters per line; default the terminal's, clipped to 120-200.
    loop : ClosedLoop, optional
        The closed loop of an analysed controller, shown after the check.
    source : str, optional
        Where that controller came from (a file name).

    Returns
    -------
    str
        The table, one section per kind of item, ending with a newline.
    """
    width = width or max(120, min(200, shutil.get_terminal_size((160, 40)).columns))
    fixed = [18, 10, 30, 30]
    widths = [*fixed, max(30, width - sum(fixed) - 3 * len(fixed))]
    rule = "-" * min(width, sum(widths) + 3 * len(fixed))
    lines: list[str] = []

    def section(title: str, items: tuple[CheckedItem, ...]) -> None:
        lines.extend(["", title, rule])
        lines.extend(_cells(["item", "verdict", "printed", "derived", "note"], widths))
        lines.append(rule)
        for it in items:
            row = [it.key, it.verdict, it.printed.text, it.derived.text, it.note]
            lines.extend(_cells(row, widths))
            lines.append(rule)

    lines.append("fuzzytrack verify-derivation: the paper's derivation checked with sympy")
    section("EQUATIONS (1)-(20)", check.equations)
    section("RELATIONS USED IN THE TEXT", check.relations)
    section("THEOREM 1: HYPOTHESES", check.hypotheses)
    section("THEOREM 1: PROOF STEPS", check.steps)
    section("THEOREM 1: CONCLUSION", (check.conclusion,))
    c = check.corrected
    lines.extend(["", "CORRECTED STATEMENT", rule])
    for para in (
        f"Verdict: {c.verdict}.",
        "Conditions: " + "; ".join(c.conditions),
        "Conclusion: " + c.conclusion,
        "Why regional: " + c.obstruction,
        c.note,
    ):
        lines.extend(textwrap.wrap(para, len(rule)))
        lines.append("")
    if loop is not None:
        lines += _loop_table(loop, source, rule, widths[0])
    return "\n".join(lines).rstrip() + "\n"


def _kind_text(loop: ClosedLoop) -> str:
    speed = "the velocity rule" if loop.speed_source == "rule" else "a fuzzy speed output"
    return f"{loop.plant}, {loop.steer_kind.replace('_', '-')} steering, {speed}"


def _loop_table(loop: ClosedLoop, source: str, rule: str, key_width: int) -> list[str]:
    """The closed loop's section of the terminal table."""
    lines = ["", f"CLOSED LOOP OF {source} ({_kind_text(loop)})", rule]
    text_width = len(rule) - key_width - 3
    for name, formula in loop.formulas():
        lines.extend(_cells([name, formula.text], [key_width, text_width]))
    lines.extend(["", "REST POINT (d_s, 0)", rule])
    notes = [loop.rest.note]
    if loop.turn_with_speed is not None:
        notes.append(loop.turn_with_speed.note)
    for para in notes:
        lines.extend(textwrap.wrap(para, len(rule)))
        lines.append("")
    return lines


# --- the Markdown appendix ------------------------------------------------------------------

_INTRO = """\
**Paper.** M. Ramezani, N. Pariz, M. B. Naghibi Sistani, M. Akbarian, "A Model-Free Mamdani
Fuzzy Controller for Moving Target Tracking with Safety Distance Enforcement in Non-Holonomic
Mobile Robots", *Control and Optimization in Applied Mathematics* (2027).

**What was checked.** Every numbered equation (1)-(20) was transcribed as printed, typos and
signs included, and compared with a derivation from first principles that uses only the
unicycle kinematics (4), the target model (7) and the definitions (11) (and, for (1), (2),
(4) and (6), two wheels rolling without slipping). The relations the text uses between
equations, the hypotheses and each step of the proof of Theorem 1, and its conclusion were
checked the same way. Section 4 gives a corrected statement.

**How.** Two expressions are declared equal when sympy simplifies their difference to zero.
Where it cannot, the difference is evaluated at random rational points in 50-digit
arithmetic; agreement found only this way is stated in the note. A `fails` verdict comes with
a concrete point, the values of both sides there, and the corrected expression (the *derived*
side). A `convention` verdict means the equation is false as printed but true under a
different sign or labelling convention, which the note names.

**Conventions and notation.** As in fuzzytrack's design notes: θ counter-clockwise from the
x axis; φ = wrap(atan2(y_T − y, x_T − x) − θ) ∈ (−π, π], φ > 0 when the target is on the
robot's left; Ω = θ̇ > 0 turns left. V is the robot's *actual* speed and ν_R its maximum (the
paper uses both V and ν_R, and an undefined ν, for the speed). The paper's Lyapunov candidate
V(d, φ) is written V_L. The target velocity is split into its components along the line of
sight, w_r (robot → target), and 90° counter-clockwise from it, w_t; the paper's ν̂_T and
Ω_T are w_r and w_t/d, and (7) gives w_r² + w_t² ≤ ν_T².
"""


def _md_escape(text: str) -> str:
    return text.replace("|", r"\|")


def _first_sentence(note: str) -> str:
    head, _, _ = note.partition(". ")
    return head.rstrip(".") + "."


def _md_item(it: CheckedItem, level: str = "###", computed: bool = False) -> list[str]:
    """One item: heading with verdict, both sides in display math, the note.

    ``computed`` labels the second side "Computed" (proof steps and hypotheses)
    rather than "Derived" / "Corrected (derived)" (equations and relations).
    """
    if computed:
        label = "Computed:"
    else:
        label = "Corrected (derived):" if it.corrected is not None else "Derived:"
    out = [f"{level} {it.key} — `{it.verdict}`", ""]
    out += ["As printed:", "", "$$", it.printed.latex, "$$", ""]
    out += [label, "", "$$", it.derived.latex, "$$", ""]
    out += [it.note, ""]
    return out


def render_markdown(
    check: DerivationCheck, loop: ClosedLoop | None = None, source: str = ""
) -> str:
    """The check as a referee's appendix in Markdown with LaTeX.

    Parameters
    ----------
    check : DerivationCheck
        What :func:`fuzzytrack.proofs.check.verify_derivation` returns.
    loop : ClosedLoop, optional
        The closed loop of an analysed controller: a section 5 after the check.
    source : str, optional
        Where that controller came from (a file name).

    Returns
    -------
    str
        The appendix: summary, one subsection per item, the corrected statement (and the
        closed loop).
    """
    import sympy

    everything = check.items()
    lines = ["# Appendix: verification of the derivation and of Theorem 1", "", _INTRO]
    lines += ["## Summary", "", "| verdict | equations | relations | hypotheses | proof steps |"]
    lines += ["|---|---|---|---|---|"]
    for v in _VERDICTS:
        row = [
            sum(1 for it in group if it.verdict == v)
            for group in (check.equations, check.relations, check.hypotheses, check.steps)
        ]
        lines.append(f"| `{v}` | " + " | ".join(str(n) for n in row) + " |")
    lines += [
        "",
        f"Theorem 1's conclusion: `{check.conclusion.verdict}`. "
        f"Corrected statement: `{check.corrected.verdict}`.",
        "",
        "Findings (every item that does not hold as printed):",
        "",
    ]
    for it in everything:
        if it.verdict != "holds":
            lines.append(
                f"- **{_md_escape(it.key)}** (`{it.verdict}`): {_first_sentence(it.note)}"
            )
    concl = check.conclusion
    lines += [f"- **Theorem 1** (`{concl.verdict}`): {_first_sentence(concl.note)}", ""]
    lines += ["## 1. Equations (1)-(20)", ""]
    for it in check.equations:
        lines += _md_item(it)
    lines += ["## 2. Relations used in the text", ""]
    for it in check.relations:
        lines += _md_item(it)
    lines += ["## 3. Theorem 1", "", "### 3.1 Hypotheses", ""]
    for it in check.hypotheses:
        lines += _md_item(it, "####", computed=True)
    lines += ["### 3.2 The proof, step by step", ""]
    for it in check.steps:
        lines += _md_item(it, "####", computed=True)
    lines += ["### 3.3 Conclusion", "", f"Verdict: `{concl.verdict}`.", ""]
    lines += ["$$", concl.printed.latex, "$$", "", concl.note, ""]
    c = check.corrected
    lines += ["## 4. A corrected statement", "", f"Verdict: `{c.verdict}`.", ""]
    for label, key in (
        ("Candidate", "candidate"),
        ("Velocity rule", "velocity_rule"),
        ("Derivative along the correct dynamics", "wdot"),
        ("Worst case, the paper's bounds (box)", "wdot_worst_box"),
        ("Worst case, the exact bound of (7) (disc)", "wdot_worst_disc"),
        ("Required gain (Omega = k phi)", "k_required"),
        ("Band at phi = 0 where no gain helps", "distance_band"),
        ("Least admissible level", "level_min"),
        ("Largest admissible level", "level_max"),
    ):
        lines += [f"{label}:", "", "$$", getattr(c, key), "$$", ""]
    lines += ["**Statement.** Assume", ""]
    lines += [f"{i}. ${cond}$" for i, cond in enumerate(c.conditions, 1)]
    lines += ["", "Then: " + c.conclusion, "", c.obstruction, "", c.note, ""]
    if loop is not None:
        lines += _loop_markdown(loop, source)
    lines += [
        "---",
        "",
        f"Generated by `fuzzytrack verify-derivation` with sympy {sympy.__version__}; "
        f"{len(everything) + 1} items checked.",
        "",
    ]
    return "\n".join(lines)


_LOOP_LABELS = {
    "V": "Speed",
    "Omega": "Turn rate",
    "ddot": "Distance, (12)",
    "phidot": "Line-of-sight angle, (16)",
    "Wdot": "Derivative of W along them",
    "Wdot_worst_box": "Worst case, the paper's bounds (box)",
    "Wdot_worst_disc": "Worst case, the exact bound of (7) (disc)",
}


def _loop_markdown(loop: ClosedLoop, source: str) -> list[str]:
    """Section 5 of the appendix: the analysed controller's closed loop."""
    lines = [
        f"## 5. The closed loop of `{_md_escape(source)}`",
        "",
        f"The controller: {_kind_text(loop)}. The error dynamics (12), (16) derived from "
        "(4) and (11) with its laws substituted, and the derivative of the corrected "
        "candidate W along them"
        + (" (V in them stands for the velocity rule):" if loop.speed_source == "rule" else ":"),
        "",
    ]
    for name, formula in loop.formulas():
        lines += [f"{_LOOP_LABELS[name]}:", "", "$$", formula.latex, "$$", ""]
    rest = loop.rest
    lines += ["**Rest point.**", "", "$$", rf"{rest.speed.latex}, \quad {rest.turn.latex}"]
    lines += ["$$", "", rest.note, ""]
    turning = loop.turn_with_speed
    if turning is not None:
        lines += ["**A bicycle turns only while it moves.**", ""]
        for formula in (turning.gain, turning.gain_at_rest, turning.phidot_at_rest):
            lines += ["$$", formula.latex, "$$", ""]
        lines += [turning.note, ""]
    return lines


def run(args: argparse.Namespace) -> int:
    """Run the checks, print the table or the JSON document, write the Markdown file.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (the options :func:`register` adds).

    Returns
    -------
    int
        The exit status, 0: a failure raises (``fuzzytrack``'s main gives its status).
    """
    from fuzzytrack.proofs.check import verify_derivation
    from fuzzytrack.reports.jsondoc import framed, json_text
    from fuzzytrack.reports.output import claim_folder, write_text

    config = config_from_args(args)
    out_dir = claim_folder(args.out, "verify-derivation")
    check = verify_derivation()
    doc = check.to_dict()
    loop = None
    if not config.is_default:
        from fuzzytrack.proofs.closed_loop import closed_loop

        loop = closed_loop(config.controller)
        doc["config_hash"] = config.hash()
        doc["closed_loop"] = {"source": config.source, **loop.to_dict()}
    markdown = render_markdown(check, loop, config.source)
    target = write_text(out_dir / MARKDOWN_NAME, markdown)
    if args.json:
        print(json_text(framed("verify-derivation", doc, {"markdown": target})))
    else:
        sys.stdout.write(render_table(check, loop=loop, source=config.source))
    print(f"fuzzytrack verify-derivation: wrote {target}", file=sys.stderr)
    return 0
