"""Tests of fuzzytrack.reports.stability.assembly.settings: the quick and the full report."""

from __future__ import annotations

from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.surface.pipeline import DEFAULT_GRID
from fuzzytrack.reports.stability.assembly.settings import ReportSettings


def test_quick_is_coarser_than_full_in_every_respect():
    quick, full = ReportSettings.quick(), ReportSettings.full()
    assert (quick.name, full.name) == ("quick", "full")
    assert full.gains_grid == DEFAULT_GRID  # the check-gains command's grid
    assert all(q < f for q, f in zip(quick.gains_grid, full.gains_grid, strict=True))
    assert quick.starts < full.starts and len(quick.noise_levels) < len(full.noise_levels)
    assert quick.plotted is not None and full.plotted is None
    assert max(quick.noise_levels) == max(full.noise_levels) == 0.5
    assert quick.lam == full.lam


def test_the_region_settings_are_the_region_analysis_own():
    assert ReportSettings.quick(seed=3).region == RegionSettings.quick(seed=3)
    assert ReportSettings.full().region == RegionSettings.full()
    assert ReportSettings.of(True) == ReportSettings.quick()
    assert ReportSettings.of(False, 5) == ReportSettings.full(5)
