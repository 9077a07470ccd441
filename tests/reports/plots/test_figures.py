"""fuzzytrack.reports.plots.figures: one PNG writer, its resolution policy and the quick
report's."""

from __future__ import annotations

import struct

import matplotlib.pyplot as plt
from fuzzytrack.reports.plots import figures


def _png_width(path) -> int:
    header = path.read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">I", header[16:20])[0]


def _figure():
    fig, ax = plt.subplots(figsize=(5.0, 3.0))
    ax.plot([0, 1], [1, 0])
    return fig


def test_quick_resolution_applies_inside_the_block_only(tmp_path):
    full = figures.save_figure(_figure(), tmp_path / "full.png")
    with figures.quick_resolution() as dpi:
        assert dpi == figures.QUICK_DPI == figures.resolution()
        quick = figures.save_figure(_figure(), tmp_path / "quick.png")
    again = figures.save_figure(_figure(), tmp_path / "again.png")
    assert figures.resolution() == figures.DPI
    assert _png_width(full) == round(5.0 * figures.DPI) == _png_width(again)
    assert _png_width(quick) == round(5.0 * figures.QUICK_DPI)


def test_quick_resolution_off_keeps_the_full_resolution(tmp_path):
    with figures.quick_resolution(False):
        path = figures.save_figure(_figure(), tmp_path / "full.png")
    assert _png_width(path) == round(5.0 * figures.DPI)


def test_save_figure_closes_the_figure_and_crop_trims(tmp_path):
    fig = _figure()
    figures.save_figure(fig, tmp_path / "a.png")
    assert not plt.fignum_exists(fig.number)
    cropped = figures.save_figure(_figure(), tmp_path / "b.png", crop=True)
    assert _png_width(cropped) < round(5.0 * figures.DPI)
