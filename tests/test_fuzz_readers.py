"""Property tests of the three readers a user feeds files to, on structured mutations.

The ``.fis`` reader (:func:`fuzzytrack.controller.fis.read_fis`), the configuration loader
(:func:`fuzzytrack.controller.config.load_config`) and the sweep-specification loader
(:func:`fuzzytrack.analysis.sweeps.spec.load_spec`) get mutants of a valid file: numbers
replaced by extremes (0, -0, 1e-200, 1e308, nan, inf, 400-digit integers,
negative counts), lines deleted, duplicated or swapped, keys renamed or given
odd values, non-UTF-8 bytes, and long lines that are slow for a backtracking
regular expression.  Each mutant either loads or raises a
:class:`~fuzzytrack.controller.errors.FuzzyTrackError` with a one-line message of
reasonable length, within a generous deadline; one that loads gives finite
results inside the output's range wherever a rule fired.

Examples are drawn deterministically (``derandomize``) and counted, so the file
runs in well under a minute; there is no shrinking, so that a slow input is
reported once instead of being re-run while it is shrunk.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fis_text import fis_text
from fuzzytrack.analysis.sweeps.spec import load_spec
from fuzzytrack.controller.config import load_config
from fuzzytrack.controller.errors import FuzzyTrackError
from fuzzytrack.controller.fis import read_fis
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from toml_text import toml_dump

#: Longest clean error message [characters]: a message is one line a person reads.
MESSAGE_LIMIT = 500
#: Deadline of one example [ms]: generous, to catch readers that take seconds or hang.
DEADLINE_MS = 5000

FUZZ = settings(
    max_examples=100,
    deadline=DEADLINE_MS,
    derandomize=True,
    database=None,
    phases=(Phase.explicit, Phase.generate),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

FIS_SEED = fis_text(
    "seed",
    [
        (
            "d",
            "0 20",
            (
                "'near':'trapmf',[0 0 0.5 2]",
                "'middle':'trimf',[0.5 2 3.5]",
                "'far':'gaussmf',[4 20]",
            ),
        ),
        ("phi", "-180 180", ("'right':'trapmf',[-180 -180 -90 0]", "'left':'trimf',[0 90 180]")),
    ],
    [
        (
            "dtheta",
            "-45 45",
            ("'r':'trimf',[-45 -30 0]", "'z':'trimf',[-15 0 15]", "'l':'trimf',[0 30 45]"),
        )
    ],
    ["1 1, 1 (1) : 1", "2 0, 2 (1) : 1", "3 2, 3 (0.5) : 2", "-1 2, 3 (1) : 1"],
)

EXTREME_NUMBERS = (
    "0", "-0", "-0.0", "1e-200", "-1e-200", "5e-324", "1e308", "-1e308",
    "1.7976931348623157e308", "-1.7976931348623157e308", "1e999", "nan", "inf", "-inf",
    "9" * 400, "-" + "9" * 400, "-1", "-3", "2.5", "1e9", "18446744073709551617",
)  # fmt: skip
#: Odd lines for a ``.fis`` file, by a short label (the label is what a failure prints).
#: The first four are slow for a backtracking regular expression (quadratic or worse).
ODD_FIS_LINES = {
    "section header [Input + 50000 digits + x": "[Input" + "1" * 50_000 + "x",
    "rule 1 + 100000 spaces + comma": "1" + " " * 100_000 + ",",
    "rule 1 + 100000 spaces + comma + 1": "1" + " " * 100_000 + ", 1",
    "rule of 30000 entries, bad connective": "1" + " 1" * 30_000 + " , 1 (1) : x",
    "MF with 20000 parameters": "MF1='a':'trimf',[" + "1 " * 20_000 + "]",
    "Name of 20000 quotes": "Name='" + "'" * 20_000,
    "20000 letters": "A" * 20_000,
    "[Input0]": "[Input0]",
    "[Input + 400 digits]": "[Input" + "9" * 400 + "]",
    "[Rules]": "[Rules]",
    "NumMFs=400 digits": "NumMFs=" + "9" * 400,
    "Range=[1e-200 2e-200]": "Range=[1e-200 2e-200]",
    "Range=[-max max]": "Range=[-1.7976931348623157e308 1.7976931348623157e308]",
    "gaussmf sigma 1e-200": "MF1='a':'gaussmf',[1e-200 0]",
    "gaussmf sigma 1e307": "MF1='a':'gaussmf',[1e307 0]",
    "gbellmf [1e-200 1e308 0]": "MF2='b':'gbellmf',[1e-200 1e308 0]",
    "sigmf [1e308 0]": "MF1='a':'sigmf',[1e308 0]",
    "rule weight 1e-200": "1 1, 1 (1e-200) : 1",
    "rule weight 400 digits": "1 1, 1 (" + "9" * 400 + ") : 1",
    "rule index 400 digits": "9" * 400 + " 1, 1 (1) : 1",
}
#: Universes [lo hi] at the edges of floating point.
ODD_RANGES = (
    "[1e-200 2e-200]", "[-1.7976931348623157e308 1.7976931348623157e308]", "[0 1e308]",
    "[-1e308 1e308]", "[0 5e-324]", "[1e300 1e301]", "[0 1]", "[1 0]", "[0 inf]",
)  # fmt: skip
_FIS_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?(?![\w.])")
_RULE_LINE = re.compile(r"\s*-?\d[\d\s.-]*,")


def fis_ops(line_labels: list[str]) -> st.SearchStrategy[list[tuple]]:
    """Lists of 1 to 3 mutations of a ``.fis`` text, adding only the lines ``line_labels``."""
    return st.lists(
        st.one_of(
            st.tuples(st.just("number"), st.integers(0, 99), st.sampled_from(EXTREME_NUMBERS)),
            st.tuples(st.just("range"), st.integers(0, 99), st.sampled_from(ODD_RANGES)),
            st.tuples(st.just("delete"), st.integers(0, 99)),
            st.tuples(st.just("duplicate"), st.integers(0, 99)),
            st.tuples(st.just("swap"), st.integers(0, 99), st.integers(0, 99)),
            st.tuples(st.just("line"), st.integers(0, 99), st.sampled_from(line_labels)),
            st.tuples(st.just("bytes"), st.integers(0, 9999), st.binary(min_size=1, max_size=3)),
        ),
        min_size=1,
        max_size=3,
    )


#: Labels of the odd lines short enough for a file that is meant to load and be evaluated.
SHORT_LINES = [label for label, line in ODD_FIS_LINES.items() if len(line) <= 1000]


def mutate_fis(text: str, ops: list[tuple]) -> bytes:
    """Apply the operations ``ops`` (see :func:`fis_ops`) to a ``.fis`` text, in order."""
    lines = text.splitlines()
    for op in ops:
        kind, at = op[0], op[1]
        i = at % max(len(lines), 1)
        if kind == "number":
            spots = [(k, m) for k, ln in enumerate(lines) for m in _FIS_NUMBER.finditer(ln)]
            if spots:
                k, m = spots[at % len(spots)]
                lines[k] = lines[k][: m.start()] + op[2] + lines[k][m.end() :]
        elif kind == "range":
            ranges = [k for k, ln in enumerate(lines) if ln.startswith("Range=")]
            lines[ranges[at % len(ranges)]] = f"Range={op[2]}"
        elif kind == "delete" and lines:
            del lines[i]
        elif kind == "duplicate" and lines:
            lines.insert(i, lines[i])
        elif kind == "swap" and lines:
            j = op[2] % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
        elif kind == "line":
            line = ODD_FIS_LINES[op[2]]
            rules = [k for k, ln in enumerate(lines) if _RULE_LINE.match(ln)]
            if line[:1].isdigit() and rules:  # a rule line replaces a rule: NumRules holds
                lines[rules[at % len(rules)]] = line
            else:
                lines.insert(i, line)
        elif kind == "bytes" and lines:
            # Undecodable bytes stay bytes: the line is decoded with surrogateescape.
            line = lines[i].encode("utf-8", "surrogateescape")
            cut = (at // 100) % (len(line) + 1)
            lines[i] = (line[:cut] + op[2] + line[cut:]).decode("utf-8", "surrogateescape")
    return ("\n".join(lines) + "\n").encode("utf-8", "surrogateescape")


def loads_or_fails_cleanly(load: Any, path: Path) -> Any:
    """``load(path)``, or None if it raised a clean :class:`FuzzyTrackError`.

    Any other exception propagates (the test fails with it); a FuzzyTrackError
    whose message is empty, has several lines or is longer than
    :data:`MESSAGE_LIMIT` fails the test.
    """
    try:
        return load(path)
    except FuzzyTrackError as exc:
        message = str(exc)
        assert message, f"{type(exc).__name__} without a message"
        assert "\n" not in message, f"multi-line message: {message[:300]!r}"
        assert len(message) <= MESSAGE_LIMIT, (
            f"message of {len(message)} characters: {message[:200]!r}..."
        )
        return None


def check_inference(fis: Any, x: np.ndarray) -> None:
    """Outputs finite and inside their range wherever a rule fired; strengths in [0, 1]."""
    for resolution in (None, 200):
        res = fis.infer(x, resolution=resolution)
        assert np.isfinite(res.firing).all(), "a firing strength is not finite"
        assert ((res.firing >= 0) & (res.firing <= 1)).all(), "a firing strength is outside [0, 1]"
        for o, var in enumerate(fis.outputs):
            y, fired = res.output[:, o], res.fired[:, o]
            assert np.isfinite(y[fired]).all(), (
                f"output {var.name!r} is {y[fired & ~np.isfinite(y)][0]} where a rule fired "
                f"(resolution={resolution}, rows {x[fired & ~np.isfinite(y)][:2].tolist()})"
            )
            inside = (y[fired] >= var.lo) & (y[fired] <= var.hi)
            assert inside.all(), f"output {var.name!r} outside [{var.lo}, {var.hi}]"


def range_points(fis: Any) -> np.ndarray:
    """Rows at every input's range ends and middle (the others at their middle)."""
    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    mid = lo / 2 + hi / 2
    rows = [lo, hi, mid]
    for i in range(len(lo)):
        for end in (lo, hi):
            row = mid.copy()
            row[i] = end[i]
            rows.append(row)
    return np.array(rows)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


# ---------------------------------------------------------------- .fis reader


@FUZZ
@given(ops=fis_ops(list(ODD_FIS_LINES)))
def test_fis_reader_loads_or_fails_cleanly(folder: Path, ops: list[tuple]) -> None:
    path = folder / "model.fis"
    path.write_bytes(mutate_fis(FIS_SEED, ops))
    loads_or_fails_cleanly(read_fis, path)


@FUZZ
@given(ops=fis_ops(SHORT_LINES))
def test_loaded_fis_is_finite_where_rules_fire(folder: Path, ops: list[tuple]) -> None:
    path = folder / "eval.fis"
    path.write_bytes(mutate_fis(FIS_SEED, ops))
    fis = loads_or_fails_cleanly(read_fis, path)
    if fis is not None:
        check_inference(fis, range_points(fis))


# ---------------------------------------------------------------- TOML documents


def _slots(node: Any, path: tuple = ()) -> list[tuple]:
    """Every key or index of a parsed document, parents before children."""
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for key, value in items:
        out.append((*path, key))
        if isinstance(value, dict | list):
            out += _slots(value, (*path, key))
    return out


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _parent(data: dict[str, Any], path: tuple) -> Any:
    for part in path[:-1]:
        data = data[part]
    return data


#: Numbers a TOML document may hold: integers of any size, subnormals, the float limits.
EXTREME_VALUES = (
    0, -0.0, 1e-200, -1e-200, 5e-324, 1e308, -1e308, 1.7976931348623157e308, math.nan,
    math.inf, -math.inf, 10**400, -(10**400), -1, -3, 2**63, 2**64 + 1,
)  # fmt: skip
#: Other odd values: strings, containers, ranges of a sweep parameter, paths.
ODD_OTHERS = (
    "inf", "nan", "", "x" * 600, [], {}, True, [1e308, -1e308], [0.0, 0.0],
    {"linspace": [0.1, 0.9, 10**400]}, {"linspace": [0.1, 0.9, -1]},
    {"logspace": [1e-300, 1e300, 4]}, {"linspace": [-1e308, 1e308, 3]}, {"list": []},
    {"linspace": [math.nan, 1.0, 3]}, {"list": [10**400]}, "/dev/null", "does-not-exist.toml",
)  # fmt: skip
ODD_VALUES = st.one_of(
    st.sampled_from(EXTREME_VALUES),
    st.sampled_from(ODD_OTHERS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-3, 3),
    st.text(max_size=8),
)
ODD_KEYS = st.one_of(
    st.sampled_from(("D_s", "nu_r", "", "a b", "params ", "x" * 300)), st.text(max_size=6)
)
#: Text added to a TOML document, by label: nesting, literals and bytes a parser may not survive.
ODD_TOML_TEXT = {
    "": b"",
    "100000 nested arrays": b"x = " + b"[" * 100_000,
    "5000 nested inline tables": b"x = " + b"{ a = " * 5_000,
    "5000-digit integer": b"x = " + b"1" * 5_000,
    "5000-digit fraction": b"x = 0." + b"1" * 5_000,
    "value of bytes ff fe": b"x = \xff\xfe",
    "key of bytes c3 28": b"\xc3\x28 = 1",
    "table of 20000 dotted parts": b"[" + b"a." * 20_000 + b"a]",
}

toml_ops = st.lists(
    st.one_of(
        st.tuples(st.just("number"), st.integers(0, 999), st.sampled_from(EXTREME_VALUES)),
        st.tuples(st.just("set"), st.integers(0, 999), ODD_VALUES),
        st.tuples(st.just("delete"), st.integers(0, 999)),
        st.tuples(st.just("rename"), st.integers(0, 999), ODD_KEYS),
        st.tuples(st.just("add"), st.integers(0, 999), ODD_KEYS, ODD_VALUES),
    ),
    min_size=1,
    max_size=3,
)
#: Mostly nothing added: most examples mutate the document's structure only.
toml_text = st.sampled_from(["", "", "", "", *ODD_TOML_TEXT])


def mutate_toml(text: str, ops: list[tuple], extra: str) -> bytes:
    """Apply ``ops`` (see :data:`toml_ops`) to a parsed TOML document, dump it, add ``extra``.

    ``extra`` is a label of :data:`ODD_TOML_TEXT`.
    """
    data = tomllib.loads(text)
    for op in ops:
        slots = _slots(data)
        if op[0] == "number":
            slots = [p for p in slots if _is_number(_parent(data, p)[p[-1]])]
        if not slots:
            break
        path = slots[op[1] % len(slots)]
        parent, key = _parent(data, path), path[-1]
        if op[0] in ("set", "number"):
            parent[key] = copy.deepcopy(op[2])  # values are shared between examples
        elif op[0] == "delete":
            del parent[key]
        elif op[0] == "rename" and isinstance(parent, dict):
            items = [(op[2] if k == key else k, v) for k, v in parent.items()]
            parent.clear()
            parent.update(items)
        elif op[0] == "add" and isinstance(parent, dict):
            parent[op[2]] = copy.deepcopy(op[3])
    return toml_dump(data).encode() + ODD_TOML_TEXT[extra]


def shipped(package: str, name: str) -> str:
    return resources.files(f"fuzzytrack.{package}").joinpath(name).read_text(encoding="utf-8")


# ---------------------------------------------------------------- configuration loader


@FUZZ
@given(ops=toml_ops, extra=toml_text)
def test_config_loader_loads_or_fails_cleanly(
    folder: Path, ops: list[tuple], extra: bytes
) -> None:
    path = folder / "config.toml"
    path.write_bytes(mutate_toml(shipped("controller", "default.toml"), ops, extra))
    config = loads_or_fails_cleanly(load_config, path)
    if config is None:
        return
    config.describe()
    config.hash()
    fis = config.fis
    x = range_points(fis)
    check_inference(fis, x)
    phi = np.radians(x[:, 1]) if config.controller.angle_unit == "deg" else x[:, 1]
    v, omega = config.controller.command(x[:, 0], phi)
    fired = fis.infer(x).fired[:, 0]
    assert np.isfinite(v).all(), "linear velocity V is not finite"
    assert np.isfinite(omega[fired]).all(), "Omega is not finite where a rule fired"


# ---------------------------------------------------------------- sweep-spec loader


@FUZZ
@given(ops=toml_ops, extra=toml_text)
def test_sweep_loader_loads_or_fails_cleanly(folder: Path, ops: list[tuple], extra: str) -> None:
    path = folder / "spec.toml"
    path.write_bytes(mutate_toml(shipped("analysis.sweeps", "specs/speed_noise.toml"), ops, extra))
    spec = loads_or_fails_cleanly(load_spec, path)
    if spec is None:
        return
    values = [v for p in spec.parameters for v in p.values]
    assert np.isfinite(values).all(), f"non-finite parameter values {values}"
    assert spec.n_points == math.prod(len(p.values) for p in spec.parameters)
