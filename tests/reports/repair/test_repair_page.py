"""The side-by-side page from two reports' data: sections paired, scenarios compared, the
safety sentence, and the page itself (Markdown and HTML, every formula rendered)."""

from __future__ import annotations

import dataclasses
import re

import pytest
from fuzzytrack.reports.repair.compare import (
    SectionVerdict,
    safety_sentence,
    scenario_rows,
    section_rows,
)
from fuzzytrack.reports.repair.index import INDEX_TITLE, ReportPair, render_index
from fuzzytrack.reports.repair.output import recording_steps
from fuzzytrack.reports.stability.assembly.builder import Step
from fuzzytrack.reports.stability.assembly.document import Section, literal
from hand_repair import SEARCH_NOTE, hand_result

TITLES = {
    "circle": "Scenario 1: circular target path",
    "sudden": "Scenario 2: sudden heading changes",
    "spiral": "Scenario 3: expanding spiral",
}


def _agg(n: int, below: int, min_d: float, settled: int, mean: float | None) -> dict:
    settling = {"n_finite": settled} | ({} if mean is None else {"mean": mean})
    return {
        "n_runs": n,
        "safe_distance_violated": {"fraction": below / n},
        "min_distance": {"min_outside": min_d},
        "settling_time_steady": settling,
    }


def _document(scenarios: dict[str, dict], noise: dict[float, dict]) -> dict:
    return {
        "sections": {
            "simulation": {
                "scenarios": {
                    k: {"title": TITLES[k], "aggregates": {"fuzzy": a}}
                    for k, a in scenarios.items()
                }
            },
            "noise": {
                "levels": list(noise),
                "aggregates": {"fuzzy": {format(lv, "g"): a for lv, a in noise.items()}},
            },
        },
        "not_computed": [],
    }


ORIGINAL = _document(
    {
        "circle": _agg(12, 0, 1.95, 12, 9.5),
        "sudden": _agg(12, 12, 1.44, 12, 42.0),
        "spiral": _agg(12, 3, 1.67, 12, 23.0),
    },
    {0.0: _agg(12, 3, 1.67, 12, 23.0), 0.5: _agg(20, 9, 1.5, 4, 60.0)},
)
REPAIRED = _document(
    {
        "circle": _agg(12, 1, 1.9, 12, 7.0),
        "sudden": _agg(12, 0, 2.0, 12, 6.0),
        "spiral": _agg(12, 0, 1.99, 12, 4.8),
    },
    {0.0: _agg(12, 0, 1.99, 12, 4.8), 0.5: _agg(20, 2, 1.8, 0, None)},
)


def test_scenarios_and_noise_levels_are_paired_in_order():
    rows = scenario_rows(ORIGINAL, REPAIRED)
    keys = [k for k, _, _ in rows]
    assert keys == ["circle", "sudden", "spiral", "spiral, noise 0 %", "spiral, noise 50 %"]
    _, a, b = rows[1]
    assert (a.below, a.min_distance, b.below, b.min_distance) == (12, 1.44, 0, 2.0)
    assert rows[3][1].title == "spiral, no noise (noise study)"
    assert rows[4][2].cells() == ("1.8", "2/20 (10 %, 95 % CI 2.79-30.1 %)", "0/20")
    assert rows[1][1].cells()[2] == "12/12, mean 42 s"


def test_a_scenario_one_report_lacks_is_none_on_its_side():
    lacking = _document({"circle": _agg(4, 0, 2.0, 4, 1.0)}, {})
    rows = scenario_rows(lacking, REPAIRED)
    assert rows[0][0] == "circle" and rows[1] == ("sudden", None, rows[1][2])
    no_simulation = {"sections": {"simulation": {"key": "simulation", "status": "fail"}}}
    assert scenario_rows(no_simulation, no_simulation) == []


def test_the_safety_sentence_says_where_the_safe_distance_is_kept_and_where_not():
    text = safety_sentence(scenario_rows(ORIGINAL, REPAIRED))
    assert text.startswith(
        "In the two reports' runs, scenarios and noise levels with a run below $d_s$, "
        "original → repaired: 4 → 2 of 5."
    )
    assert (
        "keeps the safe distance where the original broke it: Scenario 2: sudden heading "
        "changes, Scenario 3: expanding spiral and spiral, no noise (noise study)." in text
    )
    assert (
        "It still goes below $d_s$ in: Scenario 1: circular target path (1/12 runs, original "
        "0/12) and spiral with 50 % noise (noise study) (2/20 runs, original 9/20)." in text
    )
    assert "Both keep it in" not in text


def test_nothing_kept_is_said_so():
    text = safety_sentence(scenario_rows(ORIGINAL, ORIGINAL))
    assert "There is no scenario where the repaired controller keeps the safe distance" in text
    assert "Both keep it in: Scenario 1: circular target path." in text
    assert safety_sentence([]) == ""


def test_sections_are_paired_by_key_in_the_original_order():
    a = [SectionVerdict("x", "X", "fail", "bad"), SectionVerdict("y", "Y", "pass", "good")]
    b = [SectionVerdict("y", "Y", "pass", "fine"), SectionVerdict("z", "Z", "info", "new")]
    assert section_rows(a, b) == [("X", a[0], None), ("Y", a[1], b[0]), ("Z", None, b[1])]


def test_recorded_steps_keep_their_results_and_record_each_section():
    section = Section("k", "Key", "it holds", "pass")
    into: list = []
    step = Step("k", "Key", lambda ctx: (section, {"n": 1}), priority=2, needs=("a",))
    (wrapped,) = recording_steps([step], into)
    assert wrapped.build(None) == (section, {"n": 1})
    assert into == [SectionVerdict("k", "Key", "pass", "it holds")]
    assert (wrapped.key, wrapped.priority, wrapped.needs) == ("k", 2, ("a",))


@pytest.fixture
def page(tmp_path) -> tuple[str, str]:
    result = hand_result()
    sections = {
        "original": [
            SectionVerdict("surface", "Control surface", "fail", "$k = 0$ on 20.6 %"),
            SectionVerdict("regions", "Regions and bounds", "mixed", "band 0.993 m"),
        ],
        "repaired": [
            SectionVerdict("surface", "Control surface", "pass", "$k > 0$ everywhere"),
            SectionVerdict("regions", "Regions and bounds", "mixed", "band 0.794 m"),
        ],
    }
    pair = ReportPair(
        {"original": ORIGINAL, "repaired": REPAIRED},
        sections,
        {"original": "original/report.html", "repaired": "repaired/report.html"},
        quick=True,
    )
    figures = tmp_path / "figures"
    figures.mkdir()
    fig = result.plot()
    fig.savefig(figures / "front.png")
    return render_index(result, pair, figures, {"budget": 30.0, "seed": 0})


def test_the_page_leads_with_the_goal_and_the_certified_numbers(page):
    markdown, _ = page
    assert markdown.startswith(f"# {INDEX_TITLE}\n\n## Verdict\n\n**[PASS] Overall verdict.** ")
    verdict = markdown.split("\n\n")[2]
    assert "**Improved** (objective: band)" in verdict and "0.9931 m → 0.7936 m" in verdict
    # the goal typeset: its formulas in LaTeX, no ASCII operators
    assert "with $k \\ge k_{\\mathrm{lo}}$ everywhere" in verdict
    assert "Asked also to keep $d \\ge d_s$ in simulation where the original broke" in verdict
    assert "holds the robot at $d_s - b\\,\\nu_T/\\nu_R$ = 1.5 m" in verdict
    assert "->" not in verdict and ">=" not in verdict
    assert not re.search(r"(?<!\\)nu_T|k_lo|d'", verdict)
    findings = markdown.split("\n\n")[3]
    assert "Certified band max $|d - d_s|$: 0.993 m → 0.794 m." in findings
    assert "Certified region of attraction: area 2.01 m rad → 2.97 m rad." in findings
    assert "dead zone 20.6 % → 0 % of the domain" in findings
    assert (
        "$k \\ge k_{\\mathrm{lo}}$ at every bearing more than 0.0573 deg from 0: "
        "not proven for the original, proven for the repaired controller." in findings
    )
    assert findings.count("**certified** (interval branch and bound: a proof)") == 3
    assert "**sampled**" in findings and "**simulated**" in findings
    # the safety finding: the repair's own check (hand_result's numbers), not the reports'
    assert (
        "Safe distance $d_s$ = 2 m in simulation (the repair's check, 12 runs a scenario), "
        "original → repaired: sudden turns: smallest distance 1.576 m → 1.61 m, runs below "
        "$d_s$ 12/12 → 12/12; spiral with 50 % noise: smallest distance 1.823 m → 1.9 m, runs "
        "below $d_s$ 3/12 → 2/12; a target closing at $\\nu_T$ holds the robot at "
        "$d_s - b\\,\\nu_T/\\nu_R$ = 1.5 m → 1.5 m." in findings
    )
    assert "1.44 m" not in findings  # the reports' sudden-turn row is in the table only
    assert "| certified band, max $\\|d - d_s\\|$ [m] | 0.993 | 0.794 |" in markdown
    assert (
        "| $k \\ge k_{\\mathrm{lo}}$ at every bearing more than 0.0573 deg from 0 (interval "
        "branch and bound) | not proven | proven |" in markdown
    )
    search = f"the whole repair, search and certification, took 60 s. {literal(SEARCH_NOTE)}."
    assert search in markdown


def test_the_page_has_the_changes_both_reports_and_the_simulations(page):
    markdown, html = page
    assert f"| 1 | {literal('rules (far, rf) and (far, lf): z -> r and z -> l')} |" in markdown
    assert "<td>rules (far, rf) and (far, lf): z -&gt; r and z -&gt; l</td>" in html
    assert (
        "| Control surface | **[FAIL]** $k = 0$ on 20.6 % | **[PASS]** $k > 0$ everywhere |"
        in (markdown)
    )
    assert (
        "1 changes its badge: Control surface. Badges, original → repaired: PASS 0 → 1, "
        "FAIL 1 → 0, MIXED 1 → 1." in markdown
    )
    assert (
        "| Scenario 2: sudden heading changes | repaired | 2 | 0/12 (0 %, 95 % CI 0-24.2 %) |"
        in (markdown)
    )
    # the repair's own check first, then the reports' table
    simulation = markdown.split("Simulations")[-1]
    check = simulation.index("| sudden turns: smallest distance [m] | 1.58 | 1.61 |")
    assert check < simulation.index("| Scenario 2: sudden heading changes | repaired |")
    assert "scenarios and noise levels with a run below $d_s$, original → repaired: 4 → 2" in (
        simulation
    )
    assert "[the original controller's full report](original/report.html)" in markdown
    links = re.findall(r"<a href='([^']+)'>(\w+) controller: full stability report</a>", html)
    assert links == [("original/report.html", "original"), ("repaired/report.html", "repaired")]
    assert "<math" in html and "$" not in re.sub(r"<pre>.*?</pre>", "", html, flags=re.S)
    assert html.count("data:image/png;base64,") == 1  # the front figure, embedded


def test_a_repair_that_found_nothing_says_so(tmp_path):
    result = hand_result(improved=False)
    pair = ReportPair(
        {"original": ORIGINAL, "repaired": ORIGINAL},
        {"original": [], "repaired": []},
        {"original": "original/report.html", "repaired": "repaired/report.html"},
        quick=False,
    )
    figures = tmp_path / "figures"
    figures.mkdir()
    result.plot().savefig(figures / "front.png")
    markdown, _ = render_index(result, pair, figures, {})
    assert "**[FAIL] Overall verdict.** **Not improved** (objective: band)" in markdown
    assert "None: no design better than the original was found" in markdown
    assert "Both stability reports are full reports." in markdown


def test_the_last_line_names_the_page_and_the_objectives_numbers():
    from fuzzytrack.reports.cli.repair import final_line

    line = final_line("out/r/report/index.html", hand_result(), 300.4)
    assert line == (
        "fuzzytrack repair: wrote out/r/report/index.html (improved: certified band 0.993 m "
        "-> 0.794 m) in 300 s"
    )
    kept = dataclasses.replace(hand_result(improved=False), objective="roa")
    assert "(not improved: certified region of attraction 2.01 m rad -> 2.01 m rad)" in (
        final_line("i.html", kept, 1.0)
    )
