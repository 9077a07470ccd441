"""Tests of fuzzytrack.controller.paper: Table 1 of the paper as printed, and its mirror image."""

from __future__ import annotations

from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.paper import TABLE_1, paper_rules, paper_table

#: Table 1 of the paper, transcribed here independently (distance, LOS angle, steering).
PRINTED = """
near   rb vr
near   r  vr
near   rf r
near   f  z
middle rb vr
middle r  r
middle rf r
middle f  z
far    rb vr
far    r  r
far    rf z
far    f  z
"""

#: "the corresponding left-side rules are obtained by reflection".
REFLECT_ANGLE = {"rb": "lb", "r": "l", "rf": "lf", "f": "f"}
REFLECT_STEER = {"vr": "vl", "r": "l", "z": "z"}


def printed_rows() -> list[tuple[str, str, str]]:
    return [tuple(line.split()) for line in PRINTED.strip().splitlines()]


def test_table_1_as_printed() -> None:
    assert list(TABLE_1) == printed_rows()


def test_twenty_one_rules_cover_every_pair_once() -> None:
    rows = paper_table()
    assert len(rows) == 21
    pairs = [(d, a) for d, a, _ in rows]
    assert len(set(pairs)) == 21
    assert set(pairs) == {
        (d, a) for d in ("near", "middle", "far") for a in ("rb", "r", "rf", "f", "lf", "l", "lb")
    }


def test_left_rules_are_the_reflection() -> None:
    table = {(d, a): s for d, a, s in paper_table()}
    for d, a, s in printed_rows():
        assert table[(d, a)] == s
        assert table[(d, REFLECT_ANGLE[a])] == REFLECT_STEER[s]
    # Front rules are their own mirror and steer straight.
    assert all(table[(d, "f")] == "z" for d in ("near", "middle", "far"))


def test_rules_encode_the_table_against_the_default_variables() -> None:
    fis = default_config().fis
    d, phi = fis.inputs
    (steer,) = fis.outputs
    rules = paper_rules(fis.inputs, fis.outputs)
    assert tuple(rules) == fis.rules
    decoded = [
        (d.terms[r.antecedent[0] - 1].name, phi.terms[r.antecedent[1] - 1].name,
         steer.terms[r.consequent[0] - 1].name)
        for r in rules
    ]  # fmt: skip
    assert decoded == paper_table()
    assert all(r.weight == 1.0 and r.connective == "and" for r in rules)
    assert all(min(r.antecedent) > 0 and r.consequent[0] > 0 for r in rules)
