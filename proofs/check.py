"""The derivation check in one call: every verdict of :mod:`fuzzytrack.proofs`, in order.

:func:`verify_derivation` compares each numbered equation (1)-(20) of the paper and each
relation its text uses between them (:mod:`fuzzytrack.proofs.verdicts`), checks the
hypotheses, the proof steps and the conclusion of Theorem 1 (:mod:`fuzzytrack.proofs.theorem1`)
and derives the corrected statement (:mod:`fuzzytrack.proofs.corrected`).  The result,
:class:`DerivationCheck`, holds typed items; :meth:`DerivationCheck.to_dict` is the JSON
document of ``fuzzytrack verify-derivation --json``::

    {"equations": {"(1)": {"verdict", "printed", "derived", "difference", "note",
                           "summary", "label"}, ...},
     "relations": {...},
     "theorem1": {"hypotheses": [...], "steps": [...],
                  "conclusion": {"verdict", "label", "printed", "derived", "note",
                                 "summary"}},
     "corrected": {...}}

``printed``, ``derived`` and ``difference`` (derived - printed, simplified; null where no
expression is compared) are LaTeX strings there; ``summary`` (the note in one sentence)
and ``label`` (a name with a formula) are text with their formulas as ``$...$`` LaTeX,
``note`` the full reasoning in plain text.  No table is formatted here: the table and the
Markdown appendix are drawn by the reports layer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from fuzzytrack.proofs.corrected import Statement
from fuzzytrack.proofs.printed import Shown

__all__ = ["KINDS", "CheckedItem", "DerivationCheck", "verify_derivation"]

#: What an item checks: a numbered equation, a relation of the text, a hypothesis or a
#: proof step of Theorem 1, or its conclusion.
KINDS = ("equation", "relation", "hypothesis", "step", "conclusion")


@dataclass(frozen=True)
class CheckedItem:
    """One checked statement of the paper.

    Attributes
    ----------
    key : str
        The equation number (``"(12)"``), the relation's name, or the name of the
        hypothesis or proof step (``"conclusion"`` for Theorem 1's conclusion).
    kind : {"equation", "relation", "hypothesis", "step", "conclusion"}
        See :data:`KINDS`.
    verdict : {"holds", "fails", "convention", "undecided"}
        As :data:`fuzzytrack.proofs.verdicts.VERDICTS`.
    printed : Shown
        The statement as the paper prints it (LaTeX and plain text).
    derived : Shown
        The statement derived from first principles (equations, relations) or computed
        (hypotheses, proof steps, conclusion).
    note : str
        How the verdict was reached: identification, convention or counterexample.
    corrected : Shown or None
        The corrected expression where an equation or relation ``fails`` as printed (its
        derived side); None otherwise.
    difference : Shown or None
        For an equation or relation: derived - printed, simplified by sympy (``0`` where
        they agree; :attr:`fuzzytrack.proofs.verdicts.Verdict.difference`); None where no
        expression is compared, and for the other kinds.
    summary : str
        The note in one sentence, as text with its formulas as ``$...$`` LaTeX.
    label : str
        The key as text with its formulas as ``$...$`` LaTeX (empty where the key has no
        formula: an equation's number).
    """

    key: str
    kind: str
    verdict: str
    printed: Shown
    derived: Shown
    note: str
    corrected: Shown | None
    difference: Shown | None = None
    summary: str = ""
    label: str = ""

    def to_dict(self) -> dict[str, str]:
        """The item's JSON form in ``verify-derivation --json``.

        Returns
        -------
        dict
            ``{"verdict", "printed", "derived", "difference", "note", "summary", "label"}``
            (LaTeX; ``difference`` None where not compared) for equations and relations,
            ``{"name", "label", "verdict", "printed", "derived", "note", "summary"}`` for
            hypotheses and proof steps; ``{"verdict", "label", "printed", "derived", "note",
            "summary"}`` for the conclusion.
        """
        texts = {"note": self.note, "summary": self.summary}
        if self.kind == "conclusion":
            return {
                "verdict": self.verdict,
                "label": self.label,
                "printed": self.printed.latex,
                "derived": self.derived.latex,
                **texts,
            }
        body = {
            "verdict": self.verdict,
            "printed": self.printed.latex,
            "derived": self.derived.latex,
            **texts,
        }
        if self.kind in ("hypothesis", "step"):
            return {"name": self.key, "label": self.label, **body}
        difference = None if self.difference is None else self.difference.latex
        return {**body, "difference": difference, "label": self.label}


@dataclass(frozen=True)
class DerivationCheck:
    """Every verdict of the derivation check, in the paper's order.

    Attributes
    ----------
    equations : tuple of CheckedItem
        The numbered equations (1)-(20).
    relations : tuple of CheckedItem
        The relations the text uses between them.
    hypotheses : tuple of CheckedItem
        Theorem 1's hypotheses, checked on Table 1's rule base.
    steps : tuple of CheckedItem
        The proof of Theorem 1, step by step.
    conclusion : CheckedItem
        Theorem 1's conclusion ``d -> 0, phi -> 0``.
    corrected : Statement
        The corrected statement and the derived quantities it uses.
    """

    equations: tuple[CheckedItem, ...]
    relations: tuple[CheckedItem, ...]
    hypotheses: tuple[CheckedItem, ...]
    steps: tuple[CheckedItem, ...]
    conclusion: CheckedItem
    corrected: Statement

    def items(self) -> tuple[CheckedItem, ...]:
        """Every item but the conclusion: equations, relations, hypotheses, steps."""
        return (*self.equations, *self.relations, *self.hypotheses, *self.steps)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``fuzzytrack verify-derivation --json`` (module docstring)."""
        return {
            "equations": {it.key: it.to_dict() for it in self.equations},
            "relations": {it.key: it.to_dict() for it in self.relations},
            "theorem1": {
                "hypotheses": [it.to_dict() for it in self.hypotheses],
                "steps": [it.to_dict() for it in self.steps],
                "conclusion": self.conclusion.to_dict(),
            },
            "corrected": self.corrected.as_dict(),
        }


def _item(key: str, kind: str, found: Any) -> CheckedItem:
    """A :class:`CheckedItem` from a ``Verdict`` or a ``Finding`` of :mod:`fuzzytrack.proofs`."""
    compared = kind in ("equation", "relation")
    return CheckedItem(
        key,
        kind,
        found.verdict,
        found.printed,
        found.derived,
        found.note,
        found.derived if compared and found.verdict == "fails" else None,
        found.difference if compared else None,
        found.summary,
        found.label,
    )


def verify_derivation() -> DerivationCheck:
    """Check the paper's derivation and the proof of Theorem 1 symbolically (sympy).

    The equations are compared on the paper's rule base (Table 1,
    :data:`fuzzytrack.controller.paper.TABLE_1`).

    Returns
    -------
    DerivationCheck
        Deterministic: the same items on every call.
    """
    from fuzzytrack.controller.paper import TABLE_1
    from fuzzytrack.proofs import corrected, theorem1, verdicts

    table = tuple(tuple(row) for row in TABLE_1)
    return DerivationCheck(
        equations=tuple(_item(v.key, "equation", v) for v in verdicts.equations(table)),
        relations=tuple(_item(v.key, "relation", v) for v in verdicts.relations()),
        hypotheses=tuple(_item(f.name, "hypothesis", f) for f in theorem1.hypotheses(table)),
        steps=tuple(_item(f.name, "step", f) for f in theorem1.steps()),
        conclusion=_item("conclusion", "conclusion", theorem1.conclusion()),
        corrected=corrected.statement(),
    )
