"""Smoke test of the region benchmark (timings are reported, never asserted)."""

from __future__ import annotations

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
