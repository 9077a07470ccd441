"""Tests of running a sweep: local processes, a Dask LocalCluster, resume, failures, progress."""

from __future__ import annotations

import csv
import json
import logging
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from fuzzytrack.analysis.sweeps.runner import Progress, open_executor, run_points
from fuzzytrack.analysis.sweeps.spec import load_spec
from fuzzytrack.analysis.sweeps.store import ROWS_FILE, TABLE_FILE, SweepError, load_rows
from fuzzytrack.analysis.sweeps.tasks import evaluate_point
from toml_text import sweep_spec

SPEC = sweep_spec(
    5,
    {"nu_T_ratio": [0.3, 0.7], "noise": [0.0, 0.3]},
    {"scenario": "circle", "starts": 2, "duration": 6.0},
)

#: The interrupted sweep: run in a subprocess with one worker, killed after its first rows.
SUBPROCESS = """
import sys
from pathlib import Path
from fuzzytrack.analysis.sweeps.runner import open_executor, run_points
from fuzzytrack.analysis.sweeps.spec import load_spec
with open_executor(None, 1) as executor:
    run_points(load_spec(sys.argv[1]), Path(sys.argv[2]), executor, progress=False)
"""


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("spec") / "tiny.toml"
    path.write_text(SPEC)
    return path


@pytest.fixture(scope="module")
def local_run(spec_file, tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("local")
    with open_executor(None, 2) as executor:
        summary = run_points(load_spec(spec_file), out, executor, progress=False)
    return out, summary


def lines(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / ROWS_FILE).read_text().splitlines()]


def test_local_processes_write_every_point_once(local_run, spec_file):
    out, summary = local_run
    spec = load_spec(spec_file)
    assert summary["points"] == summary["computed"] == 4
    assert (summary["skipped"], summary["failed"], summary["lost"]) == (0, 0, 0)
    assert summary["complete"] is True
    ids = [row["point_id"] for row in lines(out)]
    assert sorted(ids) == sorted(p.point_id for p in spec.points())
    table = (out / TABLE_FILE).read_text().splitlines()
    assert len(table) == 1 + 4
    assert [line.split(",")[0] for line in table[1:]] == ["0", "1", "2", "3"]  # grid order


def test_a_point_rerun_alone_gives_the_same_row(local_run, spec_file):
    out, _ = local_run
    spec = load_spec(spec_file)
    point = spec.points()[3]  # noise 0.3: the seed matters
    assert evaluate_point(spec, point) == load_rows(out)[point.point_id]


def test_a_rerun_skips_every_point_and_changes_nothing(local_run, spec_file):
    out, _ = local_run
    before = {name: (out / name).read_bytes() for name in (ROWS_FILE, TABLE_FILE)}
    with ThreadPoolExecutor(1) as executor:
        summary = run_points(load_spec(spec_file), out, executor, progress=False)
    assert (summary["computed"], summary["skipped"], summary["complete"]) == (0, 4, True)
    assert {name: (out / name).read_bytes() for name in before} == before


def test_a_dask_local_cluster_gives_rows_identical_to_local_processes(
    local_run, spec_file, tmp_path
):
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed is not installed (pip install 'fuzzytrack[sweep]')"
    )
    out = tmp_path / "dask"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=None, silence_logs=logging.ERROR,
    ) as cluster:  # fmt: skip
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        with open_executor(cluster.scheduler_address) as executor:
            summary = run_points(load_spec(spec_file), out, executor, progress=False)
    assert (summary["computed"], summary["lost"], summary["complete"]) == (4, 0, True)
    local_out, _ = local_run
    assert load_rows(out) == load_rows(local_out)
    assert (out / TABLE_FILE).read_bytes() == (local_out / TABLE_FILE).read_bytes()


def test_a_killed_sweep_resumes_to_the_same_table_with_nothing_counted_twice(
    local_run, spec_file, tmp_path
):
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-c", SUBPROCESS, str(spec_file), str(out)], start_new_session=True
    )
    try:
        rows_file = out / ROWS_FILE
        while proc.poll() is None and not (rows_file.exists() and rows_file.read_text()):
            time.sleep(0.02)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    done = len(lines(out))
    assert 1 <= done < 4, "the subprocess was not interrupted mid-sweep"
    with (out / ROWS_FILE).open("a") as f:
        f.write('{"point_id": "torn", "par')  # a row cut short by the kill
    with open_executor(None, 2) as executor:
        summary = run_points(load_spec(spec_file), out, executor, progress=False)
    assert (summary["skipped"], summary["computed"]) == (done, 4 - done)
    ids = [row["point_id"] for row in lines(out)]
    assert len(ids) == len(set(ids)) == 4
    local_out, _ = local_run
    assert load_rows(out) == load_rows(local_out)
    assert (out / TABLE_FILE).read_bytes() == (local_out / TABLE_FILE).read_bytes()


def test_a_failing_point_records_its_error_and_the_sweep_goes_on(tmp_path):
    spec_file = tmp_path / "failing.toml"
    spec_file.write_text(
        SPEC.replace("noise = [0.0, 0.3]", '"fuzzy.inputs.d.terms.middle.params[1]" = [2.0, 9.0]')
    )
    with ThreadPoolExecutor(2) as executor:
        summary = run_points(load_spec(spec_file), tmp_path / "out", executor, progress=False)
    assert (summary["computed"], summary["failed"], summary["complete"]) == (4, 2, True)
    rows = lines(tmp_path / "out")
    bad = [r for r in rows if r["params"]["fuzzy.inputs.d.terms.middle.params[1]"] == 9.0]
    good = [r for r in rows if r["params"]["fuzzy.inputs.d.terms.middle.params[1]"] == 2.0]
    assert all(r["status"] == "error" and "ConfigError" in r["error"] for r in bad)
    assert all(r["status"] == "ok" and r["simulate"]["n_runs"] == 2 for r in good)
    with (tmp_path / "out" / TABLE_FILE).open() as f:
        table = list(csv.DictReader(f))
    assert [t["status"] for t in table] == ["ok", "error", "ok", "error"]
    assert all(t["error"].startswith("config: ConfigError: ") for t in table[1::2])


def fail_on_second_point(spec, point):
    """An evaluate function whose task dies for one point (an executor-side failure)."""
    if point.index == 1:
        raise RuntimeError("worker lost")
    return evaluate_point(spec, point)


def test_executor_failures_are_lost_not_recorded_and_the_next_run_computes_them(
    spec_file, tmp_path
):
    spec = load_spec(spec_file)
    with ThreadPoolExecutor(2) as executor:
        summary = run_points(
            spec, tmp_path, executor, evaluate=fail_on_second_point, progress=False
        )
    assert (summary["computed"], summary["lost"], summary["complete"]) == (3, 1, False)
    assert summary["lost_errors"][0]["error"] == "RuntimeError: worker lost"
    assert spec.points()[1].point_id not in load_rows(tmp_path)
    with ThreadPoolExecutor(2) as executor:
        again = run_points(spec, tmp_path, executor, progress=False)
    assert (again["computed"], again["skipped"], again["complete"]) == (1, 3, True)


def test_a_damaged_rows_file_is_refused(spec_file, tmp_path):
    (tmp_path / ROWS_FILE).write_text("not json\n")
    with (
        ThreadPoolExecutor(1) as executor,
        pytest.raises(SweepError, match=r"rows.jsonl:1: not a JSON row"),
    ):
        run_points(load_spec(spec_file), tmp_path, executor, progress=False)


def test_progress_counts_points_failures_and_gives_an_eta(capsys):
    reports = []
    bar = Progress(total=10, done=4, report=lambda f, m: reports.append((f, m)))
    assert bar.line().startswith("sweep: 4/10 points (40 %), 0 points/s, ETA ?")
    bar.update()
    bar.update(failed=True)
    bar.update(lost=True)
    assert len(reports) == 3
    assert bar.line().startswith("sweep: 6/10 points (60 %), 1 failed, 1 lost, ")
    fraction, message = reports[-1]
    assert fraction == pytest.approx(0.7)  # 6 with a row, 1 lost
    assert message.startswith("6/10 points, 1 failed, 1 lost, ") and "ETA 0:" in message
    assert capsys.readouterr() == ("", "")  # the runner prints nothing itself


def test_open_executor_rejects_bad_options():
    with pytest.raises(SweepError, match=r"--workers must be >= 1"), open_executor(None, 0):
        pass
    with (
        pytest.raises(SweepError, match=r"--workers applies to local processes"),
        open_executor("tcp://127.0.0.1:1", 2),
    ):
        pass


def test_more_workers_than_the_limit_are_refused_before_any_process_starts():
    from fuzzytrack.analysis.sweeps.runner import WORKERS_PER_CPU, default_workers

    n = WORKERS_PER_CPU * default_workers() + 1
    with pytest.raises(SweepError, match=rf"--workers {n} is more than"), open_executor(None, n):
        pass


def _thread_error(filename: str, exc_type: type[BaseException]):
    """``threading.excepthook`` arguments of ``exc_type`` raised in ``terminate_broken``."""
    import threading

    code = compile("def terminate_broken(e):\n    raise e('x')\n", filename, "exec")
    space: dict = {}
    exec(code, space)
    try:
        space["terminate_broken"](exc_type)
    except BaseException as exc:
        return threading.ExceptHookArgs((type(exc), exc, exc.__traceback__, None))
    raise AssertionError("not raised")


def test_only_the_pools_known_error_on_stopping_is_kept_quiet():
    from concurrent.futures import InvalidStateError

    from fuzzytrack.analysis.sweeps.runner import _quiet_broken_pool

    pool_file = os.path.join("lib", "python3.11", "concurrent", "futures", "process.py")
    reported = []
    _quiet_broken_pool(reported.append, _thread_error(pool_file, InvalidStateError))
    assert reported == []
    for args in (
        _thread_error(pool_file, RuntimeError),
        _thread_error(os.path.join("elsewhere", "process.py"), InvalidStateError),
    ):
        _quiet_broken_pool(reported.append, args)
    assert [a.exc_type for a in reported] == [RuntimeError, InvalidStateError]
