"""The report's sections 1, 2 and 4 and its appendix: formulas as LaTeX, numbers, the appendix.

Every formula of these sections is ``$...$`` LaTeX (or a displayed ``Math`` block) with
no Python syntax; the derivation table gives printed, derived and their difference as
formulas; the ``.fis`` listing and the software versions are in the last section, an
appendix, and not in section 1.
"""

from __future__ import annotations

import importlib
import re
from importlib import metadata

import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.stability.assembly.builder import ReportContext
from fuzzytrack.reports.stability.assembly.document import (
    Code,
    Math,
    Paragraph,
    Section,
    Table,
    literal,
)
from fuzzytrack.reports.stability.report import report_steps
from fuzzytrack.reports.stability.sections import proofs, system

#: A ``$...$`` formula of inline text (escapes and code spans skipped, as the renderers do).
_INLINE = re.compile(r"\\([!-/:-@\[-`{-~])|`([^`]*)`|\$((?:\\.|[^\\$])+)\$", re.S)


def _texts(section: Section) -> list[str]:
    """Every inline text of a section: verdict, paragraphs, table headers, cells, captions."""
    texts = [section.verdict]
    for block in section.blocks:
        if isinstance(block, Paragraph):
            texts.append(block.text)
        elif isinstance(block, Table):
            texts += [*block.header, block.caption, *(c for row in block.rows for c in row)]
    return texts


def formulas(section: Section) -> list[tuple[str, bool]]:
    """Every formula of a section as ``(latex, displayed)``."""
    found = [
        (m.group(3), False)
        for text in _texts(section)
        for m in _INLINE.finditer(text)
        if m.group(3) is not None
    ]
    return found + [(b.latex, True) for b in section.blocks if isinstance(b, Math)]


@pytest.fixture(scope="module")
def sections(tmp_path_factory) -> dict[str, Section]:
    """Sections 1, 2 and 4 and the appendix of the paper's controller (no surface run)."""
    figures = tmp_path_factory.mktemp("figures")
    ctx = ReportContext(config=default_config(), quick=True, seed=0, figures=figures)
    built = {}
    for name, build in (
        ("system", system.build),
        ("derivation", proofs.build_derivation),
        ("proof", proofs.build_proof),
        ("appendix", system.build_appendix),
    ):
        section, data = build(ctx)
        ctx.results[name] = data
        built[name] = section
    return built


def test_no_python_syntax_in_any_formula(sections):
    for section in sections.values():
        found = formulas(section)
        assert found or section.key == "appendix", section.key
        for latex, _ in found:
            assert "**" not in latex and "*" not in latex, (section.key, latex)
            assert latex.isprintable(), (section.key, latex)  # no "\t" from a "\to"
    for text in (t for s in sections.values() for t in _texts(s)):
        outside = _INLINE.sub("", text)
        assert "**2" not in outside and "*phi" not in outside and "phi**" not in outside, text


def test_every_formula_converts_to_mathml(sections):
    try:
        mathml = importlib.import_module("fuzzytrack.reports.stability.assembly.mathml")
    except ImportError:
        pytest.skip(
            "fuzzytrack.reports.stability.assembly.mathml (the HTML's LaTeX converter) is "
            "not in this tree: the formulas are checked for Python syntax only"
        )
    for section in sections.values():
        for latex, displayed in formulas(section):
            assert mathml.to_mathml(latex, display=displayed).startswith("<math"), latex


def test_the_derivation_table_gives_printed_derived_and_difference_as_formulas(sections):
    (table,) = [b for b in sections["derivation"].blocks if isinstance(b, Table)]
    assert table.header == ("equation / relation", "verdict: why", "", "formula")
    doc = proofs.verification_document()
    items = {**doc["equations"], **doc["relations"]}
    assert len(table.rows) == 3 * len(items)
    for k, (key, item) in enumerate(items.items()):
        first, second, third = table.rows[3 * k : 3 * k + 3]
        assert first[0] == (item["label"] or literal(key)) and second[:2] == third[:2] == ("", "")
        assert first[1] == f"**{item['verdict']}**: {item['summary']}"
        assert item["summary"].count(". ") == 0 and len(item["summary"]) < len(item["note"])
        assert (first[2], second[2], third[2]) == ("as printed", "derived", "derived - printed")
        printed, derived, difference = first[3], second[3], third[3]
        assert derived.startswith("$") and derived.endswith("$"), key
        in_words = re.fullmatch(r"\\text\{[^{}]*\}", item["printed"]) is not None
        assert printed.startswith("$") != in_words, key
        if item["difference"] is None:
            assert difference == "-", key
        else:
            assert difference == f"${item['difference']}$", key
        if item["verdict"] == "holds" and item["difference"] is not None:
            assert difference == "$0$", key
    differences = {table.rows[i][0]: table.rows[i + 2][3] for i in range(0, len(table.rows), 3)}
    assert r"$\theta + \varphi - \beta = \pi$" in differences and r"(14) $\to$ (15)" in differences
    assert differences["(19)"] == r"$2 k \varphi$"
    assert all(differences[k] not in ("-", "$0$") for k in ("(9)", "(14)", "(15)", "(18)"))


def test_the_derivation_counts_read_as_english(sections):
    verdict = sections["derivation"].verdict
    assert "of the paper's 20 numbered equations, 14 hold, 4 fail, 2 depend on a convention;" in (
        verdict
    )
    assert "tier **derived** (symbolic, exact)" in verdict
    assert proofs.count_text({"holds": 1, "fails": 1, "convention": 1, "undecided": 2}) == (
        "1 holds, 1 fails, 1 depends on a convention, 2 are undecided"
    )
    assert proofs.count_text({"undecided": 1, "holds": 3}) == "3 hold, 1 is undecided"


def test_a_formula_cell_is_a_formula_and_words_stay_words():
    aligned = r"\begin{aligned} \dot{x} &= V \\ \dot{y} &= 0 \end{aligned}"
    assert proofs.formula_cell(aligned) == f"${aligned}$"
    assert proofs.formula_cell(r"\text{Collecting d_x and (12)}") == r"Collecting d\_x and (12)"


def test_the_proof_verdict_states_scope_tier_and_the_corrected_statement(sections):
    verdict = sections["proof"].verdict
    assert verdict.startswith(
        r"Theorem 1's conclusion $d \to 0$, $\varphi \to 0$ fails, tier **derived**"
    )
    assert r"the rest point is $(d_s, 0)$" in verdict
    assert "Corrected statement (holds, tier **derived**): for $\\nu_R > \\nu_T$" in verdict
    assert r"$k > k_{req}(d, \varphi)$ on an annulus $c_{in} \leq W \leq c_{out}$" in verdict
    # each claim once: the steps and hypotheses counted once, by their LaTeX labels
    assert verdict.count("5 of its 13 proof steps and 5 of the 7 hypotheses it uses fail") == 1
    assert re.search(r"(?<![\\a-z])(nu_R|k_min|phi)\b", verdict) is None  # plain-text math
    tables = [b for b in sections["proof"].blocks if isinstance(b, Table)]
    hypotheses, steps = tables[0], tables[1]
    assert hypotheses.rows[0][0] == r"$\nu_R > \nu_T$"
    assert hypotheses.rows[0][1].startswith("**holds**: Needed: at $\\varphi = 0$")
    for table in (hypotheses, steps):
        assert table.header == (table.header[0], "verdict: why", "", "formula")
        assert [row[2] for row in table.rows[:2]] == ["as printed", "as checked"]
        for row in table.rows:
            assert row[3].startswith("$") and row[3].endswith("$"), row
    corrected = [b.latex for b in sections["proof"].blocks if isinstance(b, Math)]
    assert any(latex.startswith("W = ") for latex in corrected)
    assert any(r"\sqrt{2 c_{in}}" in latex for latex in corrected)


def test_the_appendix_is_the_last_section_and_holds_the_fis_listing(sections):
    steps = report_steps()
    assert steps[-1].key == "appendix" and steps[-1].needs == ("system",)
    appendix = sections["appendix"]
    assert appendix.appendix and appendix.key == "appendix"
    (listing,) = [b for b in appendix.blocks if isinstance(b, Code)]
    assert listing.text == default_config().describe()["fis"]
    (versions,) = [b for b in appendix.blocks if isinstance(b, Table)]
    assert versions.rows[0][0] == "python"
    assert dict(versions.rows)["sympy"] == metadata.version("sympy")
    body = sections["system"]
    assert not any(isinstance(b, Code) for b in body.blocks)
    assert not any(
        isinstance(b, Table) and b.header == ("package", "version") for b in body.blocks
    )
    assert all(not s.appendix for k, s in sections.items() if k != "appendix")


def test_section_1_names_parameters_as_formulas_with_4_digits(sections):
    section = sections["system"]
    assert "hash" not in section.verdict.lower() and "seed" not in section.verdict
    assert "$d_s$ = 2 m, $\\nu_R$ = 1 m/s, $\\nu_T$ = 0.5 m/s." in section.verdict
    params = section.blocks[0]
    assert params.header == ("parameter", "value", "unit", "meaning")
    assert params.rows[0][:3] == ("$d_s$ (`d_s`)", "2", "m")
    assert system.parameter_rows({"d_s": 2.0 / 3.0})[0][1] == "0.6667"
    assert system.parameter_rows({"extra": 1.0})[0] == ("`extra`", "1", "", "")
