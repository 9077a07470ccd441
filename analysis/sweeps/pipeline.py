"""A sweep from its specification to its answer: :func:`run_sweep`.

The points of the grid that ``out`` has no row for are computed
(:func:`fuzzytrack.analysis.sweeps.runner.run_points`), on local processes or a
Dask cluster; the spec's ``[question]`` is answered from every row
(:func:`fuzzytrack.analysis.sweeps.question.answer`).  The folder is claimed for
the sweep (a folder fuzzytrack did not write is refused) and locked while it runs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.sweeps.question import answer
from fuzzytrack.analysis.sweeps.runner import default_workers, open_executor, run_points
from fuzzytrack.analysis.sweeps.spec import Point, SweepSpec, load_spec
from fuzzytrack.analysis.sweeps.store import SweepError, load_rows, table
from fuzzytrack.controller.outfiles import claim_folder, lock_folder

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["DEFAULT_OUT", "SweepResult", "faster_targets", "run_sweep"]

#: Output folder of a sweep when none is given.
DEFAULT_OUT = "out/sweep"


@dataclass(frozen=True)
class SweepResult:
    """A sweep's rows, this run's counts and the answer to its question.

    Attributes
    ----------
    spec : SweepSpec
        The specification swept.
    out : Path
        The folder holding ``rows.jsonl`` and ``table.csv``.
    executor : str
        Where the points ran (local processes or a Dask scheduler).
    summary : dict
        This run's counts (:func:`~fuzzytrack.analysis.sweeps.runner.run_points`):
        ``points``, ``computed``, ``skipped``, ``failed``, ``lost``, ``lost_errors``,
        ``complete``, ``elapsed_s``, ``points_per_second``, ``rows_jsonl``, ``table_csv``.
    points : list of Point
        The grid, in order.
    rows : dict
        ``point_id -> row`` of every point computed so far.
    answer : dict or None
        The answer to the spec's ``[question]``, None without one.
    faster : list of dict
        The configuration of every point with ``nu_T >= nu_R``.
    """

    spec: SweepSpec
    out: Path
    executor: str
    summary: dict[str, Any]
    points: list[Point] = field(repr=False)
    rows: dict[str, dict] = field(repr=False)
    answer: dict | None
    faster: list[dict]

    @property
    def lost(self) -> int:
        """Points the executor lost in this run (a new run computes them)."""
        return int(self.summary["lost"])

    def plot(self) -> Figure:
        """The answer to the spec's question, or a heat map of its first metric.

        Returns
        -------
        Figure
            :func:`~fuzzytrack.analysis.sweeps.figures.question_figure` when the spec
            asks a question; otherwise the first metric of its first task over the
            first two swept parameters
            (:func:`~fuzzytrack.analysis.sweeps.figures.heatmap_figure`).

        Raises
        ------
        SweepError
            Without a question, if fewer than two parameters are swept or no point
            has a row yet.
        """
        from fuzzytrack.analysis.sweeps.figures import (
            DEFAULT_METRICS,
            heatmap_figure,
            question_figure,
        )

        if self.answer is not None:
            return question_figure(self.answer, self.spec.title)
        swept = self.spec.swept
        flat = table(self.points, self.rows)
        tasks = [t for t in DEFAULT_METRICS if getattr(self.spec, t) is not None]
        if len(swept) < 2 or not flat or not tasks:
            raise SweepError(
                f"sweep {self.spec.name!r}: nothing to draw (no question, "
                f"{len(swept)} swept parameters, {len(flat)} rows)"
            )
        metric = DEFAULT_METRICS[tasks[0]][0]
        return heatmap_figure(flat, swept[0], swept[1], metric, self.spec.title, swept[2:])

    def to_dict(self) -> dict[str, Any]:
        """The sweep's summary document (``summary.json`` without its file list)."""
        return {
            "name": self.spec.name,
            "title": self.spec.title,
            "executor": self.executor,
            "parameters": {p.name: list(p.values) for p in self.spec.parameters},
            "work_hash": self.spec.work_hash(),
            speeds.FLAG: bool(self.faster),
            **self.summary,
            "answer": self.answer,
        }


def faster_targets(points: list[Point], rows: dict[str, dict]) -> list[dict]:
    """The ``config`` of every point's row with ``nu_T >= nu_R``.

    Parameters
    ----------
    points : list of Point
        The sweep's points (rows of an older grid are not counted).
    rows : dict
        ``point_id -> row``; a row has a ``config`` unless its configuration failed.

    Returns
    -------
    list of dict
        The configurations, in grid order (the policy: :mod:`fuzzytrack.analysis.speeds`).
    """
    configs = [rows[p.point_id].get("config") for p in points if p.point_id in rows]
    return [c for c in configs if c and speeds.target_not_slower(c["nu_R"], c["nu_T"])]


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path = DEFAULT_OUT,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[float, str], None] | None = None,
) -> SweepResult:
    """Compute every point of ``spec`` that ``out`` has no row for, and answer its question.

    Parameters
    ----------
    spec : SweepSpec, str or Path
        A loaded specification, a TOML file, or the name of a shipped one
        (``"speed_noise"``, ``"speed_bound"``).
    out : str or Path
        Output folder: missing, empty, or an earlier run of the same sweep (resumed).
    workers : int, optional
        Local worker processes (default: the CPUs this process may use).
    scheduler : str, optional
        Address ``tcp://HOST:PORT`` of a running Dask scheduler, instead of local processes.
    progress : callable, optional
        ``progress(fraction, message)`` after each point
        (:class:`fuzzytrack.analysis.sweeps.runner.Progress`); None: quiet.

    Returns
    -------
    SweepResult

    Raises
    ------
    SweepError
        A bad specification, ``workers`` or ``scheduler``, or a damaged ``rows.jsonl``.
    OutputError
        If ``out`` holds files fuzzytrack did not write, or another sweep runs on it.
    """
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    folder = claim_folder(out, "sweep")
    executor = (
        f"dask scheduler {scheduler}"
        if scheduler
        else (f"local processes ({workers or default_workers()})")
    )
    with lock_folder(folder, "sweep"):
        with open_executor(scheduler, workers) as pool:
            summary = run_points(spec, folder, pool, progress=progress)
        points = spec.points()
        rows = load_rows(folder)
    reply = None if spec.question is None else answer(spec.question, points, rows)
    return SweepResult(
        spec=spec,
        out=folder,
        executor=executor,
        summary=summary,
        points=points,
        rows=rows,
        answer=reply,
        faster=faster_targets(points, rows),
    )
