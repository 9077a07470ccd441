"""Conformance: FuzzyLite's examples in ``../shared/conformance`` reproduce their ``.fld``.

Each ``X.fis`` comes with ``X.fld``, the outputs FuzzyLite computed on a grid of
inputs with its default resolution of 200 midpoints.  Required:

* ``resolution=200``: within ``1e-6`` of the output range;
* the default exact/quadrature mode: within ``1e-3`` of the output range;
* rows without output (``nan``) must be ``nan`` here too, and only those.

Beyond that: the ``.fld`` inputs are printed with 9 decimals, but FuzzyLite used
the unrounded grid; evaluated there, ``resolution=200`` reproduces every printed
digit of every output.

The shared folder sits beside the clone (``<clone>/../shared``) or at
``$FUZZYTRACK_SHARED``; without it these tests skip.
"""

from __future__ import annotations

import fuzzytrack.reports.cli.main as cli
import numpy as np
import pytest
from fuzzy_reference import read_fld, shared_dir
from fuzzytrack.controller.fis import read_fis
from fuzzytrack.reports.cli.fis_eval import format_value

SHARED = shared_dir()
FILES = sorted((SHARED / "conformance").glob("*.fis")) if SHARED else []
SKIP = "shared conformance data not found: clone beside ../shared or set FUZZYTRACK_SHARED"


def cases():
    if not FILES:
        return [pytest.param(None, marks=pytest.mark.skip(reason=SKIP), id="no-shared-data")]
    return [pytest.param(path, id=path.stem) for path in FILES]


def load(path):
    fis = read_fis(path)
    header, data = read_fld(path.with_suffix(".fld"))
    assert header == [*fis.input_names, *fis.output_names]
    n = len(fis.inputs)
    return fis, data[:, :n], data[:, n:]


def test_every_example_has_its_reference() -> None:
    if not FILES:
        pytest.skip(SKIP)
    assert len(FILES) >= 5
    for path in FILES:
        assert path.with_suffix(".fld").is_file(), path


@pytest.mark.parametrize("path", cases())
@pytest.mark.parametrize(("mode", "tolerance"), [({"resolution": 200}, 1e-6), ({}, 1e-3)])
def test_reproduces_fld(path, mode: dict, tolerance: float) -> None:
    fis, x, expected = load(path)
    got = fis.evaluate(x, **mode)
    span = np.array([v.hi - v.lo for v in fis.outputs])
    np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
    error = np.where(np.isnan(expected), 0.0, np.abs(got - expected)) / span
    assert error.max() <= tolerance, (path.stem, mode, error.max())


@pytest.mark.parametrize("path", cases())
def test_inputs_lie_inside_their_ranges(path) -> None:
    """FuzzyLite does not clip inputs; MATLAB and fis-eval's default do.  For these
    files it does not matter: every input is inside its range, where clip and
    extrapolate agree (checked bitwise)."""
    fis, x, _ = load(path)
    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    assert np.all((x >= lo) & (x <= hi))
    np.testing.assert_array_equal(
        fis.evaluate(x, resolution=200),
        fis.evaluate(x, resolution=200, out_of_range="extrapolate"),
    )


@pytest.mark.parametrize("path", cases())
def test_fis_eval_command_reproduces_fld(path, monkeypatch, capsys, tmp_path) -> None:
    """``fuzzytrack fis-eval X.fis X.fld --resolution 200`` gives the .fld back."""
    monkeypatch.setattr(cli, "COMMAND_MODULES", ("fuzzytrack.reports.cli.fis_eval",))
    fld = path.with_suffix(".fld")
    out = tmp_path / "out.fld"
    assert (
        cli.main(["fis-eval", str(path), str(fld), "--resolution", "200", "--out", str(out)]) == 0
    )
    assert capsys.readouterr().out == ""
    fis, _, expected = load(path)
    header, data = read_fld(out)
    assert header == [*fis.input_names, *fis.output_names]
    n = len(fis.inputs)
    # The input columns are written back exactly as the reference has them.
    ref_lines = [line.split()[:n] for line in fld.read_text().splitlines()[1:] if line.strip()]
    out_lines = [line.split()[:n] for line in out.read_text().splitlines()[1:]]
    assert out_lines == ref_lines
    span = np.array([v.hi - v.lo for v in fis.outputs])
    np.testing.assert_array_equal(np.isnan(data[:, n:]), np.isnan(expected))
    err = np.where(np.isnan(expected), 0.0, np.abs(data[:, n:] - expected)) / span
    assert err.max() <= 1e-6


@pytest.mark.parametrize("path", cases())
def test_resolution_200_reproduces_every_printed_digit(path) -> None:
    """With the unrounded input grid, resolution=200 gives FuzzyLite's text exactly.

    The .fld inputs are a grid ``lo + i (hi - lo) / (k - 1)`` printed with 9 decimals;
    FuzzyLite evaluated the unrounded values.  The grid is rebuilt (and checked to
    print as the file does), then every output must print identically.
    """
    fis, x, _ = load(path)
    n = len(fis.inputs)
    grid = np.empty_like(x)
    for j, var in enumerate(fis.inputs):
        k = np.unique(x[:, j]).size
        index = np.rint((x[:, j] - var.lo) / (var.hi - var.lo) * (k - 1))
        grid[:, j] = var.lo + index * (var.hi - var.lo) / (k - 1)
    lines = [ln.split() for ln in path.with_suffix(".fld").read_text().splitlines()[1:] if ln]
    assert [[format_value(v) for v in row] for row in grid] == [ln[:n] for ln in lines]
    out = fis.evaluate(grid, resolution=200)
    assert [[format_value(v) for v in row] for row in out] == [ln[n:] for ln in lines]
