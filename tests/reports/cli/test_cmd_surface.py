"""Tests of ``fuzzytrack surface``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from fis_text import fis_text
from fuzzytrack.analysis.limits import MAX_GRID_NODES
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.cli.main import main

TWO_INPUT_FIS = fis_text(
    "tiny",
    [
        ("d", "1 10", ("'any':'trapmf',[1 1 10 10]",)),
        ("phi", "-180 180", ("'R':'trimf',[-180 -180 180]", "'L':'trimf',[-180 180 180]")),
    ],
    [("steer", "-45 45", ("'r':'trimf',[-30 -15 0]", "'l':'trimf',[0 15 30]"))],
    ["1 1, 1 (1) : 1", "1 2, 2 (1) : 1"],
)


def assert_lists_the_svg_copies(files: dict[str, str]) -> None:
    """``files`` (a document's) lists the SVG copy of each PNG figure, and they exist."""
    pngs = [Path(f) for f in files.values() if f.endswith(".png")]
    svgs = {Path(f) for f in files.values() if f.endswith(".svg")}
    assert pngs and svgs == {p.with_suffix(".svg") for p in pngs}
    assert all(f.stat().st_size > 0 for f in svgs)


def test_surface_json_files_and_grid(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["surface", "--out", str(out), "--grid", "11", "13", "--json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)  # stdout is exactly one JSON document
    assert "sampling" in captured.err
    assert doc["grid"]["nd"] == 11 and doc["grid"]["nphi"] == 13
    assert list(doc)[:4] == ["command", "version", "config_hash", "files"]
    assert doc["command"] == "surface" and doc["config_hash"] == default_config().hash()
    for key in ("surface_3d", "surface_map", "grid", "json"):
        assert (tmp_path / "s" / doc["files"][key].split("/")[-1]).exists()
    assert_lists_the_svg_copies(doc["files"])
    assert {Path(doc["files"][f"{key}_svg"]).name for key in ("surface_3d", "surface_map")} == {
        "surface_3d.svg",
        "surface_map.svg",
    }
    data = np.load(out / "surface.npz")
    ctl = default_config().controller
    s = sample_surface(ctl, *default_grid(ctl, 11, 13))
    np.testing.assert_array_equal(data["omega"], s.omega)
    np.testing.assert_array_equal(data["phi"], s.phi)
    assert str(data["config_hash"]) == default_config().hash() == doc["config_hash"]
    assert doc["omega_max"] == float(s.omega.max())
    assert json.loads((out / "surface.json").read_text()) == doc


def test_surface_of_a_user_fis_and_text_output(tmp_path, capsys):
    fis = tmp_path / "tiny.fis"
    fis.write_text(TWO_INPUT_FIS)
    out = tmp_path / "out"
    assert main(["surface", "--fis", str(fis), "--out", str(out), "--grid", "5", "9"]) == 0
    text = capsys.readouterr().out
    assert "Omega_F of 'tiny' on 5 x 9 nodes" in text
    assert np.load(out / "surface.npz")["d"][0] == 1.0  # the .fis's range


def test_bad_grid_and_bad_fis_are_clear_errors(tmp_path, capsys):
    assert main(["surface", "--grid", "1", "9", "--out", str(tmp_path)]) == 2
    assert "--grid 1 9: ND and NPHI must both be at least 2" in capsys.readouterr().err
    fis = tmp_path / "one.fis"
    fis.write_text(
        TWO_INPUT_FIS.replace("NumInputs=2", "NumInputs=1").replace(
            "[Input2]\nName='phi'", "[Unused]\nName='phi'"
        )
    )
    assert main(["surface", "--fis", str(fis), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "error:" in err and "Traceback" not in err


def test_unwritable_out_is_a_clear_error(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["surface", "--out", str(blocker / "sub"), "--grid", "3", "3"]) == 2
    assert "--out" in capsys.readouterr().err


@pytest.mark.parametrize("grid", [("1000000", "1000000"), ("1000000000000", "2")])
def test_a_grid_over_the_node_limit_is_refused_before_it_is_sampled(tmp_path, capsys, grid):
    out = tmp_path / "out"
    assert main(["surface", "--grid", *grid, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--grid {grid[0]} {grid[1]}: {grid[0]} x {grid[1]} = " in err
    assert f"more than the limit of {MAX_GRID_NODES}" in err
    assert "Traceback" not in err and not out.exists()
