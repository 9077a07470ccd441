"""Text shared by the command line and the report: numbers and tables of results.

Progress lines are :mod:`fuzzytrack.reports.progress`'s.
"""

from __future__ import annotations

from typing import Any

__all__ = ["compare_cells", "compare_markdown", "num", "num3", "num4"]


def num(value: Any, spec: str = "g") -> str:
    """A number of a result for text, whatever form it has.

    The JSON form of a result (:func:`fuzzytrack.controller.jsonable.to_jsonable`)
    writes non-finite floats as ``"inf"``, ``"-inf"`` and ``"nan"``; those, and any
    other text, are shown as they are, and None as ``"n/a"``.

    Parameters
    ----------
    value : float, int, str or None
        The number.
    spec : str
        A format specification for a number (``"g"``, ``".4g"``).

    Returns
    -------
    str
        ``format(value, spec)`` for a number; non-finite floats as ``inf``, ``-inf``, ``nan``.
    """
    if value is None:
        return "n/a"
    if isinstance(value, str):
        return value
    return format(value, spec)


def num3(value: Any) -> str:
    """:func:`num` with three significant digits.

    Parameters
    ----------
    value : float, int, str or None
        The number.

    Returns
    -------
    str
        The number as text.
    """
    return num(value, ".3g")


def num4(value: Any) -> str:
    """:func:`num` with four significant digits.

    Parameters
    ----------
    value : float, int, str or None
        The number.

    Returns
    -------
    str
        The number as text.
    """
    return num(value, ".4g")


def compare_cells(row: dict) -> list[str]:
    """The cells of one comparison row, in the order of the comparison's columns.

    Parameters
    ----------
    row : dict
        One row of :func:`fuzzytrack.analysis.simulation.pipeline.compare_rows`.

    Returns
    -------
    list of str
        Each statistic at its display scale and 3 significant digits, ``-`` if missing;
        the settling time with ``(settled/runs)``.
    """
    from fuzzytrack.analysis.simulation.pipeline import COMPARE_COLUMNS

    cells = []
    for metric, stat, _, scale in COMPARE_COLUMNS:
        value = row[f"{stat}_{metric}"]
        cell = "-" if value is None else f"{scale * value:.3g}"
        if metric.startswith("settling"):
            cell += f" ({row[f'n_finite_{metric}']}/{row['n_runs']})"
        cells.append(cell)
    return cells


def compare_markdown(rows: list[dict], caption: str) -> str:
    """The comparison as a Markdown table (``-`` for a value that does not exist).

    Parameters
    ----------
    rows : list of dict
        :func:`fuzzytrack.analysis.simulation.pipeline.compare_rows`.
    caption : str
        The line above the table.

    Returns
    -------
    str
        Caption, blank line, table, final newline.
    """
    from fuzzytrack.analysis.simulation.pipeline import COMPARE_COLUMNS

    header = ["controller", *[h for _, _, h, _ in COMPARE_COLUMNS]]
    lines = [caption, "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join([row["controller"], *compare_cells(row)]) + " |")
    return "\n".join(lines) + "\n"
