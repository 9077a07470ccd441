"""Tests of fuzzytrack.proofs.check: the derivation check as one typed result."""

from __future__ import annotations

import json

import pytest
from fuzzytrack.controller.paper import TABLE_1
from fuzzytrack.proofs import theorem1
from fuzzytrack.proofs import verdicts as Vd
from fuzzytrack.proofs.check import KINDS, CheckedItem, DerivationCheck, verify_derivation
from fuzzytrack.proofs.corrected import Statement
from fuzzytrack.proofs.printed import Shown


@pytest.fixture(scope="module")
def check() -> DerivationCheck:
    return verify_derivation()


def test_items_are_typed_and_in_the_papers_order(check):
    assert [it.key for it in check.equations] == [f"({i})" for i in range(1, 21)]
    assert isinstance(check.corrected, Statement)
    groups = {
        "equation": check.equations,
        "relation": check.relations,
        "hypothesis": check.hypotheses,
        "step": check.steps,
        "conclusion": (check.conclusion,),
    }
    assert tuple(groups) == KINDS
    for kind, items in groups.items():
        assert items
        for it in items:
            assert isinstance(it, CheckedItem) and it.kind == kind
            assert isinstance(it.printed, Shown) and isinstance(it.derived, Shown)
            assert it.verdict in Vd.VERDICTS and it.note
    assert check.items() == (*check.equations, *check.relations, *check.hypotheses, *check.steps)


def test_the_corrected_expression_is_given_exactly_where_the_paper_is_wrong(check):
    wrong = [it for it in (*check.equations, *check.relations) if it.verdict == "fails"]
    assert wrong  # the paper has wrong equations
    for it in (*check.equations, *check.relations):
        assert (it.corrected is not None) == (it.verdict == "fails")
    for it in wrong:
        assert it.corrected == it.derived and it.corrected != it.printed
    assert all(it.corrected is None for it in (*check.hypotheses, *check.steps))


def test_to_dict_is_the_documented_json(check):
    doc = check.to_dict()
    text = json.dumps(doc, allow_nan=False)
    assert json.loads(text) == json.loads(json.dumps(doc))
    assert set(doc) == {"equations", "relations", "theorem1", "corrected"}
    for v in Vd.equations(tuple(TABLE_1)):
        assert doc["equations"][v.key] == v.as_dict()
    steps = theorem1.steps()
    assert doc["theorem1"]["steps"] == [f.as_dict() for f in steps]
    assert doc["theorem1"]["conclusion"] == {
        "verdict": check.conclusion.verdict,
        "label": check.conclusion.label,
        "printed": check.conclusion.printed.latex,
        "derived": check.conclusion.derived.latex,
        "note": check.conclusion.note,
        "summary": check.conclusion.summary,
    }
    assert doc["corrected"] == check.corrected.as_dict()


def test_each_equation_has_its_difference_derived_minus_printed(check):
    equations = {it.key: it for it in check.equations}
    for it in (*check.equations, *check.relations):
        if it.difference is not None and it.verdict == "holds":
            assert it.difference == Shown("0", "0"), it.key
        if it.verdict in ("fails", "convention") and it.difference is not None:
            assert it.difference.latex != "0", it.key
    assert equations["(3)"].difference is None  # f only named: decided by inspection
    # (2): derived -r_w (Omega_L - Omega_R)/l minus printed +r_w (Omega_L - Omega_R)/l
    assert equations["(2)"].difference.text == "-2*r_w*(Omega_L - Omega_R)/l"
    # (19): +k phi - (-k phi)
    assert equations["(19)"].difference.text == "2*k*phi"
    assert "V - nu_R" in equations["(14)"].difference.text
    assert all(equations[k].difference is not None for k in ("(9)", "(14)", "(15)", "(18)", "(2)"))
    doc = check.to_dict()
    assert doc["equations"]["(19)"]["difference"] == r"2 k \varphi"
    assert doc["equations"]["(3)"]["difference"] is None


def test_every_item_has_a_one_sentence_summary_with_latex_formulas(check):
    for it in (*check.items(), check.conclusion):
        assert it.summary and it.summary.endswith("."), it.key
        assert it.summary.count(". ") == 0 and it.summary.count("$") % 2 == 0, it.summary
        assert "**" not in it.summary and "*" not in it.summary, it.summary
        assert it.summary.isprintable() and it.label.isprintable(), it.key  # no "\t" from "\to"
    for it in (*check.hypotheses, *check.steps, check.conclusion):
        assert "*" not in it.label and it.label.count("$") % 2 == 0, it.label
    labels = {it.key: it.label for it in check.hypotheses}
    assert labels["nu_R > nu_T"] == r"$\nu_R > \nu_T$"
    assert check.conclusion.label == r"$d \to 0$, $\varphi \to 0$"


def test_the_check_is_deterministic(check):
    assert verify_derivation().to_dict() == check.to_dict()
