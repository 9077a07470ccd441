"""The repair's own files: the repaired controller (``.fis`` + TOML), its changes, the front.

* ``repaired.fis``: the repaired fuzzy system
  (:func:`fuzzytrack.controller.fis.format_fis`, numbers written so that they read back
  as the same floats);
* ``repaired.toml``: a configuration naming ``repaired.fis`` with the repaired
  tracking law, robot and wiring, every key written out (:func:`config_toml`), so that
  ``fuzzytrack report --config DIR/repaired.toml`` analyses the same controller (same
  :meth:`~fuzzytrack.controller.config.Config.hash`); the original's ``[repair]``
  table, if it had one, is kept, so a second repair searches the same space;
* ``changes.md``: the goal, the result and the changes in words (:func:`changes_markdown`);
* ``front.png`` (+ ``front.svg``): :meth:`RepairResult.plot`, saved with
  :func:`fuzzytrack.reports.plots.figures.save_figure`.

``repair.json`` is written by :mod:`fuzzytrack.reports.repair.output`, with the
comparison of the two reports.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from fuzzytrack.controller.config import Config
from fuzzytrack.controller.fis import format_fis
from fuzzytrack.controller.outfiles import write_text
from fuzzytrack.reports.plots.figures import save_figure
from fuzzytrack.reports.text import num3, num4

__all__ = [
    "FIS_NAME",
    "NO_REGION",
    "TOML_NAME",
    "changes_markdown",
    "config_toml",
    "gain_proof",
    "safety_rows",
    "score_rows",
    "toml_key",
    "toml_value",
    "write_repair_files",
]

#: The repaired controller's files, in the output folder.
FIS_NAME = "repaired.fis"
TOML_NAME = "repaired.toml"

#: A key TOML reads without quotes.
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
#: What a number of the region reads where no region was certified.
NO_REGION = "no region"
_TRACKING = ("d_s", "nu_R", "nu_T", "K_omega", "b", "T")
_ROBOT = ("r_w", "l", "wheel_speed_max")


def toml_value(value: Any) -> str:
    """``value`` as TOML: a string, a boolean, a number, a list or an inline table.

    Parameters
    ----------
    value : str, bool, int, float, list, tuple or mapping
        A value as :func:`tomllib.loads` returns them (nested freely).

    Returns
    -------
    str
        TOML text that reads back as ``value`` (floats exactly; ``inf`` and ``nan`` as
        TOML's own literals).

    Raises
    ------
    TypeError
        For any other type (a programming error).
    """
    if isinstance(value, str):
        text = json.dumps(value, ensure_ascii=False)
        return text.replace("\x7f", "\\u007f")  # the one control character JSON leaves
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return (
            "{ "
            + ", ".join(f"{toml_key(str(k))} = {toml_value(v)}" for k, v in value.items())
            + " }"
        )
    raise TypeError(f"no TOML form for {type(value).__name__}")


def _roles(config: Config) -> dict[str, Any]:
    """The ``[roles]`` of ``config``: every key, variables by their number from 1."""
    wiring = config.controller.wiring
    side = {1: "left", -1: "right"}
    roles: dict[str, Any] = {
        "distance": wiring.distance.index + 1,
        "distance_unit": wiring.distance.unit,
        "bearing": wiring.bearing.index + 1,
        "bearing_unit": wiring.bearing.unit,
        "bearing_sign": side[wiring.bearing.sign],
        "steer": wiring.steer.index + 1,
        "steer_kind": wiring.steer_kind,
        "steer_unit": wiring.steer.unit,
        "steer_sign": side[wiring.steer.sign],
        "speed": "none" if wiring.speed is None else wiring.speed.index + 1,
    }
    if wiring.speed is not None:
        roles["speed_unit"] = wiring.speed.unit
    if wiring.held:
        roles["hold"] = {config.fis.inputs[i].name: value for i, value in wiring.held}
    return roles


def toml_key(key: str) -> str:
    """A TOML key: bare where TOML allows it, else quoted.

    Parameters
    ----------
    key : str
        Any key.

    Returns
    -------
    str
        TOML text that reads back as ``key``.
    """
    return key if _BARE_KEY.fullmatch(key) else toml_value(key)


def _table(name: str, values: Mapping[str, Any]) -> list[str]:
    return [f"[{name}]", *(f"{toml_key(k)} = {toml_value(v)}" for k, v in values.items()), ""]


def config_toml(config: Config, fis_name: str = FIS_NAME, repair: Mapping[str, Any] = ()) -> str:
    """The TOML configuration of ``config`` with its fuzzy system in the file ``fis_name``.

    Parameters
    ----------
    config : Config
        The controller (tracking law, robot, wiring; the fuzzy system goes to ``fis_name``).
    fis_name : str
        The ``.fis`` file, relative to the TOML file.
    repair : mapping
        A ``[repair]`` table to keep (none when empty).

    Returns
    -------
    str
        Every ``[tracking]``, ``[robot]`` and ``[roles]`` key written out (nothing is
        left to the shipped default or to inference); loading it with
        :func:`fuzzytrack.controller.config.load_config` gives a configuration with the
        same :meth:`~fuzzytrack.controller.config.Config.hash` as ``config``.
    """
    params, ctl = config.params, config.controller
    robot: dict[str, Any] = {k: getattr(params, k) for k in _ROBOT}
    if math.isinf(robot["wheel_speed_max"]):
        robot["wheel_speed_max"] = "inf"
    robot["plant"] = ctl.plant
    if ctl.plant == "bicycle":
        robot["wheelbase"] = ctl.wheelbase
    lines = [
        "# fuzzytrack configuration of a repaired controller (fuzzytrack repair).",
        f"# The fuzzy system is {fis_name}, beside this file; every key is given.",
        "",
        *_table("tracking", {k: getattr(params, k) for k in _TRACKING}),
        *_table("robot", robot),
        *_table("fuzzy", {"fis": fis_name}),
        *_table("roles", _roles(config)),
    ]
    if repair:
        lines += _table("repair", repair)
    return "\n".join(lines)


def gain_proof(certified: bool | None) -> str:
    """The certified gain check's outcome in a word or two.

    Parameters
    ----------
    certified : bool or None
        :attr:`DesignScore.k_certified` (None: the check was not run).

    Returns
    -------
    str
        ``"proven"``, ``"not proven"`` or ``"not checked"``.
    """
    return "not checked" if certified is None else "proven" if certified else "not proven"


def score_rows(result: Any) -> list[tuple[str, str, str]]:
    """The certified numbers of both controllers: ``(quantity, before, after)`` as text.

    Parameters
    ----------
    result : RepairResult
        The repair.

    Returns
    -------
    list of tuple of str
        The band, the region of attraction's area and band, lambda, ``k_min``, the dead
        zone, the effort and whether every constraint holds (document text, 3-4
        significant digits, units in the quantity; :data:`NO_REGION` where no region
        was certified).
    """
    before, after = result.before, result.after

    def both(get) -> tuple[str, str]:
        return get(before), get(after)

    def region(x: float | None, shown=num3) -> str:
        return NO_REGION if x is None else shown(x)

    rows = [
        ("certified band, max $|d - d_s|$ [m]", *both(lambda s: region(s.band))),
        (
            "certified band, max $|\\varphi|$ [deg]",
            *both(lambda s: region(s.phi_band, lambda x: num3(math.degrees(x)))),
        ),
        ("region of attraction, area [m rad]", *both(lambda s: region(s.roa_area))),
        ("region of attraction, max $|d - d_s|$ [m]", *both(lambda s: region(s.roa_band))),
        (
            "$\\lambda$ of the certificate [$\\mathrm{m}^{-2}$]",
            *both(lambda s: region(s.lam, num4)),
        ),
        ("$k_{\\mathrm{min}}$ over the domain [1/s]", *both(lambda s: num3(s.k_min))),
        (
            "dead zone ($k \\le 0$), share of the domain",
            *both(lambda s: f"{num3(100 * s.dead_zone)} %"),
        ),
        (
            "$k \\ge k_{\\mathrm{lo}}$ at every bearing more than "
            f"{num3(math.degrees(after.k_strip or 0.0))} deg from 0 (interval branch and bound)",
            *both(lambda s: gain_proof(s.k_certified)),
        ),
        ("effort, RMS $\\Omega_F$ [rad/s]", *both(lambda s: num3(s.effort))),
        ("every constraint holds", *both(lambda s: "yes" if s.feasible else "no")),
    ]
    return rows


def safety_rows(result: Any) -> list[tuple[str, str, str]]:
    """The safety check of both controllers: ``(quantity, original, repaired)`` as text.

    Parameters
    ----------
    result : RepairResult
        The repair, with or without its :attr:`~RepairResult.safety` check.

    Returns
    -------
    list of (str, str, str)
        Each scenario's smallest distance and runs below ``d_s``, the velocity band
        ``b`` and where a target closing at ``nu_T`` holds the robot
        (:func:`~fuzzytrack.analysis.repair.safety.closing_distance`), as document text;
        empty when the check was not run.
    """
    if result.safety is None:
        return []
    before, after = result.safety
    rows = []
    for a, b in zip(before.scenarios, after.scenarios, strict=True):
        rows += [
            (f"{a.label}: smallest distance [m]", num3(a.min_distance), num3(b.min_distance)),
            (f"{a.label}: runs below $d_s$", f"{a.below}/{a.n_runs}", f"{b.below}/{b.n_runs}"),
        ]
    rows.append(("velocity band $b$ [m]", num3(before.b), num3(after.b)))
    if before.closing is not None and after.closing is not None:
        rows.append(
            (
                "held against a target closing at $\\nu_T$: $d_s - b\\,\\nu_T/\\nu_R$ [m]",
                num3(before.closing),
                num3(after.closing),
            )
        )
    return rows


def _markdown_table(rows: list[tuple[str, str, str]]) -> list[str]:
    """A Markdown table of ``(quantity, original, repaired)`` rows."""
    return [
        "| quantity | original | repaired |",
        "|---|---|---|",
        *("| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows),
        "",
    ]


def changes_markdown(result: Any) -> str:
    """``changes.md``: the goal and its result, the changes, the certified numbers, the safety
    check in simulation.

    Parameters
    ----------
    result : RepairResult
        The repair.

    Returns
    -------
    str
        Markdown, ending with a newline.
    """
    changes = result.changes
    lines = [
        "# Repair: the changes",
        "",
        result.goal,
        "",
        f"Objective: {result.objective}. Improved: {'yes' if result.improved else 'no'}.",
        "",
        "## Changes",
        "",
        *(
            [f"- {c}" for c in changes]
            if changes
            else ["None: the repaired controller is the original."]
        ),
        "",
        "## Certified numbers (interval branch and bound: a proof)",
        "",
        *_markdown_table(score_rows(result)),
    ]
    for name, score in (("original", result.before), ("repaired", result.after)):
        if score.violations:
            lines += [f"Constraints the {name} controller fails:", ""]
            lines += [f"- {v}" for v in score.violations] + [""]
    safety = safety_rows(result)
    if safety:
        runs = result.safety_before.scenarios[0].n_runs
        lines += [
            "## Safety in simulation",
            "",
            f"The fuzzy controller alone, {runs} runs a scenario (the full stability report's "
            "starts), exact engine; smallest distance of the runs that start outside $d_s$ = "
            f"{num3(result.safety_before.d_s)} m.",
            "",
            *_markdown_table(safety),
        ]
    lines += [
        "## The search",
        "",
        f"{result.evaluations} candidates scored in the inner loop (sampled tier, "
        f"{result.throughput:.0f} per minute); the whole repair took {num3(result.seconds)} s.",
        *(f"- {note}." for note in result.search_notes),
        "",
    ]
    return "\n".join(lines)


def write_repair_files(result: Any, folder: Path) -> dict[str, Path]:
    """Write ``repaired.fis``, ``repaired.toml``, ``changes.md`` and the front figure.

    Parameters
    ----------
    result : RepairResult
        The repair.
    folder : Path
        The output folder (created if missing); files are written atomically
        (:func:`fuzzytrack.controller.outfiles.atomic_write`).

    Returns
    -------
    dict of str to Path
        ``repaired_fis``, ``repaired_toml``, ``changes_md``, ``front`` (the PNG) and
        ``front_svg`` where the SVG copy was written.
    """
    folder = Path(folder)
    repaired = result.repaired
    files = {
        "repaired_fis": write_text(folder / FIS_NAME, format_fis(repaired.fis)),
        "repaired_toml": write_text(
            folder / TOML_NAME, config_toml(repaired, FIS_NAME, result.original.repair)
        ),
        "changes_md": write_text(folder / "changes.md", changes_markdown(result)),
        "front": save_figure(result.plot(), folder / "front.png"),
    }
    svg = folder / "front.svg"
    if svg.is_file():
        files["front_svg"] = svg
    return files
