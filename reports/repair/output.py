"""Everything ``fuzzytrack repair`` writes, into one folder replaced as a whole.

:func:`write_repair` writes, for a :class:`~fuzzytrack.analysis.repair.pipeline.RepairResult`:

``DIR/repaired.fis``, ``DIR/repaired.toml``, ``DIR/changes.md``, ``DIR/front.png`` (+ ``.svg``)
    the repaired controller and the repair (:mod:`fuzzytrack.reports.repair.files`);
``DIR/report/original/``, ``DIR/report/repaired/``
    each controller's full stability report
    (:func:`fuzzytrack.reports.stability.assembly.builder.write_report` with the report's
    own steps, :func:`fuzzytrack.reports.stability.report.report_steps`, each section's
    badge and verdict recorded as it is built: :func:`recording_steps`);
``DIR/report/index.html``, ``DIR/report/index.md``
    the side-by-side page (:mod:`fuzzytrack.reports.repair.index`);
``DIR/repair.json``
    the command's document: the repair (:meth:`RepairResult.to_dict`), the command's
    options, the two reports' sections and simulations side by side, every file.

As ``fuzzytrack report`` does (:mod:`fuzzytrack.reports.output`), the folder is built
beside ``DIR`` under a temporary name, sealed with a manifest naming every file as
the ``repair`` command's, and swapped into place at the end: ``DIR`` holds the old
complete output or the new one, never a mixture, and a folder holding anything the
command did not write is refused before any work.  The reports' sections are computed
again (the stability report has no way to take the repair's certified numbers); the
repair's own numbers come from the result.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from fuzzytrack.controller.config import Config
from fuzzytrack.reports import output
from fuzzytrack.reports.jsondoc import framed, json_text
from fuzzytrack.reports.plots.figures import save_figure
from fuzzytrack.reports.progress import ProgressLine
from fuzzytrack.reports.repair.compare import SectionVerdict, scenario_rows
from fuzzytrack.reports.repair.files import write_repair_files
from fuzzytrack.reports.repair.index import CONTROLLERS, FRONT_FIGURE, ReportPair, render_index
from fuzzytrack.reports.stability.assembly.builder import Step, write_report
from fuzzytrack.reports.stability.assembly.settings import ReportSettings, check_sizes
from fuzzytrack.reports.stability.report import report_steps

__all__ = [
    "COMMAND",
    "RepairOutput",
    "recording_steps",
    "repair_document",
    "write_repair",
]

#: The command whose output the folder is (its manifest names it).
COMMAND = "repair"


@dataclass(frozen=True)
class RepairOutput:
    """What :func:`write_repair` wrote.

    Attributes
    ----------
    out : Path
        The folder.
    document : dict
        The content of ``repair.json`` (the command's ``--json`` document).
    files : dict of str to Path
        Every file by a short name (``index_html``, ``repaired_toml``, ...).
    not_computed : dict of str to list
        Each report's sections not computed (``report.json``'s ``not_computed``).
    seconds : float
        The time the writing took, the two reports included [s].
    """

    out: Path
    document: dict[str, Any] = field(repr=False)
    files: dict[str, Path] = field(repr=False)
    not_computed: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    seconds: float = 0.0


def recording_steps(steps: Sequence[Step], into: list[SectionVerdict]) -> list[Step]:
    """``steps`` whose ``build`` also appends the section's badge and verdict to ``into``.

    Parameters
    ----------
    steps : sequence of Step
        The report's steps (:func:`~fuzzytrack.reports.stability.report.report_steps`).
    into : list of SectionVerdict
        Where each computed section is recorded, in the order built (a section not
        computed is not built: it is in the report's ``not_computed``).

    Returns
    -------
    list of Step
        The same steps, their results unchanged.
    """

    def recorded(build: Callable) -> Callable:
        def call(ctx: Any) -> Any:
            section, data = build(ctx)
            into.append(
                SectionVerdict(section.key, section.title, section.status, section.verdict)
            )
            return section, data

        return call

    return [replace(step, build=recorded(step.build)) for step in steps]


def _in_order(
    steps: Sequence[Step], built: Sequence[SectionVerdict], document: Mapping[str, Any]
) -> list[SectionVerdict]:
    """Every section of one report in reading order: as built, or as not computed."""
    by_key = {s.key: s for s in built}
    for failed in document["not_computed"]:
        by_key[failed["key"]] = SectionVerdict(
            failed["key"], failed["title"], failed["status"], f"Not computed: {failed['reason']}"
        )
    return [by_key[s.key] for s in steps if s.key in by_key]


def _report(
    config: Config, folder: Path, quick: bool, seed: int, line: ProgressLine, label: str
) -> tuple[dict[str, Any], list[SectionVerdict]]:
    """One controller's full report into ``folder``; its document and sections."""
    line.line(f"fuzzytrack {COMMAND}: {label}")
    steps = report_steps()
    built: list[SectionVerdict] = []
    report = write_report(config, folder, recording_steps(steps, built), quick=quick, seed=seed)
    return report.document, _in_order(steps, built, report.document)


def repair_document(
    result: Any,
    pair: ReportPair,
    files: Mapping[str, Path],
    options: Mapping[str, Any],
) -> dict[str, Any]:
    """``repair.json``: the repair, the options, both reports side by side, the files.

    Parameters
    ----------
    result : RepairResult
        The repair.
    pair : ReportPair
        The two reports.
    files : mapping of str to Path
        Every file written, by a short name (their final paths).
    options : mapping
        The command's ``objective``, ``budget`` [s], ``front``, ``seed`` and ``quick``.

    Returns
    -------
    dict
        The frame of :func:`fuzzytrack.reports.jsondoc.framed` (``config_hash``: the
        original's), then :meth:`RepairResult.to_dict`'s keys, ``options``, and
        ``comparison``: ``sections`` (each report's badges and verdicts), ``scenarios``
        (each scenario's and noise level's rows), ``not_computed``.
    """
    rows = scenario_rows(pair.documents["original"], pair.documents["repaired"])
    comparison = {
        "sections": {c: [s.as_dict() for s in pair.sections[c]] for c in CONTROLLERS},
        "scenarios": [
            {
                "scenario": key,
                "original": None if a is None else a.as_dict(),
                "repaired": None if b is None else b.as_dict(),
            }
            for key, a, b in rows
        ],
        "not_computed": {c: pair.documents[c]["not_computed"] for c in CONTROLLERS},
        "reports": dict(pair.links),
    }
    body = result.to_dict() | {
        "config_hash": result.original.hash(),
        "options": dict(options),
        "comparison": comparison,
    }
    return framed(COMMAND, body, files)


def _final_files(tmp: Path, out: Path) -> dict[str, Path]:
    """Every file under the staged folder ``tmp``, by a short name, at its place in ``out``."""
    names = {
        "repaired.fis": "repaired_fis",
        "repaired.toml": "repaired_toml",
        "changes.md": "changes_md",
        "front.png": "front",
        "front.svg": "front_svg",
        "repair.json": "repair_json",
        "report/index.html": "index_html",
        "report/index.md": "index_md",
        "report/original/report.html": "original_report_html",
        "report/repaired/report.html": "repaired_report_html",
        "report/original/report.json": "original_report_json",
        "report/repaired/report.json": "repaired_report_json",
    }
    return {
        key: out / name
        for name, key in names.items()
        if (tmp / name).is_file() or name == "repair.json"
    }


def write_repair(
    result: Any,
    out: Path | str,
    *,
    quick: bool = False,
    seed: int = 0,
    options: Mapping[str, Any] | None = None,
) -> RepairOutput:
    """Write the repair's files, both stability reports and the side-by-side page.

    Parameters
    ----------
    result : RepairResult
        The repair (:func:`fuzzytrack.analysis.repair.pipeline.repair`).
    out : Path or str
        The folder: missing, empty, or an earlier repair's output; replaced only when
        everything has been written.
    quick : bool
        Quick stability reports (:meth:`ReportSettings.quick`): coarser grids, fewer
        starts.  The repair's certified numbers do not depend on it.
    seed : int
        Seed of the reports' random choices.
    options : mapping, optional
        The command's options, kept in ``repair.json`` (``quick`` and ``seed`` are added).

    Returns
    -------
    RepairOutput

    Raises
    ------
    ConfigError
        A controller whose report would be over the size limits (before any work).
    OutputError
        If ``out`` holds anything but an earlier repair's output, or cannot be written;
        ``out`` is left as it was.
    ReportError
        A report step failed with an error that is not the system's; ``out`` is left as
        it was.
    """
    started = time.perf_counter()
    out = Path(out)
    options = dict(options or {}) | {"quick": quick, "seed": seed}
    settings = ReportSettings.of(quick, seed)
    check_sizes(result.original, settings)
    check_sizes(result.repaired, settings)
    target = output.whole_folder_target(out)
    line = ProgressLine()
    cleaned = output.recover(target, out)
    if cleaned is not None:
        line.line(f"fuzzytrack {COMMAND}: {cleaned}")
    output.check_replaceable(target, out, COMMAND)
    tmp = output.stage(target, out, COMMAND)
    try:
        write_repair_files(result, tmp)
        documents, sections = {}, {}
        for i, (name, config) in enumerate(
            zip(CONTROLLERS, (result.original, result.repaired), strict=True), 1
        ):
            label = f"the {name} controller's stability report ({i}/2) -> {out / 'report' / name}"
            documents[name], sections[name] = _report(
                config, tmp / "report" / name, quick, seed, line, label
            )
        pair = ReportPair(
            documents,
            sections,
            {name: f"{name}/report.html" for name in CONTROLLERS},
            quick,
        )
        page = tmp / "report"
        save_figure(result.plot(), page / "figures" / FRONT_FIGURE)  # full resolution
        markdown, html = render_index(result, pair, page / "figures", options)
        output.write_text(page / "index.md", markdown)
        output.write_text(page / "index.html", html)
        files = _final_files(tmp, out)
        document = repair_document(result, pair, files, options)
        output.write_text(tmp / "repair.json", json_text(document) + "\n")
        output.seal(tmp, COMMAND)
        output.check_replaceable(target, out, COMMAND)  # the user may have added a file since
        output.swap_in(tmp, target, out)
    except BaseException:
        line.clear()
        with contextlib.suppress(OSError):
            output.remove_owned(tmp)
        raise
    return RepairOutput(
        out,
        document,
        files,
        {c: documents[c]["not_computed"] for c in CONTROLLERS},
        time.perf_counter() - started,
    )
