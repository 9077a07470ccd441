"""fuzzytrack.reports.plots.figures: one PNG writer (with its SVG copy), its resolution policy
and the quick report's."""

from __future__ import annotations

import json
import struct
import xml.etree.ElementTree as ET

import matplotlib.pyplot as plt
import numpy as np
from fuzzytrack.controller.outfiles import MANIFEST, claim_folder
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
    # a quick look writes PNGs only; the SVG copies come back after the block
    assert figures.svg_file(full).is_file() and figures.svg_file(again).is_file()
    assert not figures.svg_file(quick).exists()


def test_quick_resolution_off_keeps_the_full_resolution(tmp_path):
    with figures.quick_resolution(False):
        path = figures.save_figure(_figure(), tmp_path / "full.png")
    assert _png_width(path) == round(5.0 * figures.DPI)
    assert figures.svg_file(path).is_file()


def test_save_figure_closes_the_figure_and_crop_trims(tmp_path):
    fig = _figure()
    figures.save_figure(fig, tmp_path / "a.png")
    assert not plt.fignum_exists(fig.number)
    cropped = figures.save_figure(_figure(), tmp_path / "b.png", crop=True)
    assert _png_width(cropped) < round(5.0 * figures.DPI)


def _svg_images(path) -> list:
    """The ``<image>`` elements of an SVG (its rasterized parts)."""
    return [e for e in ET.parse(path).iter() if e.tag.endswith("}image")]


def test_every_png_gets_an_svg_copy_beside_it_registered_as_the_png(tmp_path):
    folder = claim_folder(tmp_path / "out", "surface")
    png = figures.save_figure(_figure(), folder / "line.png")
    svg = figures.svg_file(png)
    assert svg == folder / "line.svg"
    assert ET.parse(svg).getroot().tag.endswith("svg")
    assert _svg_images(svg) == []  # a line stays vector
    manifest = json.loads((folder / MANIFEST).read_text())
    assert manifest["files"] == {"line.png": "surface", "line.svg": "surface"}


def test_dense_artists_are_rasterized_in_the_svg_and_lines_stay_vector(tmp_path):
    fig, (ax, ax3) = plt.subplots(1, 2, figsize=(6.0, 3.0))
    ax.pcolormesh(np.arange(301), np.arange(201), np.random.default_rng(0).random((200, 300)))
    (line,) = ax.plot([0, 300], [0, 200], color="k")
    ax3.remove()
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    x, y = np.meshgrid(np.linspace(0, 1, 60), np.linspace(0, 1, 60))
    surface = ax3.plot_surface(x, y, x * y, rcount=60, ccount=60)
    assert figures.rasterize_dense(fig) == 2
    assert surface.get_rasterized() and not line.get_rasterized()
    png = figures.save_figure(fig, tmp_path / "dense.png")
    svg = figures.svg_file(png)
    assert len(_svg_images(svg)) == 2
    assert svg.stat().st_size < 300_000  # 60 000 mesh cells and 3 600 facets as vectors: MBs
