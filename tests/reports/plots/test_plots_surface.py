"""Tests of fuzzytrack.reports.plots.surface: the figures are written, atomically."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.output import atomic_write
from fuzzytrack.reports.plots import surface as ps

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def surface():
    ctl = default_config().controller
    return sample_surface(ctl, *default_grid(ctl, 21, 37))


def is_png(path) -> bool:
    return path.read_bytes()[:8] == PNG


def test_surface_plots(tmp_path, surface):
    a = ps.plot_surface_3d(surface, tmp_path / "s3d.png", "title")
    b = ps.plot_surface_map(surface, tmp_path / "map.png", "title", 2.0)
    assert is_png(a) and is_png(b)
    # each PNG has its SVG copy, and no temporary files are left
    assert sorted(os.listdir(tmp_path)) == ["map.png", "map.svg", "s3d.png", "s3d.svg"]


def test_gain_and_vdot_maps_on_uniform_and_irregular_grids(tmp_path, surface):
    k = surface.omega / np.where(surface.phi == 0, 1.0, surface.phi)
    flagged = k <= 0
    ps.plot_gain_map(surface.d, surface.phi, k, flagged, 0.0, tmp_path / "k.png", "k", 2.0)
    d = np.array([0.5, 1.0, 3.0, 7.0])  # not uniform: drawn with pcolormesh
    phi = np.array([-2.0, -0.1, 0.3, 2.5])
    v = np.outer(d - 2.0, phi)
    ps.plot_vdot_sign(d, phi, v, np.full_like(v, 0.1), tmp_path / "v.png", "v", 2.0, "W")
    ps.plot_required_gain(
        d, {"a": d}, {"b": 1 / d}, tmp_path / "r.png", "r", 2.0, band=(1.5, 2.5), band_label="x"
    )
    assert all(is_png(tmp_path / f) for f in ("k.png", "v.png", "r.png"))


def test_atomic_write_keeps_nothing_on_failure(tmp_path):
    target = tmp_path / "out" / "file.bin"

    def fail(tmp):
        tmp.write_bytes(b"partial")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(target, fail)
    assert not target.exists() and os.listdir(target.parent) == []
    atomic_write(target, lambda tmp: tmp.write_bytes(b"whole"))
    assert target.read_bytes() == b"whole"
    assert stat.S_IMODE(target.stat().st_mode) & 0o044  # readable by others, not mkstemp's 600
