"""The stability report: steps, progress, atomic output.

:func:`build_report` runs each section builder in turn (printing progress and
timings on stderr), collects every computed number in ``report.json``, and
renders ``report.md`` and a self-contained ``report.html``.  Everything is
written to a temporary folder beside the destination and moved into place at
the end: a failed or interrupted run leaves the previous report untouched and
names the step that failed.

``report.json`` is reproducible: the same configuration and seed give the same
file, except the ``run`` field, which alone holds the timestamp and timings.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from analysis import speeds
from controller.config import Config
from controller.errors import FuzzyTrackError
from reports.background import Background
from reports.document import Section, literal, render_html, render_markdown
from reports.figures import quick_resolution

REPORT_TITLE = "fuzzytrack stability report"


class ReportError(FuzzyTrackError):
    """A report step failed; the previous report (if any) is left in place."""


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


@dataclass(frozen=True)
class Step:
    """One section of the report: ``build(ctx) -> (section, json_data)``.

    ``prepare(ctx)``, if given, runs before any section is built; a step uses it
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


def submit(ctx: ReportContext, key: str, fn: Callable[..., Any], *args: Any) -> None:
    """Start ``fn(*args)`` now in a forked worker process; :func:`collect` gets its value.

    Each piece of work gets its own child, forked at this call, so it inherits what
    the report has computed so far (prepare steps may warm shared caches first).
    """
    ctx.work[key] = Background(fn, *args)


def collect(ctx: ReportContext, key: str) -> Any:
    """The value of the work :func:`submit` started under ``key`` (waits for it)."""
    work = ctx.work[key]
    value = work.result()
    ctx.worker_seconds[key] = round(work.seconds, 3)
    return value


def to_json_ready(value: Any) -> Any:
    """Convert numpy scalars/arrays and non-finite floats to plain JSON values.

    Non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"`` so the
    file stays strict JSON.
    """
    if isinstance(value, dict):
        return {str(k): to_json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_json_ready(value.tolist())
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating | float):
        v = float(value)
        return v if math.isfinite(v) else str(v)
    return value


def _shutdown(ctx: ReportContext) -> None:
    """Stop every worker process still running (after a failure or an interruption)."""
    for work in ctx.work.values():
        work.cancel()


def _done(ctx: ReportContext, step: Step, timings: dict[str, float]) -> str:
    """``done in X s``, and the time its work took in a worker process, if any."""
    text = f"done in {timings[step.key]:.1f} s"
    if step.key in ctx.worker_seconds:
        text += f" (its work: {ctx.worker_seconds[step.key]:.1f} s in a worker process)"
    return text


def _progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _replace_dir(new: Path, target: Path) -> None:
    """Move ``new`` to ``target``, replacing an old report as atomically as a folder allows."""
    backup = target.with_name(f".{target.name}.old-{os.getpid()}")
    if target.exists():
        os.replace(target, backup)
    try:
        os.replace(new, target)
    except OSError:
        if backup.exists():
            os.replace(backup, target)
        raise
    if backup.exists():
        shutil.rmtree(backup, ignore_errors=True)


def _build_sections(
    ctx: ReportContext, steps: Sequence[Step], sections: list[Section], timings: dict[str, float]
) -> None:
    """Prepare every step (highest priority first), then build each in order, with progress."""
    ranked = sorted(enumerate(steps, 1), key=lambda item: -item[1].priority)
    for number, step in ranked:
        if step.prepare is not None:
            _progress(f"[{number}/{len(steps)}] {step.title}: starting ...")
            t0 = time.perf_counter()
            try:
                step.prepare(ctx)
            except Exception as exc:
                raise ReportError(
                    f"step {number}/{len(steps)} '{step.title}' failed to start: "
                    f"{type(exc).__name__}: {exc}"
                ) from exc
            timings[f"{step.key}.prepare"] = round(time.perf_counter() - t0, 3)
            _progress(
                f"[{number}/{len(steps)}] {step.title}: started in "
                f"{timings[f'{step.key}.prepare']:.1f} s"
            )
    for number, step in enumerate(steps, 1):
        _progress(f"[{number}/{len(steps)}] {step.title} ...")
        t0 = time.perf_counter()
        try:
            section, data = step.build(ctx)
        except Exception as exc:
            raise ReportError(
                f"step {number}/{len(steps)} '{step.title}' failed: {type(exc).__name__}: {exc}"
            ) from exc
        ctx.results[step.key] = to_json_ready(data)
        sections.append(section)
        timings[step.key] = round(time.perf_counter() - t0, 3)
        _progress(f"[{number}/{len(steps)}] {step.title}: {_done(ctx, step, timings)}")


def build_report(
    config: Config,
    out: Path,
    steps: Sequence[Step],
    *,
    quick: bool = False,
    seed: int = 0,
) -> Path:
    """Build the report into ``out`` (``report.md``, ``report.html``, ``report.json``, figures).

    Parameters
    ----------
    config : Config
        The system to analyse.
    out : Path
        Destination folder; replaced only when every step succeeded.
    steps : sequence of Step
        The section builders, in order.
    quick : bool
        Coarser settings for a fast look.
    seed : int
        Seed for every stochastic step.

    Raises
    ------
    ReportError
        Naming the step that failed; ``out`` is left as it was.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / "figures").mkdir(parents=True)
    ctx = ReportContext(config=config, quick=quick, seed=seed, figures=tmp / "figures")
    sections: list[Section] = []
    timings: dict[str, float] = {}
    started = time.perf_counter()
    try:
        with quick_resolution(quick):
            _build_sections(ctx, steps, sections, timings)
        preamble = (
            f"Configuration {literal(config.source)} (hash `{config.hash()[:16]}`), seed {seed}, "
            + (
                "quick analysis (coarser grids, fewer starts, the key figures only; run "
                "without `--quick` for the full analysis). "
                if quick
                else "full analysis. "
            )
            + "Every number and verdict below is "
            "computed; `report.json` holds them all. Evidence is labelled by tier: "
            "**sampled** (a grid: evidence, not proof), **optimised** (a local numerical "
            "search), **certified** (interval branch-and-bound: a proof)."
        )
        document = {
            "title": REPORT_TITLE,
            "config_source": config.source,
            "config_hash": config.hash(),
            speeds.FLAG: speeds.target_not_slower(config.params.nu_R, config.params.nu_T),
            "seed": seed,
            "quick": quick,
            "sections": ctx.results,
            "run": {
                "timestamp": datetime.now(UTC).isoformat(timespec="seconds"),
                "timings_s": timings,
                "worker_s": ctx.worker_seconds,
                "total_s": round(time.perf_counter() - started, 3),
            },
        }
        (tmp / "report.json").write_text(
            json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n",
            encoding="utf-8",
        )
        (tmp / "report.md").write_text(
            render_markdown(REPORT_TITLE, preamble, sections), encoding="utf-8"
        )
        (tmp / "report.html").write_text(
            render_html(REPORT_TITLE, preamble, sections, tmp / "figures"), encoding="utf-8"
        )
        _replace_dir(tmp, out)
    except BaseException:
        _shutdown(ctx)
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _shutdown(ctx)
    _progress(f"report written to {out} in {time.perf_counter() - started:.1f} s")
    return out
