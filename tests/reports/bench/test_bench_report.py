"""The report benchmark: medians against the targets, and its table (no real runs)."""

from __future__ import annotations

from fuzzytrack.reports.bench import report as br


def _fake_runs(monkeypatch, walls):
    runs = iter(walls)

    def fake(quick):
        wall = next(runs)
        return {
            "wall_s": wall,
            "inside_s": wall - 2.0,
            "steps_s": {"surface": 4.0, "surface.prepare": 6.0, "summary": 0.01},
            "workers_s": {"regions": 8.5},
        }

    monkeypatch.setattr(br, "time_report", fake)


def test_median_decides_the_verdict_and_the_table_names_it(monkeypatch):
    _fake_runs(monkeypatch, [14.0, 30.0, 13.0, 70.0])
    result = br.bench_report(quick_repeats=3, full_repeats=1)
    quick, full = result["runs"]
    assert quick["walls_s"] == [14.0, 30.0, 13.0] and quick["median_s"] == 14.0
    assert quick["under_target"] and not full["under_target"]
    assert quick["median_run"]["wall_s"] == 14.0
    table = br.format_report_table(result)
    assert "quick  median   14.0 s (under the 15 s target)" in table
    assert "full   median   70.0 s (OVER the 60 s target)" in table
    assert "surface.prepare 6.0 s" in table and "summary" not in table
    assert "in worker processes: regions 8.5 s" in table
