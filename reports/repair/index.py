"""The side-by-side page of a repair: ``report/index.html`` and ``report/index.md``.

In reading order: the repair's goal and result (the overall verdict, its formulas
typeset: :data:`TYPESET`, with the certified band and region before -> after,
``k_min`` and the dead zone, each with its tier, and the repair's safety check in
simulation, :func:`safety_finding`), then the sections

1. the repair: the certified numbers of both controllers, the constraints, the search;
2. the changes in words (:func:`fuzzytrack.analysis.repair.changes.describe_changes`);
3. the front figure (:meth:`RepairResult.plot`);
4. every section of the two stability reports, badge and verdict side by side;
5. the simulations: the repair's safety check (:attr:`RepairResult.safety`), then every
   scenario and noise level of the two reports, both controllers;
6. the two full reports, linked;

and the repaired ``.fis`` as an appendix.  Rendered with
:mod:`fuzzytrack.reports.stability.assembly.document` (Markdown, and HTML with the
figure embedded); the links to the two full reports are added to the HTML page as a
list after its title (:func:`with_links`), since the document model has no links.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.repair.goal import Notation, safety_numbers
from fuzzytrack.controller.fis import format_fis
from fuzzytrack.reports.repair.compare import (
    ARROW,
    BADGES,
    SectionVerdict,
    safety_sentence,
    scenario_rows,
    section_rows,
)
from fuzzytrack.reports.repair.files import NO_REGION, gain_proof, safety_rows, score_rows
from fuzzytrack.reports.stability.assembly.document import (
    Code,
    Figure,
    Front,
    KeyFinding,
    Paragraph,
    Section,
    Table,
    link_vectors,
    literal,
    render_html,
    render_markdown,
)
from fuzzytrack.reports.stability.assembly.tiers import tier_text
from fuzzytrack.reports.text import num, num3

__all__ = [
    "INDEX_TITLE",
    "TYPESET",
    "ReportPair",
    "index_sections",
    "render_index",
    "safety_finding",
    "with_links",
]

INDEX_TITLE = "fuzzytrack repair: the original and the repaired controller"
#: The two controllers, in the order the page shows them.
CONTROLLERS = ("original", "repaired")
#: The least gain over the domain, in formulas.
K_MIN = "$k_{\\mathrm{min}}$"
#: The front figure's name in the page's ``figures/`` folder.
FRONT_FIGURE = "front.png"
#: The repair's goal typeset for the page (:meth:`RepairResult.goal_in`).
TYPESET = Notation(
    "$k \\ge k_{\\mathrm{lo}}$", ARROW, "$d \\ge d_s$", "$d_s$", "$d = d_s$", "$V = 0$",
    "$\\dot d$", "$\\nu_T$", "$b$", "$d_s - b\\,\\nu_T/\\nu_R$",
)  # fmt: skip


@dataclass(frozen=True)
class ReportPair:
    """The two stability reports as the page reads them.

    Attributes
    ----------
    documents : dict of str to dict
        ``"original"`` and ``"repaired"``: each report's ``report.json`` content.
    sections : dict of str to list of SectionVerdict
        Each report's sections as written, in reading order.
    links : dict of str to str
        Each report's ``report.html``, relative to the page.
    quick : bool
        Whether both are quick reports.
    """

    documents: dict[str, dict[str, Any]]
    sections: dict[str, list[SectionVerdict]]
    links: dict[str, str]
    quick: bool


def _cell(verdict: SectionVerdict | None) -> str:
    if verdict is None:
        return "not in this report"
    return f"**[{BADGES[verdict.status]}]** {verdict.verdict}"


def _number_text(x: float | None, unit: str) -> str:
    return NO_REGION if x is None else f"{num3(x)} {unit}"


def _safety_status(result: Any) -> str:
    """``pass`` when the repaired controller keeps ``d_s`` in the repair's check, ``fail``
    when its safety is worse than the original's, else ``mixed``."""
    if result.safety_worse:
        return "fail"
    return "mixed" if result.safety_after.broken else "pass"


def safety_finding(result: Any) -> str:
    """The repair's safety check in one sentence, both controllers (document text).

    Parameters
    ----------
    result : RepairResult
        The repair, its safety check run (:attr:`RepairResult.safety` not None).

    Returns
    -------
    str
        Each scenario's smallest distance and runs below ``d_s``, original
        :data:`ARROW` repaired, and where a target closing at ``nu_T`` holds each.
    """
    before, after = result.safety
    text = (
        f"Safe distance $d_s$ = {num(before.d_s)} m in simulation (the repair's check, "
        f"{before.scenarios[0].n_runs} runs a scenario), original {ARROW} repaired: "
        f"{safety_numbers(before, after, TYPESET)}"
    )
    if before.closing is not None and after.closing is not None:
        text += (
            f"; a target closing at $\\nu_T$ holds the robot at $d_s - b\\,\\nu_T/\\nu_R$ = "
            f"{num3(before.closing)} m {ARROW} {num3(after.closing)} m"
        )
    return text + "."


def _front(result: Any):
    """The overall verdict and its key findings."""
    before, after = result.before, result.after
    findings = [
        KeyFinding(
            f"Certified band max $|d - d_s|$: {_number_text(before.band, 'm')} {ARROW} "
            f"{_number_text(after.band, 'm')}.",
            _status(after.band, before.band, smaller=True),
            "certified",
            "repair",
        ),
        KeyFinding(
            "Certified region of attraction: area "
            f"{_number_text(before.roa_area, 'm rad')} {ARROW} "
            f"{_number_text(after.roa_area, 'm rad')}.",
            _status(after.roa_area, before.roa_area, smaller=False),
            "certified",
            "repair",
        ),
        KeyFinding(
            f"{K_MIN} = {num3(before.k_min)} 1/s {ARROW} {num3(after.k_min)} 1/s; dead zone "
            f"{num3(100 * before.dead_zone)} % {ARROW} {num3(100 * after.dead_zone)} % of the "
            "domain.",
            "pass" if after.k_min > 0 and after.dead_zone == 0 else "fail",
            "sampled",
            "repair",
        ),
    ]
    if after.k_strip is not None:
        k_lo = "" if result.space is None else f" = {num(result.space.k_lo)} 1/s"
        findings.append(
            KeyFinding(
                f"$k \\ge k_{{\\mathrm{{lo}}}}${k_lo} at every bearing "
                f"more than {num3(math.degrees(after.k_strip))} deg from 0: "
                f"{gain_proof(before.k_certified)} for the original, "
                f"{gain_proof(after.k_certified)} for the repaired controller.",
                "pass" if after.k_certified else "fail",
                "certified",
                "repair",
            )
        )
    if result.safety is not None:
        findings.append(
            KeyFinding(safety_finding(result), _safety_status(result), "simulated", "simulation")
        )
    status = "pass" if result.improved else "fail"
    verdict = (
        f"**{'Improved' if result.improved else 'Not improved'}** "
        f"(objective: {result.objective}). {result.goal_in(TYPESET)}"
    )
    return Front(verdict, status, tuple(findings))


def _status(new: float | None, old: float | None, *, smaller: bool) -> str:
    """``pass`` when ``new`` is better than ``old``, ``info`` when equal, else ``fail``."""
    if new is None:
        return "fail"
    if old is None or new == old:
        return "pass" if old is None else "info"
    return "pass" if (new < old) == smaller else "fail"


def _repair_section(result: Any) -> Section:
    before, after = result.before, result.after
    rows = tuple((q, a, b) for q, a, b in score_rows(result))
    blocks: list = [
        Table(
            ("quantity", "original", "repaired"),
            rows,
            f"Band, region and $\\lambda$: {tier_text(before.tier, meaning=False)}; {K_MIN}, "
            f"dead zone and effort: {tier_text('sampled', meaning=False)} on the gain check's "
            "grid.",
        )
    ]
    for name, score in (("original", before), ("repaired", after)):
        if score.violations:
            blocks.append(
                Paragraph(
                    f"Constraints the {name} controller fails: "
                    + "; ".join(literal(v) for v in score.violations)
                    + "."
                )
            )
    blocks.append(
        Paragraph(
            f"The search scored {result.evaluations} candidates in its inner loop "
            f"({result.throughput:.0f} per minute, tier {tier_text('sampled')}); the whole "
            f"repair, search and certification, took {num3(result.seconds)} s."
            + "".join(f" {literal(note)}." for note in result.search_notes)
        )
    )
    verdict = f"{result.goal_in(TYPESET)} Tier of the band and region: {tier_text(after.tier)}."
    return Section("repair", "The repair", verdict, "pass" if result.improved else "fail", blocks)


def _changes_section(result: Any) -> Section:
    changes = result.changes
    if not changes:
        return Section(
            "changes",
            "The changes",
            "None: no design better than the original was found, and the original is kept.",
            "info",
        )
    rows = tuple((str(i), literal(c)) for i, c in enumerate(changes, 1))
    verdict = (
        f"{len(changes)} change{'s' if len(changes) > 1 else ''} from the original to the "
        "repaired controller, in the original's names and units."
    )
    return Section("changes", "The changes", verdict, "info", [Table(("", "change"), rows, "")])


def _front_section(result: Any) -> Section:
    n = len(result.front)
    verdict = (
        f"{n} certified design{'s' if n != 1 else ''} on the front of band, region of "
        "attraction and effort (no other certified design is better on all three); tier "
        f"{tier_text('certified')}."
    )
    caption = (
        "Certified band max $|d - d_s|$ [m] against the certified region of attraction's area "
        "[m rad]; marker size and colour: the effort (RMS $\\Omega_F$ [rad/s]). The original "
        "and the repaired controller are ringed and named; lower and further right is better."
    )
    return Section("front", "The front", verdict, "info", [Figure(FRONT_FIGURE, caption)])


def _sections_section(pair: ReportPair) -> Section:
    rows = section_rows(pair.sections["original"], pair.sections["repaired"])
    table = tuple((title, _cell(a), _cell(b)) for title, a, b in rows)
    changed = [
        title for title, a, b in rows if a is not None and b is not None and a.status != b.status
    ]
    verdict = f"Of the {len(rows)} sections of the stability report, " + (
        f"{len(changed)} {'changes its' if len(changed) == 1 else 'change their'} badge: "
        f"{', '.join(changed)}."
        if changed
        else "none changes its badge."
    )
    counts = [
        f"{BADGES[status]} {n_a} {ARROW} {n_b}"
        for status in BADGES
        for n_a, n_b in [[sum(s.status == status for s in pair.sections[c]) for c in CONTROLLERS]]
        if n_a or n_b
    ]
    if counts:
        verdict += f" Badges, original {ARROW} repaired: {', '.join(counts)}."
    return Section(
        "sections",
        "Section by section",
        verdict,
        "info",
        [
            Table(
                ("section", "original", "repaired"),
                table,
                "Each section's badge and verdict as the two full reports write them.",
            )
        ],
    )


def _check_table(result: Any) -> list[Table]:
    """The repair's safety check of both controllers, as a table (none if not run)."""
    rows = safety_rows(result)
    if not rows:
        return []
    caption = (
        "The repair's safety check: the fuzzy controller alone from the full stability "
        f"report's starts, exact engine ({tier_text('simulated', meaning=False)}); smallest "
        "distance of the runs that start outside $d_s$."
    )
    return [Table(("quantity", "original", "repaired"), tuple(rows), caption)]


def _simulation_section(result: Any, pair: ReportPair) -> Section:
    rows = scenario_rows(pair.documents["original"], pair.documents["repaired"])
    cells = []
    for _, a, b in rows:
        for name, row in (("original", a), ("repaired", b)):
            if row is not None:
                cells.append((row.title, name, *row.cells()))
    tables = _check_table(result)
    if not cells and not tables:
        return Section(
            "simulation",
            "Simulations",
            "Not computed: neither report has simulations (see their sections).",
            "undecided",
        )
    if cells:
        tables.append(
            Table(
                (
                    "scenario",
                    "controller",
                    "min $d$, starts outside $d_s$ [m]",
                    "runs below $d_s$ (95 % CI)",
                    "settled runs, mean time",
                ),
                tuple(cells),
                "The fuzzy controller's runs in each report: every scenario of the simulation "
                "section and every noise level of the noise study (the spiral), on the same "
                "starts and noise for both controllers; settled: within the settling band to "
                "the end of the run.",
            )
        )
    parts = [f"Tier {tier_text('simulated')}."]
    if result.safety is not None:
        parts.append(safety_finding(result))
    parts.append(safety_sentence(rows))
    verdict = " ".join(p for p in parts if p)
    if result.safety is not None:
        status = _safety_status(result)
    else:
        status = "pass" if all(b.below == 0 for _, _, b in rows if b is not None) else "mixed"
    return Section("simulation", "Simulations", verdict, status, tables)


def _reports_section(pair: ReportPair) -> Section:
    kind = "quick" if pair.quick else "full"
    text = (
        f"Each controller's {kind} stability report: the original's is "
        f"`{pair.links['original']}`, the repaired one's `{pair.links['repaired']}` "
        "(beside this page, each with its `report.md` and `report.json`)."
    )
    return Section("reports", "The full reports", text, "info")


def index_sections(result: Any, pair: ReportPair) -> tuple[list[Section], Front]:
    """The page's sections and its overall verdict.

    Parameters
    ----------
    result : RepairResult
        The repair.
    pair : ReportPair
        The two stability reports.

    Returns
    -------
    (list of Section, Front)
        The sections in reading order (the repaired ``.fis`` as an appendix) and the
        overall verdict.
    """
    sections = [
        _repair_section(result),
        _changes_section(result),
        _front_section(result),
        _sections_section(pair),
        _simulation_section(result, pair),
        _reports_section(pair),
        Section(
            "fis",
            "The repaired fuzzy system",
            "The repaired system as written to `repaired.fis`, beside `repaired.toml`.",
            "info",
            [Code(format_fis(result.repaired.fis))],
            appendix=True,
        ),
    ]
    return sections, _front(result)


def _preamble(result: Any, pair: ReportPair, options: Mapping[str, Any]) -> str:
    original = result.original
    kind = "quick" if pair.quick else "full"
    budget = options.get("budget")
    return (
        f"Configuration {literal(original.source)} (hash `{original.hash()[:16]}`), repaired "
        f"for the objective {result.objective}"
        + ("" if budget is None else f" with a search budget of {num(budget)} s")
        + f", seed {options.get('seed', 0)}; the repaired controller has hash "
        f"`{result.repaired.hash()[:16]}`. Both stability reports are {kind} reports. "
        "Each number names how it was established: "
        + "; ".join(tier_text(t) for t in ("certified", "sampled", "simulated"))
        + "."
    )


def with_links(page: str, links: Mapping[str, str]) -> str:
    """``page`` with a list of links to the two full reports after its title.

    Parameters
    ----------
    page : str
        The HTML page of :func:`render_html`.
    links : mapping of str to str
        ``"original"`` and ``"repaired"``: each report's ``report.html``, relative.

    Returns
    -------
    str
        The page with ``<nav class='reports'>`` after the first ``</h1>``.
    """
    items = "".join(
        f"<li><a href='{html.escape(href)}'>{html.escape(name)} controller: full stability "
        "report</a></li>"
        for name, href in links.items()
    )
    nav = f"<nav class='reports'><ul>{items}</ul></nav>"
    return page.replace("</h1>", "</h1>" + nav, 1)


def render_index(
    result: Any, pair: ReportPair, figures: Path, options: Mapping[str, Any]
) -> tuple[str, str]:
    """The page as Markdown and as HTML.

    Parameters
    ----------
    result : RepairResult
        The repair.
    pair : ReportPair
        The two stability reports.
    figures : Path
        The page's ``figures/`` folder, holding :data:`FRONT_FIGURE`.
    options : mapping
        The command's ``budget`` [s] and ``seed``, for the preamble.

    Returns
    -------
    (str, str)
        ``index.md`` (the reports linked in its first paragraph) and ``index.html``.
    """
    sections, front = index_sections(result, pair)
    sections = link_vectors(sections, figures)
    preamble = _preamble(result, pair, options)
    links = " and ".join(
        f"[the {name} controller's full report]({href})" for name, href in pair.links.items()
    )
    markdown = render_markdown(INDEX_TITLE, f"{preamble}\n\nSee {links}.", sections, front)
    page = render_html(INDEX_TITLE, preamble, sections, figures, front)
    return markdown, with_links(page, pair.links)
