"""The results of a sweep on disk: JSON lines as they arrive, a tidy CSV from them.

``DIR/rows.jsonl`` holds one JSON object per computed point (the rows of
:func:`fuzzytrack.analysis.sweeps.tasks.evaluate_point`), appended and flushed as each
point finishes, in completion order.  It is the sweep's only state:

* a re-run reads it and skips every point whose ``point_id`` is there (resume);
* a last line without its newline (the process was killed while writing it)
  is cut off before anything is appended, so that point is simply computed
  again: nothing is lost and nothing counted twice;
* should an id appear twice (two sweeps writing one folder), the first row wins.

``DIR/table.csv`` is rewritten from the rows after every run: one row per point
of the current grid that has a result, in grid order, with the columns
``index, point_id, <parameters>, seed, status, error, warnings, config.*,
<task>.<metric>.<statistic>``.  Rows of points outside the current grid (an
older grid) stay in ``rows.jsonl`` but not in the table.

Both files are written through :mod:`fuzzytrack.controller.outfiles`: the table through
its atomic writer (a temporary file of a unique name, renamed over the table),
and inside a claimed ``--out`` folder both are recorded in its manifest.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.sweeps.spec import Point, canonical
from fuzzytrack.controller.errors import FuzzyTrackError
from fuzzytrack.controller.outfiles import atomic_write, open_append

ROWS_FILE = "rows.jsonl"
TABLE_FILE = "table.csv"
#: Columns every table row starts with (then the parameters, then these, then results).
ID_COLUMNS = ("index", "point_id")
STATUS_COLUMNS = ("seed", "status", "error", "warnings")
#: Row keys that are not result blocks.
ROW_KEYS = ("point_id", "params", "seed", "status", "error", "warnings")


class SweepError(FuzzyTrackError):
    """The sweep's output folder or executor is not usable (named, with the reason)."""


def parse_rows(text: str, path: str) -> dict[str, dict[str, Any]]:
    """Rows of complete JSON lines, by point id (the first row of an id wins).

    Parameters
    ----------
    text : str
        Complete lines (each ending in a newline).
    path : str
        Names the file in errors.

    Raises
    ------
    SweepError
        If a line is not a JSON object with a ``point_id``.
    """
    rows: dict[str, dict[str, Any]] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as exc:
            raise SweepError(f"{path}:{number}: not a JSON row ({exc.msg})") from None
        if not isinstance(row, dict) or not isinstance(row.get("point_id"), str):
            raise SweepError(f"{path}:{number}: a row must be a JSON object with a point_id")
        rows.setdefault(row["point_id"], row)
    return rows


def load_rows(folder: Path) -> dict[str, dict[str, Any]]:
    """The rows in ``folder/rows.jsonl`` (empty if none).

    Bytes after the last newline (a row cut short when the process was killed)
    are removed from the file, so the next row starts on a line of its own.

    Raises
    ------
    SweepError
        If a complete line is not a row, or the file is not UTF-8.
    """
    path = folder / ROWS_FILE
    if not path.exists():
        return {}
    data = path.read_bytes()
    complete = data.rfind(b"\n") + 1
    if complete < len(data):
        with path.open("r+b") as f:
            f.truncate(complete)
    try:
        text = data[:complete].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SweepError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    return parse_rows(text, str(path))


class RowWriter:
    """Appends rows to ``folder/rows.jsonl``, one flushed and synced line each.

    Use as a context manager; :meth:`write` after the file is closed raises.
    """

    def __init__(self, folder: Path):
        self.path = folder / ROWS_FILE
        self._file = open_append(self.path)

    def write(self, row: dict[str, Any]) -> None:
        """Append one row (canonical JSON, one line) and push it to disk."""
        self._file.write(canonical(row) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> RowWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def flatten(row: dict[str, Any]) -> dict[str, Any]:
    """A row as flat columns: ``config.d_s``, ``simulate.rms_distance_error.mean``, ...

    Parameters and status keys keep their names; nested result keys are joined
    with ``.``; lists (e.g. boxes) are kept as JSON text.
    """
    flat: dict[str, Any] = dict(row["params"])
    for key in STATUS_COLUMNS:
        value = row.get(key)
        flat[key] = "; ".join(value) if key == "warnings" else value
    for block, value in row.items():
        if block not in ROW_KEYS:
            _flatten_into(flat, block, value)
    return flat


def _flatten_into(flat: dict[str, Any], prefix: str, value: Any) -> None:
    if isinstance(value, dict):
        for key, inner in value.items():
            _flatten_into(flat, f"{prefix}.{key}", inner)
    elif isinstance(value, list):
        flat[prefix] = json.dumps(value)
    else:
        flat[prefix] = value


def table(points: Iterable[Point], rows: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Flat rows of the ``points`` that have a row, in grid order, with their ``index``."""
    return [
        {"index": p.index, "point_id": p.point_id, **flatten(rows[p.point_id])}
        for p in points
        if p.point_id in rows
    ]


def columns(names: tuple[str, ...], flat_rows: list[dict[str, Any]]) -> list[str]:
    """Column order: ids, parameters ``names``, status, then results by first appearance."""
    head = [*ID_COLUMNS, *names, *STATUS_COLUMNS]
    seen = dict.fromkeys(head)
    for row in flat_rows:
        seen.update(dict.fromkeys(row))
    return list(seen)


def write_table(
    folder: Path, names: tuple[str, ...], points: list[Point], rows: dict[str, dict[str, Any]]
) -> Path:
    """Write ``folder/table.csv`` (atomically) and return its path.

    Missing values (a failed point's results, ``None``) are empty cells.
    """
    flat = table(points, rows)

    def write(tmp: Path) -> None:
        with tmp.open("w", encoding="utf-8", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=columns(names, flat), restval="")
            writer.writeheader()
            for row in flat:
                writer.writerow({k: "" if v is None else v for k, v in row.items()})

    return atomic_write(folder / TABLE_FILE, write)
