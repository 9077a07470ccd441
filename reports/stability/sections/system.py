"""Report section 1: the system analysed (parameters, sets, rules, provenance).

Also how the report names the system: :func:`is_paper_system` tells the shipped
default from a user's system, whose text names it (:func:`system_name`,
:func:`of_system`) and its variables (:func:`variables_text`).
"""

from __future__ import annotations

import math
import platform
from dataclasses import asdict
from functools import cache
from importlib import metadata
from typing import Any

from fuzzytrack.controller.config import Config, default_config
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.sugeno import FuzzySystem, Sugeno
from fuzzytrack.reports.plots.controller import plot_membership
from fuzzytrack.reports.stability.assembly.builder import ReportContext
from fuzzytrack.reports.stability.assembly.document import (
    Code,
    Figure,
    Paragraph,
    Section,
    Table,
    literal,
)
from fuzzytrack.reports.text import num4

#: Packages whose versions the report records.
PACKAGES = ("fuzzytrack", "numpy", "scipy", "sympy", "control", "casadi", "matplotlib")

#: The velocity rule as document text.
_VELOCITY_RULE = r"$V = \nu_R \operatorname{sat}((d - d_s)/b)$"

#: Each parameter's symbol (LaTeX), unit and meaning (document text).
PARAM_DOC = {
    "d_s": (r"d_s", "m", "safe tracking distance"),
    "nu_R": (r"\nu_R", "m/s", "robot's maximum linear speed"),
    "nu_T": (r"\nu_T", "m/s", "bound on the target's speed, (7)"),
    "K_omega": (r"K_\omega", "1/s", r"steering gain, $\Omega = K_\omega\, \Delta\theta$"),
    "b": ("b", "m", "velocity band of the rule " + _VELOCITY_RULE),
    "T": (r"T", "s", "sampling period of (20)"),
    "r_w": (r"r_w", "m", "wheel radius"),
    "l": (r"l", "m", "track width"),
    "wheel_speed_max": (r"\omega_{max}", "rad/s", "wheel-speed limit"),
}


def parameter_rows(params: dict[str, float]) -> tuple[tuple[str, str, str, str], ...]:
    """The parameters table's rows: symbol (and configuration key), value, unit, meaning.

    Parameters
    ----------
    params : dict of str to float
        :class:`~fuzzytrack.controller.config.Params` as a dict (SI units).

    Returns
    -------
    tuple of (str, str, str, str)
        Document text; values with 4 significant digits (:func:`num4`).
    """
    rows = []
    for key, value in params.items():
        symbol, unit, meaning = PARAM_DOC.get(key, ("", "", ""))
        name = f"${symbol}$ (`{key}`)" if symbol else f"`{key}`"
        rows.append((name, num4(value), unit, meaning))
    return tuple(rows)


def package_versions() -> dict[str, str]:
    """Installed versions of the packages the analysis depends on, and Python's."""
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


@cache
def _paper_fis() -> str:
    """The shipped default's fuzzy system as ``.fis`` text."""
    return default_config().describe()["fis"]


def is_paper_system(config: Config) -> bool:
    """Whether ``config``'s fuzzy system is the paper's (the shipped default's).

    The report's text says "the paper's fuzzy controller" for it and names the
    system (its ``.fis`` name and variables) for any other.

    Parameters
    ----------
    config : Config
        The configuration analysed (its tracking parameters may differ).

    Returns
    -------
    bool
        True when its fuzzy system, written as ``.fis`` text, is the default's.
    """
    return config.describe()["fis"] == _paper_fis()


def system_name(config: Config) -> str:
    """The fuzzy system's name as document text, quoted: ``'gappy'``.

    Parameters
    ----------
    config : Config

    Returns
    -------
    str
        Escaped (:func:`~fuzzytrack.reports.stability.assembly.document.literal`).
    """
    return f"'{literal(config.fis.name)}'"


def of_system(config: Config) -> str:
    """``""`` for the paper's system, else ``" of 'gappy'"`` (to follow a noun).

    Parameters
    ----------
    config : Config

    Returns
    -------
    str
    """
    return "" if is_paper_system(config) else f" of {system_name(config)}"


def variables_text(config: Config) -> str:
    """Which of the system's variables play d, phi and dtheta, with their units.

    Parameters
    ----------
    config : Config

    Returns
    -------
    str
        ``"$d$ = input 'Distance' [m], $\\varphi$ = input 'Angle' [deg], steering = output
        'Steer' [deg]"`` as document text (the wiring's roles and units).
    """
    fis, w = config.fis, config.controller.wiring
    (a, b), out = (
        (fis.inputs[w.distance.index], fis.inputs[w.bearing.index]),
        fis.outputs[w.steer.index],
    )
    return (
        f"$d$ = input '{literal(a.name)}' [{w.distance.unit}], $\\varphi$ = input "
        f"'{literal(b.name)}' "
        f"[{w.bearing.unit}], steering = output '{literal(out.name)}' [{w.steer.unit}]"
    )


def clause_text(variables, codes, joiner: str) -> str:
    """``"d is near and phi is not rb"``: the named terms of one side of a rule."""
    parts = []
    for var, code in zip(variables, codes, strict=True):
        if code:
            negation = "not " if code < 0 else ""
            parts.append(f"{var.name} is {negation}{var.terms[abs(code) - 1].name}")
    return joiner.join(parts)


def rule_text(fis: FuzzySystem, rule: Rule) -> tuple[str, str]:
    """The ``if`` and ``then`` parts of a rule, in words."""
    return (
        clause_text(fis.inputs, rule.antecedent, f" {rule.connective} "),
        clause_text(fis.outputs, rule.consequent, ", "),
    )


def consequent_table(fis: Sugeno) -> Table:
    """The output functions of a Sugeno system: ``z = a_1 x_1 + ... + a_n x_n + c``.

    Parameters
    ----------
    fis : Sugeno
        The system.

    Returns
    -------
    Table
        One row per output term: output, term, kind and the function in words.
    """
    rows = []
    for var in fis.outputs:
        for term in var.terms:
            parts = [
                f"{num4(a)} {literal(x.name)}"
                for a, x in zip(term.coefficients, fis.inputs, strict=False)
                if a != 0
            ]
            formula = " + ".join([*parts, num4(term.constant)])
            rows.append((literal(var.name), literal(term.name), term.shape, formula))
    return Table(
        ("output", "term", "kind", "value"),
        tuple(rows),
        "Output functions of the Sugeno system (its rules' consequents).",
    )


def rule_grid(fis: FuzzySystem) -> Table | None:
    """The rule base as a grid (input-1 terms by input-2 terms), if it is one.

    Names are escaped as document text
    (:func:`fuzzytrack.reports.stability.assembly.document.literal`).
    Returns None unless the system has two inputs and one output and every rule
    is an un-negated AND rule naming both inputs with weight 1, at most one per cell.
    """
    if len(fis.inputs) != 2 or len(fis.outputs) != 1:
        return None
    a, b = fis.inputs
    out = fis.outputs[0]
    cells: dict[tuple[int, int], str] = {}
    for rule in fis.rules:
        i, j = rule.antecedent
        (c,) = rule.consequent
        if i <= 0 or j <= 0 or c <= 0 or rule.connective != "and" or rule.weight != 1.0:
            return None
        if (i, j) in cells:
            return None
        cells[(i, j)] = literal(out.terms[c - 1].name)
    rows = tuple(
        (
            literal(a.terms[i - 1].name),
            *(cells.get((i, j), "-") for j in range(1, len(b.terms) + 1)),
        )
        for i in range(1, len(a.terms) + 1)
    )
    header = (f"{literal(a.name)} \\\\ {literal(b.name)}", *(literal(t.name) for t in b.terms))
    return Table(
        header, rows, f"Rule base: the {literal(out.name)} set chosen for each pair of sets."
    )


def wiring_table(roles: dict[str, Any], plant: str, wheelbase: float) -> Table:
    """How the fuzzy system sits in the loop: each role, its variable, unit and sign.

    Parameters
    ----------
    roles : dict
        :meth:`fuzzytrack.controller.roles.Wiring.describe`.
    plant : str
        ``"unicycle"`` or ``"bicycle"``.
    wheelbase : float
        The bicycle's ``L`` [m] (NaN for a unicycle).

    Returns
    -------
    Table
        One row per role, then the plant.
    """
    kind = roles["steer_kind"].replace("_", " ")
    rows = [
        ("distance $d$", literal(roles["distance"]), roles["distance_unit"], ""),
        (
            r"bearing $\varphi$",
            literal(roles["bearing"]),
            roles["bearing_unit"],
            f"positive: target on the robot's {roles['bearing_sign']}",
        ),
        (
            f"steering ({kind})",
            literal(roles["steer"]),
            roles["steer_unit"],
            f"positive: turns {roles['steer_sign']}",
        ),
        (
            "speed $V$",
            literal(roles["speed"]) if roles["speed"] else "(velocity rule)",
            roles["speed_unit"] or "m/s",
            "fuzzy speed output" if roles["speed"] else _VELOCITY_RULE,
        ),
    ]
    rows += [(f"held input {literal(k)}", num4(v), "", "") for k, v in roles["hold"].items()]
    robot = "unicycle (differential drive)" if plant == "unicycle" else "bicycle (car-like)"
    rows.append(("plant", robot, "m" if plant == "bicycle" else "", _wheelbase(wheelbase)))
    return Table(
        ("role", "variable", "unit", "convention"),
        tuple(rows),
        "How the fuzzy system is wired into the tracking loop.",
    )


def _wheelbase(wheelbase: float) -> str:
    return "" if math.isnan(wheelbase) else f"wheelbase $L$ = {num4(wheelbase)} m"


def _inferred_row(note: str) -> tuple[str, str]:
    """A note of :attr:`Config.inferred` as (what, why), split at its first colon."""
    what, _, why = note.partition(": ")
    return literal(what), literal(why[:1].upper() + why[1:]) + "."


def membership_caption(fis: FuzzySystem, units: dict[str, str], sugeno: bool) -> str:
    """What the membership figure shows: each variable's terms over its range.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The fuzzy system.
    units : dict of str to str
        Unit of each variable that has a role in the loop, by name.
    sugeno : bool
        Whether the outputs are Sugeno consequents (not plotted).

    Returns
    -------
    str
        Document text.
    """
    plotted = list(fis.inputs) if sugeno else [*fis.inputs, *fis.outputs]
    parts = []
    for v in plotted:
        unit = f" {units[v.name]}" if v.name in units else ""
        names = ", ".join(literal(t.name) for t in v.terms)
        parts.append(
            f"{literal(v.name)}: {len(v.terms)} terms ({names}) over "
            f"[{num4(v.lo)}, {num4(v.hi)}]{unit}"
        )
    return (
        "Membership functions, one curve per term; where two curves overlap, two rules "
        "fire and their outputs blend. "
        + "; ".join(parts)
        + ("." if not sugeno else "; the outputs are Sugeno consequents (table below).")
    )


def build(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The system section: every parameter, the sets (plotted), the rules, provenance."""
    config = ctx.config
    fis = config.fis
    controller = config.controller
    unit = controller.angle_unit
    roles = controller.wiring.describe(fis.inputs, fis.outputs)
    units = {
        roles["distance"]: roles["distance_unit"],
        roles["bearing"]: roles["bearing_unit"],
        roles["steer"]: roles["steer_unit"],
    }
    if roles["speed"] is not None:
        units[roles["speed"]] = roles["speed_unit"]
    sugeno = isinstance(fis, Sugeno)
    plot_membership(fis, units, ctx.figures / "membership.png")
    params = asdict(config.params)
    versions = package_versions()
    data = {
        "source": config.source,
        "config_hash": config.hash(),
        "seed": ctx.seed,
        "quick": ctx.quick,
        "params": params,
        "angle_unit": unit,
        "roles": roles,
        "inferred": list(config.inferred),
        "warnings": list(config.warnings),
        "plant": {"plant": controller.plant, "wheelbase": controller.wheelbase},
        "fis": {
            "name": fis.name,
            "inputs": [v.name for v in fis.inputs],
            "outputs": [v.name for v in fis.outputs],
            "n_rules": len(fis.rules),
            "methods": {
                "and": fis.and_method,
                "or": fis.or_method,
                "implication": fis.imp_method,
                "aggregation": fis.agg_method,
                "defuzzification": fis.defuzz_method,
            },
            "exact_defuzzification": fis.is_exact(0),
            "type": "sugeno" if sugeno else "mamdani",
        },
        "versions": versions,
    }
    blocks: list = [
        Table(
            ("parameter", "value", "unit", "meaning"),
            parameter_rows(params),
            "Parameters of the tracking law and the robot.",
        ),
        Figure("membership.png", membership_caption(fis, units, sugeno)),
        wiring_table(roles, controller.plant, controller.wheelbase),
    ]
    if sugeno:
        blocks.append(consequent_table(fis))
    if config.warnings:
        blocks.append(Paragraph("Warning: " + " ".join(f"{literal(w)}." for w in config.warnings)))
    if config.inferred:
        blocks.append(
            Table(
                ("inferred, not declared", "why"),
                tuple(_inferred_row(note) for note in config.inferred),
                "What fuzzytrack inferred about the wiring: declare a role with its "
                "command-line option or a [roles] key to change it.",
            )
        )
    grid = rule_grid(fis)
    if grid is not None:
        blocks.append(grid)
    else:
        blocks.append(
            Table(
                ("#", "if", "then", "weight"),
                tuple(
                    (str(k), *map(literal, rule_text(fis, r)), num4(r.weight))
                    for k, r in enumerate(fis.rules, 1)
                ),
                "Rule base.",
            )
        )
    exact = (
        "as the weighted "
        + ("average" if fis.defuzz_method == "wtaver" else "sum")
        + " of the rule outputs"
        if sugeno
        else "exactly (closed form on the piecewise-linear aggregate)"
        if data["fis"]["exact_defuzzification"]
        else "by quadrature"
    )
    kind = f"Sugeno (order {fis.order})" if sugeno else "Mamdani"
    verdict = (
        f"A {len(fis.inputs)}-input, {len(fis.outputs)}-output {kind} system "
        f"{system_name(config)} with {len(fis.rules)} rules "
        f"({fis.and_method}/{fis.or_method}/{fis.imp_method}/{fis.agg_method}/"
        f"{fis.defuzz_method}), defuzzified {exact}; $d_s$ = {num4(params['d_s'])} m, "
        f"$\\nu_R$ = {num4(params['nu_R'])} m/s, $\\nu_T$ = {num4(params['nu_T'])} m/s."
    )
    if not is_paper_system(config):
        verdict += f" The tracking law reads its variables as {variables_text(config)}."
    return Section("system", "The system analysed", verdict, "info", blocks), data


def build_appendix(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The appendix: the fuzzy system as analysed (``.fis``) and the software's versions.

    Reference material, after the body: the versions are the system section's
    (``ctx.results["system"]["versions"]``, where ``report.json`` keeps them).

    Parameters
    ----------
    ctx : ReportContext
        After the system step.

    Returns
    -------
    Section
        An appendix (``appendix=True``): the ``.fis`` listing, the versions table.
    dict
        ``{"fis_lines", "packages"}``: the listing's length, the packages listed.
    """
    versions = ctx.results["system"]["versions"]
    fis_text = ctx.config.describe()["fis"]
    blocks = [
        Paragraph("The fuzzy system exactly as analysed, in MATLAB .fis format:"),
        Code(fis_text),
        Table(
            ("package", "version"),
            tuple(versions.items()),
            "Versions of the software that produced this report.",
        ),
    ]
    verdict = (
        f"The fuzzy system {system_name(ctx.config)} as analysed "
        f"({len(fis_text.splitlines())} lines of .fis) and the versions of Python and "
        f"the {len(versions) - 1} packages that produced this report."
    )
    data = {"fis_lines": len(fis_text.splitlines()), "packages": list(versions)}
    title = "The fuzzy system as analysed, and the software"
    return Section("appendix", title, verdict, "info", blocks, appendix=True), data
