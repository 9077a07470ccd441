"""Tests of fuzzytrack.reports.bench.engine and ``fuzzytrack bench``: tiny runs, no timings
asserted."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import shutil

import fuzzytrack.reports.bench.engine as bench
import numpy as np
import pytest
from fuzzytrack.analysis.limits import MAX_GRID_NODES, MAX_ROBOT_STEPS
from fuzzytrack.controller import kernel
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.fis import parse_fis
from fuzzytrack.reports.bench.engine import (
    ENGINES,
    KERNEL_TARGET,
    bench_engine,
    best_time,
    deviation,
    format_engine_table,
    grid_inputs,
    kernel_target,
    parse_cli_benchmark,
)
from fuzzytrack.reports.cli.main import main


def test_grid_is_the_issues_41_by_73_over_both_ranges():
    fis = default_config().fis
    x = grid_inputs(fis)
    assert x.shape == (41 * 73, 2)
    assert (x[0] == [0, -180]).all() and (x[-1] == [20, 180]).all()
    assert x[1, 0] == 0 and x[1, 1] == -175 and x[73, 0] == 0.5  # phi runs fastest
    with pytest.raises(FisError, match="at least 2"):
        grid_inputs(fis, (1, 5))


def test_grid_needs_two_inputs():
    text = (
        "[System]\nNumInputs=1\nNumOutputs=1\nNumRules=1\n[Input1]\nName='a'\nRange=[0 1]\n"
        "NumMFs=1\nMF1='m':'trimf',[0 0 1]\n[Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\n"
        "MF1='n':'trimf',[0 1 1]\n[Rules]\n1, 1 (1) : 1\n"
    )
    with pytest.raises(FisError, match="2-input system, got 1"):
        grid_inputs(parse_fis(text))


class FakeClock:
    """perf_counter advancing by ``step`` seconds per call to the timed function."""

    def __init__(self, step: float):
        self.now, self.step, self.calls = 0.0, step, 0

    def perf_counter(self) -> float:
        return self.now

    def work(self) -> int:
        self.calls += 1
        self.now += self.step * (2 if self.calls == 1 else 1)  # the first run is slower
        return self.calls


def test_best_time_repeats_fast_functions_and_stops_slow_ones(monkeypatch):
    fast = FakeClock(0.01)
    monkeypatch.setattr(bench.time, "perf_counter", fast.perf_counter)
    best, runs, last = best_time(fast.work, repeats=3, budget=100.0, min_seconds=0.505)
    assert best == pytest.approx(0.01) and runs == last == 50  # 0.02 + 49 * 0.01 >= 0.505
    slow = FakeClock(4.0)
    monkeypatch.setattr(bench.time, "perf_counter", slow.perf_counter)
    best, runs, _ = best_time(slow.work, repeats=5, budget=10.0, min_seconds=0.5)
    assert best == pytest.approx(4.0) and runs == 2  # 8 + 4 > 10: stop
    once = FakeClock(50.0)
    monkeypatch.setattr(bench.time, "perf_counter", once.perf_counter)
    assert best_time(once.work, repeats=5, budget=10.0)[1] == 1


def test_deviation_ignores_nan_rows_but_counts_mismatches():
    ref = np.array([1.0, 2.0, np.nan, np.nan])
    out = deviation(np.array([1.5, 1.0, np.nan, 3.0]), ref, span=10.0)
    assert out == {"max_abs": 1.0, "max_rel_range": 0.1, "nan_mismatches": 1}


def test_parse_cli_benchmark_reads_the_per_run_times():
    # The body row of Debian's fuzzylite 6.0 without expected outputs in the .fld.
    text = (
        "library\tname\tinputs\toutputs\truns\tevaluations\tunits\tsum(t)\tmean(t)\tsd(t)"
        "\tt1\tt2\tt3\n"
        "fuzzylite 6.0\tpaper\t2\t1\t1\t21\t3\t2993\tnanoseconds\t371613446\t123871148.667"
        "\t7176400.491\t119287646\t120184242\t132141558\n"
    )
    assert parse_cli_benchmark(text, 3) == pytest.approx([0.119287646, 0.120184242, 0.132141558])
    with pytest.raises(FisError, match="cannot read the times"):
        parse_cli_benchmark("library\tname\nfuzzylite\tx\n", 3)


def tiny(**kwargs):
    kwargs.setdefault("fresh_process", False)
    return bench_engine(
        grid=(6, 9), resolution=200, repeats=1, min_seconds=0.0, skfuzzy_points=201, **kwargs
    )


def test_tiny_benchmark_reports_every_engine():
    result = tiny(fresh_process=True)
    rows = {r["engine"]: r for r in result["results"]}
    assert list(rows) == list(ENGINES)
    assert result["evaluations"] == 54 and result["output_range"] == [[-45.0, 45.0]]
    exact = rows["fuzzytrack-exact"]
    assert exact["ratio_to_exact"] == 1.0 and exact["deviation"]["max_abs"] == 0.0
    sampled = rows["fuzzytrack-sampled"]
    assert sampled["status"] == "ok" and sampled["resolution"] == 200
    compiled = rows["fuzzytrack-kernel"]
    assert compiled["status"] == ("ok" if kernel.AVAILABLE else "not installed"), compiled
    if kernel.AVAILABLE:
        assert compiled["deviation"]["max_rel_range"] <= 1e-12
        assert compiled["deviation"]["nan_mismatches"] == 0
        assert compiled["first_call"]["seconds"] > 0
        fresh = compiled["fresh_process"]
        assert fresh["import_seconds"] > 0 and fresh["first_call_seconds"] > 0
        # the fresh process finds what this one compiled or loaded in the cache
        assert fresh["cache_hits"] >= 1 and fresh["cache_misses"] == 0
    assert 0 < sampled["deviation"]["max_rel_range"] < 1e-4
    installed = {
        "pyfuzzylite": importlib.util.find_spec("fuzzylite") is not None,
        "scikit-fuzzy": importlib.util.find_spec("skfuzzy") is not None
        and importlib.util.find_spec("networkx") is not None,
        "fuzzylite-cli": shutil.which("fuzzylite") is not None,
    }
    for peer, present in installed.items():
        row = rows[peer]
        assert row["status"] == ("ok" if present else "not installed"), row
        if present:
            assert row["seconds_per_eval"] > 0 and row["runs"] >= 1
            assert row["deviation"]["nan_mismatches"] == 0
            assert row["deviation"]["max_rel_range"] < 1e-4
    if installed["pyfuzzylite"] and installed["fuzzylite-cli"]:
        # same midpoint rule, same resolution: same numbers as fuzzytrack's sampled mode
        gap = abs(rows["pyfuzzylite"]["deviation"]["max_abs"] - sampled["deviation"]["max_abs"])
        assert gap < 1e-9 * 90
        assert rows["fuzzylite-cli"]["deviation"] == pytest.approx(sampled["deviation"])


def test_missing_peers_are_reported_not_raised(monkeypatch):
    monkeypatch.setattr(bench, "_installed", lambda module: False)
    monkeypatch.setattr(bench.shutil, "which", lambda name: None)
    result = tiny(engines=("fuzzytrack-exact", "pyfuzzylite", "scikit-fuzzy", "fuzzylite-cli"))
    status = {r["engine"]: r["status"] for r in result["results"]}
    assert status == {
        "fuzzytrack-exact": "ok",
        "fuzzytrack-kernel": "ok" if kernel.AVAILABLE else "not installed",
        "pyfuzzylite": "not installed",
        "scikit-fuzzy": "not installed",
        "fuzzylite-cli": "not installed",
    }
    table = format_engine_table(result)
    assert "pyfuzzylite          not installed" in table
    assert "fuzzylite-cli        not installed" in table


def test_unknown_engine_is_an_error():
    with pytest.raises(FisError, match="unknown engine"):
        bench_engine(engines=("fuzzytrack-exact", "matlab"))


def test_table_lists_times_ratios_and_deviations():
    result = tiny(engines=("fuzzytrack-exact", "fuzzytrack-sampled"))
    table = format_engine_table(result)
    assert "6 x 9 grid = 54 evaluations" in table
    lines = {ln.split()[0]: ln.split() for ln in table.splitlines() if ln.startswith("fuzzytrack")}
    assert lines["fuzzytrack-exact"][1:2] == ["exact"] and lines["fuzzytrack-exact"][3] == "1.00"
    assert lines["fuzzytrack-sampled"][1] == "200"


def test_kernel_row_without_numba_says_not_installed(monkeypatch):
    monkeypatch.setattr(kernel, "AVAILABLE", False)
    monkeypatch.setattr(bench, "_installed", lambda module: False)
    result = tiny(engines=("fuzzytrack-exact",))
    row = {r["engine"]: r for r in result["results"]}["fuzzytrack-kernel"]
    assert row["status"] == "not installed" and "numba is not installed" in row["note"]
    assert result["kernel_target"] is None
    assert "fuzzytrack-kernel vs the C++ tool: not measured" in format_engine_table(result)


def test_kernel_row_for_an_unsupported_system():
    fis = dataclasses.replace(default_config().fis, defuzz_method="bisector")
    result = bench_engine(
        fis, grid=(3, 3), repeats=1, min_seconds=0.0, engines=(), fresh_process=False
    )
    row = {r["engine"]: r for r in result["results"]}["fuzzytrack-kernel"]
    expected = "unsupported" if kernel.AVAILABLE else "not installed"
    assert row["status"] == expected and "cannot evaluate" in row["note"]


def test_kernel_target_compares_with_the_cpp_tool_of_the_same_run():
    def row(engine, seconds):
        return {"engine": engine, "status": "ok", "seconds_per_eval": seconds}

    met = kernel_target([row("fuzzytrack-kernel", 1e-6), row("fuzzylite-cli", 30e-6)])
    assert met == {"speedup": pytest.approx(30.0), "target": KERNEL_TARGET, "met": True}
    missed = kernel_target([row("fuzzytrack-kernel", 2e-6), row("fuzzylite-cli", 30e-6)])
    assert missed["speedup"] == pytest.approx(15.0) and not missed["met"]
    assert kernel_target([row("fuzzytrack-kernel", 1e-6)]) is None
    result = tiny(engines=("fuzzytrack-exact",))
    result["kernel_target"] = missed
    assert "15.0x faster than the C++ tool" in format_engine_table(result)
    assert "target 20x NOT met" in format_engine_table(result)


def test_cli_json_is_one_document(capsys):
    status = main(
        [
            *("bench", "--only", "engine", "--peers", "none", "--grid", "5", "7"),
            *("--repeats", "1", "--min-seconds", "0", "--json"),
        ]
    )
    assert status == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["command"] == "bench" and list(doc["sections"]) == ["engine"]
    engines = [r["engine"] for r in doc["sections"]["engine"]["results"]]
    assert engines == ["fuzzytrack-exact", "fuzzytrack-kernel", "fuzzytrack-sampled"]


def test_cli_table_and_simulation_section(capsys):
    status = main(
        [
            *("bench", "--only", "engine,simulation", "--peers", "none", "--grid", "3", "3"),
            *(
                "--repeats",
                "1",
                "--min-seconds",
                "0",
                "--sim-starts",
                "4",
                "--sim-duration",
                "0.2",
            ),
        ]
    )
    assert status == 0
    out = capsys.readouterr().out
    assert "engine benchmark" in out and "simulation benchmark: 4 starts" in out
    assert "robot-steps/s" in out


def test_cli_rejects_unknown_sections_and_peers(capsys):
    for argv in (["bench", "--only", "engine,warp"], ["bench", "--peers", "matlab"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
    assert "unknown" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "named", "limit"),
    [
        (("--only", "simulation", "--sim-starts", str(10**11)), "--sim-starts", MAX_ROBOT_STEPS),
        (("--only", "simulation", "--sim-duration", "1e12"), "duration 1e+12 s", MAX_ROBOT_STEPS),
        (("--only", "engine", "--grid", "1000000", "1000000"), "--grid", MAX_GRID_NODES),
    ],
)
def test_cli_refuses_sizes_over_the_limits_before_any_section(capsys, argv, named, limit):
    assert main(["bench", *argv]) == 2
    err = capsys.readouterr().err
    assert named in err and f"more than the limit of {limit}" in err
    assert "Traceback" not in err and "fuzzytrack bench: engine ..." not in err
    assert "fuzzytrack bench: simulation ..." not in err
