"""FuzzyLite's own Takagi-Sugeno examples reproduce their ``.fld`` outputs, digit for digit.

Debian's ``fuzzylite`` package ships examples with the outputs FuzzyLite computed
(``/usr/share/doc/fuzzylite/examples/takagi-sugeno``), among them systems of
Octave's fuzzy-logic-toolkit (MATLAB-compatible).  They are read where the
package installs them (not copied here); without the package these tests skip.
As in ``test_conformance``: the ``.fld`` inputs are a grid printed with 9
decimals, FuzzyLite evaluated the unrounded grid, so the grid is rebuilt (and
checked to print as the file does) and every output must print identically.
The examples fuzzytrack does not support must say why.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fuzzy_reference import read_fld
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.fis import read_fis
from fuzzytrack.controller.sugeno import Sugeno
from fuzzytrack.reports.cli.fis_eval import format_value

EXAMPLES = Path("/usr/share/doc/fuzzylite/examples/takagi-sugeno")
SKIP = f"FuzzyLite's examples are not installed at {EXAMPLES} (Debian package: fuzzylite)"
SUPPORTED = [
    "SimpleDimmer",
    "octave/cubic_approximator",
    "octave/heart_disease_risk",
    "octave/linear_tip_calculator",
]
#: Example, and what the refusal must say.
UNSUPPORTED = [
    ("approximation", "'function' is not a Sugeno output function"),
    ("ObstacleAvoidance", "unknown membership function 'rampmf'"),
    ("octave/sugeno_tip_calculator", "rule term indices must be whole numbers, got '1.300'"),
]


def example(name: str) -> Path:
    path = EXAMPLES / f"{name}.fis"
    if not path.is_file():
        pytest.skip(SKIP)
    return path


def unrounded_grid(fis: Sugeno, x: np.ndarray) -> np.ndarray:
    """The grid ``lo + i (hi - lo) / (k - 1)`` whose 9-decimal print is ``x``."""
    grid = np.empty_like(x)
    for j, var in enumerate(fis.inputs):
        k = np.unique(x[:, j]).size
        index = np.rint((x[:, j] - var.lo) / (var.hi - var.lo) * (k - 1))
        grid[:, j] = var.lo + index * (var.hi - var.lo) / (k - 1)
    return grid


@pytest.mark.parametrize("name", SUPPORTED)
@pytest.mark.parametrize("mode", [{"resolution": 200}, {}], ids=["resolution", "exact"])
def test_every_printed_digit_is_reproduced(name, mode) -> None:
    path = example(name)
    fis = read_fis(path)
    assert isinstance(fis, Sugeno)
    header, data = read_fld(path.with_suffix(".fld"))
    assert header == [*fis.input_names, *fis.output_names]
    n = len(fis.inputs)
    grid = unrounded_grid(fis, data[:, :n])
    lines = [ln.split() for ln in path.with_suffix(".fld").read_text().splitlines()[1:] if ln]
    assert len(lines) >= 1000
    assert [[format_value(v) for v in row] for row in grid] == [ln[:n] for ln in lines]
    out = fis.evaluate(grid, **mode)
    assert [[format_value(v) for v in row] for row in out] == [ln[n:] for ln in lines]


def test_a_first_order_example_is_among_them() -> None:
    fis = read_fis(example("octave/cubic_approximator"))
    assert fis.order == 1


@pytest.mark.parametrize(("name", "reason"), UNSUPPORTED)
def test_unsupported_examples_say_why(name, reason) -> None:
    with pytest.raises(FisError, match=reason):
        read_fis(example(name))
