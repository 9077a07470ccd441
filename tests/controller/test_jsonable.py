"""Tests of fuzzytrack.controller.jsonable: the one conversion to strict JSON data."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.controller.jsonable import to_jsonable


def test_numpy_values_become_python_values():
    data = to_jsonable(
        {"a": np.float64(1.5), "b": np.array([1, 2]), "d": np.bool_(True), "i": np.int64(3)}
    )
    assert data == {"a": 1.5, "b": [1, 2], "d": True, "i": 3}
    assert type(data["a"]) is float and type(data["d"]) is bool and type(data["i"]) is int


@pytest.mark.parametrize(
    ("value", "text"), [(float("inf"), "inf"), (np.float64("-inf"), "-inf"), (np.nan, "nan")]
)
def test_non_finite_floats_become_strings(value, text):
    doc = to_jsonable({"x": [value, (value,)]})
    assert doc == {"x": [text, [text]]}
    json.dumps(doc, allow_nan=False)


def test_keys_paths_and_results_with_to_dict():
    @dataclass
    class Result:
        k: np.ndarray

        def to_dict(self) -> dict:
            return {"k": self.k, "where": Path("out") / "a.json"}

    doc = to_jsonable({1: Result(np.array([np.inf, 2.0]))})
    assert doc == {"1": {"k": ["inf", 2.0], "where": str(Path("out") / "a.json")}}


def test_bool_is_not_turned_into_an_int():
    assert to_jsonable([True, np.bool_(False)]) == [True, False]
