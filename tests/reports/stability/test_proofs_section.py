"""The report's proof section: the closed loop of a controller other than the paper's."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from fuzzytrack.controller.config import default_config, load_fis_config
from fuzzytrack.controller.fis import write_fis
from fuzzytrack.controller.variable import Term, Variable
from fuzzytrack.reports.stability.assembly.builder import ReportContext
from fuzzytrack.reports.stability.assembly.document import Table, literal, render_markdown
from fuzzytrack.reports.stability.sections import proofs


def _context(config, tmp_path: Path) -> ReportContext:
    return ReportContext(config=config, quick=True, seed=0, figures=tmp_path)


@pytest.fixture(scope="module")
def speed_config(tmp_path_factory):
    """The paper's system with a speed output that stops at 2.75 m (d_s = 2 m)."""
    fis = default_config().fis
    speed = Variable(
        "speed", -1.0, 1.0,
        (Term("back", "trimf", (-1.0, -0.5, 0.0)), Term("go", "trimf", (0.0, 0.5, 1.0))),
    )  # fmt: skip
    by_distance = {1: 1, 2: 1, 3: 2}  # near, middle -> back; far -> go
    rules = tuple(
        replace(r, consequent=(*r.consequent, by_distance[r.antecedent[0]])) for r in fis.rules
    )
    path = tmp_path_factory.mktemp("fis") / "speed.fis"
    write_fis(replace(fis, outputs=(*fis.outputs, speed), rules=rules, defaults=()), path)
    return load_fis_config(path)


def test_a_users_controller_gets_its_closed_loop(speed_config, tmp_path):
    ctx = _context(speed_config, tmp_path)
    proofs.prepare(ctx)
    section, data = proofs.build_proof(ctx)
    loop = data["closed_loop"]
    assert loop["speed_source"] == "fuzzy" and not loop["rest_point"]["holds"]
    assert "$(d_s, 0)$ is NOT a rest point" in section.verdict
    assert "stops at $d$ = 2.75 m." in section.verdict
    tables = [b for b in section.blocks if isinstance(b, Table)]
    laws, rest = tables[-2], tables[-1]
    assert [row[0] for row in laws.rows][:4] == [
        literal(w) for w in ("speed", "turn rate", "distance, (12)", "line-of-sight angle, (16)")
    ]
    assert laws.rows[0][1] == f"${loop['formulas']['V']['latex']}$"
    assert laws.rows[0][1].startswith("$V = V_{F}") and "*" not in laws.rows[0][1]
    assert rest.rows[0][1] == "-0.5 m/s" and rest.rows[0][3] == "fails"
    assert rest.rows[1][3] == "holds" and rest.rows[2][1] == "at $d$ = 2.75 m"
    text = render_markdown("t", "", [section])
    assert "The closed loop of the analysed controller" in text


def test_the_shipped_default_has_no_closed_loop(tmp_path):
    ctx = _context(default_config(), tmp_path)
    section, data = proofs.build_proof(ctx)
    assert "closed_loop" not in data and set(data) == {"theorem1", "corrected"}
    assert "closed loop" not in section.verdict
    assert not any(
        isinstance(b, Table) and b.header[0] == "rest-point condition" for b in section.blocks
    )
