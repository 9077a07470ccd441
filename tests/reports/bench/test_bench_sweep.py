"""Smoke tests of the sweep benchmark's set-up (the benchmark itself is not a test)."""

from __future__ import annotations

import json

from fuzzytrack.analysis.sweeps.spec import canonical
from fuzzytrack.reports.bench.sweep import bench_spec, noop_point


def test_the_benchmark_sweep_has_the_stated_points_and_starts():
    spec = bench_spec(100, 100)
    assert spec.n_points == 100 and spec.swept == ("nu_T_ratio", "noise")
    assert (spec.simulate.starts, spec.simulate.engine, spec.simulate.scenario) == (
        100, "exact", "circle",
    )  # fmt: skip
    assert bench_spec(6, 4, duration=2.0).simulate.duration == 2.0


def test_a_noop_row_is_a_valid_row():
    spec = bench_spec(4, 1)
    point = spec.points()[0]
    row = noop_point(spec, point)
    assert json.loads(canonical(row)) == row
    assert (row["point_id"], row["status"]) == (point.point_id, "ok")
