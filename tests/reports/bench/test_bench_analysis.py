"""Tests of fuzzytrack.reports.bench.check_gains (the structure of its results; no timings
asserted)."""

from __future__ import annotations

from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.bench.check_gains import bench_stages, format_bench

STAGES = {
    "surface",
    "zero_slope",
    "sector",
    "continuity",
    "fit",
    "gain_bounds",
    "vdot_maps",
    "local",
}


def test_bench_stages_reports_every_stage():
    result = bench_stages(default_config(), grid=(21, 37))
    assert set(result["stages"]) == STAGES
    assert all(t["wall"] >= 0 and t["cpu"] >= 0 for t in result["stages"].values())
    assert result["evaluations"] == 21 * 37
    assert result["total"]["wall"] >= result["stages"]["surface"]["wall"]
    command = {"min_seconds": 7.5, "target_seconds": 10.0, "under_target": True}
    text = format_bench({"stages": result, "command": command, "cpu_count": 2})
    assert "end to end: 7.50 s (target < 10 s: met)" in text
    assert all(name in text for name in STAGES)
