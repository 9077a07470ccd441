"""Tests of fuzzytrack.reports.bench.simulation on a tiny batch (the real benchmark is not a
test)."""

from __future__ import annotations

from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.bench.simulation import bench_simulation


def test_tiny_benchmark_reports_rates_and_the_fast_path_error():
    out = bench_simulation(
        default_config().controller, n_starts=5, duration=0.5, d_step=1.0, phi_step_deg=10.0
    )
    assert out["robot_steps"] == 5 * 10
    for engine in ("exact", "lookup"):
        assert out[engine]["robot_steps_per_second"] > 0
    err = out["lookup_interpolation_error"]
    assert 0 < err["rms"] <= err["max_abs"]
    assert out["lookup_grid"] == [21, 37]
    assert out["lookup_vs_exact_final_distance"]["max"] < 0.1
