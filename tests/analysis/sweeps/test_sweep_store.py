"""Tests of the sweep's results on disk: JSON lines, torn last lines, the tidy CSV."""

from __future__ import annotations

import csv
import json

import pytest
from fuzzytrack.analysis.sweeps.spec import Point
from fuzzytrack.analysis.sweeps.store import (
    ROWS_FILE,
    RowWriter,
    SweepError,
    flatten,
    load_rows,
    parse_rows,
    write_table,
)


def row(pid: str, x: float, status: str = "ok", **blocks) -> dict:
    return {
        "point_id": pid, "params": {"x": x}, "seed": 1, "status": status,
        "error": None if status == "ok" else "simulate: ValueError: bad", "warnings": [],
        **blocks,
    }  # fmt: skip


def test_writer_appends_one_line_per_row_and_load_reads_them_back(tmp_path):
    with RowWriter(tmp_path) as w:
        w.write(row("a", 1.0))
        w.write(row("b", 2.0))
    lines = (tmp_path / ROWS_FILE).read_text().splitlines()
    assert [json.loads(line)["point_id"] for line in lines] == ["a", "b"]
    assert load_rows(tmp_path) == {"a": row("a", 1.0), "b": row("b", 2.0)}
    assert load_rows(tmp_path / "nothing-here") == {}


def test_a_torn_last_line_is_cut_off_so_the_next_row_starts_clean(tmp_path):
    with RowWriter(tmp_path) as w:
        w.write(row("a", 1.0))
    path = tmp_path / ROWS_FILE
    with path.open("a") as f:
        f.write('{"point_id": "b", "params": {"x": 2')  # killed mid-write
    assert set(load_rows(tmp_path)) == {"a"}
    assert path.read_text().endswith("}\n")
    with RowWriter(tmp_path) as w:
        w.write(row("b", 2.0))
    assert set(load_rows(tmp_path)) == {"a", "b"}
    assert len(path.read_text().splitlines()) == 2


def test_first_row_of_an_id_wins_and_damage_inside_the_file_is_an_error():
    text = json.dumps(row("a", 1.0)) + "\n" + json.dumps(row("a", 9.0)) + "\n"
    assert parse_rows(text, "r.jsonl")["a"]["params"] == {"x": 1.0}
    with pytest.raises(SweepError, match=r"r.jsonl:2: not a JSON row"):
        parse_rows(json.dumps(row("a", 1.0)) + "\n{oops\n", "r.jsonl")
    with pytest.raises(
        SweepError, match=r"r.jsonl:1: a row must be a JSON object with a point_id"
    ):
        parse_rows("[1, 2]\n", "r.jsonl")


def test_flatten_joins_nested_keys_and_keeps_lists_as_json():
    r = row("a", 1.0, simulate={"n_runs": 4, "min_distance": {"mean": 1.5}},
            region={"boxes": [[0, 1]]})  # fmt: skip
    r["warnings"] = ["w1", "w2"]
    flat = flatten(r)
    assert flat["x"] == 1.0
    assert flat["simulate.n_runs"] == 4
    assert flat["simulate.min_distance.mean"] == 1.5
    assert flat["region.boxes"] == "[[0, 1]]"
    assert flat["warnings"] == "w1; w2"
    assert "point_id" not in flat and "params" not in flat


def test_table_is_in_grid_order_with_empty_cells_for_missing_values(tmp_path):
    points = [Point(i, {"x": float(i)}, f"p{i}", i) for i in range(3)]
    rows = {
        "p2": row("p2", 2.0, simulate={"m": {"mean": 0.5}}),
        "p0": row("p0", 0.0, status="error"),
        "stale": row("stale", 7.0, simulate={"m": {"mean": 9.9}}),
    }
    path = write_table(tmp_path, ("x",), points, rows)
    with path.open() as f:
        table = list(csv.DictReader(f))
    assert [t["point_id"] for t in table] == ["p0", "p2"]  # p1 missing, stale not in the grid
    assert list(table[0])[:8] == [
        "index", "point_id", "x", "seed", "status", "error", "warnings", "simulate.m.mean",
    ]  # fmt: skip
    assert table[0]["simulate.m.mean"] == "" and table[0]["status"] == "error"
    assert table[1]["index"] == "2" and float(table[1]["simulate.m.mean"]) == 0.5
