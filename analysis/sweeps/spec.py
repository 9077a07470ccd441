"""The sweep specification: parameters and their ranges, the grid, what to compute.

A sweep is a TOML file (example: ``analysis/sweeps/specs/speed_noise.toml``)::

    [sweep]
    name = "speed_noise"         # optional (default: the file's stem)
    title = "..."                # optional, for plots
    seed = 2027                  # integer >= 0; every point's seed derives from it
    config = "default"           # or a fuzzytrack TOML configuration, relative to this file

    [parameters]                 # the grid is the cartesian product, first key slowest
    nu_T_ratio = { linspace = [0.1, 0.95, 18] }  # nu_T = ratio * nu_R
    noise = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]       # a list (or { list = [...] })
    K_omega = { logspace = [0.5, 8.0, 5] }       # geometric: 0.5 ... 8.0, 5 values
    d_s = 2.0                                    # a single value
    "fuzzy.inputs.d.terms.middle.params[1]" = [1.5, 2.0, 2.5]  # a TOML key (quoted)

    [simulate]                   # a task: simulation metrics of a scenario (SimulateTask)
    scenario = "circle"          # stationary, circle, sudden, spiral
    starts = 8                   # starts of the scenario (named ones first)
    seeds = 2                    # noise realisations per start (runs = starts * seeds)
    # duration, noise (if not swept), noise_distribution, integrator, engine,
    # controller, settle_tol, violation_tol: see SimulateTask

    [gains]                      # a task: the gain check of check-gains (GainsTask)
    lambda = 1.0                 # if not swept
    grid = [201, 361]            # nodes along d and phi
    disturbance = "box"          # or "disc"

    [region]                     # a task: region and ultimate bound of `region` (RegionTask)
    tier = "sampled"             # sampled, optimised or certified (labelled in every row)
    # lambda (else searched), lambdas = [lo, hi, num], grid = [d m, phi deg],
    # min_width = [d m, phi rad], disturbance: see RegionTask

    [question]                   # optional: the question the sweep answers
    along = "nu_T_ratio"
    where = { noise = 0.3 }
    metric = "simulate.safe_distance_violated.fraction"
    at_most = 0.0

    [plots]                      # optional: heat maps [x, y, metric]
    heatmaps = [["nu_T_ratio", "noise", "simulate.rms_distance_error.mean"]]

Parameters
----------
``d_s``, ``nu_R``, ``nu_T``, ``K_omega``, ``b``, ``T``
    Tracking parameters (:meth:`fuzzytrack.controller.config.Config.with_params`), SI units.
``nu_T_ratio``
    The target speed as a fraction of the robot's: ``nu_T = nu_T_ratio * nu_R``
    (with the point's ``nu_R``); excludes ``nu_T``.
``noise``
    Measurement noise amplitude as a fraction of the true ``d`` and ``phi``
    (:meth:`fuzzytrack.analysis.simulation.sensing.NoiseModel.relative`); needs ``[simulate]``.
``lambda``
    Weight of ``d`` in the paper's Lyapunov candidate ``V = phi^2 / 2 + lambda d``;
    needs ``[gains]`` or ``[region]``.
dotted keys
    Any number of the configuration's TOML, e.g. a membership-function
    breakpoint ``"fuzzy.inputs.d.terms.middle.params[1]"`` (:func:`set_dotted`).

Every key is checked when the file is read: a missing, misspelt or ill-typed
key raises :class:`~fuzzytrack.controller.errors.ConfigError` naming the file, the key
and the reason (with the closest allowed key).

Limits, checked when the file is read, before anything is allocated: the file
(and a ``config``) is UTF-8 TOML of at most
:data:`fuzzytrack.controller.config.MAX_TOML_BYTES` bytes whose numbers fit a float;
the grid has at most :data:`MAX_POINTS` points (the product of the
parameters' sizes, each ``num`` at most that too); a simulation point at most
:data:`fuzzytrack.analysis.limits.MAX_ROBOT_STEPS` robot-steps
(``starts * seeds * ceil(duration / T)`` with the smallest ``T`` of the sweep);
a gain grid, or a region's sampled grid (estimated on the base configuration's
distance universe), at most :data:`fuzzytrack.analysis.limits.MAX_GRID_NODES` nodes; a
lambda search at most :data:`MAX_LAMBDAS` lambdas.  Whether a *point* is a valid
controller (e.g. breakpoints out of order) is found when it runs: its row
records the error and the sweep goes on.

Identity and seeds: a point's id is a hash of its parameters and of the
sweep's *work* (base configuration, tasks, seed), so a changed task never
reuses stale rows, and an extended grid reuses the rows it already has.  A
point's seed is ``SeedSequence(seed, spawn_key=hash(parameters))``: the same
point gets the same noise whether it runs alone, locally or on a cluster.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import sys
from dataclasses import asdict, dataclass, replace
from importlib import resources
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np
from fuzzytrack.analysis.limits import MAX_GRID_NODES, MAX_ROBOT_STEPS
from fuzzytrack.analysis.regions.settings import DISTURBANCES, TIERS
from fuzzytrack.analysis.simulation.baselines import CONTROLLERS
from fuzzytrack.analysis.simulation.plant import INTEGRATORS
from fuzzytrack.analysis.simulation.scenarios import SCENARIOS, build_scenario
from fuzzytrack.analysis.simulation.sensing import DISTRIBUTIONS
from fuzzytrack.analysis.surface.pipeline import DEFAULT_GRID, DEFAULT_LAMBDA
from fuzzytrack.controller.config import (
    DEFAULT_CONFIG,
    Config,
    file_name,
    parse_config,
    parse_toml,
    read_toml,
)
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.textfile import excerpt, label, suggest
from fuzzytrack.controller.textfile import names as joined

#: Tracking parameters a sweep may set by name (Config.with_params).
TRACKING_PARAMETERS = ("d_s", "nu_R", "nu_T", "K_omega", "b", "T")
#: Parameters that are not configuration numbers.
SPECIAL_PARAMETERS = ("nu_T_ratio", "noise", "lambda")
#: Ways to give a parameter's values.
RANGE_KINDS = ("list", "linspace", "logspace")
#: Which parameters must be > 0 (others named here must be >= 0).
POSITIVE = ("d_s", "nu_R", "K_omega", "b", "T", "lambda")
NON_NEGATIVE = ("nu_T", "nu_T_ratio", "noise")
#: Version of the row layout; part of the work hash.
ROW_SCHEMA = 1
#: Folder of the shipped specifications, in the analysis package.
SHIPPED = "specs"

#: Fuzzy engines of the simulation task: the exact one, or the sampled surface.
ENGINES = ("exact", "lookup")

#: Most points of a grid (the product of the parameters' sizes).  Listing the
#: points alone takes about 0.1-0.5 ms each.
MAX_POINTS = 100_000
#: Most lambdas of a region's lambda search (each is a region computation).
MAX_LAMBDAS = 1_000

_TOP_KEYS = ("sweep", "parameters", "simulate", "gains", "region", "question", "plots")
_TASK_KEYS = ("simulate", "gains", "region")
_SWEEP_KEYS = ("name", "title", "seed", "config")
_SIMULATE_KEYS = (
    "scenario", "starts", "seeds", "duration", "noise", "noise_distribution",
    "integrator", "engine", "controller", "settle_tol", "violation_tol",
)  # fmt: skip
_GAINS_KEYS = ("lambda", "grid", "disturbance")
_REGION_KEYS = ("tier", "lambda", "lambdas", "grid", "min_width", "disturbance")
_QUESTION_KEYS = ("along", "where", "metric", "at_most")
_PLOTS_KEYS = ("heatmaps",)
_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_-]*)((?:\[\d+\])*)$")


def shown(value: Any) -> str:
    """``repr(value)``, cut short for a message
    (:func:`fuzzytrack.controller.textfile.excerpt`)."""
    return excerpt(repr(value), quote=False)


# ---------------------------------------------------------------- dotted keys


def parse_dotted(key: str) -> list[str | int]:
    """Split ``"a.b[1].c"`` into ``["a", "b", 1, "c"]``.

    Raises
    ------
    ConfigError
        If a segment is not ``name`` or ``name[i]...``.
    """
    path: list[str | int] = []
    for segment in key.split("."):
        match = _SEGMENT.match(segment)
        if not match:
            raise ConfigError(f"{shown(key)} is not a dotted key like 'fuzzy.inputs.d.range[1]'")
        path.append(match.group(1))
        path.extend(int(i) for i in re.findall(r"\[(\d+)\]", match.group(2)))
    return path


def _step(node: Any, part: str | int, done: str, key: str) -> Any:
    if isinstance(part, int):
        if not isinstance(node, list):
            raise ConfigError(f"{shown(key)}: {done} is not a list, it cannot take [{part}]")
        if part >= len(node):
            raise ConfigError(
                f"{shown(key)}: {done} has {len(node)} entries, [{part}] is out of range"
            )
        return node[part]
    if not isinstance(node, dict):
        raise ConfigError(f"{shown(key)}: {done} is not a table, it has no key {shown(part)}")
    if part not in node:
        where = f"{label(done)}." if done else ""
        raise ConfigError(
            f"{shown(key)}: there is no key {where}{label(part)}{suggest(part, list(node))}; "
            f"{label(done) if done else 'the configuration'} has: {joined(node)}"
        )
    return node[part]


def get_dotted(data: dict[str, Any], key: str) -> Any:
    """The value at the dotted ``key`` of a parsed TOML document.

    Raises
    ------
    ConfigError
        If the key does not exist (with the closest existing key).
    """
    node: Any = data
    done = ""
    for part in parse_dotted(key):
        node = _step(node, part, done, key)
        done = f"{done}[{part}]" if isinstance(part, int) else (f"{done}.{part}" if done else part)
    return node


def set_dotted(data: dict[str, Any], key: str, value: float) -> dict[str, Any]:
    """A deep copy of ``data`` with the number at the dotted ``key`` replaced.

    Parameters
    ----------
    data : dict
        A parsed configuration TOML (e.g. ``controller/default.toml``).
    key : str
        Table keys joined by ``.``, list indices as ``[i]``, e.g.
        ``"fuzzy.inputs.d.terms.middle.params[1]"``.
    value : float
        The new number.

    Returns
    -------
    dict
        The changed copy; ``data`` is not modified.

    Raises
    ------
    ConfigError
        If the key does not exist or does not hold a number.
    """
    current = get_dotted(data, key)
    if isinstance(current, bool) or not isinstance(current, int | float):
        raise ConfigError(
            f"{shown(key)} holds {shown(current)}, not a number: only numbers can be swept"
        )
    out = copy.deepcopy(data)
    *parents, last = parse_dotted(key)
    node: Any = out
    for part in parents:
        node = node[part]
    node[last] = float(value)
    return out


def is_dotted(name: str) -> bool:
    """Whether a parameter name is a configuration key (``"a.b"`` or ``"a[0]"``)."""
    return "." in name or "[" in name


# ---------------------------------------------------------------- the spec


@dataclass(frozen=True)
class Parameter:
    """One swept parameter.

    Attributes
    ----------
    name : str
        A tracking parameter, a special parameter or a dotted key.
    values : tuple of float
        Its values, in grid order (distinct).
    """

    name: str
    values: tuple[float, ...]


@dataclass(frozen=True)
class SimulateTask:
    """Simulation metrics of a scenario at every point
    (:mod:`fuzzytrack.analysis.simulation.scenarios`).

    Attributes
    ----------
    scenario : str
        One of :data:`SCENARIOS`.
    starts : int
        Starts of the scenario (the named ones first, then random ones seeded
        by the sweep's seed: the same starts at every point).
    seeds : int
        Noise realisations per start; the batch has ``starts * seeds`` runs.
    duration : float or None
        Horizon [s]; None: the scenario's.
    noise : float
        Noise fraction when ``noise`` is not a swept parameter.
    noise_distribution, integrator, engine, controller : str
        See :class:`fuzzytrack.analysis.simulation.sensing.NoiseModel`,
        :mod:`fuzzytrack.analysis.simulation.plant`,
        :mod:`fuzzytrack.analysis.simulation.lookup` (``"lookup"``: the sampled surface) and
        :func:`fuzzytrack.analysis.simulation.baselines.make_controllers`.
    settle_tol : float or None
        Settling band [m]; None: ``0.1 d_s``.
    violation_tol : float
        Slack below ``d_s`` that is not a violation [m].
    """

    scenario: str
    starts: int = 4
    seeds: int = 1
    duration: float | None = None
    noise: float = 0.0
    noise_distribution: str = "uniform"
    integrator: str = "euler"
    engine: str = "exact"
    controller: str = "fuzzy"
    settle_tol: float | None = None
    violation_tol: float = 1e-3


@dataclass(frozen=True)
class GainsTask:
    """The gain check of ``fuzzytrack check-gains`` at every point
    (:mod:`fuzzytrack.analysis.surface.gain_bounds`).

    Attributes
    ----------
    lam : float
        ``lambda`` of the Lyapunov candidates when it is not a swept parameter
        (``V = phi^2/2 + lambda d`` [1/m], ``W = phi^2/2 + lambda/2 (d - d_s)^2`` [1/m^2]).
    grid : (int, int)
        Nodes along ``d`` (the distance universe) and ``phi`` (``[-pi, pi]``), as
        ``fuzzytrack check-gains --grid``.
    disturbance : str
        Model of the target's motion in the corrected condition: ``"box"`` or ``"disc"``.
    """

    lam: float = DEFAULT_LAMBDA
    grid: tuple[int, int] = DEFAULT_GRID
    disturbance: str = "box"


@dataclass(frozen=True)
class RegionTask:
    """The region and ultimate bound of ``fuzzytrack region`` at every point.

    For the corrected candidate ``W = phi^2/2 + lambda/2 (d - d_s)^2``, as
    ``fuzzytrack region`` computes it (without its counterexample search,
    simulation check and gain curve).

    Attributes
    ----------
    tier : str
        ``"sampled"``, ``"optimised"`` or ``"certified"``: every row says which.
    lam : float or None
        lambda, when it is not a swept parameter; None: the tier's lambda search
        picks the one with the smallest guaranteed band (the row says which won).
    lambdas : (float, float, int) or None
        The search's lambdas, geometric ``[lo, hi, num]``; None: the module's default.
    grid : (float, float) or None
        Node spacing of the sampled surface ``(d [m], phi [deg])``; None: the default.
    min_width : (float, float) or None
        Smallest boxes of the certified tier ``(d [m], phi [rad])``; None: the default.
    disturbance : str
        ``"box"`` or ``"disc"`` target-motion set.
    """

    tier: str = "sampled"
    lam: float | None = None
    lambdas: tuple[float, float, int] | None = None
    grid: tuple[float, float] | None = None
    min_width: tuple[float, float] | None = None
    disturbance: str = "box"


@dataclass(frozen=True)
class Question:
    """A yes/no criterion along one parameter: up to which value does it hold?

    Attributes
    ----------
    along : str
        The swept parameter scanned upwards.
    where : dict
        Values of every other swept parameter (one slice of the grid).
    metric : str
        A result column, e.g. ``"simulate.safe_distance_violated.fraction"``.
    at_most : float
        The criterion ``metric <= at_most``.
    """

    along: str
    where: dict[str, float]
    metric: str
    at_most: float


@dataclass(frozen=True)
class Point:
    """One point of the grid.

    Attributes
    ----------
    index : int
        Position in the grid (first parameter slowest).
    params : dict
        ``name -> value``, in the spec's order.
    point_id : str
        Stable id (16 hex digits) from the parameters and the sweep's work hash.
    seed : int
        The point's seed (see the module docstring).
    """

    index: int
    params: dict[str, float]
    point_id: str
    seed: int


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep specification (see the module docstring).

    Attributes
    ----------
    path : str
        Where it was read from (for messages).
    name, title : str
    seed : int
    config_source : str
        ``"default"`` or the configuration file's path.
    config_data : dict
        The base configuration's parsed TOML.
    config_dir : str
        Folder the configuration's relative paths refer to.
    parameters : tuple of Parameter
    simulate : SimulateTask or None
    gains : GainsTask or None
    region : RegionTask or None
    question : Question or None
    heatmaps : tuple of (str, str, str)
        ``(x, y, metric)`` heat maps asked for (empty: the defaults).
    """

    path: str
    name: str
    title: str
    seed: int
    config_source: str
    config_data: dict[str, Any]
    config_dir: str
    parameters: tuple[Parameter, ...]
    simulate: SimulateTask | None = None
    gains: GainsTask | None = None
    region: RegionTask | None = None
    question: Question | None = None
    heatmaps: tuple[tuple[str, str, str], ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names, in grid order."""
        return tuple(p.name for p in self.parameters)

    @property
    def swept(self) -> tuple[str, ...]:
        """The parameters with more than one value."""
        return tuple(p.name for p in self.parameters if len(p.values) > 1)

    @property
    def n_points(self) -> int:
        return math.prod(len(p.values) for p in self.parameters)

    def work(self) -> dict[str, Any]:
        """What determines every row besides the point's parameters (JSON-ready)."""
        return {
            "schema": ROW_SCHEMA,
            "seed": self.seed,
            "config": self.config_data,
            "simulate": asdict(self.simulate) if self.simulate else None,
            "gains": asdict(self.gains) if self.gains else None,
            "region": asdict(self.region) if self.region else None,
        }

    def work_hash(self) -> str:
        """SHA-256 of :meth:`work` (hex)."""
        return hashlib.sha256(canonical(self.work()).encode()).hexdigest()

    def points(self) -> list[Point]:
        """Every point of the grid (cartesian product, first parameter slowest)."""
        work = self.work_hash()
        names = self.names
        return [
            make_point(i, dict(zip(names, values, strict=True)), work, self.seed)
            for i, values in enumerate(product(*(p.values for p in self.parameters)))
        ]


def canonical(data: Any) -> str:
    """Canonical JSON text (sorted keys, no spaces, exact float repr)."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def point_seed(seed: int, params: dict[str, float]) -> int:
    """The seed of the point ``params``: ``SeedSequence(seed, spawn_key=hash(params))``.

    Returns
    -------
    int
        A 63-bit integer (the first word of that sequence's state).
    """
    digest = hashlib.sha256(canonical(params).encode()).digest()
    words = tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4))
    state = np.random.SeedSequence(seed, spawn_key=words).generate_state(1, np.uint64)
    return int(state[0] >> np.uint64(1))


def make_point(index: int, params: dict[str, float], work_hash: str, seed: int) -> Point:
    """A :class:`Point` with its stable id and seed."""
    text = canonical({"work": work_hash, "params": params})
    point_id = hashlib.sha256(text.encode()).hexdigest()[:16]
    return Point(index, params, point_id, point_seed(seed, params))


def point_config(spec: SweepSpec, params: dict[str, float]) -> Config:
    """The controller configuration of the point ``params``.

    Dotted keys edit the base TOML (then re-parsed, so every check of
    :func:`fuzzytrack.controller.config.parse_config` applies); tracking parameters go
    through :meth:`~fuzzytrack.controller.config.Config.with_params`; ``nu_T_ratio`` sets
    ``nu_T = nu_T_ratio * nu_R``.

    Raises
    ------
    ConfigError
        If the point is not a valid configuration.
    """
    data = spec.config_data
    for name, value in params.items():
        if is_dotted(name):
            data = set_dotted(data, name, value)
    source = f"{spec.config_source} (sweep point {canonical(params)})"
    config = parse_config(data, source, Path(spec.config_dir))
    changes = {k: v for k, v in params.items() if k in TRACKING_PARAMETERS}
    if "nu_T_ratio" in params:
        nu_R = changes.get("nu_R", config.params.nu_R)
        changes["nu_T"] = params["nu_T_ratio"] * nu_R
    return config.with_params(**changes) if changes else config


# ---------------------------------------------------------------- reading


class _Reader:
    """Typed access to a TOML table with errors that name the file and the key."""

    def __init__(self, path: str):
        self.path = path

    def fail(self, where: str, reason: str) -> ConfigError:
        return ConfigError(f"{self.path}: {where}: {reason}")

    def keys(self, table: dict[str, Any], allowed: tuple[str, ...], where: str) -> None:
        for key in table:
            if key not in allowed:
                name = f"{where}.{label(key)}" if where else label(key)
                raise self.fail(
                    name, f"unknown key{suggest(key, allowed)}; allowed: {', '.join(allowed)}"
                )

    def table(self, data: dict[str, Any], key: str) -> dict[str, Any] | None:
        if key not in data:
            return None
        if not isinstance(data[key], dict):
            raise self.fail(key, f"must be a table [{key}], got {shown(data[key])}")
        return data[key]

    def number(self, value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(where, f"must be a number, got {shown(value)}")
        if isinstance(value, int) and abs(value) > sys.float_info.max:
            raise self.fail(
                where,
                f"an integer of {len(str(abs(value)))} digits is too large "
                f"(a number must be below {sys.float_info.max:.3g} in size)",
            )
        if not math.isfinite(value):
            raise self.fail(where, f"must be finite, got {shown(value)}")
        return float(value)

    def positive(self, value: Any, where: str, *, allow_zero: bool = False) -> float:
        x = self.number(value, where)
        if not (x >= 0 if allow_zero else x > 0):
            raise self.fail(
                where, f"must be {'>= 0' if allow_zero else '> 0'}, got {shown(value)}"
            )
        return x

    def integer(self, value: Any, where: str, lo: int, hi: int | None = None) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            raise self.fail(where, f"must be an integer >= {lo}, got {shown(value)}")
        if hi is not None and value > hi:
            raise self.fail(where, f"must be at most {hi}, got {shown(value)}")
        return value

    def choice(self, value: Any, where: str, allowed: tuple[str, ...]) -> str:
        if value not in allowed:
            hint = suggest(str(value), allowed)
            raise self.fail(
                where, f"{shown(value)} is unknown{hint}; choose one of {', '.join(allowed)}"
            )
        return value

    def string(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(where, f"must be a non-empty string, got {shown(value)}")
        return value


def _range_values(r: _Reader, value: Any, where: str) -> tuple[float, ...]:
    if isinstance(value, dict):
        kinds = [k for k in value if k in RANGE_KINDS]
        if len(value) != 1 or not kinds:
            if not kinds:
                hint = suggest(next(iter(value), ""), RANGE_KINDS)
                raise r.fail(
                    where,
                    "a parameter is a number, a list or one of { list = [...] }, "
                    "{ linspace = [start, stop, num] }, { logspace = [start, stop, num] }; "
                    f"got a table with keys [{joined(value, quote=True)}]{hint} (a dotted "
                    "configuration key "
                    'must be quoted: "fuzzy.inputs.d.range[1]" = ...)',
                )
            raise r.fail(
                where,
                f"give exactly one of {', '.join(RANGE_KINDS)}, got [{joined(value, quote=True)}]",
            )
        kind = kinds[0]
        args = value[kind]
        where = f"{where}.{kind}"
        if kind == "list":
            return _list_values(r, args, where)
        if not isinstance(args, list) or len(args) != 3:
            raise r.fail(where, f"must be [start, stop, num], got {shown(args)}")
        start, stop = r.number(args[0], f"{where}[0]"), r.number(args[1], f"{where}[1]")
        num = r.integer(args[2], f"{where}[2]", 1, MAX_POINTS)
        if kind == "logspace" and not (start > 0 and stop > 0):
            raise r.fail(where, f"start and stop must be > 0 (geometric), got {shown(args)}")
        with np.errstate(over="ignore", invalid="ignore"):  # overflow is checked below
            spaced = np.geomspace if kind == "logspace" else np.linspace
            values = spaced(start, stop, num)
        if not np.isfinite(values).all():
            raise r.fail(where, f"the values overflow a float: {shown(args)}")
        return _distinct(r, tuple(float(v) for v in values), where)
    if isinstance(value, list):
        return _list_values(r, value, where)
    return (r.number(value, where),)


def _list_values(r: _Reader, values: Any, where: str) -> tuple[float, ...]:
    if not isinstance(values, list) or not values:
        raise r.fail(where, f"must be a non-empty list of numbers, got {shown(values)}")
    return _distinct(r, tuple(r.number(v, f"{where}[{i}]") for i, v in enumerate(values)), where)


def _distinct(r: _Reader, values: tuple[float, ...], where: str) -> tuple[float, ...]:
    if len(set(values)) != len(values):
        raise r.fail(
            where,
            "values must be distinct (a repeat is the same point): "
            f"{excerpt(str(values), quote=False)}",
        )
    return values


def _parameter_name(r: _Reader, name: str, config_data: dict[str, Any]) -> None:
    where = f"parameters.{label(name)}"
    if is_dotted(name):
        if name.startswith("tracking."):
            short = name.removeprefix("tracking.")
            raise r.fail(where, f"write the tracking parameter by name: {shown(short)}")
        try:
            get_dotted(config_data, name)
            set_dotted(config_data, name, 0.0)
        except ConfigError as exc:
            raise r.fail(where, str(exc)) from None
        return
    allowed = TRACKING_PARAMETERS + SPECIAL_PARAMETERS
    if name not in allowed:
        raise r.fail(
            where,
            f"unknown parameter{suggest(name, allowed)}; allowed: {', '.join(allowed)}, "
            "or a quoted dotted key of the configuration",
        )


def _parameters(
    r: _Reader, table: dict[str, Any] | None, config_data: dict[str, Any]
) -> tuple[Parameter, ...]:
    if not table:
        raise r.fail("parameters", "missing or empty: name at least one parameter")
    out = []
    for name, value in table.items():
        if name in config_data and isinstance(value, dict):
            raise r.fail(
                f"parameters.{label(name)}",
                "a dotted configuration key must be quoted, or TOML reads it as nested "
                'tables: write "fuzzy.inputs.d.range[1]" = [...]',
            )
        _parameter_name(r, name, config_data)
        values = _range_values(r, value, f"parameters.{label(name)}")
        for i, v in enumerate(values):
            if name in POSITIVE and not v > 0:
                raise r.fail(f"parameters.{label(name)}", f"value {v} (entry {i}) must be > 0")
            if name in NON_NEGATIVE and not v >= 0:
                raise r.fail(f"parameters.{label(name)}", f"value {v} (entry {i}) must be >= 0")
        out.append(Parameter(name, values))
    names = [p.name for p in out]
    if "nu_T" in names and "nu_T_ratio" in names:
        raise r.fail("parameters", "give nu_T or nu_T_ratio, not both")
    sizes = [len(p.values) for p in out]
    if math.prod(sizes) > MAX_POINTS:
        product_text = " x ".join(f"{n} ({p.name})" for n, p in zip(sizes, out, strict=True))
        raise r.fail(
            "parameters",
            f"the grid has {product_text} = {math.prod(sizes)} points, more than the "
            f"limit of {MAX_POINTS}: sweep fewer values, or split the sweep",
        )
    return tuple(out)


def _simulate(r: _Reader, table: dict[str, Any]) -> SimulateTask:
    r.keys(table, _SIMULATE_KEYS, "simulate")
    if "scenario" not in table:
        raise r.fail("simulate.scenario", f"missing; choose one of {', '.join(SCENARIOS)}")
    w = "simulate."
    opts: dict[str, Any] = {"scenario": r.choice(table["scenario"], w + "scenario", SCENARIOS)}
    for key in ("starts", "seeds"):
        if key in table:
            opts[key] = r.integer(table[key], w + key, 1, MAX_ROBOT_STEPS)
    for key in ("duration", "settle_tol", "violation_tol"):
        if key in table:
            opts[key] = r.positive(table[key], w + key)
    if "noise" in table:
        opts["noise"] = r.positive(table["noise"], w + "noise", allow_zero=True)
    for key, allowed in (
        ("noise_distribution", DISTRIBUTIONS),
        ("integrator", INTEGRATORS),
        ("engine", ENGINES),
        ("controller", CONTROLLERS),
    ):
        if key in table:
            opts[key] = r.choice(table[key], w + key, allowed)
    if opts.get("engine") == "lookup" and opts.get("controller", "fuzzy") != "fuzzy":
        raise r.fail("simulate.engine", "the lookup engine replaces the fuzzy controller only")
    return SimulateTask(**opts)


def _gains(r: _Reader, table: dict[str, Any]) -> GainsTask:
    r.keys(table, _GAINS_KEYS, "gains")
    opts: dict[str, Any] = {}
    if "lambda" in table:
        opts["lam"] = r.positive(table["lambda"], "gains.lambda")
    if "grid" in table:
        grid = table["grid"]
        if not (isinstance(grid, list) and len(grid) == 2):
            raise r.fail("gains.grid", f"must be [nd, nphi], got {shown(grid)}")
        opts["grid"] = (
            r.integer(grid[0], "gains.grid[0]", 2, MAX_GRID_NODES),
            r.integer(grid[1], "gains.grid[1]", 2, MAX_GRID_NODES),
        )
        if math.prod(opts["grid"]) > MAX_GRID_NODES:
            nd, nphi = opts["grid"]
            raise r.fail(
                "gains.grid",
                f"{nd} x {nphi} = {nd * nphi} nodes, more than the limit of {MAX_GRID_NODES}",
            )
    if "disturbance" in table:
        from fuzzytrack.analysis.surface.lyapunov_maps import DISTURBANCE_MODELS

        opts["disturbance"] = r.choice(
            table["disturbance"], "gains.disturbance", DISTURBANCE_MODELS
        )
    return GainsTask(**opts)


def _pair(r: _Reader, value: Any, where: str) -> tuple[float, float]:
    if not (isinstance(value, list) and len(value) == 2):
        raise r.fail(where, f"must be two numbers [a, b], got {shown(value)}")
    return (r.positive(value[0], f"{where}[0]"), r.positive(value[1], f"{where}[1]"))


def _region(r: _Reader, table: dict[str, Any]) -> RegionTask:
    r.keys(table, _REGION_KEYS, "region")
    w = "region."
    opts: dict[str, Any] = {}
    if "tier" in table:
        opts["tier"] = r.choice(table["tier"], w + "tier", TIERS)
    if "lambda" in table:
        opts["lam"] = r.positive(table["lambda"], w + "lambda")
    if "lambdas" in table:
        args = table["lambdas"]
        if not (isinstance(args, list) and len(args) == 3):
            raise r.fail(w + "lambdas", f"must be [lo, hi, num] (geometric), got {shown(args)}")
        lo, hi = r.positive(args[0], w + "lambdas[0]"), r.positive(args[1], w + "lambdas[1]")
        opts["lambdas"] = (lo, hi, r.integer(args[2], w + "lambdas[2]", 1, MAX_LAMBDAS))
    for key in ("grid", "min_width"):
        if key in table:
            opts[key] = _pair(r, table[key], w + key)
    if "disturbance" in table:
        opts["disturbance"] = r.choice(table["disturbance"], w + "disturbance", DISTURBANCES)
    return RegionTask(**opts)


def _base_config(r: _Reader, value: Any, spec_dir: Path) -> tuple[Config, dict[str, Any], str]:
    """The base configuration, its parsed TOML and the folder its paths are relative to."""
    if value == "default":
        text = resources.files("fuzzytrack.controller").joinpath(DEFAULT_CONFIG).read_text("utf-8")
        data, source, folder = parse_toml(text, "default"), "default", "."
    else:
        p = spec_dir / file_name(value, "sweep.config", r.path)
        try:
            data = read_toml(p)
        except ConfigError as exc:
            raise r.fail("sweep.config", str(exc)) from None
        source, folder = str(p), str(p.parent)
    try:
        config = parse_config(data, source, Path(folder))
    except ConfigError as exc:
        raise r.fail("sweep.config", f"the base configuration is invalid: {exc}") from None
    return config, data, folder


def _values_of(name: str, parameters: tuple[Parameter, ...], base: float) -> tuple[float, ...]:
    """The values a tracking parameter takes in the sweep (swept, or the base one)."""
    return next((p.values for p in parameters if p.name == name), (base,))


def _check_simulation_size(
    r: _Reader, task: SimulateTask, base: Config, parameters: tuple[Parameter, ...]
) -> None:
    """Refuse a simulation point of more than :data:`MAX_ROBOT_STEPS` robot-steps."""
    if task.duration is not None:
        horizon = task.duration
    else:  # the scenario's own horizon, which does not depend on the target speed
        horizon = build_scenario(task.scenario, replace(base.params, nu_T=1.0), 1).duration
    period = min(_values_of("T", parameters, base.params.T))
    steps = math.ceil(horizon / period)
    runs = task.starts * task.seeds
    if runs * steps > MAX_ROBOT_STEPS:
        raise r.fail(
            "simulate",
            f"a point would simulate {task.starts} starts x {task.seeds} seeds x {steps} steps "
            f"(duration {horizon:g} s / T = {period:g} s) = {runs * steps} robot-steps, more "
            f"than the limit of {MAX_ROBOT_STEPS}: fewer starts, seeds or a shorter duration",
        )


def _check_region_grid(
    r: _Reader, task: RegionTask, base: Config, parameters: tuple[Parameter, ...]
) -> None:
    """Refuse a region grid spacing of more than :data:`MAX_GRID_NODES` nodes.

    The count is estimated on the base configuration's distance universe
    (``hi / spacing`` nodes along ``d``, ``360 deg / spacing`` along ``phi``).
    """
    if task.grid is None:
        return
    d_hi = base.controller.distance_range[1]
    n_d = math.ceil(
        max(d_hi, 2.0 * max(_values_of("d_s", parameters, base.params.d_s))) / task.grid[0]
    )
    n_phi = math.ceil(360.0 / task.grid[1])
    if n_d * n_phi > MAX_GRID_NODES:
        raise r.fail(
            "region.grid",
            f"spacing {task.grid[0]:g} m x {task.grid[1]:g} deg gives about {n_d} x {n_phi} = "
            f"{n_d * n_phi} nodes, more than the limit of {MAX_GRID_NODES}",
        )


def _question(
    r: _Reader, table: dict[str, Any], parameters: tuple[Parameter, ...], tasks: tuple[str, ...]
) -> Question:
    r.keys(table, _QUESTION_KEYS, "question")
    for key in _QUESTION_KEYS:
        if key not in table:
            raise r.fail(f"question.{key}", "missing")
    names = [p.name for p in parameters]
    swept = [p.name for p in parameters if len(p.values) > 1]
    along = r.string(table["along"], "question.along")
    if along not in swept:
        raise r.fail(
            "question.along", f"{shown(along)} is not a swept parameter{suggest(along, swept)}; "
            f"swept: {excerpt(', '.join(swept), quote=False) or 'none'}",
        )  # fmt: skip
    where_table = table["where"]
    if not isinstance(where_table, dict):
        raise r.fail(
            "question.where", f"must be a table {{ name = value }}, got {shown(where_table)}"
        )
    where = {}
    for name, value in where_table.items():
        if name not in names or name == along:
            raise r.fail(
                f"question.where.{label(name)}",
                f"not a parameter other than {shown(along)}{suggest(name, names)}",
            )
        where[name] = r.number(value, f"question.where.{label(name)}")
        values = next(p.values for p in parameters if p.name == name)
        if not np.isclose(values, where[name], rtol=1e-9, atol=0.0).any():
            raise r.fail(
                f"question.where.{label(name)}",
                f"{shown(value)} is not one of its values {excerpt(str(values), quote=False)}",
            )
    loose = [n for n in swept if n != along and n not in where]
    if loose:
        raise r.fail(
            "question.where", f"must fix every other swept parameter; missing: {joined(loose)}"
        )
    metric = r.string(table["metric"], "question.metric")
    task = metric.split(".")[0]
    if task not in tasks:
        raise r.fail(
            "question.metric",
            f"{shown(metric)} must name a result column of a task of this spec, "
            f"<task>.<metric>.<statistic> with <task> one of {', '.join(tasks)}"
            f"{suggest(task, tasks)}",
        )
    return Question(along, where, metric, r.number(table["at_most"], "question.at_most"))


def _heatmaps(r: _Reader, table: dict[str, Any], swept: tuple[str, ...]) -> tuple:
    r.keys(table, _PLOTS_KEYS, "plots")
    maps = table.get("heatmaps", [])
    if not isinstance(maps, list):
        raise r.fail("plots.heatmaps", f"must be a list of [x, y, metric], got {shown(maps)}")
    out = []
    for i, item in enumerate(maps):
        where = f"plots.heatmaps[{i}]"
        strings = isinstance(item, list) and all(isinstance(s, str) for s in item)
        if not (strings and len(item) == 3):
            raise r.fail(where, f"must be [x, y, metric] (three strings), got {shown(item)}")
        for axis in item[:2]:
            if axis not in swept:
                raise r.fail(
                    where, f"{shown(axis)} is not a swept parameter{suggest(axis, swept)}"
                )
        if item[0] == item[1]:
            raise r.fail(where, "x and y must be different parameters")
        out.append(tuple(item))
    return tuple(out)


def parse_spec(data: dict[str, Any], path: str, base_dir: Path | None = None) -> SweepSpec:
    """Validate a parsed sweep TOML and build the :class:`SweepSpec`.

    Parameters
    ----------
    data : dict
        The parsed TOML.
    path : str
        Names the file in error messages.
    base_dir : Path, optional
        Folder that ``sweep.config`` is relative to (default: the current one).

    Raises
    ------
    ConfigError
        On any missing, unknown (with a suggestion) or ill-typed key or value.
    """
    r = _Reader(path)
    r.keys(data, _TOP_KEYS, "")
    sweep = r.table(data, "sweep") or {}
    r.keys(sweep, _SWEEP_KEYS, "sweep")
    seed = r.integer(sweep.get("seed", 0), "sweep.seed", 0)
    base, config_data, config_dir = _base_config(
        r, sweep.get("config", "default"), base_dir or Path(".")
    )
    parameters = _parameters(r, r.table(data, "parameters"), config_data)
    tasks = {key: r.table(data, key) for key in _TASK_KEYS}
    if all(t is None for t in tasks.values()):
        raise r.fail("tasks", "nothing to compute: add a [simulate], [gains] or [region] table")
    names = [p.name for p in parameters]
    if "noise" in names and tasks["simulate"] is None:
        raise r.fail("parameters.noise", "the noise fraction is used only by a [simulate] task")
    if "lambda" in names and tasks["gains"] is None and tasks["region"] is None:
        raise r.fail("parameters.lambda", "lambda is used only by a [gains] or [region] task")
    repeated = (("noise", "simulate", "noise"), ("lambda", "gains", "lambda"),
                ("lambda", "region", "lambda"))  # fmt: skip
    for name, task, key in repeated:
        if name in names and key in (tasks[task] or {}):
            raise r.fail(f"{task}.{key}", f"{name} is a swept parameter: give it in one place")
    present = tuple(key for key, table in tasks.items() if table is not None)
    swept = tuple(p.name for p in parameters if len(p.values) > 1)
    question, plots = r.table(data, "question"), r.table(data, "plots")
    simulate = None if tasks["simulate"] is None else _simulate(r, tasks["simulate"])
    if simulate is not None:
        _check_simulation_size(r, simulate, base, parameters)
    region = None if tasks["region"] is None else _region(r, tasks["region"])
    if region is not None:
        _check_region_grid(r, region, base, parameters)
    stem = Path(path).stem or "sweep"
    return SweepSpec(
        path=path,
        name=r.string(sweep.get("name", stem), "sweep.name"),
        title=r.string(sweep.get("title", stem), "sweep.title"),
        seed=seed,
        config_source=base.source,
        config_data=config_data,
        config_dir=config_dir,
        parameters=parameters,
        simulate=simulate,
        gains=None if tasks["gains"] is None else _gains(r, tasks["gains"]),
        region=region,
        question=None if question is None else _question(r, question, parameters, present),
        heatmaps=() if plots is None else _heatmaps(r, plots, swept),
    )


def shipped_specs() -> tuple[str, ...]:
    """Names of the sweep specifications shipped in ``analysis/sweeps/specs/``."""
    folder = resources.files("fuzzytrack.analysis.sweeps").joinpath(SHIPPED)
    return tuple(sorted(f.name.removesuffix(".toml") for f in folder.iterdir()
                        if f.name.endswith(".toml")))  # fmt: skip


def spec_path(name: str | Path) -> Path:
    """The file of a spec: ``name`` itself if it exists, else the shipped spec ``name``."""
    p = Path(name)
    if p.exists() or p.suffix:
        return p
    shipped = resources.files("fuzzytrack.analysis.sweeps").joinpath(SHIPPED, f"{p.name}.toml")
    return Path(str(shipped)) if shipped.is_file() else p


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep specification file (or a shipped one, by name).

    Parameters
    ----------
    path : str or Path
        A TOML file, or the name (no suffix) of a shipped spec when no such file exists
        (:func:`spec_path`).

    Returns
    -------
    SweepSpec
        The validated spec; its ``sweep.config`` is taken relative to the file's folder.

    Raises
    ------
    ConfigError
        If the file cannot be read, is not a regular UTF-8 file of at most
        :data:`fuzzytrack.controller.config.MAX_TOML_BYTES` bytes, is not TOML, or is not
        a valid spec.
    """
    p = spec_path(path)
    if not p.exists():
        raise ConfigError(
            f"{p}: no such file (shipped specs: {', '.join(shipped_specs()) or 'none'})"
        )
    return parse_spec(read_toml(p), str(p), p.parent)
