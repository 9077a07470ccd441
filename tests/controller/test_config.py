"""Tests of fuzzytrack.controller.config: the shipped default, a user's TOML, a user's .fis."""

from __future__ import annotations

import math
import re
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.controller.config import (
    default_config,
    load_config,
    load_fis_config,
    resolve_config,
)
from fuzzytrack.controller.errors import ConfigError, FisError
from fuzzytrack.controller.fis import format_fis, write_fis

DEFAULT_TEXT = (
    resources.files("fuzzytrack.controller").joinpath("default.toml").read_text(encoding="utf-8")
)


def write(tmp_path: Path, text: str, name: str = "user.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def edited(old: str, new: str) -> str:
    assert DEFAULT_TEXT.count(old) == 1, old
    return DEFAULT_TEXT.replace(old, new)


def refusal(tmp_path: Path, edit: tuple[str, str]) -> tuple[Path, str]:
    """The default with ``edit = (old, new)`` made, written, and the ConfigError's message."""
    path = write(tmp_path, edited(*edit))
    with pytest.raises(ConfigError) as info:
        load_config(path)
    return path, str(info.value)


def test_default_loads_with_the_documented_values() -> None:
    cfg = default_config()
    p = cfg.params
    assert (p.d_s, p.nu_R, p.nu_T, p.K_omega, p.b, p.T) == (2.0, 1.0, 0.5, 2.0, 1.0, 0.05)
    assert (p.r_w, p.l, p.wheel_speed_max) == (0.10, 0.80, 20.0)
    fis = cfg.fis
    d, phi = fis.inputs
    (steer,) = fis.outputs
    assert (d.name, d.lo, d.hi, [t.name for t in d.terms]) == (
        "d",
        0,
        20,
        ["near", "middle", "far"],
    )
    assert (phi.lo, phi.hi) == (-180, 180)
    assert [t.name for t in phi.terms] == ["rb", "r", "rf", "f", "lf", "l", "lb"]
    assert (steer.lo, steer.hi, [t.name for t in steer.terms]) == (
        -45,
        45,
        ["vr", "r", "z", "l", "vl"],
    )
    assert (fis.and_method, fis.or_method, fis.imp_method, fis.agg_method, fis.defuzz_method) == (
        "min", "max", "min", "max", "centroid",
    )  # fmt: skip
    assert len(fis.rules) == 21
    middle = d.terms[1]
    assert middle.shape == "trimf" and middle.params[1] == p.d_s  # middle centred on d_s
    assert cfg.controller.angle_unit == "deg"


def test_user_toml_identical_to_default_loads_equal(tmp_path: Path) -> None:
    cfg = load_config(write(tmp_path, DEFAULT_TEXT))
    assert cfg.hash() == default_config().hash()
    assert cfg.source == str(tmp_path / "user.toml")
    changed = load_config(write(tmp_path, edited("d_s = 2.0 ", "d_s = 3.0 ")))
    assert changed.params.d_s == 3.0
    assert changed.hash() != cfg.hash()


BAD_TOML = [
    (
        "misspelt key",
        ("K_omega = 2.0 ", "K_omgea = 2.0 "),
        r"unknown key tracking\.K_omgea \(did you mean 'K_omega'\?\)",
    ),
    (
        "misspelt wheel key",
        ("wheel_speed_max = ", "wheel_speed_mx = "),
        r"unknown key robot\.wheel_speed_mx \(did you mean 'wheel_speed_max'\?\)",
    ),
    (
        "misspelt robot key",
        ("r_w = 0.10", "rw = 0.10"),
        r"unknown key robot\.rw \(did you mean 'r_w'\?\)",
    ),
    (
        "misspelt method",
        ("agg_method = ", "agg_metod = "),
        r"unknown key fuzzy\.agg_metod \(did you mean 'agg_method'\?\)",
    ),
    ("wrong type", ("d_s = 2.0 ", 'd_s = "two" '), r"tracking\.d_s must be a number, got 'two'"),
    ("bool is not a number", ("b = 1.0 ", "b = true "), r"tracking\.b must be a number, got True"),
    ("non-positive", ("b = 1.0 ", "b = 0.0 "), r"b = 0\.0 must be positive"),
    ("negative", ("l = 0.80", "l = -0.80"), r"l = -0\.8 must be positive"),
    (
        "negative target speed",
        ("nu_T = 0.5 ", "nu_T = -0.5 "),
        r"nu_T = -0\.5 must be finite and non-negative",
    ),
    ("infinite gain", ("K_omega = 2.0 ", 'K_omega = "inf" '), r"K_omega = inf must be finite"),
    (
        "bad MF name",
        ('middle = { mf = "trimf"', 'middle = { mf = "trimff"'),
        r"fuzzy\.inputs\.d\.terms\.middle: term 'middle': unknown membership function 'trimff'",
    ),
    (
        "bad MF params",
        ("params = [0.5, 2.0, 3.5]", "params = [3.5, 2.0, 0.5]"),
        r"fuzzy\.inputs\.d\.terms\.middle: .*\[3\.5, 2\.0, 0\.5\] must be non-decreasing",
    ),
    (
        "bad MF count",
        ("params = [0.5, 2.0, 3.5]", "params = [0.5, 2.0]"),
        r"terms\.middle: .*trimf takes 3 parameters",
    ),
    (
        "MF params not numbers",
        ("params = [0.5, 2.0, 3.5]", 'params = [0.5, "x", 3.5]'),
        r"terms\.middle\.params must be a list of numbers",
    ),
    (
        "misspelt term key",
        ('middle = { mf = "trimf",  params', 'middle = { mf = "trimf",  param'),
        r"unknown key fuzzy\.inputs\.d\.terms\.middle\.param \(did you mean 'params'\?\)",
    ),
    ("renamed term", ("near   = {", "close  = {"), r"variable 'd' has no term 'near'"),
    (
        "inverted range",
        ("range = [0.0, 20.0]", "range = [20.0, 0.0]"),
        r"fuzzy\.inputs\.d: variable 'd': range \[20\.0, 0\.0\] is empty or inverted",
    ),
    (
        "range not a pair",
        ("range = [0.0, 20.0]", "range = [0.0]"),
        r"fuzzy\.inputs\.d\.range must be \[lo, hi\], got \[0\.0\]",
    ),
    (
        "angle unit",
        ('angle_unit = "deg"', 'angle_unit = "grad"'),
        r"fuzzy\.angle_unit must be one of \('deg', 'rad'\), got 'grad'",
    ),
    (
        "unknown method",
        ('imp_method = "min"', 'imp_method = "max"'),
        r"fuzzy.imp_method 'max' is not supported \(choose one of min, prod\)",
    ),
    ("not TOML", ("d_s = 2.0 ", "d_s = = 2.0 "), r"not valid TOML"),
]

#: Misspellings whose hint must survive a change of case or a top-level table name.
SPELLING = [
    pytest.param(
        ("nu_R = 1.0 ", "nu_r = 1.0 "),
        r"unknown key tracking\.nu_r \(did you mean 'nu_R'\?\)",
        id="misspelt case",
    ),
    pytest.param(
        ("[robot]", "[robots]"),
        r"unknown key robots \(did you mean 'robot'\?\)",
        id="misspelt table",
    ),
]


@pytest.mark.parametrize(
    ("edit", "reason"),
    [pytest.param(*b[1:], id=b[0]) for b in BAD_TOML] + SPELLING,
)
def test_bad_toml_names_file_field_and_reason(
    tmp_path: Path, edit: tuple[str, str], reason: str
) -> None:
    path, message = refusal(tmp_path, edit)
    assert message.startswith(f"{path}: "), message
    assert re.search(reason, message), message


def test_missing_table_or_key_keeps_the_default(tmp_path: Path) -> None:
    start = DEFAULT_TEXT.index("[robot]")
    end = DEFAULT_TEXT.index("[fuzzy]")
    no_robot = load_config(write(tmp_path, DEFAULT_TEXT[:start] + DEFAULT_TEXT[end:]))
    assert no_robot.hash() == default_config().hash()
    no_t = load_config(write(tmp_path, edited("T = 0.05 ", "# T removed ")))
    assert no_t.params == default_config().params


def test_partial_toml_gives_only_what_differs(tmp_path: Path) -> None:
    cfg = load_config(write(tmp_path, "[tracking]\nnu_T = 0.3\n"))
    assert cfg.params == replace(default_config().params, nu_T=0.3)
    assert cfg.fis == default_config().fis
    methods = load_config(write(tmp_path, '[fuzzy]\ndefuzz_method = "bisector"\n'))
    assert methods.fis.defuzz_method == "bisector"
    assert methods.fis.inputs == default_config().fis.inputs


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "absent.toml")


def test_wheel_limit_may_be_infinite(tmp_path: Path) -> None:
    cfg = load_config(write(tmp_path, edited("wheel_speed_max = 20.0", 'wheel_speed_max = "inf"')))
    assert cfg.params.wheel_speed_max == math.inf
    assert cfg.describe()["params"]["wheel_speed_max"] == "inf"


# --- a user's .fis as the fuzzy part -------------------------------------------------

TWO_INPUT = """\
[System]
Name='mine'
Type='mamdani'
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='prod'
OrMethod='max'
ImpMethod='prod'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='dist'
Range=[0 10]
NumMFs=1
MF1='any':'trapmf',[-1 0 10 11]

[Input2]
Name='bearing'
Range=[-180 180]
NumMFs=3
MF1='right':'trimf',[-360 -180 0]
MF2='ahead':'trimf',[-90 0 90]
MF3='left':'trimf',[0 180 360]

[Output1]
Name='turn'
Range=[-30 30]
NumMFs=3
MF1='cw':'trimf',[-60 -30 0]
MF2='none':'trimf',[-30 0 30]
MF3='ccw':'trimf',[0 30 60]

[Rules]
1 1, 1 (1) : 1
1 2, 2 (1) : 1
1 3, 3 (1) : 1
"""


def test_user_two_input_fis_works(tmp_path: Path) -> None:
    path = write(tmp_path, TWO_INPUT, "mine.fis")
    cfg = load_fis_config(path)
    assert cfg.fis.name == "mine" and cfg.source == str(path)
    assert cfg.params == default_config().params
    # bearing 90 deg: left = 1/2 and ahead = 0 -> 'ccw' scaled by 1/2 on [0, 30] of the
    # triangle (0, 30, 60): a right triangle, centroid 2/3 * 30 = 20 deg.
    steer = cfg.controller.steering(np.array([5.0]), np.array([math.pi / 2]))
    assert steer[0] == pytest.approx(math.radians(20.0), abs=1e-12)
    assert resolve_config(fis=str(path)).fis == cfg.fis


def test_three_input_fis_is_rejected(tmp_path: Path) -> None:
    three = (
        TWO_INPUT.replace("NumInputs=2", "NumInputs=3")
        .replace(
            "[Output1]",
            "[Input3]\nName='extra'\nRange=[0 1]\nNumMFs=1\n"
            "MF1='x':'trimf',[0 0.5 1]\n\n[Output1]",
        )
        .replace("1 1, 1 (1)", "1 1 0, 1 (1)")
        .replace("1 2, 2 (1)", "1 2 0, 2 (1)")
        .replace("1 3, 3 (1)", "1 3 1, 3 (1)")
    )
    path = write(tmp_path, three, "three.fis")
    with pytest.raises(
        ConfigError,
        match=r"three\.fis: the system has 3 input\(s\) \('dist', 'bearing', 'extra'\).*"
        r"declare them \(--distance-input, --bearing-input, and --hold NAME=VALUE",
    ):
        load_fis_config(path)
    roles = {"distance": "dist", "bearing": "bearing"}
    with pytest.raises(ConfigError, match=r"'extra' have no role in tracking: hold each"):
        load_fis_config(path, roles=roles)
    held = load_fis_config(path, roles=roles | {"hold": {"extra": 0.5}}).controller
    assert held.wiring.held == ((2, 0.5),)
    d, phi = np.array([1.0, 3.0]), np.array([0.2, -0.4])
    x = np.column_stack([d, np.degrees(phi), np.full(2, 0.5)])
    expected = default_config().params.K_omega * np.radians(held.fis.evaluate(x)[:, 0])
    assert np.array_equal(held.omega(d, phi), expected)


def test_toml_may_point_at_a_fis(tmp_path: Path) -> None:
    write(tmp_path, TWO_INPUT, "mine.fis")
    start = DEFAULT_TEXT.index("[fuzzy]")
    text = DEFAULT_TEXT[:start] + '[fuzzy]\nfis = "mine.fis"\nangle_unit = "deg"\n'
    cfg = load_config(write(tmp_path, text))
    assert cfg.fis.name == "mine"
    with pytest.raises(ConfigError, match=r"fuzzy\.fis is given, so fuzzy\.name must not be"):
        load_config(write(tmp_path, text + 'name = "x"\n', "both.toml"))
    bad = write(tmp_path, TWO_INPUT.replace("'trimf',[0 30 60]", "'trimf',[60 30 0]"), "bad.fis")
    with pytest.raises(FisError, match=r"bad\.fis:\d+: .*must be non-decreasing"):
        load_fis_config(bad)


def test_resolve_config(tmp_path: Path) -> None:
    assert resolve_config().source == "default"
    path = write(tmp_path, DEFAULT_TEXT)
    assert resolve_config(config=str(path)).source == str(path)
    with pytest.raises(ConfigError, match="give --config or --fis, not both"):
        resolve_config(config=str(path), fis="x.fis")


def test_describe_hash_and_overrides(tmp_path: Path) -> None:
    cfg = default_config()
    described = cfg.describe()
    assert described["params"]["d_s"] == 2.0
    assert described["fis"] == format_fis(cfg.fis)
    # The same system from a written .fis hashes equal; a changed parameter does not.
    write_fis(cfg.fis, tmp_path / "paper.fis")
    assert load_fis_config(tmp_path / "paper.fis").hash() == cfg.hash()
    faster = cfg.with_params(nu_R=2.0)
    assert faster.params.nu_R == 2.0 and faster.hash() != cfg.hash()
    with pytest.raises(ConfigError, match=r"unknown tracking parameter\(s\) \['speed'\]"):
        cfg.with_params(speed=1.0)
    with pytest.raises(ConfigError, match=r"T = -1\.0 must be positive"):
        cfg.with_params(T=-1.0)


# --- numbers beyond a float, bytes that are not UTF-8, files that are not files ---------

HUGE_INT = "1" + "0" * 400  # 1e400 written as an integer: beyond any float


@pytest.mark.parametrize(
    ("edit", "reason"),
    [
        pytest.param(
            ("d_s = 2.0 ", f"d_s = {HUGE_INT} "),
            r"tracking\.d_s = an integer of 401 digits is too large",
            id="tracking key",
        ),
        pytest.param(
            ("range = [0.0, 20.0]", f"range = [0.0, {HUGE_INT}]"),
            r"fuzzy\.inputs\.d\.range\[1\] = an integer of 401 digits is too large",
            id="range",
        ),
        pytest.param(
            ("params = [0.5, 2.0, 3.5]", f"params = [0.5, 2.0, {HUGE_INT}]"),
            r"fuzzy\.inputs\.d\.terms\.middle\.params\[2\] = an integer of 401 digits",
            id="MF parameter",
        ),
        pytest.param(
            ("d_s = 2.0 ", "d_s = 1" + "0" * 5000 + " "),
            r"not valid TOML: a number is too long \(.*4300 digits",
            id="beyond int() digits",
        ),
        pytest.param(
            ("d_s = 2.0 ", "d_s = 1e400 "),
            r"the number 1e400 is too large",
            id="float literal overflow",
        ),
        pytest.param(
            ("wheel_speed_max = 20.0", "wheel_speed_max = 1e400"),
            r"the number 1e400 is too large",
            id="overflow is not infinity",
        ),
    ],
)
def test_numbers_beyond_a_float_are_refused(
    tmp_path: Path, edit: tuple[str, str], reason: str
) -> None:
    path, message = refusal(tmp_path, edit)
    assert message.startswith(f"{path}: "), message[:300]
    assert re.search(reason, message), message[:300]
    assert len(message) < 300, message[:300]


def test_non_utf8_config_names_the_byte_offset_and_line(tmp_path: Path) -> None:
    data = DEFAULT_TEXT.encode("utf-8")
    offset = data.index(b"d_s = 2.0")
    path = tmp_path / "latin.toml"
    path.write_bytes(data[:offset] + b"\xe9" + data[offset:])
    line = DEFAULT_TEXT[: DEFAULT_TEXT.index("d_s = 2.0")].count("\n") + 1
    with pytest.raises(
        ConfigError,
        match=rf"latin\.toml: not UTF-8 text: byte 0xe9 at offset {offset} \(line {line}\)",
    ):
        load_config(path)


def test_special_and_oversized_files_are_refused_before_reading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import fuzzytrack.controller.config as config_module

    start = DEFAULT_TEXT.index("[fuzzy]")
    zero = write(tmp_path, DEFAULT_TEXT[:start] + '[fuzzy]\nfis = "/dev/zero"\n')
    with pytest.raises(FisError, match=r"^/dev/zero: cannot read: not a regular file$"):
        load_config(zero)
    with pytest.raises(FisError, match=r"^/dev/zero: cannot read: not a regular file$"):
        load_fis_config("/dev/zero")
    with pytest.raises(ConfigError, match=r"^/dev/zero: cannot read: not a regular file$"):
        load_config("/dev/zero")
    with pytest.raises(ConfigError, match=r"cannot read: not a regular file"):
        load_config(tmp_path)  # a directory
    path = write(tmp_path, DEFAULT_TEXT)
    monkeypatch.setattr(config_module, "MAX_TOML_BYTES", len(DEFAULT_TEXT) - 1)
    with pytest.raises(
        ConfigError, match=rf"user\.toml: larger than the limit of {len(DEFAULT_TEXT) - 1} bytes"
    ):
        load_config(path)


#: Terms of the "huge variable" tests; the name check used to be quadratic in it (16 s).
MANY_TERMS = 20_000


def test_a_variable_of_many_terms_loads_and_is_quoted_briefly(tmp_path: Path) -> None:
    extra = "".join(
        f'x{i} = {{ mf = "trimf", params = [0.5, 2.0, 3.5] }}\n' for i in range(MANY_TERMS)
    )
    anchor = DEFAULT_TEXT.index("near   = {")
    text = DEFAULT_TEXT[:anchor] + extra + DEFAULT_TEXT[anchor:]
    cfg = load_config(write(tmp_path, text))
    assert len(cfg.fis.inputs[0].terms) == MANY_TERMS + 3
    renamed = text.replace("near   = {", "close  = {")
    with pytest.raises(ConfigError, match=r"variable 'd' has no term 'near'") as info:
        load_config(write(tmp_path, renamed, "renamed.toml"))
    assert len(str(info.value)) < 400, str(info.value)[:400]


@pytest.mark.parametrize(
    "nested",
    [
        pytest.param("x = " + "[" * 100_000, id="arrays"),
        pytest.param("x = " + "{ a = " * 5_000, id="inline tables"),
    ],
)
def test_deeply_nested_toml_is_a_config_error(tmp_path: Path, nested: str) -> None:
    path = write(tmp_path, nested + "\n")
    with pytest.raises(ConfigError, match=r"user\.toml: not valid TOML: .*nested too deep"):
        load_config(path)


def clean(message: str) -> str:
    """``message`` if it is one line of at most 500 characters (a message a user can read)."""
    assert "\n" not in message and len(message) <= 500, message[:600]
    return message


LONG = "x" * 300


@pytest.mark.parametrize(
    ("edit", "reason"),
    [
        pytest.param(
            ('rf = { mf = "trimf"', "rf = { mf = 1000000000000000000000000000000000000000"),
            r"fuzzy.inputs.phi.terms.rf.mf must be the name of a membership function "
            r"\(a string\), got 1000000000",
            id="a huge integer as mf",
        ),
        pytest.param(
            ('rf = { mf = "trimf"', f'rf = {{ mf = "{LONG}"'),
            r"unknown membership function 'xxxx.*\.\.\. \(300 characters\)",
            id="a long mf name",
        ),
        pytest.param(
            ("rf = { mf", f'"{LONG}" = {{ mf = "trimf" }}\nrf = {{ mf'),
            r"fuzzy.inputs.phi.terms.'xxx.*\.\.\. \(300 characters\) needs both",
            id="a long term name",
        ),
        pytest.param(
            ('rf = { mf = "trimf"', '"r\\nf" = { mf = "trimf"'),
            r"has no term 'rf' \(terms: rb, r, 'r\\nf', f",
            id="a newline in a term name",
        ),
        pytest.param(
            ("[fuzzy.output.dtheta]", f'[fuzzy.output."{LONG}\\n"]'),
            r"\[fuzzy.output\] must hold exactly one variable, got \['xxx.*\.\.\. \(",
            id="a long output name with a newline",
        ),
        pytest.param(
            ("[fuzzy.inputs.phi]", f'[fuzzy.inputs."{LONG}"]'),
            r"\[fuzzy.inputs\] must define d and then phi, got \['d', 'xxx.*\.\.\. \(",
            id="a long input name",
        ),
        pytest.param(
            ('defuzz_method = "centroid"', f'defuzz_method = "{LONG}"'),
            r"fuzzy.defuzz_method 'xxx.*\.\.\. \(300 characters\) is not supported",
            id="a long method name",
        ),
        pytest.param(
            ('defuzz_method = "centroid"', "defuzz_method = 12"),
            r"fuzzy.defuzz_method must be a string, got 12",
            id="a number as a method",
        ),
        pytest.param(
            ('name = "paper"', "name = 7"),
            r"fuzzy.name must be a string, got 7",
            id="a number as the name",
        ),
    ],
)
def test_messages_quote_user_text_briefly_on_one_line(
    tmp_path: Path, edit: tuple[str, str], reason: str
) -> None:
    _, message = refusal(tmp_path, edit)
    assert re.search(reason, clean(message)), message[:600]


#: Dotted parts of the pathological keys (tomllib takes time quadratic in the parts).
MANY_PARTS = 50_000


@pytest.mark.parametrize(
    ("text", "line"),
    [
        pytest.param("[" + ".".join(["a"] * MANY_PARTS) + "]\n", 1, id="table header"),
        pytest.param("x = 1\n[[" + ".".join(["a"] * MANY_PARTS) + "]]\n", 2, id="array header"),
        pytest.param("\n" + ".".join(["a"] * MANY_PARTS) + " = 1\n", 2, id="dotted key"),
        pytest.param("x = { " + " . ".join(['"a"'] * MANY_PARTS) + " = 1 }\n", 1, id="inline"),
    ],
)
def test_a_key_of_too_many_dotted_parts_is_refused_before_parsing(
    tmp_path: Path, text: str, line: int
) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError, match=rf"user\.toml: line {line}: a key of more than 64"):
        load_config(path)  # refused before tomllib, which took 25 s on the table header


def test_dots_in_strings_and_numbers_are_not_key_parts(tmp_path: Path) -> None:
    dots = ".".join(["a"] * 100)
    text = edited('name = "paper"', f'name = "{dots[:50]}"  # {dots}') + (
        f'\n# {dots}\n[notes]\ntext = """\n{dots}\n"""\nlit = \'{dots}\'\n'
    )
    with pytest.raises(ConfigError, match=r"unknown key notes"):
        load_config(write(tmp_path, text))


@pytest.mark.parametrize(
    ("fis", "reason"),
    [
        pytest.param('"a\\nb.fis"', r"fuzzy.fis must be a file path on one line, got 'a\\nb.fis'"),
        pytest.param(f'"{"d/" * 150}m.fis"', r"fuzzy.fis = 'd/d/.*\.\.\. \(305 characters\) is "),
        pytest.param("3", r"fuzzy.fis must be a file path on one line, got 3"),
    ],
)
def test_a_fis_path_in_a_toml_is_one_short_line(tmp_path: Path, fis: str, reason: str) -> None:
    text = "[tracking]\n" + DEFAULT_TEXT.split("[tracking]")[1].split("[fuzzy]")[0]
    path = write(tmp_path, f"{text}[fuzzy]\nfis = {fis}\n")
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert re.search(reason, clean(str(info.value))), str(info.value)[:600]
