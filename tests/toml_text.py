"""TOML text of parsed data, for the fuzzing campaign, the readers' property tests and sweeps.

The inverse of :func:`tomllib.loads` for the documents they mutate: top-level
tables as ``[headers]``, deeper tables inline, every float written so that it
reads back as the same float (``nan``, ``inf``, ``-inf`` included).
"""

from __future__ import annotations

import json
import math
import re
from typing import Any


def toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else toml_string(key)


def toml_string(text: str) -> str:
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def toml_value(value: Any) -> str:
    """TOML text of a value (tables inline)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        text = repr(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return (
            "{ " + ", ".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in value.items()) + " }"
        )
    raise TypeError(type(value))


def toml_dump(data: dict[str, Any]) -> str:
    """A TOML document: top-level tables as ``[headers]``, deeper tables inline."""
    lines = []
    for key, value in data.items():
        if not isinstance(value, dict):
            lines.append(f"{toml_key(key)} = {toml_value(value)}")
    for key, value in data.items():
        if isinstance(value, dict):
            lines.append(f"\n[{toml_key(key)}]")
            lines += [f"{toml_key(k)} = {toml_value(v)}" for k, v in value.items()]
    return "\n".join(lines) + "\n"


def sweep_spec(
    seed: int,
    parameters: dict[str, list[Any]],
    simulate: dict[str, Any],
    *,
    title: str | None = None,
    question: dict[str, Any] | None = None,
) -> str:
    """The TOML text of a sweep specification (tables ``sweep``, ``parameters``, ...)."""
    sweep = {"seed": seed} if title is None else {"title": title, "seed": seed}
    data = {"sweep": sweep, "parameters": parameters, "simulate": simulate}
    return toml_dump(data if question is None else {**data, "question": question})
