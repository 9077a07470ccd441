"""Running a sweep: every pending point as a task on one concurrent.futures Executor.

There is one code path.  :func:`open_executor` gives either a local
``ProcessPoolExecutor(max_workers=N)`` (the default, no setup) or, for
``scheduler="tcp://HOST:PORT"``, the executor of a ``distributed.Client``
connected to an existing Dask cluster; :func:`run_points` submits
:func:`fuzzytrack.analysis.sweeps.tasks.evaluate_point` for every point that has no row
yet, and writes each row as it arrives (:mod:`fuzzytrack.analysis.sweeps.store`).

Failures are of two kinds:

* a *point* fails (its configuration is invalid, the simulation hits a NaN,
  ...): the task returns a row with ``status = "error"``; it is kept, counted
  as failed, and not recomputed on a re-run (the same point fails the same way);
* the *executor* fails to run a point (a worker died, the cluster went away,
  the task could not be unpickled): no row is written, the point is counted
  as lost and the next run of the same command computes it.

Progress over points, with the rate and an ETA, goes to stderr.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from concurrent.futures import (
    Executor,
    Future,
    InvalidStateError,
    ProcessPoolExecutor,
    as_completed,
)
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.sweeps.spec import Point, SweepSpec, canonical
from fuzzytrack.analysis.sweeps.store import (
    ROWS_FILE,
    RowWriter,
    SweepError,
    load_rows,
    write_table,
)
from fuzzytrack.analysis.sweeps.tasks import evaluate_point
from fuzzytrack.controller.lifetime import bind_to_parent, interrupts_held

Evaluate = Callable[[SweepSpec, Point], dict[str, Any]]
#: Lost points whose executor error is kept in the summary.
MAX_LOST_ERRORS = 5
#: Most local worker processes per CPU (``--workers``).
WORKERS_PER_CPU = 4


def default_workers() -> int:
    """Local worker processes by default: the CPUs this process may use."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


@contextmanager
def open_executor(scheduler: str | None = None, workers: int | None = None) -> Iterator[Executor]:
    """The executor a sweep runs on, closed on exit.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://HOST:PORT``); default: local
        processes.
    workers : int, optional
        Local worker processes (default :func:`default_workers`, at most
        :data:`WORKERS_PER_CPU` per CPU); not allowed with ``scheduler`` (a
        cluster's workers are set when it is started).

    Raises
    ------
    SweepError
        Bad ``workers``, ``distributed`` not installed, or no scheduler at ``scheduler``.
    """
    if scheduler is None:
        n = default_workers() if workers is None else workers
        if n < 1:
            raise SweepError(f"--workers must be >= 1, got {n}")
        if n > WORKERS_PER_CPU * default_workers():
            raise SweepError(
                f"--workers {n} is more than {WORKERS_PER_CPU} per CPU ({default_workers()} "
                "CPUs here): each worker is a process of its own, and more only slow the sweep"
            )
        context = _Spawn()
        executor = ProcessPoolExecutor(
            max_workers=n, mp_context=context, initializer=bind_to_parent, initargs=(os.getpid(),)
        )
        previous_hook = threading.excepthook
        threading.excepthook = partial(_quiet_broken_pool, previous_hook)
        try:
            yield executor
        except BaseException:  # an error or a signal: the running points are abandoned
            context.stop()
            # With its workers gone the pool's thread fails the waiting points and
            # ends at once.  Waiting for it here closes the pool's wake-up pipe
            # before the interpreter's exit handler writes to it (CPython 3.11
            # races the two otherwise), and lets the hook go back afterwards.
            executor.shutdown(wait=True, cancel_futures=True)
            raise
        else:
            executor.shutdown(wait=True)
        finally:
            threading.excepthook = previous_hook
        return
    if workers is not None:
        raise SweepError(
            "--workers applies to local processes; a Dask cluster's workers are set when "
            "the cluster is started"
        )
    try:
        from distributed import Client
    except ImportError:
        raise SweepError(
            "--scheduler needs dask.distributed: pip install 'fuzzytrack[sweep]'"
        ) from None
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"cannot connect to the Dask scheduler at {scheduler}: {exc}") from None
    try:
        executor = client.get_executor()
        yield executor
        executor.shutdown(wait=True)
    finally:
        client.close()


def _quiet_broken_pool(previous: Callable[[Any], None], args: Any) -> None:
    """``threading.excepthook`` that drops CPython 3.11's error on stopping a pool.

    When the workers are stopped while cancelled points still wait in the pool,
    the pool's management thread sets ``BrokenProcessPool`` on every waiting
    future, cancelled ones included, and raises ``InvalidStateError`` (CPython
    3.12 ignores it there).  Every other exception goes to ``previous``.
    """
    frames = traceback.extract_tb(args.exc_traceback)
    if args.exc_type is InvalidStateError and any(
        f.name == "terminate_broken" and f.filename.endswith(os.path.join("futures", "process.py"))
        for f in frames
    ):
        return
    previous(args)


class _Spawn(multiprocessing.context.SpawnContext):
    """The ``spawn`` start method, keeping the processes it starts so that they can be stopped.

    Each pool worker (:class:`_Worker`) is bound to this process
    (:func:`fuzzytrack.controller.lifetime.bind_to_parent`, the pool's initializer), so it ends
    with it whatever the signal; once the workers have gone, so has the
    multiprocessing resource tracker (it exits when the last process holding its
    pipe does).
    """

    def __init__(self) -> None:
        super().__init__()
        self.started: list[multiprocessing.process.BaseProcess] = []

    def Process(self, *args: Any, **kwargs: Any) -> multiprocessing.process.BaseProcess:
        process = _Worker(*args, **kwargs)
        self.started.append(process)
        return process

    def stop(self) -> None:
        """Terminate every process started that is still running, and wait for them."""
        for process in self.started:
            if process.is_alive():
                process.terminate()
        for process in self.started:
            process.join()


class _Worker(multiprocessing.context.SpawnProcess):
    """A pool worker started with Ctrl-C held back: it ignores SIGINT, the parent stops it."""

    def start(self) -> None:
        with interrupts_held():
            super().start()


class Progress:
    """Progress over points: done/total, failed, rate, ETA, reported to a callback.

    Parameters
    ----------
    total : int
        Points of the grid.
    done : int
        Points that already had a row.
    report : callable, optional
        ``report(fraction, message)`` after each point: the fraction of the grid
        finished (with a row or lost) and the counts (``6/10 points, 1 failed, 2.5
        points/s, ETA 0:00:02``); None (or False): quiet.
    """

    def __init__(
        self, total: int, done: int, report: Callable[[float, str], None] | None = None
    ) -> None:
        self.total, self.done, self.skipped = total, done, done
        self.failed = self.lost = 0
        self.report = report or None
        self.start = time.monotonic()

    def line(self) -> str:
        """The current progress line (without newline)."""
        percent = 100 * self.done // self.total if self.total else 100
        return f"sweep: {self.done}/{self.total} points ({percent} %){self._rest()}"

    def _rest(self) -> str:
        """``, 1 failed, 1 lost, 2.5 points/s, ETA 0:00:04``."""
        ran = self.done - self.skipped + self.lost
        elapsed = time.monotonic() - self.start
        rate = ran / elapsed if ran and elapsed > 0 else 0.0
        left = self.total - self.done - self.lost
        eta = _clock(left / rate) if rate > 0 else ("?" if left else _clock(0.0))
        extra = f", {self.failed} failed" if self.failed else ""
        extra += f", {self.lost} lost" if self.lost else ""
        return f"{extra}, {rate:.3g} points/s, ETA {eta}"

    def update(self, *, failed: bool = False, lost: bool = False) -> None:
        """Count one finished point (``failed``: an error row; ``lost``: no row)."""
        self.done += not lost
        self.failed += failed
        self.lost += lost
        self.show()

    def show(self) -> None:
        """Report the current counts."""
        if self.report is not None:
            finished = (self.done + self.lost) / self.total if self.total else 1.0
            self.report(finished, f"{self.done}/{self.total} points{self._rest()}")


def _clock(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


def run_points(
    spec: SweepSpec,
    out: Path,
    executor: Executor,
    *,
    evaluate: Evaluate = evaluate_point,
    progress: Callable[[float, str], None] | None = None,
) -> dict[str, Any]:
    """Compute every point of ``spec`` that ``out`` has no row for, on ``executor``.

    Parameters
    ----------
    spec : SweepSpec
    out : Path
        Output folder (``rows.jsonl`` and ``table.csv``; created).
    executor : concurrent.futures.Executor
        From :func:`open_executor`.
    evaluate : callable, optional
        ``evaluate(spec, point) -> row``, a picklable module-level function;
        default :func:`fuzzytrack.analysis.sweeps.tasks.evaluate_point`.
    progress : callable, optional
        ``progress(fraction, message)`` after each point (:class:`Progress`); None (or
        False): quiet.

    Returns
    -------
    dict
        The run's summary: ``points``, ``computed`` (this run), ``skipped`` (rows
        already there), ``failed`` (error rows in the table), ``lost`` and
        ``lost_errors`` (executor failures, computed by the next run),
        ``complete``, ``elapsed_s``, ``points_per_second`` (this run),
        ``rows_jsonl``, ``table_csv``.

    Raises
    ------
    SweepError
        If ``out`` holds a damaged ``rows.jsonl``.
    KeyboardInterrupt
        Passed on after cancelling the pending points; the table is written first.
    """
    out = Path(out)
    rows = load_rows(out)
    points = spec.points()
    pending = [p for p in points if p.point_id not in rows]
    bar = Progress(len(points), len(points) - len(pending), progress)
    bar.show()
    started = time.perf_counter()
    lost: list[dict[str, Any]] = []
    futures: dict[Future, Point] = {}
    try:
        with RowWriter(out) as writer:
            futures = {executor.submit(evaluate, spec, p): p for p in pending}
            for future in as_completed(futures):
                point = futures.pop(future)
                try:
                    row = future.result()
                except Exception as exc:
                    lost.append({"point_id": point.point_id, "params": point.params,
                                 "error": f"{type(exc).__name__}: {exc}"})  # fmt: skip
                    bar.update(lost=True)
                    continue
                row = json.loads(canonical(row))  # as a re-run will read it back
                writer.write(row)
                rows.setdefault(row["point_id"], row)
                bar.update(failed=row["status"] != "ok")
    finally:
        for future in futures:
            future.cancel()
        table = write_table(out, spec.names, points, rows)
    elapsed = time.perf_counter() - started
    computed = len(pending) - len(lost)
    present = [rows[p.point_id] for p in points if p.point_id in rows]
    return {
        "points": len(points),
        "computed": computed,
        "skipped": len(points) - len(pending),
        "failed": sum(r["status"] != "ok" for r in present),
        "lost": len(lost),
        "lost_errors": lost[:MAX_LOST_ERRORS],
        "complete": len(present) == len(points),
        "elapsed_s": elapsed,
        "points_per_second": computed / elapsed if computed and elapsed > 0 else None,
        "rows_jsonl": str(out / ROWS_FILE),
        "table_csv": str(table),
    }
