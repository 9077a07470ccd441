"""TOML text of parsed data, for the fuzzing campaign, the readers' property tests and sweeps.

The inverse of :func:`tomllib.loads` for the documents they mutate: top-level
tables as ``[headers]``, deeper tables inline, every value written by the repair's
TOML writer (:func:`fuzzytrack.reports.repair.files.toml_value`: floats read back as
the same float, ``nan``, ``inf``, ``-inf`` included).
"""

from __future__ import annotations

from typing import Any

from fuzzytrack.reports.repair.files import toml_key, toml_value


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
