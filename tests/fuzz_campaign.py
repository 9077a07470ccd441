"""Fuzzing campaign of fuzzytrack's readers: ``.fis`` models, TOML configurations, sweep specs.

A standalone script, not collected by pytest::

    python tests/fuzz_campaign.py --n 5000 --seed 0 --out out/fuzz [--jobs 2] [--cli 150]

It mutates seed inputs (the ``.fis`` texts of the tests, the conformance models
of ``../shared/conformance`` when present, the shipped configuration and a
``.fis`` exported from it, the shipped sweep specifications), runs each mutant
in a forked child with a time limit, doing what a user does with it, and
classifies the outcome:

``loaded``
    Read and evaluated; every output finite and inside its range where a rule
    fired (the engine's ``fired`` mask), NaN only where none fired.
``clean error``
    A :class:`fuzzytrack.controller.errors.FuzzyTrackError` whose message is one line of at
    most :data:`MESSAGE_LIMIT` characters.
``bad message``
    A :class:`~fuzzytrack.controller.errors.FuzzyTrackError` with a multi-line or overlong message.
``traceback``
    Any other exception (or a crashed child): its type and the innermost frame
    inside the project are recorded.
``hang``
    No answer within the time limit (10 s); the stack one second before the
    limit is recorded.
``silent wrong``
    Loaded, but NaN or infinite where a rule fired, a firing strength outside
    [0, 1], an output outside its range, or a system whose exported ``.fis``
    does not read back as the same system.

A smaller part runs the command line (``fuzzytrack fis-eval`` and
``fuzzytrack check-gains --fis/--config`` with a small grid) in subprocesses:
exit 0 is ``loaded``, exit 2 whose last stderr line is the one-line
``fuzzytrack CMD: error: ...`` is ``clean error``, a Python traceback on stderr
is ``traceback``.

The code under test is whatever ``controller`` is first on ``sys.path`` (e.g.
``PYTHONPATH=/path/to/checkout``); the seeds are read from this script's own
repository, so the inputs depend only on ``--seed`` and ``--n`` (one seed, the
shipped configuration exported as ``.fis``, is written by the code under test).
Written to ``--out``: ``summary.md`` and ``summary.json`` (counts per class and
kind, and per failure signature), ``cases.jsonl`` (every case that is not loaded
or a clean error) and ``cases/<index>-<kind>/`` (its files).  Afterwards::

    python tests/fuzz_campaign.py --minimise --out out/fuzz     # shrink one case per signature
    python tests/fuzz_campaign.py --replay out/fuzz/cases/00042-fis   # re-run one, traceback shown

On 2 shared cores, 5000 inputs and 150 command-line inputs take about 20 minutes.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("MPLBACKEND", "Agg")

import argparse  # noqa: E402
import ast  # noqa: E402
import faulthandler  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import random  # noqa: E402
import re  # noqa: E402
import resource  # noqa: E402
import select  # noqa: E402
import shutil  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
import traceback  # noqa: E402
import warnings  # noqa: E402
from collections import Counter  # noqa: E402
from collections.abc import Callable  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from toml_text import toml_dump, toml_value  # noqa: E402  (beside this script)

# Drop this script's own folder from the import path: the code under test comes
# from PYTHONPATH or the installed package, never from tests/.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

import fuzzytrack.analysis.sweeps.spec as sweep_spec  # noqa: E402
import fuzzytrack.controller  # noqa: E402
import numpy as np  # noqa: E402
from fuzzytrack.controller import config as config_mod  # noqa: E402
from fuzzytrack.controller import fis as fis_mod  # noqa: E402
from fuzzytrack.controller.errors import FuzzyTrackError  # noqa: E402

REPO = _HERE.parent
CONFORMANCE = REPO.parent / "shared" / "conformance"
#: Root of the code under test (the folder holding the imported ``controller``).
CODE_ROOT = Path(fuzzytrack.controller.__file__).resolve().parent.parent
PROJECT_PACKAGES = ("controller", "analysis", "proofs", "reports")
TIMEOUT = 10.0  # [s] per in-process input
CLI_TIMEOUT = 60.0  # [s] per command-line input (interpreter start and imports included)
MESSAGE_LIMIT = 500  # [characters] of a clean error message
MEMORY_LIMIT = 2 << 30  # [bytes] of address space a child may add
CLASSES = ("loaded", "clean error", "bad message", "traceback", "hang", "silent wrong")
KINDS = ("fis", "config", "sweep", "cli-fis-eval", "cli-check-gains")
KIND_WEIGHTS = {"fis": 0.45, "config": 0.30, "sweep": 0.25}

# ------------------------------------------------------------------ the inputs


@dataclass
class Case:
    """One generated input.

    Attributes
    ----------
    index : int
        Position in the campaign (its random stream is derived from it and the seed).
    kind : str
        One of :data:`KINDS`.
    seed_name : str
        The seed it was mutated from.
    mutations : list of str
        What was done to the seed, in order.
    files : dict of str to bytes
        Files of the case folder (relative name -> content).
    main : str
        The file to load: a name in ``files`` or an absolute path (``/dev/zero``).
    argv : list of str
        Command-line arguments after ``fuzzytrack`` (command-line kinds only).
    """

    index: int
    kind: str
    seed_name: str
    mutations: list[str]
    files: dict[str, bytes]
    main: str
    argv: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Seed:
    """A valid (or at least plausible) input to mutate, with its companion files."""

    name: str
    kind: str
    text: str
    companions: tuple[tuple[str, str], ...] = ()


def _test_fis_texts() -> list[tuple[str, str]]:
    """String constants of the test files that look like whole ``.fis`` files."""
    found = []
    for path in sorted((REPO / "tests").rglob("test_*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                text = node.value
                if "[System]" in text and "[Rules]" in text and "[Input1]" in text:
                    found.append((f"{path.name}:{node.lineno}", text))
    return found


def _exported_default_fis() -> str:
    """The shipped configuration's fuzzy system as ``.fis`` text."""
    return fis_mod.format_fis(config_mod.default_config().fis)


def build_seeds(log: Callable[[str], None]) -> dict[str, list[Seed]]:
    """Every seed, by kind (``fis``, ``config``, ``sweep``), in a fixed order."""
    fis_seeds = [Seed(name, "fis", text) for name, text in _test_fis_texts()]
    if CONFORMANCE.is_dir():
        for path in sorted(CONFORMANCE.glob("*.fis")):
            fis_seeds.append(Seed(f"conformance/{path.name}", "fis", path.read_text("utf-8")))
    else:
        log(f"{CONFORMANCE} is absent: conformance seeds skipped")
    exported = _exported_default_fis()
    fis_seeds.append(Seed("default.toml exported", "fis", exported))
    default_toml = (REPO / "controller" / "default.toml").read_text(encoding="utf-8")
    head = default_toml[: default_toml.index("[fuzzy]")]
    config_seeds = [
        Seed("default.toml", "config", default_toml),
        Seed(
            "default.toml with fis",
            "config",
            head + '[fuzzy]\nangle_unit = "deg"\nfis = "model.fis"\n',
            (("model.fis", exported),),
        ),
    ]
    sweep_seeds = [
        Seed(f"sweeps/{p.name}", "sweep", p.read_text(encoding="utf-8"))
        for p in sorted((REPO / "analysis" / "sweeps" / "specs").glob("*.toml"))
    ]
    sweep_seeds.append(
        Seed(
            "sweep with base config",
            "sweep",
            '[sweep]\nseed = 3\nconfig = "base.toml"\n\n[parameters]\n'
            "K_omega = { logspace = [0.5, 8.0, 3] }\n"
            '"fuzzy.inputs.d.terms.middle.params[1]" = [1.5, 2.0, 2.5]\n'
            'lambda = [0.5, 1.0]\n\n[gains]\ngrid = [11, 13]\ndisturbance = "box"\n\n'
            '[simulate]\nscenario = "circle"\nstarts = 2\n\n'
            '[plots]\nheatmaps = [["K_omega", "lambda", "gains.k_min.min"]]\n',
            (("base.toml", default_toml),),
        )
    )
    log(
        f"seeds: {len(fis_seeds)} .fis, {len(config_seeds)} configurations, "
        f"{len(sweep_seeds)} sweep specs"
    )
    return {"fis": fis_seeds, "config": config_seeds, "sweep": sweep_seeds}


# ------------------------------------------------------------------ mutations

EXTREMES = (
    "0", "-0", "0.0", "-0.0", "1e-200", "-1e-200", "5e-324", "1e308", "-1e308",
    "1.7976931348623157e308",
    "1e999", "nan", "-nan", "inf", "-inf", "NaN", "Infinity", "9" * 400, "-" + "9" * 400,
    "-1", "-3", "2.5", "0.5", "1e9", "4294967296", "18446744073709551617", "1e-320", "0x10",
    "1_000", "+1", ".5", "5.", "1e", "--1",
)  # fmt: skip
TOML_EXTREMES: tuple[Any, ...] = (
    0, -0.0, 0.0, 1e-200, -1e-200, 5e-324, 1e308, -1e308, math.nan, math.inf, -math.inf,
    10**400, -(10**400), -1, -3, 2.5, 0.5, 10**9, 2**63, 2**64 + 1, True, False, "inf", "nan",
    "abc", "", [], {}, [1, 2, 3], [0.0, 0.0], [[1.0]], "x" * 2000, "a'b", "a\nb",
)  # fmt: skip
SHAPE_NAMES = (
    "trimf", "trapmf", "gaussmf", "gauss2mf", "gbellmf", "sigmf", "dsigmf", "psigmf", "smf",
    "zmf", "pimf", "TRIMF", "", "trimf ", "constant", "linear",
)  # fmt: skip
METHODS = (
    "min", "max", "prod", "probor", "sum", "centroid", "bisector", "mom", "som", "lom",
    "wtaver", "", "MIN", "min ", "custom",
)  # fmt: skip
RUN_LENGTHS = (1_000, 10_000, 50_000, 200_000)
SPECIAL_PATHS = ("/dev/zero", "/dev/null", "/", "does-not-exist", "/dev/urandom", "")
_NUMBER = re.compile(rb"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")


def _lines(data: bytes) -> list[bytes]:
    return data.split(b"\n")


def _join(lines: list[bytes]) -> bytes:
    return b"\n".join(lines)


def m_byte_flip(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    if not data:
        return b"\xff", "byte flip on empty"
    buf = bytearray(data)
    count = rng.randint(1, 4)
    for _ in range(count):
        i = rng.randrange(len(buf))
        buf[i] ^= 1 << rng.randrange(8)
    return bytes(buf), f"flip {count} bits"


def m_delete_lines(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    k = rng.randint(1, 3)
    return _join(lines[:i] + lines[i + k :]), f"delete lines {i + 1}..{i + k}"


def m_duplicate_lines(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    k = rng.randint(1, 4)
    j = rng.randrange(len(lines) + 1)
    return _join(lines[:j] + lines[i : i + k] + lines[j:]), f"copy lines {i + 1}+{k} to {j + 1}"


def m_duplicate_section(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    heads = [i for i, ln in enumerate(lines) if ln.strip().startswith(b"[")]
    if not heads:
        return m_duplicate_lines(rng, data, kind)
    start = rng.choice(heads)
    end = next((h for h in heads if h > start), len(lines))
    block = lines[start:end]
    where = rng.choice((end, len(lines)))
    return _join(lines[:where] + block + lines[where:]), f"duplicate section at line {start + 1}"


def m_swap_lines(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[i], lines[j] = lines[j], lines[i]
    return _join(lines), f"swap lines {i + 1} and {j + 1}"


def m_swap_keys(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    keyed = [i for i, ln in enumerate(lines) if b"=" in ln and not ln.startswith(b"[")]
    if len(keyed) < 2:
        return m_swap_lines(rng, data, kind)
    i, j = rng.sample(keyed, 2)
    ki, vi = lines[i].split(b"=", 1)
    kj, vj = lines[j].split(b"=", 1)
    lines[i], lines[j] = kj + b"=" + vi, ki + b"=" + vj
    return _join(lines), f"swap keys of lines {i + 1} and {j + 1}"


def m_number_extreme(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    spots = list(_NUMBER.finditer(data))
    if not spots:
        return m_insert_garbage(rng, data, kind)
    chosen = rng.sample(spots, min(len(spots), rng.choice((1, 1, 1, 2, 3))))
    out = data
    labels = []
    for spot in sorted(chosen, key=lambda m: m.start(), reverse=True):
        value = rng.choice(EXTREMES)
        out = out[: spot.start()] + value.encode() + out[spot.end() :]
        labels.append(f"{spot.group().decode()}->{value[:12]}")
    return out, "numbers " + ", ".join(labels)


def m_truncate(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    cut = rng.randrange(len(data) + 1)
    return data[:cut], f"truncate at byte {cut}"


GARBAGE = (
    b"'", b'"', b"[", b"]", b"{", b"}", b"=", b",", b"#", b"%", b":", b"(", b")", b"\x00",
    b"\r", b"\t", b" ", b"\\", b"\xc3\xa9", b"\xe2\x80\xa8", b"\n", b"\n[", b"=\n", b"..",
)  # fmt: skip


def m_insert_garbage(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    i = rng.randrange(len(data) + 1)
    junk = b"".join(rng.choice(GARBAGE) for _ in range(rng.randint(1, 3)))
    return data[:i] + junk + data[i:], f"insert {junk!r} at byte {i}"


def m_non_utf8(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    choice = rng.randrange(4)
    if choice == 0:
        i = rng.randrange(len(data) + 1)
        junk = rng.choice((b"\xff\xfe", b"\xc3\x28", b"\x80", b"\xed\xa0\x80", b"\xf8\x88"))
        return data[:i] + junk + data[i:], f"insert non-UTF-8 {junk!r} at byte {i}"
    if choice == 1:
        return data.decode("utf-8", "replace").encode("utf-16"), "re-encode as UTF-16"
    if choice == 2:
        return b"\xef\xbb\xbf" + data, "UTF-8 byte order mark"
    return data.replace(b"\n", b"\r\n"), "CRLF line ends"


def m_long_run(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    """Insert a long line that is pathological for a backtracking regex or a naive parser."""
    n = rng.choice(RUN_LENGTHS)
    if kind == "fis":
        templates = (
            ("[Input" + "1" * n + "x", "section header of digits"),
            ("1" + " " * n, "rule line of spaces"),
            ("1" + " " * n + ",", "rule line of spaces and a comma"),
            ("1 " * n + ", 1 (1) : 1", "rule with many entries"),
            ("1" + " 1" * n + " , 1 (1) : x", "long rule with a bad connective"),
            ("MF1='a':'trimf',[" + "1 " * n + "]", "MF with many parameters"),
            ("Name='" + "'" * n, "name of quotes"),
            ("A" * n, "long bare word"),
            ("%" * n, "long comment"),
            ("[" * n, "brackets"),
            ("Range=[" + "-" * n + "1 2]", "minus signs"),
            ("MF1='" + "a" * n + "':'trimf',[0 1 2", "unterminated MF"),
        )
    else:
        templates = (
            ("x = " + "[" * n, "nested arrays"),
            ("x = " + "{ a = " * min(n, 5000), "nested inline tables"),
            ("x = " + "1" * n, "huge integer literal"),
            ("x = 0." + "1" * n, "long fraction"),
            ('x = "' + "a" * n + '"', "long string"),
            ("a" * n + " = 1", "long key"),
            ("#" * n, "long comment"),
            ("[" + "a." * n + "a]", "deep dotted table"),
            ('x = "' + "\\" * n, "backslashes"),
        )
    text, label = rng.choice(templates)
    lines = _lines(data)
    rules = [i for i, ln in enumerate(lines) if re.match(rb"\s*-?\d[\d\s.-]*,", ln)]
    if kind == "fis" and label.startswith("rule") and rules:
        i = rules[-1]  # in place of a rule, so that NumRules still matches
        lines[i] = text.encode()
        return _join(lines), f"{label} (N={n}) in place of line {i + 1}"
    i = rng.randrange(len(lines) + 1)
    return _join([*lines[:i], text.encode(), *lines[i:]]), f"{label} (N={n}) at line {i + 1}"


GENERIC = (
    (m_byte_flip, 3), (m_delete_lines, 3), (m_duplicate_lines, 3), (m_duplicate_section, 2),
    (m_swap_lines, 1), (m_swap_keys, 2), (m_number_extreme, 6), (m_truncate, 1),
    (m_insert_garbage, 3), (m_non_utf8, 1), (m_long_run, 2),
)  # fmt: skip

# --- .fis structure


def _fis_key_lines(lines: list[bytes], key: bytes) -> list[int]:
    return [i for i, ln in enumerate(lines) if ln.strip().startswith(key)]


def mf_count(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    key = rng.choice((b"NumInputs", b"NumOutputs", b"NumRules", b"NumMFs"))
    spots = _fis_key_lines(lines, key)
    if not spots:
        return m_number_extreme(rng, data, kind)
    i = rng.choice(spots)
    value = rng.choice(("0", "-1", "-3", "1.5", "1e9", "9" * 400, "nan", "inf", "2", "100000",
                        "3.0", "1e400", "+2", " 2 ", ""))  # fmt: skip
    lines[i] = key + b"=" + value.encode()
    return _join(lines), f"{key.decode()}={value[:12]}"


def mf_shape(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    spots = [i for i, ln in enumerate(lines) if re.match(rb"\s*MF\d+=", ln)]
    if not spots:
        return m_number_extreme(rng, data, kind)
    i = rng.choice(spots)
    head = lines[i].split(b"=", 1)[0]
    shape = rng.choice(SHAPE_NAMES)
    count = rng.choice((0, 1, 2, 2, 3, 3, 4, 4, 5, 6))
    params = " ".join(rng.choice((*EXTREMES, "1", "2", "3", "-1", "0.1")) for _ in range(count))
    name = rng.choice(("t", "t", "a b", "", "a'b", "x" * 50))
    lines[i] = head + f"='{name}':'{shape}',[{params}]".encode()
    return _join(lines), f"MF line {i + 1} -> {shape} [{params[:40]}]"


def mf_range(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    spots = _fis_key_lines(lines, b"Range")
    if not spots:
        return m_number_extreme(rng, data, kind)
    i = rng.choice(spots)
    value = rng.choice(("[1 0]", "[1 1]", "[0 1e308]", "[-1e308 1e308]", "[1e-200 2e-200]",
                        "[nan 1]", "[0]", "[0 1 2]", "[]", "[0 inf]", "0 1", "[0,1]",
                        "[-1.7976931348623157e308 1.7976931348623157e308]", "[0 5e-324]",
                        "[1e300 1e301]"))  # fmt: skip
    lines[i] = b"Range=" + value.encode()
    return _join(lines), f"Range={value}"


def mf_rule(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    spots = [i for i, ln in enumerate(lines) if re.match(rb"\s*-?\d[\d\s.-]*,", ln)]
    if not spots:
        return m_number_extreme(rng, data, kind)
    i = rng.choice(spots)
    head, _, tail = lines[i].partition(b",")
    ins = head.split()
    outs = re.split(rb"[\s(]+", tail.strip())[:1] or [b"1"]
    part = rng.randrange(4)
    if part == 0 and ins:
        ins[rng.randrange(len(ins))] = rng.choice((*EXTREMES, "999", "-999", "0")).encode()
    elif part == 1:
        outs = [rng.choice((*EXTREMES, "999", "-999", "0")).encode()]
    weight = rng.choice(("1", "1", "0", "2", "-1", "nan", "1e-200", "0.5", "inf", "1e400"))
    conn = rng.choice(("1", "1", "2", "0", "3", "9" * 30, "-1"))
    if part == 3:
        ins = ins + ins
    lines[i] = b" ".join(ins) + b", " + b" ".join(outs) + f" ({weight}) : {conn}".encode()
    return _join(lines), f"rule line {i + 1} -> {lines[i][:60].decode('utf-8', 'replace')}"


def mf_method(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    lines = _lines(data)
    key = rng.choice((b"AndMethod", b"OrMethod", b"ImpMethod", b"AggMethod", b"DefuzzMethod",
                      b"Type", b"Name"))  # fmt: skip
    spots = _fis_key_lines(lines, key)
    value = rng.choice((*METHODS, "mamdani", "sugeno"))
    quoted = rng.choice((f"'{value}'", f"'{value}'", value, f'"{value}"', f"'{value}"))
    text = key + b"=" + quoted.encode()
    if spots:
        lines[rng.choice(spots)] = text
    else:
        lines.insert(1, text)
    return _join(lines), f"{key.decode()}={quoted}"


def mf_huge(rng: random.Random, data: bytes, kind: str) -> tuple[bytes, str]:
    """A valid system with many terms and rules: tests the cost of reading and inference."""
    n_terms = rng.choice((20, 100, 500))
    n_rules = rng.choice((100, 1000, 5000))
    n_inputs = rng.choice((2, 2, 4, 16))
    shape = rng.choice(("trimf", "gaussmf", "trapmf"))
    out = ["[System]", "Name='huge'", "Type='mamdani'", f"NumInputs={n_inputs}",
           "NumOutputs=1", f"NumRules={n_rules}",
           f"AggMethod='{rng.choice(('max', 'sum', 'probor'))}'",
           f"DefuzzMethod='{rng.choice(('centroid', 'bisector', 'mom'))}'"]  # fmt: skip

    def variable(head: str, k: int) -> list[str]:
        lines = [f"[{head}]", f"Name='{head.lower()}'", f"Range=[0 {k}]", f"NumMFs={k}"]
        for t in range(1, k + 1):
            params = {"trimf": f"{t - 1} {t - 0.5} {t}", "gaussmf": f"0.5 {t - 0.5}",
                      "trapmf": f"{t - 1} {t - 0.7} {t - 0.3} {t}"}[shape]  # fmt: skip
            lines.append(f"MF{t}='t{t}':'{shape}',[{params}]")
        return lines

    for k in range(1, n_inputs + 1):
        out += variable(f"Input{k}", n_terms if k <= 2 else 3)
    out += variable("Output1", n_terms)
    out.append("[Rules]")
    for _ in range(n_rules):
        ins = [rng.randint(1, n_terms if k <= 2 else 3) for k in range(1, n_inputs + 1)]
        out.append(" ".join(map(str, ins)) + f", {rng.randint(1, n_terms)} (1) : 1")
    label = f"huge system {n_inputs} inputs, {n_terms} terms, {n_rules} rules, {shape}"
    return "\n".join(out).encode() + b"\n", label


FIS_STRUCTURE = (
    (mf_count, 4), (mf_shape, 6), (mf_range, 3), (mf_rule, 5), (mf_method, 2),
    (m_number_extreme, 6), (m_duplicate_section, 1), (m_long_run, 1),
)  # fmt: skip

# --- TOML structure (configurations and sweep specs)


def _containers(data: Any, path: tuple = ()) -> list[tuple[tuple, Any]]:
    """Every (path, dict-or-list) in a parsed document, the root first."""
    out = [(path, data)]
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        if isinstance(value, dict | list):
            out += _containers(value, (*path, key))
    return out


def _leaves(data: Any, path: tuple = ()) -> list[tuple]:
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        if isinstance(value, dict | list) and value:
            out += _leaves(value, (*path, key))
        else:
            out.append((*path, key))
    return out


def _at(data: Any, path: tuple) -> Any:
    for part in path:
        data = data[part]
    return data


def _format_path(path: tuple) -> str:
    return ".".join(f"[{p}]" if isinstance(p, int) else str(p) for p in path)


NEAR_KEYS = (
    "D_s", "nu_r", "Kw", "k_omega", "range ", "term", "mf ", "param", "linspace ", "lambda_",
    "fis", "extra", "seed", "config", "tier", "inputs", "output", "",
)  # fmt: skip
SWEEP_NAMES = (
    "fuzzy.inputs.d.range[1]", "fuzzy.inputs.d.terms.middle.params[9]", "fuzzy.name",
    "robot.l", "tracking.d_s", "a..b", "[0]",
    "fuzzy.inputs.d.terms.middle.params[" + "9" * 30 + "]",
    "fuzzy.inputs.phi.terms.f.params[1]", "fuzzy.output.dtheta.range[0]", "nu_T", "nu_T_ratio",
    "noise", "lambda", "b", "T", "fuzzy.angle_unit", "fuzzy", "robot.wheel_speed_max",
)  # fmt: skip
RANGE_VALUES: tuple[Any, ...] = (
    {"linspace": [0.1, 0.9, 10**6]}, {"linspace": [0.1, 0.9, 10**9]},
    {"linspace": [0.1, 0.9, 10**400]},
    {"linspace": [0.1, 0.9, -1]}, {"linspace": [0.1, 0.9, 0]}, {"logspace": [-1.0, 8.0, 3]},
    {"logspace": [1e-300, 1e300, 5]}, {"linspace": [1.0, 1.0, 3]}, {"list": []}, {"list": [1, 1]},
    {"linspace": [math.nan, 1.0, 3]}, {"logspace": [1.0, 1e308, 400]}, {"list": [10**400]},
    {"linspace": [0.1, 0.9, 3], "list": [1.0]}, {"linspace": [0.1, 0.9]}, {"linspace": "x"},
    [0.5, 10**400], [5e-324], [1e308, -1e308], 10**400, -0.0, 1e-200,
    {"linspace": [0.0, 1e308, 4]}, {"logspace": [5e-324, 1.0, 4]},
    {"linspace": [-1e308, 1e308, 4]}, {"linspace": [0.1, 0.9, 2.5]},
)  # fmt: skip


def mt_set_leaf(rng: random.Random, data: dict, kind: str) -> str:
    leaves = _leaves(data)
    if not leaves:
        data["x"] = 1
        return "add x"
    path = rng.choice(leaves)
    value = rng.choice(TOML_EXTREMES)
    if kind == "sweep" and path[0] == "parameters" and rng.random() < 0.7:
        value = rng.choice(RANGE_VALUES)
        path = path[:2]
    _at(data, path[:-1])[path[-1]] = value
    return f"{_format_path(path)} = {toml_value(value)[:40]}"


def mt_delete(rng: random.Random, data: dict, kind: str) -> str:
    containers = [(p, c) for p, c in _containers(data) if c]
    path, node = rng.choice(containers)
    key = rng.choice(list(node) if isinstance(node, dict) else range(len(node)))
    del node[key]
    return f"delete {_format_path((*path, key))}"


def mt_add_key(rng: random.Random, data: dict, kind: str) -> str:
    tables = [(p, c) for p, c in _containers(data) if isinstance(c, dict)]
    path, node = rng.choice(tables)
    key = rng.choice(NEAR_KEYS)
    if node:
        key = rng.choice(
            (key, str(rng.choice(list(node))).upper(), str(rng.choice(list(node))) + "s")
        )
    node[key] = rng.choice(TOML_EXTREMES)
    return f"add {_format_path((*path, key))}"


def mt_rename(rng: random.Random, data: dict, kind: str) -> str:
    """Swap two keys of one table (their values stay), or give a key an odd name."""
    tables = [(p, c) for p, c in _containers(data) if isinstance(c, dict) and c]
    path, node = rng.choice(tables)
    keys = list(node)
    if len(keys) >= 2 and rng.random() < 0.6:
        a, b = rng.sample(keys, 2)
        items = [(b if k == a else a if k == b else k, v) for k, v in node.items()]
        node.clear()
        node.update(items)
        return f"swap keys {a} and {b} of {_format_path(path) or 'top'}"
    old = rng.choice(keys)
    new = rng.choice(("a b", "a'b", "a\nb", "", "é", "x" * 300, 'a"b', "a#b", "0", "\t"))
    items = [(new if k == old else k, v) for k, v in node.items()]
    node.clear()
    node.update(items)
    return f"rename {_format_path((*path, old))} to {new[:10]!r}"


def mt_terms(rng: random.Random, data: dict, kind: str) -> str:
    """Change the terms of a configuration variable: many, none, odd shapes."""
    terms = [
        (p, c) for p, c in _containers(data) if p and p[-1] == "terms" and isinstance(c, dict)
    ]
    if not terms:
        return mt_set_leaf(rng, data, kind)
    path, node = rng.choice(terms)
    choice = rng.randrange(4)
    if choice == 0:
        node.clear()
        return f"empty {_format_path(path)}"
    if choice == 1:
        k = rng.choice((50, 500, 3000))
        for t in range(k):
            node[f"extra{t}"] = {
                "mf": "trimf",
                "params": [t * 0.01, t * 0.01 + 0.005, t * 0.01 + 0.01],
            }
        return f"add {k} terms to {_format_path(path)}"
    name = rng.choice(list(node)) if node else "t"
    count = rng.choice((0, 1, 2, 3, 4, 5))
    params = [
        rng.choice((0.0, 1.0, -1.0, 1e-200, 1e308, -1e308, 5e-324, 2.0, 10**400))
        for _ in range(count)
    ]
    node[name] = {"mf": rng.choice(SHAPE_NAMES), "params": params}
    return f"{_format_path((*path, name))} = {toml_value(node[name])[:60]}"


def mt_path(rng: random.Random, data: dict, kind: str) -> str:
    """Point the file reference (fuzzy.fis or sweep.config) at something odd."""
    table = "fuzzy" if kind == "config" else "sweep"
    key = "fis" if kind == "config" else "config"
    node = data.setdefault(table, {})
    if not isinstance(node, dict):
        return mt_set_leaf(rng, data, kind)
    target = rng.choice((*SPECIAL_PATHS, "companion", "."))
    if target == "companion":
        target = "model.fis" if kind == "config" else "base.toml"
    if kind == "config" and rng.random() < 0.7:
        for extra in [k for k in node if k not in ("fis", "angle_unit")]:
            del node[extra]
    node[key] = target
    return f"{table}.{key} = {target!r}"


def mt_sweep_name(rng: random.Random, data: dict, kind: str) -> str:
    params = data.setdefault("parameters", {})
    if not isinstance(params, dict):
        return mt_set_leaf(rng, data, kind)
    name = rng.choice(SWEEP_NAMES)
    params[name] = rng.choice(([0.5, 1.0], 1.0, {"linspace": [0.1, 0.9, 3]}, *RANGE_VALUES[:6]))
    return f"parameters.{name!r} = {toml_value(params[name])[:40]}"


TOML_STRUCTURE = (
    (mt_set_leaf, 8),
    (mt_delete, 3),
    (mt_add_key, 2),
    (mt_rename, 2),
    (mt_terms, 2),
    (mt_path, 1),
)
SWEEP_STRUCTURE = (*TOML_STRUCTURE, (mt_sweep_name, 3))


def _weighted(rng: random.Random, table: tuple) -> Callable:
    funcs, weights = zip(*table, strict=True)
    return rng.choices(funcs, weights=weights)[0]


def mutate(rng: random.Random, seed: Seed) -> tuple[bytes, list[str], str | None]:
    """A mutant of ``seed``: its bytes, what was done, and a special path to load instead."""
    data = seed.text.encode()
    labels: list[str] = []
    if rng.random() < 0.015:
        path = rng.choice(SPECIAL_PATHS)
        return data, [f"load the path {path!r}"], path
    if seed.kind == "fis" and rng.random() < 0.02:
        data, label = mf_huge(rng, data, seed.kind)
        return data, [label], None
    structural = rng.random() < 0.55
    if structural and seed.kind != "fis":
        try:
            doc = tomllib.loads(data.decode())
        except (tomllib.TOMLDecodeError, UnicodeDecodeError, ValueError, RecursionError):
            doc = None
        if doc is not None:
            table = SWEEP_STRUCTURE if seed.kind == "sweep" else TOML_STRUCTURE
            for _ in range(rng.choice((1, 1, 1, 2, 3))):
                labels.append(_weighted(rng, table)(rng, doc, seed.kind))
            data = toml_dump(doc).encode()
            if rng.random() < 0.15:
                data, label = _weighted(rng, GENERIC)(rng, data, seed.kind)
                labels.append(label)
            return data, labels, None
    for _ in range(rng.choice((1, 1, 1, 1, 2, 3))):
        table = FIS_STRUCTURE if (seed.kind == "fis" and structural) else GENERIC
        data, label = _weighted(rng, table)(rng, data, seed.kind)
        labels.append(label)
    return data, labels, None


def _fis_inputs(text: str) -> list[tuple[str, float, float]]:
    """(name, lo, hi) of each [InputK] of a ``.fis`` text, read loosely (for CLI tables)."""
    found = []
    for block in re.split(r"^\[", text, flags=re.M):
        if not block.startswith("Input"):
            continue
        name = re.search(r"^Name='([^']*)'", block, flags=re.M)
        rng_ = re.search(r"^Range=\[([^\]]*)\]", block, flags=re.M)
        try:
            lo, hi = (float(v) for v in rng_.group(1).split()) if rng_ else (0.0, 1.0)
        except ValueError:
            lo, hi = 0.0, 1.0
        found.append((name.group(1) if name else "x", lo, hi))
    return found


def make_case(seed_value: int, index: int, kind: str | None, seeds: dict[str, list[Seed]]) -> Case:
    """The input number ``index`` of the campaign, a function of ``seed_value`` and ``index``."""
    rng = random.Random(f"fuzzytrack-fuzz:{seed_value}:{index}")
    if kind is None:
        kind = rng.choices(list(KIND_WEIGHTS), weights=list(KIND_WEIGHTS.values()))[0]
    source_kind = {"cli-fis-eval": "fis", "cli-check-gains": rng.choice(("fis", "config"))}.get(
        kind, kind
    )
    seed = rng.choice(seeds[source_kind])
    if kind == "cli-check-gains" and source_kind == "fis":
        two = [s for s in seeds["fis"] if len(_fis_inputs(s.text)) == 2]
        seed = rng.choice(two or seeds["fis"])
    data, labels, special = mutate(rng, seed)
    main = {"fis": "model.fis", "config": "config.toml", "sweep": "spec.toml"}[source_kind]
    files = {name: text.encode() for name, text in seed.companions}
    files[main] = data
    if special is not None:
        main = special
    argv: list[str] = []
    if kind == "cli-fis-eval":
        inputs = _fis_inputs(seed.text) or [("x", 0.0, 1.0)]
        header = " ".join(n for n, _, _ in inputs)
        rows = [" ".join(repr(f(lo, hi)) for _, lo, hi in inputs)
                for f in (lambda a, b: a, lambda a, b: b, lambda a, b: a / 2 + b / 2)]  # fmt: skip
        files["inputs.fld"] = (header + "\n" + "\n".join(rows) + "\n").encode()
        argv = ["fis-eval", main, "inputs.fld"]
        argv += rng.choice(([], [], ["--resolution", "200"], ["--out-of-range", "error"]))
    elif kind == "cli-check-gains":
        flag = "--fis" if source_kind == "fis" else "--config"
        argv = ["check-gains", flag, main, "--grid", "5", "7", "--out", "out", "--json"]
    return Case(index, kind, seed.name, labels, files, main, argv)


# ------------------------------------------------------------------ what a user does


class Stage:
    """The step a child is in, for the record of where it failed."""

    name = "read"


def _project_frames(tb_frames: list[tuple[str, int, str]]) -> list[str]:
    """``package/file.py:line function`` of the frames inside the code under test."""
    out = []
    for filename, line, func in tb_frames:
        try:
            rel = Path(filename).resolve().relative_to(CODE_ROOT)
        except ValueError:
            continue
        if rel.parts and rel.parts[0] in PROJECT_PACKAGES:
            out.append(f"{rel.as_posix()}:{line} {func}")
    return out


def _fis_points(fis: Any, rng: random.Random) -> np.ndarray:
    """Input rows: every range end, the middle, each input at its ends, a few random rows."""
    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    mid = lo / 2 + hi / 2
    rows = [lo, hi, mid]
    for i in range(min(len(lo), 6)):
        for end in (lo, hi):
            row = mid.copy()
            row[i] = end[i]
            rows.append(row)
    for _ in range(4):
        u = np.array([rng.random() for _ in lo])
        rows.append(lo * (1 - u) + hi * u)
    return np.array(rows)


def _check_inference(fis: Any, x: np.ndarray, label: str) -> list[str]:
    """Impossible results of inference on ``x`` (empty if none)."""
    problems = []
    for resolution in (None, 200):
        Stage.name = f"evaluate{'' if resolution is None else ' resolution=200'}"
        res = fis.infer(x, resolution=resolution)
        firing = np.asarray(res.firing)
        if (~np.isfinite(firing) | (firing < 0) | (firing > 1)).any():
            problems.append(f"{label}: firing strength NaN or outside [0, 1]")
        for o, var in enumerate(fis.outputs):
            y, fired = res.output[:, o], res.fired[:, o]
            if (fired & ~np.isfinite(y)).any():
                problems.append(f"{label}: non-finite output where a rule fired ({Stage.name})")
            if (np.isfinite(y) & ((y < var.lo) | (y > var.hi))).any():
                problems.append(f"{label}: output outside its range ({Stage.name})")
    return problems


def _check_roundtrip(fis: Any) -> list[str]:
    Stage.name = "roundtrip"
    text = fis_mod.format_fis(fis)
    try:
        back = fis_mod.parse_fis(text, "<exported>")
    except FuzzyTrackError:
        return ["exported .fis does not read back (FisError)"]
    return [] if back == fis else ["exported .fis reads back as a different system"]


def act_fis(path: str, rng: random.Random) -> list[str]:
    Stage.name = "read"
    fis = fis_mod.read_fis(path)
    problems = _check_inference(fis, _fis_points(fis, rng), "fis")
    return problems + _check_roundtrip(fis)


def act_config(path: str, rng: random.Random) -> list[str]:
    Stage.name = "read"
    cfg = config_mod.load_config(path)
    Stage.name = "describe"
    cfg.describe()
    cfg.hash()
    ctl = cfg.controller
    fis = cfg.fis
    d_var, phi_var = fis.inputs
    d = np.array([d_var.lo, d_var.hi, d_var.lo / 2 + d_var.hi / 2, cfg.params.d_s])
    phi_fis = np.array([phi_var.lo, phi_var.hi, phi_var.lo / 2 + phi_var.hi / 2, 0.0])
    dd, pp = np.meshgrid(d, phi_fis)
    problems = _check_inference(fis, np.stack([dd.ravel(), pp.ravel()], axis=1), "config")
    Stage.name = "controller command"
    phi = np.radians(pp) if ctl.angle_unit == "deg" else pp
    v, omega = ctl.command(dd, phi)
    fired = fis.infer(np.stack([dd.ravel(), pp.ravel()], axis=1)).fired[:, 0].reshape(dd.shape)
    if not np.isfinite(v).all():
        problems.append("config: non-finite linear velocity V")
    if (fired & ~np.isfinite(omega)).any():
        problems.append("config: non-finite Omega where a rule fired")
    return problems + _check_roundtrip(fis)


def act_sweep(path: str, rng: random.Random) -> list[str]:
    Stage.name = "read"
    spec = sweep_spec.load_spec(path)
    Stage.name = "points"
    points = spec.points()
    spec.work_hash()
    values = [v for p in spec.parameters for v in p.values]
    problems = (
        [] if np.isfinite(values).all() else ["sweep: non-finite parameter value in the grid"]
    )
    if points:
        Stage.name = "point config"
        try:
            sweep_spec.point_config(spec, points[0].params)
        except FuzzyTrackError:
            pass  # an invalid point is recorded in its row by the sweep
    return problems


ACTIONS = {"fis": act_fis, "config": act_config, "sweep": act_sweep}


def classify_exception(exc: BaseException) -> dict[str, Any]:
    frames = [(f.filename, f.lineno, f.name) for f in traceback.extract_tb(exc.__traceback__)]
    project = _project_frames(frames)
    message = str(exc)
    info = {
        "stage": Stage.name,
        "type": type(exc).__name__,
        "message": message[:300],
        "message_chars": len(message),
        "message_lines": message.count("\n") + 1,
        "where": project[-1]
        if project
        else (f"{frames[-1][0]}:{frames[-1][1]}" if frames else "?"),
        "entry": project[0] if project else "",
    }
    if isinstance(exc, FuzzyTrackError):
        if "\n" in message or not message or len(message) > MESSAGE_LIMIT:
            info["class"] = "bad message"
        else:
            info["class"] = "clean error"
    else:
        info["class"] = "traceback"
    return info


def run_in_child(case: Case, folder: Path) -> dict[str, Any]:
    """What the child does: the user's action on the case; a JSON-ready outcome."""
    main = case.main if case.main.startswith("/") or not case.main else str(folder / case.main)
    rng = random.Random(case.index)
    try:
        problems = ACTIONS[case.kind](main, rng)
    except BaseException as exc:
        return classify_exception(exc)
    if problems:
        return {"class": "silent wrong", "stage": Stage.name, "problems": sorted(set(problems))}
    return {"class": "loaded"}


# ------------------------------------------------------------------ running


def write_case(case: Case, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in case.files.items():
        (folder / name).write_bytes(data)


def _limit_child() -> None:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[0])
    size = pages * os.sysconf("SC_PAGE_SIZE") + MEMORY_LIMIT
    resource.setrlimit(resource.RLIMIT_AS, (size, size))
    resource.setrlimit(resource.RLIMIT_CPU, (int(TIMEOUT) + 5, int(TIMEOUT) + 6))


def _hang_frames(dump: str) -> list[str]:
    """Project frames of a faulthandler dump, innermost first."""
    frames = re.findall(r'File "([^"]+)", line (\d+) in (\S+)', dump)
    return _project_frames([(f, int(n), fn) for f, n, fn in frames])


@dataclass
class Running:
    case: Case
    folder: Path
    pid: int
    fd: int
    start: float
    chunks: list[bytes] = field(default_factory=list)


def start_child(case: Case, folder: Path) -> Running:
    write_case(case, folder)
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child
        code = 0
        try:
            os.close(read_fd)
            os.setsid()
            _limit_child()
            warnings.simplefilter("ignore")
            dump = open(folder / "hang-stack.txt", "w")
            faulthandler.dump_traceback_later(TIMEOUT - 1.0, exit=False, file=dump)
            outcome = run_in_child(case, folder)
            faulthandler.cancel_dump_traceback_later()
            os.write(write_fd, json.dumps(outcome).encode())
        except BaseException:
            code = 3
        finally:
            os._exit(code)
    os.close(write_fd)
    return Running(case, folder, pid, read_fd, time.perf_counter())


def finish_child(job: Running, timed_out: bool) -> dict[str, Any]:
    if timed_out:
        try:
            os.killpg(job.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    _, status = os.waitpid(job.pid, 0)
    os.close(job.fd)
    elapsed = time.perf_counter() - job.start
    if timed_out:
        dump = (job.folder / "hang-stack.txt").read_text(errors="replace")
        frames = _hang_frames(dump)
        outcome = {"class": "hang", "where": frames[0] if frames else "?", "stack": frames[:6]}
    else:
        raw = b"".join(job.chunks)
        try:
            outcome = json.loads(raw)
        except ValueError:
            sig = os.WTERMSIG(status) if os.WIFSIGNALED(status) else None
            outcome = {
                "class": "traceback",
                "type": f"child died (signal {sig})"
                if sig
                else f"child exit {os.WEXITSTATUS(status)}",
                "where": "?",
                "stage": "?",
            }
    outcome["seconds"] = round(elapsed, 3)
    return outcome


def run_forked(cases: list[Case], work: Path, jobs: int, progress: Callable) -> list[dict]:
    """Run every case in a forked child, ``jobs`` at a time."""
    results: dict[int, dict] = {}
    pending = list(reversed(cases))
    running: dict[int, Running] = {}
    while pending or running:
        while pending and len(running) < jobs:
            case = pending.pop()
            job = start_child(case, work / f"{case.index:05d}")
            running[job.fd] = job
        now = time.perf_counter()
        wait = min(job.start + TIMEOUT - now for job in running.values())
        ready, _, _ = select.select(list(running), [], [], max(wait, 0.0))
        for fd in ready:
            job = running[fd]
            chunk = os.read(fd, 1 << 16)
            if chunk:
                job.chunks.append(chunk)
                continue
            del running[fd]
            results[job.case.index] = finish_child(job, timed_out=False)
            progress(job.case, results[job.case.index])
        now = time.perf_counter()
        for fd, job in list(running.items()):
            if now - job.start >= TIMEOUT:
                del running[fd]
                results[job.case.index] = finish_child(job, timed_out=True)
                progress(job.case, results[job.case.index])
    return [results[c.index] for c in cases]


def classify_cli(case: Case, rc: int | None, stderr: str) -> dict[str, Any]:
    command = case.argv[0]
    if rc is None:
        return {"class": "hang", "where": "?", "stage": "cli"}
    if "Traceback (most recent call last)" in stderr:
        frames = re.findall(r'File "([^"]+)", line (\d+), in (\S+)', stderr)
        project = _project_frames([(f, int(n), fn) for f, n, fn in frames])
        last = [ln for ln in stderr.strip().splitlines() if ln and not ln.startswith(" ")][-1]
        return {
            "class": "traceback",
            "stage": "cli",
            "type": last.split(":", 1)[0][:80],
            "message": last[:300],
            "where": project[-1] if project else "?",
            "entry": project[0] if project else "",
        }
    if rc == 0:
        return {"class": "loaded"}
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    prefix = f"fuzzytrack {command}: error: "
    if rc == 2 and lines and lines[-1].startswith(prefix):
        message = lines[-1][len(prefix) :]
        clean = 0 < len(message) <= MESSAGE_LIMIT
        errors = [ln for ln in lines if ln.startswith(prefix)]
        ok = clean and len(errors) == 1 and (command != "fis-eval" or len(lines) == 1)
        return {
            "class": "clean error" if ok else "bad message",
            "stage": "cli",
            "type": "exit 2",
            "message": message[:300],
            "message_chars": len(message),
            "where": "cli",
        }
    return {
        "class": "traceback",
        "stage": "cli",
        "type": f"exit {rc}",
        "message": (lines[-1] if lines else "")[:300],
        "where": "?",
    }


def run_cli(cases: list[Case], work: Path, jobs: int, progress: Callable) -> list[dict]:
    """Run the command-line cases as subprocesses, ``jobs`` at a time."""
    results: dict[int, dict] = {}
    pending = list(reversed(cases))
    running: dict[int, tuple[Case, subprocess.Popen, float, Any, Any]] = {}
    while pending or running:
        while pending and len(running) < jobs:
            case = pending.pop()
            folder = work / f"{case.index:05d}"
            write_case(case, folder)
            err = open(folder / "stderr.txt", "wb")
            out = open(folder / "stdout.txt", "wb")
            proc = subprocess.Popen(
                [sys.executable, "-m", "fuzzytrack", *case.argv],
                cwd=folder, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                start_new_session=True,
            )  # fmt: skip
            running[case.index] = (case, proc, time.perf_counter(), out, err)
        time.sleep(0.05)
        for index, (case, proc, start, out, err) in list(running.items()):
            rc = proc.poll()
            timed_out = rc is None and time.perf_counter() - start > CLI_TIMEOUT
            if rc is None and not timed_out:
                continue
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the command and any worker it left
            except ProcessLookupError:
                pass
            proc.wait()
            out.close()
            err.close()
            del running[index]
            folder = work / f"{case.index:05d}"
            stderr = (folder / "stderr.txt").read_text(errors="replace")
            outcome = classify_cli(case, None if timed_out else rc, stderr)
            outcome["stderr_tail"] = stderr[-1500:]
            outcome["seconds"] = round(time.perf_counter() - start, 3)
            results[index] = outcome
            progress(case, outcome)
    return [results[c.index] for c in cases]


# ------------------------------------------------------------------ reporting


_TRIGGER = re.compile(r"huge system|load the path '[^']*'|(?:fis|config) = '/dev/\w+'")


def _trigger(mutations: list[str]) -> str:
    """The mutation that explains a hang by itself (a huge system, an endless file), if any."""
    for label in mutations:
        found = _TRIGGER.search(label)
        if found:
            return f" ({found.group()})"
    return ""


def signature(kind: str, outcome: dict[str, Any], mutations: list[str]) -> str:
    """What identifies a failure: class, kind, stage, exception type and project frame."""
    cls = outcome["class"]
    where = re.sub(r":\d+ ", " ", outcome.get("where", "?"))  # file and function, not line
    if cls == "silent wrong":
        return f"silent wrong | {kind} | {'; '.join(outcome['problems'])}"
    if cls == "hang":
        return f"hang | {kind} | {where}{_trigger(mutations)}"
    if cls == "bad message":
        reason = "multi-line" if outcome.get("message_lines", 1) > 1 else "long or empty"
        return f"bad message ({reason}) | {kind} | {outcome.get('type')} | {where}"
    trigger = _trigger(mutations) if outcome.get("type") == "MemoryError" else ""
    return (
        f"traceback | {kind} | {outcome.get('stage')} | {outcome.get('type')} | {where}{trigger}"
    )


def summarise(cases: list[Case], outcomes: list[dict], out: Path, meta: dict) -> str:
    counts: dict[str, Counter] = {k: Counter() for k in KINDS}
    signatures: dict[str, list[tuple[Case, dict]]] = {}
    with open(out / "cases.jsonl", "w", encoding="utf-8") as jsonl:
        for case, outcome in zip(cases, outcomes, strict=True):
            counts[case.kind][outcome["class"]] += 1
            if outcome["class"] in ("loaded", "clean error"):
                continue
            sig = signature(case.kind, outcome, case.mutations)
            signatures.setdefault(sig, []).append((case, outcome))
            folder = out / "cases" / f"{case.index:05d}-{case.kind}"
            write_case(case, folder)
            record = {
                "index": case.index,
                "kind": case.kind,
                "seed": case.seed_name,
                "mutations": case.mutations,
                "main": case.main,
                "argv": case.argv,
                "signature": sig,
                "folder": str(folder),
                **outcome,
            }
            (folder / "case.json").write_text(json.dumps(record, indent=1) + "\n")
            jsonl.write(json.dumps(record) + "\n")
    kinds = [k for k in KINDS if sum(counts[k].values())]
    header = "| kind | inputs | " + " | ".join(CLASSES) + " |"
    rows = [header, "|" + " --- |" * (len(CLASSES) + 2)]
    total = Counter()
    for k in kinds:
        total.update(counts[k])
        cells = " | ".join(str(counts[k][c]) for c in CLASSES)
        rows.append(f"| {k} | {sum(counts[k].values())} | {cells} |")
    cells = " | ".join(str(total[c]) for c in CLASSES)
    rows.append(f"| **all** | {sum(total.values())} | {cells} |")
    sig_rows = ["| count | signature | smallest example |", "| --- | --- | --- |"]
    ordered = sorted(signatures.items(), key=lambda kv: (-len(kv[1]), kv[0]))
    sig_json = []
    for sig, members in ordered:
        smallest = min(
            members, key=lambda m: (sum(len(v) for v in m[0].files.values()), m[0].index)
        )
        example = f"cases/{smallest[0].index:05d}-{smallest[0].kind}"
        sig_rows.append(f"| {len(members)} | {sig.replace('|', '/')} | {example} |")
        sig_json.append({
            "signature": sig, "count": len(members), "example": example,
            "indices": [m[0].index for m in members],
            "message": smallest[1].get("message", "")[:200],
            "where": smallest[1].get("where", ""),
        })  # fmt: skip
    text = "\n".join(
        [
            "# Fuzzing campaign",
            "",
            f"Code under test: `{meta['code_root']}`; seed {meta['seed']}; "
            f"{meta['inputs']} inputs in {meta['seconds']:.0f} s ({meta['jobs']} at a time).",
            "",
            *rows,
            "",
            "## Failure signatures",
            "",
            *sig_rows,
            "",
        ]
    )
    (out / "summary.md").write_text(text, encoding="utf-8")
    summary = {
        **meta,
        "counts": {k: dict(counts[k]) for k in kinds},
        "total": dict(total),
        "signatures": sig_json,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    return text


def _load_case(folder: Path) -> tuple[Case, dict[str, Any]]:
    """A case saved by :func:`summarise`, and its record."""
    record = json.loads((folder / "case.json").read_text())
    names = [p.name for p in folder.iterdir() if p.name != "case.json"]
    files = {name: (folder / name).read_bytes() for name in sorted(names)}
    case = Case(record["index"], record["kind"], record["seed"], record["mutations"], files,
                record["main"], record["argv"])  # fmt: skip
    return case, record


def shrink(case: Case, target: str, work: Path, budget: int) -> Case:
    """A smaller case with the same signature: chunks of lines removed, long lines halved."""
    trials = 0

    def same(lines: list[bytes]) -> bool:
        nonlocal trials
        trials += 1
        trial = Case(case.index, case.kind, case.seed_name, case.mutations,
                     {**case.files, case.main: _join(lines)}, case.main)  # fmt: skip
        outcome = run_forked([trial], work / f"trial-{trials}", 1, lambda *_: None)[0]
        return signature(case.kind, outcome, case.mutations) == target

    lines = _lines(case.files[case.main])
    chunk = max(len(lines) // 2, 1)
    while chunk >= 1 and trials < budget:
        i = 0
        while i < len(lines) and trials < budget:
            candidate = lines[:i] + lines[i + chunk :]
            if candidate and same(candidate):
                lines = candidate
            else:
                i += chunk
        chunk //= 2
    for k in range(len(lines)):
        while len(lines[k]) > 64 and trials < budget:
            keep = len(lines[k]) // 4  # a quarter from each end
            shorter = lines[k][:keep] + lines[k][-keep:]
            candidate = [*lines[:k], shorter, *lines[k + 1 :]]
            if not same(candidate):
                break
            lines = candidate
    return Case(case.index, case.kind, case.seed_name, case.mutations,
                {**case.files, case.main: _join(lines)}, case.main)  # fmt: skip


def minimise(out: Path, budget: int) -> None:
    """Shrink the smallest example of every signature of a campaign in ``out``.

    Hangs, command-line cases and cases that load a special path (``/dev/zero``) are
    left as they are.  Writes ``out/minimal/<signature number>-<kind>/`` and
    ``out/minimal.md``.
    """
    summary = json.loads((out / "summary.json").read_text())
    shutil.rmtree(out / "minimal", ignore_errors=True)
    report = ["# Minimal cases", ""]
    with tempfile.TemporaryDirectory(prefix="fuzz-min-") as tmp:
        for number, entry in enumerate(summary["signatures"], start=1):
            case, record = _load_case(out / entry["example"])
            sig = entry["signature"]
            skip = (
                record["class"] == "hang"
                or case.kind.startswith("cli-")
                or case.main.startswith("/")
                or case.main not in case.files
            )
            small = case if skip else shrink(case, sig, Path(tmp) / str(number), budget)
            folder = out / "minimal" / f"{number:02d}-{case.kind}"
            write_case(small, folder)
            (folder / "case.json").write_text(json.dumps({**record, "files": sorted(small.files)}))
            data = small.files.get(small.main, b"")
            where = f"`{folder}` (main file `{small.main}`, {len(data)} bytes)"
            report += [f"## {number}. {sig} ({entry['count']} inputs)", "", where, ""]
            if len(data) <= 1500 and not skip:
                report += ["```", data.decode("utf-8", "backslashreplace"), "```", ""]
            print(f"fuzz_campaign: minimised {number}: {sig}", file=sys.stderr, flush=True)
    (out / "minimal.md").write_text("\n".join(report) + "\n", encoding="utf-8")


def replay(folder: Path) -> int:
    """Run a saved case in this process and show what happens (traceback included)."""
    record = json.loads((folder / "case.json").read_text())
    print(f"{record['kind']} case {record['index']}: {record['signature']}")
    if record["kind"].startswith("cli-"):
        cmd = [sys.executable, "-m", "fuzzytrack", *record["argv"]]
        print("$", " ".join(cmd))
        return subprocess.call(cmd, cwd=folder)
    main = record["main"] if record["main"].startswith("/") else str(folder / record["main"])
    rng = random.Random(record["index"])
    print(ACTIONS[record["kind"]](main, rng) or "loaded")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=5000, help="in-process inputs (default 5000)")
    parser.add_argument("--cli", type=int, default=None, help="command-line inputs (default n/33)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="out/fuzz")
    parser.add_argument("--jobs", type=int, default=2, help="children at a time (default 2)")
    parser.add_argument("--replay", metavar="CASE_DIR", help="re-run one saved case and stop")
    parser.add_argument(
        "--minimise", action="store_true", help="shrink one example of each signature in --out"
    )
    parser.add_argument("--budget", type=int, default=300, help="trials per signature (300)")
    args = parser.parse_args(argv)
    if args.replay:
        return replay(Path(args.replay))
    if args.minimise:
        minimise(Path(args.out), args.budget)
        return 0
    out = Path(args.out)
    if out.exists():
        shutil.rmtree(out / "cases", ignore_errors=True)
    out.mkdir(parents=True, exist_ok=True)

    def log(message: str) -> None:
        print(f"fuzz_campaign: {message}", file=sys.stderr, flush=True)

    log(f"code under test: {CODE_ROOT}")
    seeds = build_seeds(log)
    n_cli = args.cli if args.cli is not None else round(args.n * 0.03)
    cases = [make_case(args.seed, i, None, seeds) for i in range(args.n)]
    cli_kinds = ["cli-fis-eval" if i % 3 else "cli-check-gains" for i in range(n_cli)]
    cli_cases = [make_case(args.seed, args.n + i, k, seeds) for i, k in enumerate(cli_kinds)]
    start = time.perf_counter()
    done = Counter()

    def progress(case: Case, outcome: dict) -> None:
        done[outcome["class"]] += 1
        total = sum(done.values())
        if outcome["class"] not in ("loaded", "clean error"):
            sig = signature(case.kind, outcome, case.mutations)
            log(f"#{case.index} {sig} ({outcome.get('seconds', 0):.1f} s)")
        if total % 250 == 0:
            log(f"{total} done in {time.perf_counter() - start:.0f} s: {dict(done)}")

    with tempfile.TemporaryDirectory(prefix="fuzz-") as tmp:
        outcomes = run_forked(cases, Path(tmp), args.jobs, progress)
        outcomes += run_cli(cli_cases, Path(tmp), args.jobs, progress)
    meta = {
        "code_root": str(CODE_ROOT),
        "seed": args.seed,
        "inputs": len(cases) + len(cli_cases),
        "jobs": args.jobs,
        "seconds": time.perf_counter() - start,
        "timeout_s": TIMEOUT,
        "command": " ".join(["python", "tests/fuzz_campaign.py", *sys.argv[1:]]),
    }
    print(summarise(cases + cli_cases, outcomes, out, meta))
    return 0


if __name__ == "__main__":
    sys.exit(main())
