"""Smoke test of the region benchmark (timings are reported, never asserted)."""

from __future__ import annotations

import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.bench.regions import TARGETS, bench_regions, format_regions_table


def test_bench_reports_both_tiers_and_formats() -> None:
    result = bench_regions(default_config().controller, disturbance="disc")
    assert result["targets"] == TARGETS
    assert result["certified_seconds"] >= result["optimised_seconds"] > 0
    assert result["certified"]["boxes_evaluated"] > 0
    assert result["certified"]["ultimate_bound"] < result["certified"]["roa_level"]
    table = format_regions_table(result)
    assert "certified tier" in table and "optimised tier" in table
    assert result["kernel"] in ("compiled", "numpy") and f"engine: {result['kernel']};" in table


def test_the_numpy_path_gives_the_same_levels() -> None:
    fast = bench_regions(default_config().controller, disturbance="disc")
    numpy = bench_regions(default_config().controller, disturbance="disc", kernel="numpy")
    assert numpy["kernel"] == "numpy"
    assert numpy["lambda"] == fast["lambda"]
    for tier in ("optimised", "certified"):
        for level in ("ultimate_bound", "roa_level"):
            assert numpy[tier][level] == pytest.approx(fast[tier][level], rel=1e-9, abs=1e-12)
