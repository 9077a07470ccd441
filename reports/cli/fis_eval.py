"""``fuzzytrack fis-eval``: evaluate a MATLAB ``.fis`` model (Mamdani or Sugeno) on a
table of inputs.

::

    fuzzytrack fis-eval MODEL.fis INPUTS [--out FILE] [--resolution R]
                        [--out-of-range {clip,extrapolate,error}] [--json]

``INPUTS`` is a whitespace-separated table whose first line names its columns.
Every input of the model must be a column; other columns (for instance the
outputs of a FuzzyLite ``.fld`` file) are ignored, so a ``.fld`` file is a
valid ``INPUTS``.  Blank lines and lines starting with ``#`` are skipped.
``INPUTS`` is a regular file of at most :data:`MAX_INPUTS_BYTES` bytes.

The result is written in FuzzyLite's ``.fld`` layout: a header line with the
input names (in the model's order) and the output names, then one line per
input row with every value printed with 9 decimals, ``nan`` where no rule fired
for an output.  As FuzzyLite does, a value that prints as zero is written
``0.000000000`` (never ``-0.000000000``).  ``--json`` prints the inputs and the
outputs as one JSON document instead (``"nan"`` where no rule fired), with or
without ``--out``.

Defuzzification is the engine's default, exact on piecewise-linear outputs and
by quadrature otherwise; ``--resolution R`` selects FuzzyLite's scheme instead
(``R`` midpoints of each output range; the conformance ``.fld`` files were made
with 200).  ``R`` is at most 1000000 (:data:`fuzzytrack.controller.engine.MAX_RESOLUTION`);
rows are evaluated in blocks, so memory stays bounded at any ``R``.

A Sugeno model (``Type='sugeno'``) is evaluated in closed form (weighted average
or sum of its constant and linear rule outputs, not clipped to the output range);
``--resolution`` samples nothing there but selects FuzzyLite's scheme all the
same (rules weaker than 1e-6 are not activated), which reproduces the C++
``fuzzylite`` tool's numbers.

Inputs outside a variable's range follow ``--out-of-range``: ``clip`` (the
default, as MATLAB and the engine do), ``extrapolate`` (evaluate the membership
functions at the raw value, as FuzzyLite does) or ``error``.  For the shipped
conformance examples the choice does not matter: every input of their ``.fld``
files lies inside its range, where the three policies agree.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING

from fuzzytrack.controller.errors import InputError

if TYPE_CHECKING:
    import numpy as np
    from fuzzytrack.controller.sugeno import FuzzySystem

#: Decimals of FuzzyLite's ``.fld`` values.
FLD_DECIMALS = 9
#: Largest ``INPUTS`` file [bytes]: about a million rows of two columns, which take
#: about 10 s and 0.5 GB to read and evaluate.
MAX_INPUTS_BYTES = 20_000_000


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fis-eval`` subcommand to the ``fuzzytrack`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The object returned by ``ArgumentParser.add_subparsers``.
    """
    parser = subparsers.add_parser(
        "fis-eval",
        help="evaluate a .fis model on a table of inputs, write FuzzyLite's .fld layout",
        description=(
            "Evaluate a MATLAB .fis (Mamdani or Sugeno) model on a whitespace-separated table "
            "whose header names the model's inputs (other columns are ignored, so a FuzzyLite "
            ".fld file is a valid table), and write the input columns with the outputs appended "
            "in FuzzyLite's .fld layout (9 decimals, nan where no rule fired)."
        ),
    )
    parser.add_argument("model", metavar="MODEL.fis", help="the MATLAB .fis model")
    parser.add_argument("inputs", metavar="INPUTS", help="the input table (e.g. a .fld file)")
    parser.add_argument(
        "--out", metavar="FILE", default=None, help="write to FILE instead of stdout"
    )
    parser.add_argument(
        "--resolution",
        metavar="R",
        type=_resolution,
        default=None,
        help="sample each output range at R midpoints, 1 <= R <= 1000000, as FuzzyLite 6 "
        "does: centroid, bisector, mom, som and lom follow its algorithms, so values "
        "match its to rounding (default: exact defuzzification, quadrature for non "
        "piecewise-linear outputs); a Sugeno model samples nothing, but R drops its rules "
        "weaker than 1e-6, as FuzzyLite does",
    )
    parser.add_argument(
        "--out-of-range",
        choices=("clip", "extrapolate", "error"),
        default="clip",
        help="inputs outside their range: clip to the range (default, as MATLAB), "
        "extrapolate the membership functions (as FuzzyLite), or stop with an error",
    )
    parser.add_argument(
        "--json",
        action="store_true",
        help="print the inputs and outputs as one JSON document (nan where no rule fired)",
    )
    parser.set_defaults(func=run)


def _resolution(text: str) -> int:
    """argparse type: a whole number from 1 to the engine's ``MAX_RESOLUTION``."""
    from fuzzytrack.controller.engine import MAX_RESOLUTION

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a positive whole number, got {text!r}"
        ) from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}")
    if value > MAX_RESOLUTION:
        raise argparse.ArgumentTypeError(
            f"at most {MAX_RESOLUTION} midpoints per output range, got {text}"
        )
    return value


def format_value(value: float) -> str:
    """One value as FuzzyLite writes it in a ``.fld`` file.

    Parameters
    ----------
    value : float

    Returns
    -------
    str
        ``nan``, ``inf``/``-inf``, or the value with 9 decimals; values that
        round to zero are written ``0.000000000``.
    """
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if abs(value) < 10.0**-FLD_DECIMALS:
        value = 0.0
    return f"{value:.{FLD_DECIMALS}f}"


@dataclass(frozen=True)
class Table:
    """The input columns of a table file.

    Attributes
    ----------
    values : ndarray, shape (N, n_columns)
        The requested columns, as floats, in the requested order.
    lines : list of int
        The 1-based line number of each row in the file (for error messages).
    columns : list of int
        The 1-based position of each requested column in the header.
    """

    values: np.ndarray
    lines: list[int]
    columns: list[int]


def read_table(path: str, names: tuple[str, ...]) -> Table:
    """Read the columns ``names`` of a whitespace-separated table with a header line.

    Parameters
    ----------
    path : str
        The table file.
    names : tuple of str
        Columns to read, in this order (the model's input names).

    Returns
    -------
    Table

    Raises
    ------
    InputError
        Unreadable file (not a regular file, or larger than :data:`MAX_INPUTS_BYTES`),
        no header, missing or duplicated columns, a row with the
        wrong number of fields, or a value that is not a finite number, naming the
        file, the line and the column.
    """
    import numpy as np
    from fuzzytrack.controller.textfile import read_limited

    data = read_limited(path, MAX_INPUTS_BYTES, lambda reason: InputError(f"{path}: {reason}"))
    text = data.decode("utf-8", errors="replace")
    rows = [
        (number, line.split())
        for number, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not rows:
        raise InputError(f"{path}: empty table, expected a header line naming the columns")
    header_line, header = rows[0]
    missing = [n for n in names if n not in header]
    if missing:
        raise InputError(
            f"{path}:{header_line}: missing input column(s) {', '.join(missing)} "
            f"(the model's inputs are {', '.join(names)}; the header has {', '.join(header)})"
        )
    duplicated = [n for n in names if header.count(n) > 1]
    if duplicated:
        raise InputError(
            f"{path}:{header_line}: column(s) {', '.join(duplicated)} appear more than once "
            "in the header"
        )
    columns = [header.index(n) for n in names]
    values = np.empty((len(rows) - 1, len(names)))
    lines = []
    for r, (number, fields) in enumerate(rows[1:]):
        if len(fields) != len(header):
            raise InputError(
                f"{path}:{number}: expected {len(header)} values (one per header column), "
                f"got {len(fields)}"
            )
        for k, (name, col) in enumerate(zip(names, columns, strict=True)):
            token = fields[col]
            try:
                value = float(token)
            except ValueError:
                raise InputError(
                    f"{path}:{number}: column {col + 1} ({name}): {token!r} is not a number"
                ) from None
            if not math.isfinite(value):
                raise InputError(
                    f"{path}:{number}: column {col + 1} ({name}): input value {token!r} "
                    "is not finite"
                )
            values[r, k] = value
        lines.append(number)
    return Table(values, lines, [c + 1 for c in columns])


def _check_range(fis: FuzzySystem, table: Table, path: str) -> None:
    """Raise naming file/line/column for the first input outside its variable's range."""
    import numpy as np

    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    outside = (table.values < lo) | (table.values > hi)
    if outside.any():
        row, k = np.argwhere(outside)[0]
        var = fis.inputs[k]
        raise InputError(
            f"{path}:{table.lines[row]}: column {table.columns[k]} ({var.name}): "
            f"{float(table.values[row, k])!r} is "
            f"outside the range [{var.lo:g}, {var.hi:g}] of input {var.name!r} "
            "(--out-of-range error)"
        )


def format_fld(names: tuple[str, ...], table: np.ndarray) -> str:
    """The text of a ``.fld`` file: a header line of ``names``, then the rows of ``table``."""
    lines = [" ".join(names)]
    lines += [" ".join(format_value(float(v)) for v in row) for row in table]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    """Evaluate ``args.model`` on ``args.inputs`` and write the ``.fld`` table.

    Returns
    -------
    int
        0 on success (errors are raised as :class:`~fuzzytrack.controller.errors.FuzzyTrackError`).
    """
    import numpy as np
    from fuzzytrack.controller.fis import read_fis
    from fuzzytrack.reports.output import claim_file, write_text

    if args.out is not None:
        claim_file(args.out, "fis-eval")
    fis = read_fis(args.model)
    for var in (*fis.inputs, *fis.outputs):
        if not var.name or any(ch.isspace() for ch in var.name):
            raise InputError(
                f"{args.model}: variable name {var.name!r} cannot be a column name "
                "(it is empty or contains whitespace)"
            )
    table = read_table(args.inputs, fis.input_names)
    if args.out_of_range == "error":
        _check_range(fis, table, args.inputs)
    y = fis.evaluate(table.values, resolution=args.resolution, out_of_range=args.out_of_range)
    text = format_fld((*fis.input_names, *fis.output_names), np.hstack([table.values, y]))
    if args.out is not None:
        write_text(args.out, text)
    if args.json:
        from fuzzytrack.reports.jsondoc import json_document, json_text

        body = {
            "model": str(args.model),
            "inputs": list(fis.input_names),
            "outputs": list(fis.output_names),
            "x": table.values,
            "y": y,
        }
        files = {} if args.out is None else {"fld": args.out}
        print(json_text(json_document("fis-eval", body, files=files)))
    elif args.out is None:
        sys.stdout.write(text)
    return 0
