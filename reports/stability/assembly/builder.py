"""The stability report: steps, progress, atomic output.

:func:`write_report` runs each section builder in turn (printing one progress line
per step, in order, on stderr, with an estimate of the time left:
:class:`fuzzytrack.reports.progress.StepProgress` and :data:`STEP_COSTS`), collects
every computed number in ``report.json``, and renders ``report.md`` and a
self-contained ``report.html``.  Everything is written to a temporary folder
beside the destination and swapped into place at the end
(:mod:`fuzzytrack.reports.output`): a failed or interrupted run leaves the previous
report untouched and names the step that failed, and the next run cleans up what
a killed one left.  The report replaces only a folder that holds nothing but an
earlier report (or is empty); anything else is refused before any work starts.

``report.json`` is reproducible: the same configuration and seed give the same
file, except the ``run`` field, which alone holds the timestamp and timings.
"""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.findings import ControllerFinding
from fuzzytrack.analysis.simulation.simulate import SimulationError
from fuzzytrack.controller.background import Background
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.errors import FuzzyTrackError, OutputError
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.kernel import use_kernel
from fuzzytrack.reports import browser, output
from fuzzytrack.reports.plots.figures import quick_resolution
from fuzzytrack.reports.progress import ProgressLine, StepProgress
from fuzzytrack.reports.stability.assembly.document import (
    Front,
    Section,
    Table,
    link_vectors,
    literal,
    render_html,
    render_markdown,
)
from fuzzytrack.reports.stability.assembly.tiers import TIER_MEANINGS, tier_text

REPORT_TITLE = "fuzzytrack stability report"
#: The command whose output a report folder is (its manifest names it).
COMMAND = "report"
#: The report's documents, beside its ``figures/`` folder.
REPORT_FILES = ("report.md", "report.html", "report.json")

#: Expected cost of each report step, quick and full: the seconds each took in the
#: step loop (waiting for its worker included) on a 2-core machine, so that only
#: their ratios matter; ``start`` is the preparation of the background work, ``write``
#: the documents.  The time left printed while a report runs scales these by the time
#: the steps done so far took (:class:`fuzzytrack.reports.progress.StepProgress`).
STEP_COSTS: dict[str, dict[str, float]] = {
    "quick": {
        "start": 2.4, "system": 1.9, "derivation": 7.4, "surface": 0.1, "proof": 0.05,
        "gains": 0.05, "lyapunov": 0.05, "regions": 0.1, "local": 0.05, "simulation": 0.1,
        "prediction": 0.9, "noise": 0.1, "summary": 0.05, "appendix": 0.05, "write": 0.2,
    },
    "full": {
        "start": 2.2, "system": 3.0, "derivation": 6.3, "surface": 2.0, "proof": 0.05,
        "gains": 0.05, "lyapunov": 0.05, "regions": 22.3, "local": 0.05, "simulation": 0.1,
        "prediction": 0.9, "noise": 0.1, "summary": 0.05, "appendix": 0.05, "write": 0.4,
    },
}  # fmt: skip
#: The expected cost of a step :data:`STEP_COSTS` does not list.
DEFAULT_COST = 0.1


class ReportError(FuzzyTrackError):
    """A report step failed; the previous report (if any) is left in place."""


#: Errors that are a finding against the controller (the section says FAIL): it lacks a
#: property the analysis needs, or it returned no command in a simulation.
FINDINGS = (ControllerFinding, SimulationError)


def failure_status(exc: BaseException) -> str | None:
    """How a section whose analysis raised ``exc`` is shown, or None if the report must stop.

    Parameters
    ----------
    exc : BaseException
        What a step's ``prepare`` or ``build`` raised.

    Returns
    -------
    {"fail", "undecided"} or None
        ``"fail"`` for a finding against the controller (:data:`FINDINGS`),
        ``"undecided"`` for any other error fuzzytrack raises on purpose (the system
        does not allow the analysis, e.g. an unsupported membership shape); None for
        an output error, an interruption or a programming error (a bare exception),
        which stop the report.
    """
    if not isinstance(exc, FuzzyTrackError) or isinstance(exc, OutputError | ReportError):
        return None
    return "fail" if isinstance(exc, FINDINGS) else "undecided"


@dataclass(frozen=True)
class NotComputed:
    """A section that was not computed, and why.

    Attributes
    ----------
    key, title : str
        The step's.
    status : {"fail", "undecided"}
        Its badge: a finding against the controller, or an analysis that cannot decide.
    reason : str
        Why, in words.
    where : str
        Where: the part of the (d, phi) plane, or the analysis that stopped.
    needs : str or None
        The key of the failed step it needed (None when its own analysis failed).
    error : str or None
        The type of the error its analysis raised.
    """

    key: str
    title: str
    status: str
    reason: str
    where: str
    needs: str | None = None
    error: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """Plain data for ``report.json``."""
        return {
            "key": self.key,
            "title": self.title,
            "status": self.status,
            "reason": self.reason,
            "where": self.where,
            "needs": self.needs,
            "error": self.error,
        }

    def section(self) -> Section:
        """The section as written: the badge, the reason and where."""
        verdict = (
            f"Not computed: {literal(self.reason)}"
            if self.needs is not None
            else f"Not computed: this system does not allow the analysis: {literal(self.reason)}"
        )
        rows = (("reason", literal(self.reason)), ("where", literal(self.where)))
        if self.error is not None:
            rows += (("error", self.error),)
        return Section(
            self.key,
            self.title,
            verdict,
            self.status,
            [Table(("", ""), rows, "Why this section was not computed.")],
        )


@dataclass
class ReportContext:
    """What every section builder sees.

    Attributes
    ----------
    config : Config
        The system analysed.
    quick : bool
        Coarser grids and fewer starts, for a fast look.
    seed : int
        Seed of every random choice in the report.
    figures : Path
        Folder where builders write their PNGs (inside the temporary report folder).
    results : dict
        JSON-ready results of the sections built so far, by section key.
    cache : dict
        Intermediate Python objects shared between sections (not written out).
    work : dict
        Work running in worker processes, by key (:func:`submit`).
    worker_seconds : dict
        Time each collected piece of work took in its worker [s].
    """

    config: Config
    quick: bool
    seed: int
    figures: Path
    results: dict[str, Any] = field(default_factory=dict)
    cache: dict[str, Any] = field(default_factory=dict)
    work: dict[str, Background] = field(default_factory=dict)
    worker_seconds: dict[str, float] = field(default_factory=dict)
    not_computed: dict[str, NotComputed] = field(default_factory=dict)
    #: The overall verdict shown first (set by the summary step).
    front: Front | None = None
    #: Where the steps' progress goes (:func:`collect` passes the work's on to it).
    progress: StepProgress | None = None

    def missing(self, key: str) -> str | None:
        """Why the result of step ``key`` is not there, or None if it is.

        ``"not computed: needs 'Regions and bounds', which failed: <reason>"``, for a
        section that reads the result where it exists and says so where it does not.
        """
        if key in self.results:
            return None
        failed = self.not_computed.get(key)
        if failed is None:
            return f"not computed: needs '{key}', which has not run"
        return f"not computed: needs '{failed.title}', which failed: {_root_reason(failed)}"


@dataclass(frozen=True)
class Step:
    """One section of the report: ``build(ctx) -> (section, json_data)``.

    A step runs after the steps it ``needs`` and ``uses`` (they come earlier in the
    list).  ``prepare(ctx)``, if given, runs before any section is built; a step uses it
    to start its heavy work in a worker process (:func:`submit`) and collects
    the result in ``build``, so independent steps use both cores.  Steps with a
    higher ``priority`` are prepared first: work that needs nothing shared starts
    at once, and a prepare that builds shared state (sympy derivations) runs before
    the work forked later, which inherits it.
    """

    key: str
    title: str
    build: Callable[[ReportContext], tuple[Section, dict[str, Any]]]
    prepare: Callable[[ReportContext], None] | None = None
    priority: int = 0
    #: Earlier steps whose results ``build`` cannot do without: when one was not
    #: computed, this one is not either (its section says which and why).
    needs: tuple[str, ...] = ()
    #: Earlier steps whose results ``build`` reads where they exist; without one, it
    #: computes what it can and says what is missing (:meth:`ReportContext.missing`).
    uses: tuple[str, ...] = ()


def submit(ctx: ReportContext, key: str, fn: Callable[..., Any], *args: Any) -> None:
    """Start ``fn(*args)`` now in a forked worker process; :func:`collect` gets its value.

    Each piece of work gets its own child, forked at this call, so it inherits what
    the report has computed so far (prepare steps may warm shared caches first).
    """
    ctx.work[key] = Background(fn, *args)


def collect(ctx: ReportContext, key: str) -> Any:
    """The value of the work :func:`submit` started under ``key`` (waits for it).

    While it waits, the progress the work reports
    (:func:`fuzzytrack.controller.background.report_progress`) is shown as the current
    step's (:meth:`fuzzytrack.reports.progress.StepProgress.work`).
    """
    work = ctx.work[key]
    steps = ctx.progress

    def shown(fraction: float, message: str) -> None:
        if steps is not None:
            steps.work(fraction, message, ran=time.perf_counter() - work.started)

    value = work.result(progress=shown)
    ctx.worker_seconds[key] = round(work.seconds, 3)
    return value


def _shutdown(ctx: ReportContext) -> None:
    """Stop every worker process still running (after a failure or an interruption)."""
    for work in ctx.work.values():
        work.cancel()


def _root_reason(failed: NotComputed) -> str:
    """The reason of the step that failed first in a chain of unmet needs."""
    return failed.reason.split("which failed: ", 1)[-1] if failed.needs else failed.reason


def _failed(
    ctx: ReportContext, number: int, steps: Sequence[Step], exc: Exception, verb: str
) -> None:
    """Record step ``number``'s failure (shown when its turn comes), or raise
    :class:`ReportError` if it must stop the report (:func:`failure_status`)."""
    step = steps[number - 1]
    status = failure_status(exc)
    if status is None:
        raise ReportError(
            f"step {number}/{len(steps)} '{step.title}' {verb}: {type(exc).__name__}: {exc}"
        ) from exc
    where = getattr(exc, "where", None) or f"step {number}/{len(steps)} '{step.title}'"
    ctx.not_computed[step.key] = NotComputed(
        step.key, step.title, status, str(exc), where, error=type(exc).__name__
    )


def _unmet(ctx: ReportContext, step: Step) -> NotComputed | None:
    """The section of a step one of whose ``needs`` was not computed, or None."""
    for key in step.needs:
        failed = ctx.not_computed.get(key)
        if failed is not None:
            return NotComputed(
                step.key,
                step.title,
                "undecided",
                f"needs '{failed.title}', which failed: {_root_reason(failed)}",
                failed.where,
                needs=key,
            )
    return None


def step_costs(steps: Sequence[Step], quick: bool) -> tuple[list[float], float, float]:
    """The expected cost of each step, of the start and of the writing (:data:`STEP_COSTS`).

    Parameters
    ----------
    steps : sequence of Step
        The report's steps.
    quick : bool
        A quick report or a full one.

    Returns
    -------
    weights : list of float
        Each step's, in order (:data:`DEFAULT_COST` for a step the table does not list).
    start, write : float
        The preparation's and the documents'.
    """
    costs = STEP_COSTS["quick" if quick else "full"]
    weights = [costs.get(step.key, DEFAULT_COST) for step in steps]
    return weights, costs["start"], costs["write"]


def _prepare_all(ctx: ReportContext, steps: Sequence[Step], timings: dict[str, float]) -> int:
    """Prepare every step that has a ``prepare`` (highest priority first), quietly.

    A failure is recorded (:func:`_failed`) and shown when the step's turn comes.
    Returns how many steps started their work.
    """
    started = 0
    for number, step in sorted(enumerate(steps, 1), key=lambda item: -item[1].priority):
        if step.prepare is None:
            continue
        t0 = time.perf_counter()
        try:
            step.prepare(ctx)
        except Exception as exc:
            _failed(ctx, number, steps, exc, "failed to start")
            continue
        timings[f"{step.key}.prepare"] = round(time.perf_counter() - t0, 3)
        started += 1
    return started


def _build_sections(
    ctx: ReportContext, steps: Sequence[Step], sections: list[Section], timings: dict[str, float]
) -> None:
    """Prepare every step, then build each in order, one progress line per step
    (on ``ctx.progress``).

    A step whose analysis the system does not allow (:func:`failure_status`), and every
    step that needs it, is written as a section saying so (:class:`NotComputed`).
    """
    progress = ctx.progress
    progress.background(_prepare_all(ctx, steps, timings))
    for number, step in enumerate(steps, 1):
        unmet = ctx.not_computed.get(step.key) or _unmet(ctx, step)
        if unmet is not None:
            ctx.not_computed[step.key] = unmet
            progress.not_computed(number, unmet.status, unmet.reason)
            sections.append(unmet.section())
            continue
        progress.start(number)
        t0 = time.perf_counter()
        try:
            section, data = step.build(ctx)
        except Exception as exc:
            _failed(ctx, number, steps, exc, "failed")
            failed = ctx.not_computed[step.key]
            progress.not_computed(number, failed.status, failed.reason)
            sections.append(failed.section())
            continue
        ctx.results[step.key] = to_jsonable(data)
        sections.append(section)
        timings[step.key] = round(time.perf_counter() - t0, 3)
        progress.done(number, timings[step.key])


@dataclass(frozen=True)
class StabilityReport:
    """A report written: where, what it holds and its files.

    Attributes
    ----------
    out : Path
        The report's folder.
    document : dict
        The content of ``report.json``: every section's data (a section not computed
        holds its :meth:`NotComputed.as_dict`), ``not_computed`` (the list of those),
        the configuration's hash and source, the seed, and the run's timings.
    files : dict of str to Path
        ``report_md``, ``report_html``, ``report_json`` and every figure (by its stem).
    seconds : float
        The time it took to build and write [s].
    """

    out: Path
    document: dict[str, Any] = field(repr=False)
    files: dict[str, Path] = field(repr=False)
    seconds: float = 0.0

    @property
    def not_computed(self) -> list[dict[str, Any]]:
        """The sections not computed, with their reasons (``report.json``'s
        ``not_computed``), in reading order."""
        return self.document["not_computed"]

    @property
    def n_sections(self) -> int:
        """How many sections the report has, computed or not."""
        return len(self.document["sections"])

    @property
    def summary(self) -> dict[str, Any]:
        """The summary section's data (claims, verdicts, changes), if the report has one."""
        return self.document["sections"].get("summary", {})

    def to_dict(self) -> dict[str, Any]:
        """The content of ``report.json``."""
        return self.document


def write_report(
    config: Config,
    out: Path | str,
    steps: Sequence[Step],
    *,
    quick: bool = False,
    seed: int = 0,
    pdf: bool = False,
) -> StabilityReport:
    """Build the report into ``out`` (``report.md``, ``report.html``, ``report.json``, figures).

    Parameters
    ----------
    config : Config
        The system to analyse.
    out : Path or str
        Destination folder: missing, empty, or an earlier report; replaced only
        when every step has been built or written as not computed.
    steps : sequence of Step
        The section builders, in order.
    quick : bool
        Coarser settings for a fast look.
    seed : int
        Seed for every stochastic step.
    pdf : bool
        Also print ``report.html`` to ``report.pdf`` with headless Chromium
        (:func:`fuzzytrack.reports.browser.print_pdf`), inside the temporary folder, so
        it is swapped in with the rest.

    Returns
    -------
    StabilityReport

    Raises
    ------
    OutputError
        If ``out`` holds anything but an earlier report, or cannot be written;
        ``out`` is left as it was.
    ReportError
        Naming the step that failed with an error that is not the system's
        (:func:`failure_status`); ``out`` is left as it was.

    Notes
    -----
    The sections are built under ``use_kernel("auto")``
    (:func:`fuzzytrack.controller.kernel.use_kernel`): the compiled engine kernel where
    numba is installed (the ``fast`` extra), else numpy.
    """
    out = Path(out)
    target = output.whole_folder_target(out)
    cleaned = output.recover(target, out)
    lines = ProgressLine()
    if cleaned is not None:
        lines.line(f"fuzzytrack {COMMAND}: {cleaned}")
    output.check_replaceable(target, out, COMMAND)
    tmp = output.stage(target, out, COMMAND)
    weights, start, write = step_costs(steps, quick)
    progress = StepProgress(
        [step.title for step in steps], weights, setup=start, finish=write, line=lines
    )
    ctx = ReportContext(
        config=config, quick=quick, seed=seed, figures=tmp / "figures", progress=progress
    )
    sections: list[Section] = []
    timings: dict[str, float] = {}
    started = time.perf_counter()
    try:
        output.make_folder(ctx.figures)
        # the sections evaluate the fuzzy system millions of times: the compiled kernel
        # where numba is installed (the same numbers as numpy, to rounding)
        with quick_resolution(quick), use_kernel("auto"):
            _build_sections(ctx, steps, sections, timings)
        preamble = (
            f"Configuration {literal(config.source)} (hash `{config.hash()[:16]}`), seed {seed}, "
            + (
                "quick analysis (coarser grids, fewer starts, the key figures only; run "
                "without `--quick` for the full analysis). "
                if quick
                else "full analysis. "
            )
            + "Every number and verdict below is computed; `report.json` holds them all, "
            "at full precision. Each finding names how it was established: "
            + "; ".join(tier_text(tier) for tier in TIER_MEANINGS)
            + "."
        )
        document = {
            "title": REPORT_TITLE,
            "config_source": config.source,
            "config_hash": config.hash(),
            speeds.FLAG: speeds.target_not_slower(config.params.nu_R, config.params.nu_T),
            "seed": seed,
            "quick": quick,
            "sections": ctx.results | {k: f.as_dict() for k, f in ctx.not_computed.items()},
            "not_computed": [
                ctx.not_computed[s.key].as_dict() for s in steps if s.key in ctx.not_computed
            ],
            "run": {
                "timestamp": datetime.now(UTC).isoformat(timespec="seconds"),
                "timings_s": timings,
                "worker_s": ctx.worker_seconds,
                "total_s": round(time.perf_counter() - started, 3),
            },
        }
        output.write_text(
            tmp / "report.json",
            json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n",
        )
        sections = link_vectors(sections, ctx.figures)
        output.write_text(
            tmp / "report.md", render_markdown(REPORT_TITLE, preamble, sections, ctx.front)
        )
        output.write_text(
            tmp / "report.html",
            render_html(REPORT_TITLE, preamble, sections, tmp / "figures", ctx.front),
        )
        if pdf:
            output.atomic_write(
                tmp / "report.pdf", lambda t: browser.print_pdf(tmp / "report.html", t)
            )
        output.seal(tmp, COMMAND)
        output.check_replaceable(target, out, COMMAND)  # the user may have added a file since
        output.swap_in(tmp, target, out)
    except BaseException:
        lines.clear()  # the error is printed on a line of its own
        _shutdown(ctx)
        with contextlib.suppress(OSError):  # what is left, the next run's recover() removes
            output.remove_owned(tmp)
        raise
    _shutdown(ctx)
    names = REPORT_FILES + (("report.pdf",) if pdf else ())
    files = {name.replace(".", "_"): out / name for name in names}
    figures = sorted((out / "figures").glob("*.png"))
    return StabilityReport(
        out, document, files | {f.stem: f for f in figures}, time.perf_counter() - started
    )
