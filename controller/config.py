"""Configuration: the shipped default (TOML), a user's TOML, or a user's ``.fis``.

A configuration file has up to five tables, the first four documented in the shipped
default ``controller/default.toml``:

``[tracking]``  d_s, nu_R, nu_T, K_omega, b, T
``[robot]``     r_w, l, wheel_speed_max, plant (``"unicycle"`` or ``"bicycle"``),
                wheelbase (the bicycle's L [m])
``[fuzzy]``     name, angle_unit, the five methods, ``inputs.d``, ``inputs.phi``,
                ``output.dtheta`` (each a ``range`` and its ``terms``), or instead
                ``fis = "path/to/model.fis"`` (relative to the TOML file).
``[roles]``     for a ``fuzzy.fis`` system: which input is the distance and which
                the bearing, which output steers and which sets the speed, their
                units and signs, and values for other inputs
                (:data:`fuzzytrack.controller.roles.ROLE_KEYS`); what is not given
                is inferred (:func:`fuzzytrack.controller.roles.infer_wiring`).
``[repair]``    the search space of ``fuzzytrack repair``: kept raw on
                :attr:`Config.repair` (it is not part of the controller) and checked
                by :mod:`fuzzytrack.analysis.repair.space`.

A file gives only what differs from the shipped default: a missing key of
``[tracking]`` or ``[robot]`` keeps its default, a missing ``[fuzzy]`` the
paper's fuzzy system; in a ``[fuzzy]`` table without ``fis``, a missing method,
name or unit keeps the default's, and ``inputs`` and ``output`` replace the
default's as a whole when given.

The rule base of a TOML configuration is the paper's Table 1 (with its mirror
image), so the term names must be the paper's.  A ``.fis`` file brings its own
rules.  Every key is checked: a misspelt or ill-typed key raises
:class:`~fuzzytrack.controller.errors.ConfigError` naming the file, the key and the reason.

Limits: a TOML file (configuration or sweep specification, :func:`read_toml`)
is UTF-8 text of at most :data:`MAX_TOML_BYTES` bytes, and a ``.fis`` at most
:data:`fuzzytrack.controller.fis.MAX_FIS_BYTES`; a larger file, or one that is not a
regular file (a directory, ``/dev/zero``), is refused before it is read; so
is a key or table header of more than :data:`MAX_KEY_PARTS` dotted parts.  A
file path given in a TOML file is one line of at most :data:`MAX_PATH_CHARS`
characters.  A number must be representable as a float (``|x| < 1.8e308``): a
longer integer or a float literal that overflows (``1e400``) is refused, not
read as infinity; write ``"inf"`` where infinity is meant (``wheel_speed_max``).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import sys
import tomllib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import ConfigError, FisError
from fuzzytrack.controller.fis import METHOD_CHOICES, format_fis, read_fis
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.paper import paper_rules
from fuzzytrack.controller.roles import Wiring, infer_wiring, paper_wiring
from fuzzytrack.controller.sugeno import FuzzySystem
from fuzzytrack.controller.textfile import excerpt, label, names, read_limited, suggest
from fuzzytrack.controller.tracking import ANGLE_UNITS, TrackingController, TrackingParams
from fuzzytrack.controller.units import PLANTS, ROLE_KEYS
from fuzzytrack.controller.variable import Term, Variable

__all__ = [
    "DEFAULT_CONFIG",
    "Config",
    "default_config",
    "file_name",
    "load_config",
    "load_fis_config",
    "parse_config",
    "parse_toml",
    "read_toml",
    "resolve_config",
]

DEFAULT_CONFIG = "default.toml"
#: Largest TOML file read (configuration or sweep specification) [bytes].
MAX_TOML_BYTES = 2_000_000
#: Most dotted parts of a TOML key or table header (``a.b.c`` has 3); no configuration
#: nests deeper than about 6, and Python's TOML parser is slow (quadratic) on long keys.
MAX_KEY_PARTS = 64
#: Longest file path a TOML file may name (``fuzzy.fis``, ``sweep.config``) [characters].
MAX_PATH_CHARS = 200

_TRACKING_KEYS = ("d_s", "nu_R", "nu_T", "K_omega", "b", "T")
_ROBOT_KEYS = ("r_w", "l", "wheel_speed_max")
_PLANT_KEYS = ("plant", "wheelbase")
_METHOD_KEYS = ("and_method", "or_method", "imp_method", "agg_method", "defuzz_method")
#: The ``.fis`` name of each method key.
_FIS_METHOD_KEYS = dict(zip(_METHOD_KEYS, ("AndMethod", "OrMethod", "ImpMethod", "AggMethod",
                                           "DefuzzMethod"), strict=True))  # fmt: skip
_FUZZY_KEYS = ("name", "angle_unit", *_METHOD_KEYS, "inputs", "output", "fis")
_POSITIVE = ("d_s", "nu_R", "K_omega", "b", "T", "r_w", "l", "wheel_speed_max")


@dataclass(frozen=True)
class Config:
    """A resolved configuration.

    Attributes
    ----------
    controller : TrackingController
        The fuzzy system and the tracking law.
    source : str
        Where it came from (file path, or ``"default"``).
    repair : mapping
        The file's ``[repair]`` table as read (empty if none): the search space of the
        repair (:mod:`fuzzytrack.analysis.repair.space` checks its keys).  Not part of
        the controller, so neither :meth:`describe` nor :meth:`hash` nor ``==`` sees it.
    """

    controller: TrackingController
    source: str
    repair: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @property
    def params(self) -> TrackingParams:
        """The tracking law's and the robot's parameters."""
        return self.controller.params

    @property
    def fis(self) -> FuzzySystem:
        """The fuzzy system (Mamdani or Sugeno)."""
        return self.controller.fis

    @property
    def is_default(self) -> bool:
        """True for the shipped default (the paper's controller)."""
        return self.source == "default"

    def describe(self) -> dict[str, Any]:
        """Every parameter as plain data (JSON-ready), the fuzzy system as ``.fis`` text."""
        params = to_jsonable(asdict(self.params))
        ctl = self.controller
        return {
            "source": self.source,
            "params": params,
            "angle_unit": ctl.angle_unit,
            "roles": ctl.wiring.describe(self.fis.inputs, self.fis.outputs),
            "plant": {"plant": ctl.plant, "wheelbase": to_jsonable(ctl.wheelbase)},
            "fis": format_fis(self.fis),
        }

    @property
    def inferred(self) -> tuple[str, ...]:
        """What was inferred about the wiring rather than declared, one sentence each."""
        return self.controller.wiring.notes

    @property
    def warnings(self) -> tuple[str, ...]:
        """What in the configuration is probably not what was meant, one sentence each.

        The safe distance outside the fuzzy distance universe (the fuzzy system sees
        every larger distance as the universe's top, so the analyses around ``d_s``
        describe the clipped controller), and a fuzzy speed output that cannot outrun
        a target of speed ``nu_T``.
        """
        ctl, p = self.controller, self.params
        lo, hi = ctl.distance_range
        out = []
        if not lo <= p.d_s <= hi:
            out.append(
                f"the safe distance d_s = {p.d_s:g} m lies outside the distance input's range "
                f"[{lo:g}, {hi:g}] m (the fuzzy system sees every distance beyond it as the "
                "end of its range); give tracking.d_s in a configuration file if that is not "
                "meant"
            )
        if not ctl.uses_speed_rule and not ctl.speed_limit > p.nu_T:
            out.append(
                f"the fuzzy speed output reaches at most {ctl.speed_limit:.4g} m/s, no faster "
                f"than the target (nu_T = {p.nu_T:g} m/s), which can therefore outrun the "
                f"robot; the analyses' speed hypothesis nu_T < nu_R uses nu_R = {p.nu_R:g} m/s"
            )
        return tuple(out)

    def hash(self) -> str:
        """SHA-256 of :meth:`describe` without the source: equal systems, equal hashes."""
        data = {k: v for k, v in self.describe().items() if k != "source"}
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def with_params(self, **changes: float) -> Config:
        """A copy with some tracking parameters replaced (validated)."""
        unknown = sorted(set(changes) - {f.name for f in fields(TrackingParams)})
        if unknown:
            raise ConfigError(f"unknown tracking parameter(s) [{names(unknown, quote=True)}]")
        params = replace(self.params, **{k: float(v) for k, v in changes.items()})
        _check_params(params, "parameter override")
        controller = replace(self.controller, params=params)
        return Config(controller, self.source, self.repair)


def _shown(value: Any) -> str:
    """``repr(value)``, cut short (:func:`fuzzytrack.controller.textfile.excerpt`)."""
    return excerpt(repr(value), quote=False)


def _table(data: dict[str, Any], key: str, where: str, path: str) -> dict[str, Any]:
    if key not in data:
        raise ConfigError(f"{path}: missing table [{where}{key}]")
    value = data[key]
    if not isinstance(value, dict):
        raise ConfigError(f"{path}: {where}{key} must be a table, got {type(value).__name__}")
    return value


def _check_keys(table: dict[str, Any], allowed: tuple[str, ...], where: str, path: str) -> None:
    for key in table:
        if key not in allowed:
            name = f"{where}.{label(key)}" if where else label(key)
            raise ConfigError(
                f"{path}: unknown key {name}{suggest(key, allowed, ignore_case=True)}; "
                f"allowed: {', '.join(allowed)}"
            )


def _float(table: dict[str, Any], key: str, where: str, path: str) -> float:
    if key not in table:
        raise ConfigError(f"{path}: missing key {where}.{key}")
    value = table[key]
    if isinstance(value, str) and value.strip().lower() in ("inf", "+inf"):
        return math.inf
    if not is_number(value):
        raise ConfigError(f"{path}: {where}.{key} must be a number, got {_shown(value)}")
    number = as_float(value, f"{where}.{key}", path)
    if math.isnan(number):
        raise ConfigError(f"{path}: {where}.{key} must be a number, got nan")
    return number


def is_number(value: Any) -> bool:
    """Whether a TOML value is a number (an int or a float, not a bool)."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def as_float(value: int | float, where: str, path: str) -> float:
    """A TOML number as a float; an integer beyond the float range is a :class:`ConfigError`."""
    if isinstance(value, int) and abs(value) > sys.float_info.max:
        digits = len(str(abs(value)))
        raise ConfigError(
            f"{path}: {where} = an integer of {digits} digits is too large "
            f"(a number must be below {sys.float_info.max:.3g} in size)"
        )
    return float(value)


def _check_params(params: TrackingParams, path: str) -> None:
    for key in _POSITIVE:
        value = getattr(params, key)
        if not value > 0:
            raise ConfigError(f"{path}: {key} = {value} must be positive")
    if not (params.nu_T >= 0 and math.isfinite(params.nu_T)):
        raise ConfigError(f"{path}: nu_T = {params.nu_T} must be finite and non-negative")
    for key in ("d_s", "nu_R", "K_omega", "b", "T", "r_w", "l"):
        if not math.isfinite(getattr(params, key)):
            raise ConfigError(f"{path}: {key} = {getattr(params, key)} must be finite")


def _variable(table: dict[str, Any], name: str, where: str, path: str) -> Variable:
    _check_keys(table, ("range", "terms"), where, path)
    bounds = table.get("range")
    if not isinstance(bounds, list) or len(bounds) != 2 or not all(map(is_number, bounds)):
        raise ConfigError(f"{path}: {where}.range must be [lo, hi], got {_shown(bounds)}")
    lo, hi = (as_float(b, f"{where}.range[{i}]", path) for i, b in enumerate(bounds))
    terms_table = _table(table, "terms", f"{where}.", path)
    terms = []
    for term, spec in terms_table.items():
        here = f"{where}.terms.{label(term)}"
        if not isinstance(spec, dict):
            raise ConfigError(f"{path}: {here} must be {{ mf = ..., params = [...] }}")
        _check_keys(spec, ("mf", "params"), here, path)
        if "mf" not in spec or "params" not in spec:
            raise ConfigError(f"{path}: {here} needs both 'mf' and 'params'")
        params = spec["params"]
        if not isinstance(params, list) or not all(map(is_number, params)):
            raise ConfigError(
                f"{path}: {here}.params must be a list of numbers, got {_shown(params)}"
            )
        if not isinstance(spec["mf"], str):
            raise ConfigError(
                f"{path}: {here}.mf must be the name of a membership function (a string), "
                f"got {_shown(spec['mf'])}"
            )
        numbers = tuple(as_float(p, f"{here}.params[{i}]", path) for i, p in enumerate(params))
        try:
            terms.append(Term(term, spec["mf"], numbers))
        except FisError as exc:
            raise ConfigError(f"{path}: {here}: {exc}") from None
    try:
        return Variable(name, lo, hi, tuple(terms))
    except FisError as exc:
        raise ConfigError(f"{path}: {where}: {exc}") from None


def _single(table: dict[str, Any], where: str, path: str) -> tuple[str, dict[str, Any]]:
    if len(table) != 1:
        raise ConfigError(
            f"{path}: [{where}] must hold exactly one variable, got [{names(table, quote=True)}]"
        )
    ((name, body),) = table.items()
    if not isinstance(body, dict):
        raise ConfigError(f"{path}: {where}.{label(name)} must be a table")
    return name, body


def _fuzzy(
    table: dict[str, Any], roles: dict[str, Any], plant: str, path: str, base_dir: Path
) -> tuple[FuzzySystem, Wiring]:
    _check_keys(table, _FUZZY_KEYS, "fuzzy", path)
    if "fis" in table:
        extra = sorted(set(table) - {"fis", "angle_unit"})
        if extra:
            raise ConfigError(f"{path}: fuzzy.fis is given, so fuzzy.{extra[0]} must not be")
        if "angle_unit" in table:  # the unit of both angles, unless [roles] says otherwise
            unit = _angle_unit(table, path)
            roles = {"bearing_unit": unit, "steer_unit": unit} | roles
        fis_path = base_dir / file_name(table["fis"], "fuzzy.fis", path)
        return _wired(read_fis(fis_path), roles, plant, str(fis_path))
    if roles:
        raise ConfigError(
            f"{path}: [roles] applies to a fuzzy system read from a .fis file (fuzzy.fis); "
            "a [fuzzy] table defines the paper's inputs d, phi and one steering output"
        )
    unit = _angle_unit(table, path)
    inputs_table = _table(table, "inputs", "fuzzy.", path)
    if list(inputs_table) != ["d", "phi"]:
        raise ConfigError(
            f"{path}: [fuzzy.inputs] must define d and then phi, "
            f"got [{names(inputs_table, quote=True)}]"
        )
    inputs = tuple(
        _variable(body, name, f"fuzzy.inputs.{name}", path) for name, body in inputs_table.items()
    )
    out_name, out_body = _single(_table(table, "output", "fuzzy.", path), "fuzzy.output", path)
    output = _variable(out_body, out_name, f"fuzzy.output.{label(out_name)}", path)
    methods = {key: _method(table, key, path) for key in _METHOD_KEYS}
    name = table.get("name", "fis")
    if not isinstance(name, str):
        raise ConfigError(f"{path}: fuzzy.name must be a string, got {_shown(name)}")
    try:
        rules = tuple(paper_rules(inputs, (output,)))
        fis = Mamdani(inputs, (output,), rules, name=name, **methods)
    except FisError as exc:
        raise ConfigError(f"{path}: [fuzzy]: {exc}") from None
    if plant != "unicycle":
        raise ConfigError(
            f"{path}: the paper's [fuzzy] system steers by a heading correction, which does "
            f"not fit the {plant} plant: give a .fis whose output is a wheel angle (fuzzy.fis)"
        )
    return fis, paper_wiring(unit)


def _angle_unit(table: dict[str, Any], path: str) -> str:
    unit = table.get("angle_unit", "deg")
    if unit not in ANGLE_UNITS:
        raise ConfigError(
            f"{path}: fuzzy.angle_unit must be one of {ANGLE_UNITS}, got {_shown(unit)}"
        )
    return unit


def _method(table: dict[str, Any], key: str, path: str) -> str:
    """The method ``fuzzy.<key>`` (``defuzz_method``), one of the engine's choices."""
    if key not in table:
        raise ConfigError(f"{path}: missing key fuzzy.{key}")
    value = table[key]
    if not isinstance(value, str):
        raise ConfigError(f"{path}: fuzzy.{key} must be a string, got {_shown(value)}")
    choices = METHOD_CHOICES[_FIS_METHOD_KEYS[key]]
    if value not in choices:
        raise ConfigError(
            f"{path}: fuzzy.{key} {excerpt(value)} is not supported "
            f"(choose one of {', '.join(choices)})"
        )
    return value


def file_name(value: Any, where: str, path: str) -> str:
    """A file path given in a TOML file: a string of one line, at most :data:`MAX_PATH_CHARS`.

    Parameters
    ----------
    value : object
        The value read from the file.
    where : str
        The key it was read from, for the error message.
    path : str
        Name of the TOML file, for the error message.

    Returns
    -------
    str
        ``value``, checked.

    Raises
    ------
    ConfigError
        If ``value`` is not a non-empty printable string of at most :data:`MAX_PATH_CHARS`.
    """
    if not (isinstance(value, str) and value and value.isprintable()):
        raise ConfigError(f"{path}: {where} must be a file path on one line, got {_shown(value)}")
    if len(value) > MAX_PATH_CHARS:
        raise ConfigError(
            f"{path}: {where} = {excerpt(value)} is longer than {MAX_PATH_CHARS} characters"
        )
    return value


def _wired(
    fis: FuzzySystem, roles: dict[str, Any], plant: str, path: str
) -> tuple[FuzzySystem, Wiring]:
    """``fis`` and its wiring (:func:`~fuzzytrack.controller.roles.infer_wiring`).

    Errors name ``path``.
    """
    try:
        return fis, infer_wiring(fis, roles, plant, path)
    except ConfigError as exc:
        text = str(exc)
        raise ConfigError(text if text.startswith(path) else f"{path}: {text}") from None


def parse_config(data: dict[str, Any], path: str, base_dir: Path | None = None) -> Config:
    """Build a :class:`Config` from parsed TOML ``data`` (``path`` names it in errors).

    What ``data`` does not give is the shipped default's (see the module docstring).

    Parameters
    ----------
    data : dict
        The parsed TOML document.
    path : str
        Name of the document, for error messages.
    base_dir : Path, optional
        Folder that relative file names in ``data`` are read from (the current folder if None).

    Returns
    -------
    Config
        The configuration.
    """
    _check_keys(data, ("tracking", "robot", "fuzzy", "roles", "repair"), "", path)
    repair = _table(data, "repair", "", path) if "repair" in data else {}
    data = _over_default(data, path)
    tracking, robot, roles = data["tracking"], data["robot"], data["roles"]
    _check_keys(tracking, _TRACKING_KEYS, "tracking", path)
    _check_keys(robot, _ROBOT_KEYS + _PLANT_KEYS, "robot", path)
    _check_keys(roles, ROLE_KEYS, "roles", path)
    values = {k: _float(tracking, k, "tracking", path) for k in _TRACKING_KEYS}
    values |= {k: _float(robot, k, "robot", path) for k in _ROBOT_KEYS}
    params = TrackingParams(**values)
    _check_params(params, path)
    plant, wheelbase = _plant(robot, path)
    fis, wiring = _fuzzy(data["fuzzy"], roles, plant, path, base_dir or Path("."))
    return Config(_controller(fis, params, wiring, plant, wheelbase, path), path, repair)


def _controller(
    fis: Mamdani,
    params: TrackingParams,
    wiring: Wiring,
    plant: str,
    wheelbase: float,
    path: str,
) -> TrackingController:
    """The :class:`TrackingController`, its refusal naming ``path``."""
    try:
        return TrackingController(fis, params, wiring, plant, wheelbase)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _plant(robot: dict[str, Any], path: str) -> tuple[str, float]:
    """The robot model ``[robot] plant`` and its wheelbase [m] (NaN for a unicycle)."""
    plant = robot.get("plant", "unicycle")
    if plant not in PLANTS:
        raise ConfigError(
            f"{path}: robot.plant must be one of {', '.join(PLANTS)}, got {_shown(plant)}"
        )
    if plant == "unicycle":
        if "wheelbase" in robot:
            raise ConfigError(f'{path}: robot.wheelbase is for plant = "bicycle" only')
        return plant, math.nan
    if "wheelbase" not in robot:
        raise ConfigError(f'{path}: plant = "bicycle" needs robot.wheelbase, L [m]')
    wheelbase = _float(robot, "wheelbase", "robot", path)
    if not 0.0 < wheelbase < math.inf:
        raise ConfigError(f"{path}: robot.wheelbase = {wheelbase} must be positive and finite")
    return plant, wheelbase


@cache
def _default_text() -> str:
    return (
        resources.files("fuzzytrack.controller")
        .joinpath(DEFAULT_CONFIG)
        .read_text(encoding="utf-8")
    )


def _over_default(data: dict[str, Any], path: str) -> dict[str, Any]:
    """``data`` completed by the shipped default, table by table (module docstring)."""
    default = parse_toml(_default_text(), "default")
    merged = {"roles": dict(_table(data, "roles", "", path)) if "roles" in data else {}}
    for key in ("tracking", "robot"):
        mine = _table(data, key, "", path) if key in data else {}
        merged[key] = default[key] | mine
    if "fuzzy" not in data:
        merged["fuzzy"] = default["fuzzy"]
        return merged
    fuzzy = _table(data, "fuzzy", "", path)
    if "fis" in fuzzy:
        merged["fuzzy"] = fuzzy
    else:
        merged["fuzzy"] = default["fuzzy"] | fuzzy
    return merged


class _FloatOverflow(Exception):
    """A TOML float literal beyond the float range (``1e400``), which Python reads as inf."""


def _parse_float(text: str) -> float:
    value = float(text)
    if math.isinf(value) and "inf" not in text:
        raise _FloatOverflow(text)
    return value


#: The tokens of TOML text that matter for counting the parts of a dotted key: the
#: start of a multi-line string, a part (a quoted string or a bare word), a dot, a
#: newline, blanks and comments; anything else ends a key.
_TOML_TOKEN = re.compile(
    r"""(?P<multi>"{3}|'{3})"""
    r"""|(?P<part>"(?:[^"\\\n]|\\.)*"?|'[^'\n]*'?|[A-Za-z0-9_-]+)"""
    r"""|(?P<dot>\.)|(?P<newline>\n)|(?P<blank>[ \t]+|#[^\n]*)|(?P<other>.)""",
    re.DOTALL,
)
#: The rest of a multi-line string after its opening quotes (up to two quotes may end it).
_MULTI_END = {
    '"""': re.compile(r'''(?:[^"\\]|\\.|"(?!""))*"""(?:"{1,2}(?!"))?''', re.DOTALL),
    "'''": re.compile(r"""(?:[^']|'(?!''))*'''(?:'{1,2}(?!'))?""", re.DOTALL),
}


def _check_key_parts(text: str, path: str) -> None:
    """Refuse a key or table header of more than :data:`MAX_KEY_PARTS` dotted parts.

    Linear in the length of ``text``: a scan of its tokens that counts the parts
    (bare words or quoted strings joined by dots) of each dotted run, skipping
    strings and comments, so that a dot inside a string is no part (and a number
    such as ``2.5`` has only two).
    """
    if all(line.count(".") < MAX_KEY_PARTS for line in text.splitlines()):
        return  # no line has that many dots
    line, parts, after_dot, pos = 1, 0, False, 0
    while pos < len(text):
        token = _TOML_TOKEN.match(text, pos)
        kind, pos = token.lastgroup, token.end()
        if kind == "part":
            parts = parts + 1 if after_dot else 1
            after_dot = False
            if parts > MAX_KEY_PARTS:
                raise ConfigError(
                    f"{path}: line {line}: a key of more than {MAX_KEY_PARTS} dotted parts "
                    f"(a configuration nests about 6 deep)"
                )
        elif kind == "dot":
            after_dot, parts = (True, parts) if parts and not after_dot else (False, 0)
        elif kind != "blank":
            parts, after_dot = 0, False
            if kind == "newline":
                line += 1
            elif kind == "multi":
                end = _MULTI_END[token.group()].match(text, pos)
                stop = end.end() if end else len(text)
                line += text.count("\n", pos, stop)
                pos = stop


def parse_toml(text: str, path: str) -> dict[str, Any]:
    """Parse TOML ``text`` (``path`` names it in errors).

    Parameters
    ----------
    text : str
        The TOML text.
    path : str
        Name of the document, for error messages.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ConfigError
        If it is not valid TOML (or nests arrays or tables deeper than
        Python's parser recurses, or has a key of more than
        :data:`MAX_KEY_PARTS` dotted parts, naming the line), or holds a
        float literal beyond the float range or an integer of more digits than
        Python converts (4300).
    """
    _check_key_parts(text, path)
    try:
        return tomllib.loads(text, parse_float=_parse_float)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ConfigError(f"{path}: not valid TOML: arrays or tables nested too deep") from None
    except _FloatOverflow as exc:
        raise ConfigError(
            f"{path}: the number {excerpt(str(exc), quote=False)} is too large "
            f"(a number must be below {sys.float_info.max:.3g} in size)"
        ) from None
    except ValueError as exc:  # int() of more than sys.get_int_max_str_digits() digits
        reason = str(exc).split(";")[0]
        raise ConfigError(f"{path}: not valid TOML: a number is too long ({reason})") from None


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read and parse a TOML file: UTF-8, at most :data:`MAX_TOML_BYTES` bytes.

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ConfigError
        Naming the file: it cannot be read, is not a regular file, is too
        large (checked before reading), is not UTF-8 (naming the byte offset
        and line) or not valid TOML (:func:`parse_toml`).
    """
    data = read_limited(path, MAX_TOML_BYTES, lambda reason: ConfigError(f"{path}: {reason}"))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ConfigError(
            f"{path}: not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start} "
            f"(line {line})"
        ) from None
    return parse_toml(text, str(path))


def default_config() -> Config:
    """The shipped default: the paper's controller (``controller/default.toml``).

    Returns
    -------
    Config
        The configuration of ``controller/default.toml``.
    """
    return parse_config(parse_toml(_default_text(), "default"), "default")


def load_config(
    path: str | Path,
    roles: Mapping[str, Any] | None = None,
    robot: Mapping[str, Any] | None = None,
) -> Config:
    """Load a user's TOML configuration (only what differs from the shipped default).

    Parameters
    ----------
    path : str or Path
        The TOML file; relative file names in it are read from its folder.
    roles : mapping, optional
        ``[roles]`` keys that replace the file's (the command-line options).
    robot : mapping, optional
        ``[robot]`` keys that replace the file's (``plant``, ``wheelbase``).

    Returns
    -------
    Config
        The configuration.
    """
    p = Path(path)
    data = read_toml(p)
    data = _with_overrides(data, roles, robot, str(p))
    return parse_config(data, str(p), p.parent)


def _with_overrides(
    data: dict[str, Any],
    roles: Mapping[str, Any] | None,
    robot: Mapping[str, Any] | None,
    path: str,
) -> dict[str, Any]:
    data = dict(data)
    for key, given in (("roles", roles), ("robot", robot)):
        given = {k: v for k, v in (given or {}).items() if v is not None}
        if given:
            table = _table(data, key, "", path) if key in data else {}
            data[key] = table | given
    return data


def load_fis_config(
    fis_path: str | Path,
    base: Config | None = None,
    roles: Mapping[str, Any] | None = None,
    robot: Mapping[str, Any] | None = None,
) -> Config:
    """A user's ``.fis`` as the fuzzy part, with the default (or ``base``) tracking law.

    The roles, units and signs of its inputs and outputs are ``roles`` where given,
    and inferred otherwise (:func:`fuzzytrack.controller.roles.infer_wiring`,
    which records why in :attr:`Config.inferred`).

    Parameters
    ----------
    fis_path : str or Path
        The MATLAB ``.fis`` file.
    base : Config, optional
        The configuration whose tracking law and robot are kept; the shipped default if None.
    roles : mapping, optional
        ``[roles]`` keys (:data:`fuzzytrack.controller.roles.ROLE_KEYS`).
    robot : mapping, optional
        ``plant`` and ``wheelbase`` of the robot (a unicycle if not given).

    Returns
    -------
    Config
        ``base`` with the fuzzy system of ``fis_path``.
    """
    base = base or default_config()
    robot = {k: v for k, v in (robot or {}).items() if v is not None}
    plant, wheelbase = _plant(robot, str(fis_path))
    roles = {k: v for k, v in (roles or {}).items() if v is not None}
    fis, wiring = _wired(read_fis(fis_path), roles, plant, str(fis_path))
    controller = _controller(fis, base.params, wiring, plant, wheelbase, str(fis_path))
    return Config(controller, str(fis_path))


def resolve_config(
    config: str | None = None,
    fis: str | None = None,
    roles: Mapping[str, Any] | None = None,
    robot: Mapping[str, Any] | None = None,
) -> Config:
    """The configuration a command was asked for: ``--config FILE``, ``--fis FILE`` or default.

    Parameters
    ----------
    config : str, optional
        A TOML configuration file (``--config``).
    fis : str, optional
        A ``.fis`` file (``--fis``), with the default tracking law.
    roles : mapping, optional
        Roles, units and signs given on the command line (``--distance-input`` ...);
        they replace the configuration's ``[roles]`` keys.
    robot : mapping, optional
        ``plant`` and ``wheelbase`` given on the command line.

    Returns
    -------
    Config
        The configuration of ``config``, else of ``fis``, else the shipped default.
    """
    if config and fis:
        raise ConfigError("give --config or --fis, not both")
    if config:
        return load_config(config, roles, robot)
    if fis:
        return load_fis_config(fis, roles=roles, robot=robot)
    declared = sorted(k for k, v in {**(roles or {}), **(robot or {})}.items() if v is not None)
    if declared:
        raise ConfigError(
            f"{', '.join(declared)}: roles and the robot model apply to a controller given by "
            "--fis FILE or --config FILE (the shipped default is the paper's)"
        )
    return default_config()
