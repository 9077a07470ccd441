"""The answer to a sweep's ``[question]``: up to which value of a parameter a criterion holds.

The question fixes every swept parameter but one (``along``) and asks, of a
result column ``metric``, whether ``metric <= at_most``.  Scanning ``along``
upwards from its smallest value, the answer is the last value before the
criterion first fails: "it holds up to ``holds_up_to``".  A point without a
usable value (failed, not yet computed, or the metric missing) ends the scan
with ``stopped_by`` saying so, since nothing can be said beyond it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from fuzzytrack.analysis.sweeps.spec import Point, Question
from fuzzytrack.analysis.sweeps.store import flatten


def question_slice(question: Question, points: list[Point]) -> list[Point]:
    """The points of the question's slice of the grid, by increasing ``along``."""
    where = question.where.items()
    chosen = [
        p for p in points if all(np.isclose(p.params[k], v, rtol=1e-9, atol=0.0) for k, v in where)
    ]
    return sorted(chosen, key=lambda p: p.params[question.along])


def answer(question: Question, points: list[Point], rows: dict[str, dict]) -> dict[str, Any]:
    """Scan the slice and state up to which ``along`` value the criterion holds.

    Parameters
    ----------
    question : Question
    points : list of Point
        The grid.
    rows : dict
        ``point_id -> row``.

    Returns
    -------
    dict
        ``along``, ``where``, ``metric``, ``at_most``; ``values``: one
        ``{along: value, "metric": value or None, "holds": bool or None,
        "config": resolved tracking parameters}`` per slice point;
        ``holds_up_to`` (the largest value of a leading run where it holds,
        None if it fails at the smallest), ``first_failure`` (the first value
        where it fails, None if none), ``stopped_by`` (None, or why the scan
        stopped early), and ``statement``: one sentence.
    """
    values = []
    holds_up_to = first_failure = stopped_by = None
    holds_row: dict | None = None
    for p in question_slice(question, points):
        row = rows.get(p.point_id)
        x = p.params[question.along]
        metric = None if row is None else flatten(row).get(question.metric)
        ok = None if metric is None else bool(metric <= question.at_most)
        values.append({question.along: x, "metric": metric, "holds": ok,
                       "config": None if row is None else row.get("config")})  # fmt: skip
        if first_failure is not None or stopped_by is not None:
            continue
        if ok is None:
            stopped_by = _why(row, question.metric, x, question.along)
        elif ok:
            holds_up_to, holds_row = x, row
        else:
            first_failure = x
    return {
        "along": question.along,
        "where": question.where,
        "metric": question.metric,
        "at_most": question.at_most,
        "values": values,
        "holds_up_to": holds_up_to,
        "holds_up_to_config": None if holds_row is None else holds_row.get("config"),
        "first_failure": first_failure,
        "stopped_by": stopped_by,
        "statement": statement(question, holds_up_to, first_failure, stopped_by, values),
    }


def _why(row: dict | None, metric: str, x: float, along: str) -> str:
    if row is None:
        return f"{along} = {x:g} is not computed yet"
    if row["status"] != "ok":
        return f"{along} = {x:g} failed: {row['error']}"
    return f"{along} = {x:g} has no column {metric!r}"


def statement(
    question: Question,
    holds_up_to: float | None,
    first_failure: float | None,
    stopped_by: str | None,
    values: list[dict],
) -> str:
    """One sentence answering the question."""
    where = ", ".join(f"{k} = {v:g}" for k, v in question.where.items())
    crit = f"{question.metric} <= {question.at_most:g}"
    at = f" at {where}" if where else ""
    if not values:
        return f"no point of the grid lies on the slice{at}"
    if holds_up_to is None and first_failure is not None:
        lo = values[0][question.along]
        return f"{crit} fails already at the smallest {question.along} = {lo:g}{at}"
    if holds_up_to is None:
        return f"{crit}{at}: unknown ({stopped_by})"
    text = f"{crit} holds for {question.along} up to {holds_up_to:g}{at}"
    if first_failure is not None:
        failed = next(v["metric"] for v in values if v[question.along] == first_failure)
        text += f"; it first fails at {first_failure:g} ({failed:.3g})"
    elif stopped_by is not None:
        text += f"; beyond that unknown ({stopped_by})"
    else:
        text += " (the largest value of the grid)"
    return text
