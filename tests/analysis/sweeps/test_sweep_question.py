"""Tests of the answer to a sweep's question: up to which value a criterion holds."""

from __future__ import annotations

from fuzzytrack.analysis.sweeps.question import answer
from fuzzytrack.analysis.sweeps.spec import Point, Question

QUESTION = Question("v", {"n": 0.3}, "simulate.bad.fraction", 0.0)


def grid(values: dict[float, float | None], failed: tuple[float, ...] = ()) -> tuple:
    """Points over v x n = {0.0, 0.3}; rows only for n = 0.3 (metric per v), n = 0 is all bad."""
    points, rows = [], {}
    for i, (v, n) in enumerate((v, n) for v in values for n in (0.0, 0.3)):
        pid = f"{v}-{n}"
        points.append(Point(i, {"v": v, "n": n}, pid, i))
        metric = 1.0 if n == 0.0 else values[v]
        if metric is None and v not in failed:
            continue
        status = "error" if v in failed and n == 0.3 else "ok"
        rows[pid] = {
            "point_id": pid, "params": {"v": v, "n": n}, "seed": i, "status": status,
            "error": "simulate: boom" if status == "error" else None, "warnings": [],
            "config": {"nu_T": v},
            **({} if status == "error" else {"simulate": {"bad": {"fraction": metric}}}),
        }  # fmt: skip
    return points, rows


def test_holds_up_to_the_last_value_before_the_first_failure():
    points, rows = grid({0.3: 0.0, 0.1: 0.0, 0.2: 0.0, 0.4: 0.25, 0.5: 0.0})
    a = answer(QUESTION, points, rows)
    assert [v["v"] for v in a["values"]] == [0.1, 0.2, 0.3, 0.4, 0.5]  # sorted along v
    assert (a["holds_up_to"], a["first_failure"], a["stopped_by"]) == (0.3, 0.4, None)
    assert a["holds_up_to_config"] == {"nu_T": 0.3}
    assert [v["holds"] for v in a["values"]] == [True, True, True, False, True]
    assert a["statement"].startswith("simulate.bad.fraction <= 0 holds for v up to 0.3 at n = 0.3")
    assert "first fails at 0.4 (0.25)" in a["statement"]


def test_fails_at_the_smallest_value_and_holds_everywhere():
    points, rows = grid({0.1: 0.5, 0.2: 0.0})
    a = answer(QUESTION, points, rows)
    assert (a["holds_up_to"], a["first_failure"]) == (None, 0.1)
    assert "fails already at the smallest v = 0.1" in a["statement"]
    points, rows = grid({0.1: 0.0, 0.2: 0.0})
    a = answer(QUESTION, points, rows)
    assert (a["holds_up_to"], a["first_failure"]) == (0.2, None)
    assert "(the largest value of the grid)" in a["statement"]


def test_a_missing_or_failed_point_stops_the_scan():
    points, rows = grid({0.1: 0.0, 0.2: None, 0.3: 0.0})
    a = answer(QUESTION, points, rows)
    assert (a["holds_up_to"], a["first_failure"]) == (0.1, None)
    assert a["stopped_by"] == "v = 0.2 is not computed yet"
    points, rows = grid({0.1: None, 0.2: 0.0}, failed=(0.1,))
    a = answer(QUESTION, points, rows)
    assert a["holds_up_to"] is None and a["stopped_by"] == "v = 0.1 failed: simulate: boom"
    assert "unknown (v = 0.1 failed" in a["statement"]
