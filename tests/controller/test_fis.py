"""Tests of fuzzytrack.controller.fis: MATLAB .fis read and write.

Malformed files must raise :class:`FisError` naming the file, the line and the
reason; the expected line is found in the test's own text, never taken from
the parser.  Property tests: random text and random mutations of valid files
raise nothing but :class:`FisError`, and engine -> .fis -> engine is the identity.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from fuzzy_reference import shared_dir, systems
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.fis import format_fis, parse_fis, read_fis, write_fis
from fuzzytrack.controller.rules import Rule
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

VALID = """\
% a hand-written system (MATLAB comment)
[System]
Name='demo'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=2
AndMethod='prod'
OrMethod='probor'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='speed'
Range=[0 10]
NumMFs=2
MF1='slow':'trapmf',[0 0 2 6]
MF2='fast':'trimf',[4 10 10]   # trailing comment

[Input2]
Name='angle'
Range=[-1 1]
NumMFs=2
MF1='neg':'gaussmf',[0.4 -1]
MF2='pos':'gbellmf',[0.5 2 1]

[Output1]
Name='power'
Range=[0 1]
NumMFs=2
MF1='low':'trimf',[0 0.25 0.5]
MF2='high':'trimf',[0.5 0.75 1]

[Rules]
1 -2, 2 (0.5) : 1
2 0, -1 (1) : 2
"""


def line_of(text: str, needle: str) -> int:
    """1-based number of the first line of ``text`` containing ``needle``."""
    for number, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return number
    raise AssertionError(f"{needle!r} not in text")


def test_parse_hand_written_file() -> None:
    fis = parse_fis(VALID, "demo.fis")
    assert fis.name == "demo"
    assert (fis.and_method, fis.or_method, fis.imp_method) == ("prod", "probor", "min")
    assert (fis.agg_method, fis.defuzz_method) == ("max", "centroid")
    speed, angle = fis.inputs
    assert (speed.name, speed.lo, speed.hi) == ("speed", 0.0, 10.0)
    assert [(t.name, t.shape, t.params) for t in speed.terms] == [
        ("slow", "trapmf", (0.0, 0.0, 2.0, 6.0)),
        ("fast", "trimf", (4.0, 10.0, 10.0)),
    ]
    assert [(t.name, t.shape, t.params) for t in angle.terms] == [
        ("neg", "gaussmf", (0.4, -1.0)),
        ("pos", "gbellmf", (0.5, 2.0, 1.0)),
    ]
    assert fis.output_names == ("power",)
    assert fis.rules == (Rule((1, -2), (2,), 0.5, "and"), Rule((2, 0), (-1,), 1.0, "or"))


def test_fuzzylite_number_style_and_defaults() -> None:
    """FuzzyLite writes '1.000 , 3.000 (1.000) : 1'; missing method keys take MATLAB's defaults."""
    text = "\n".join(
        line
        for line in VALID.replace("1 -2, 2 (0.5) : 1", "1.000 -2.000 , 2.000 (0.500) : 1")
        .replace("Range=[0 10]", "Range=[0.000 10.000]")
        .splitlines()
        if not line.startswith(("AndMethod", "OrMethod", "ImpMethod", "AggMethod", "DefuzzMethod"))
    )
    fis = parse_fis(text)
    assert fis.rules[0] == Rule((1, -2), (2,), 0.5, "and")
    assert fis.inputs[0].hi == 10.0
    assert (fis.and_method, fis.or_method, fis.imp_method, fis.agg_method) == (
        "min",
        "max",
        "min",
        "max",
    )
    assert fis.defuzz_method == "centroid"


def test_write_and_read_files(tmp_path) -> None:
    fis = parse_fis(VALID)
    path = tmp_path / "demo.fis"
    write_fis(fis, path)
    assert read_fis(path) == fis
    assert read_fis(str(path)) == fis


def test_round_trip_text_is_stable() -> None:
    """.fis -> engine -> .fis -> engine: equal engines, and the text is a fixed point."""
    fis = parse_fis(VALID)
    text = format_fis(fis)
    again = parse_fis(text)
    assert again == fis
    assert format_fis(again) == text


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems())
def test_round_trip_random_systems(fis: Mamdani) -> None:
    again = parse_fis(format_fis(fis))
    assert again == fis
    rng = np.random.default_rng(0)
    x = np.stack([rng.uniform(v.lo, v.hi, 5) for v in fis.inputs], axis=1)
    np.testing.assert_array_equal(again.evaluate(x), fis.evaluate(x))


def conformance_files() -> list:
    shared = shared_dir()
    return sorted((shared / "conformance").glob("*.fis")) if shared else []


@pytest.mark.parametrize(
    "path", conformance_files() or [None], ids=lambda p: p.name if p else "none"
)
def test_conformance_files_parse_and_round_trip(path) -> None:
    if path is None:
        pytest.skip(
            "shared conformance data not found (set FUZZYTRACK_SHARED or clone beside ../shared)"
        )
    fis = read_fis(path)
    again = parse_fis(format_fis(fis))
    assert again == fis
    x = np.stack([np.linspace(v.lo, v.hi, 37) for v in fis.inputs], axis=1)
    np.testing.assert_array_equal(again.evaluate(x), fis.evaluate(x))
    np.testing.assert_array_equal(
        again.evaluate(x, resolution=200), fis.evaluate(x, resolution=200)
    )


# --- malformed files ---------------------------------------------------------------------

# (description, old text, new text, the line to blame (a needle in the *new* text), reason)
MALFORMED = [
    (
        "unknown MF",
        "'fast':'trimf'",
        "'fast':'trimff'",
        "'fast':'trimff'",
        r"unknown membership function 'trimff'",
    ),
    (
        "parameter count",
        "'trimf',[4 10 10]",
        "'trimf',[4 10]",
        "'fast'",
        r"trimf takes 3 parameters \[a b c\], got 2",
    ),
    (
        "a b c not ordered",
        "[0.5 0.75 1]",
        "[0.75 0.5 1]",
        "'high'",
        r"\[0.75, 0.5, 1.0\] must be non-decreasing",
    ),
    (
        "empty range",
        "Range=[-1 1]",
        "Range=[1 1]",
        "Range=[1 1]",
        r"range \[1.0, 1.0\] is empty or inverted",
    ),
    (
        "inverted range",
        "Range=[0 1]",
        "Range=[1 0]",
        "Range=[1 0]",
        r"range \[1.0, 0.0\] is empty or inverted",
    ),
    ("range arity", "Range=[0 10]", "Range=[0]", "Range=[0]", r"needs two numbers \[lo hi\]"),
    (
        "rule input term",
        "2 0, -1 (1) : 2",
        "3 0, -1 (1) : 2",
        "3 0, -1",
        r"rule 2: input 1 \('speed'\) names term 3, but it has only 2 terms",
    ),
    (
        "rule output term",
        "1 -2, 2 (0.5) : 1",
        "1 -2, 4 (0.5) : 1",
        "1 -2, 4",
        r"rule 1: output 1 \('power'\) names term 4",
    ),
    (
        "rule count",
        "NumRules=2",
        "NumRules=3",
        "NumRules=3",
        r"NumRules=3 but the \[Rules\] section has 2 rules",
    ),
    ("rule syntax", "1 -2, 2 (0.5) : 1", "1 -2 2 (0.5) : 1", "1 -2 2", r"a rule must look like"),
    (
        "rule entries",
        "2 0, -1 (1) : 2",
        "2, -1 (1) : 2",
        "2, -1",
        r"rule has 1 input and 1 output entries, the system has 2 inputs",
    ),
    (
        "rule connective",
        "2 0, -1 (1) : 2",
        "2 0, -1 (1) : 3",
        "2 0, -1 (1) : 3",
        r"connective must be 1 \(AND\) or 2 \(OR\)",
    ),
    ("rule weight", "(0.5)", "(1.5)", "(1.5)", r"rule weight 1.5 must lie in \[0, 1\]"),
    (
        "rule fraction",
        "2 0, -1 (1) : 2",
        "2 0.5, -1 (1) : 2",
        "2 0.5",
        r"term indices must be whole numbers",
    ),
    ("rule all don't care", "2 0, -1 (1) : 2", "0 0, -1 (1) : 2", "0 0, -1", r"no antecedent"),
    (
        "NumMFs",
        "NumMFs=2\nMF1='neg'",
        "NumMFs=3\nMF1='neg'",
        "NumMFs=3",
        r"declares NumMFs=3 but defines MF\[1, 2\]",
    ),
    ("missing key", "Range=[0 1]\n", "", "[Output1]", r"section \[Output1\] has no Range= line"),
    (
        "missing NumInputs",
        "NumInputs=2\n",
        "",
        "[System]",
        r"section \[System\] has no NumInputs= line",
    ),
    (
        "missing section",
        "[Input2]",
        "[Output2]",
        "[System]",
        r"declares 2 inputs but the file has sections \['\[Input1\]'\]",
    ),
    (
        "duplicate section",
        "[Input2]",
        "[Input1]",
        "[Input1]\nName='angle'",
        r"section \[Input1\] appears twice",
    ),
    ("unknown section", "[Rules]", "[Rulez]", "[Rulez]", r"unknown section \[Rulez\]"),
    (
        "no key=value",
        "Name='speed'",
        "Name 'speed'",
        "Name 'speed'",
        r"expected 'Key=value', got \"Name 'speed'\"",
    ),
    ("unquoted name", "Name='speed'", "Name=speed", "Name=speed", r"Name must be a quoted string"),
    ("bad number", "[0.4 -1]", "[0.4 -x]", "[0.4 -x]", r"MF1 must be a number, got '-x'"),
    (
        "bad MF syntax",
        "MF1='low':'trimf',[0 0.25 0.5]",
        "MF1='low' trimf [0 0.25 0.5]",
        "MF1='low' trimf",
        r"MF1 must look like",
    ),
    (
        "neither mamdani nor sugeno",
        "Type='mamdani'",
        "Type='tsk2'",
        "Type='tsk2'",
        r"only Type='mamdani' and Type='sugeno' systems are supported",
    ),
    (
        "sugeno with a Mamdani output set",
        "Type='mamdani'",
        "Type='sugeno'",
        "MF1='low':'trimf'",
        r"'trimf' is not a Sugeno output function",
    ),
    (
        "AndMethod",
        "AndMethod='prod'",
        "AndMethod='max'",
        "AndMethod",
        r"AndMethod 'max' is not supported",
    ),
    (
        "ImpMethod",
        "ImpMethod='min'",
        "ImpMethod='sum'",
        "ImpMethod",
        r"ImpMethod 'sum' is not supported",
    ),
    (
        "AggMethod",
        "AggMethod='max'",
        "AggMethod='min'",
        "AggMethod",
        r"AggMethod 'min' is not supported",
    ),
    (
        "DefuzzMethod",
        "DefuzzMethod='centroid'",
        "DefuzzMethod='wtaver'",
        "DefuzzMethod",
        r"DefuzzMethod 'wtaver' is not supported",
    ),
    (
        "count not whole",
        "NumOutputs=1",
        "NumOutputs=1.5",
        "NumOutputs",
        r"NumOutputs must be a non-negative whole number",
    ),
    (
        "count infinite",
        "NumMFs=2\nMF1='slow'",
        "NumMFs=inf\nMF1='slow'",
        "NumMFs=inf",
        r"NumMFs must be a non-negative whole number, got 'inf'",
    ),
    (
        "count nan",
        "NumInputs=2",
        "NumInputs=nan",
        "NumInputs=nan",
        r"must be a non-negative whole number, got 'nan'",
    ),
    (
        "count huge",
        "NumMFs=2\nMF1='slow'",
        "NumMFs=1e30\nMF1='slow'",
        "NumMFs=1e30",
        r"declares NumMFs=1000000000000000019884624838656",
    ),
    (
        "text before sections",
        "% a hand-written",
        "garbage % a hand-written",
        "garbage",
        r"expected a section header",
    ),
    ("non-finite parameter", "[0.4 -1]", "[nan -1]", "[nan -1]", r"must be finite"),
    (
        "duplicate term",
        "MF2='high'",
        "MF2='low'",
        "Range=[0 1]",
        r"duplicate term names \['low'\]",
    ),
]


@pytest.mark.parametrize(
    ("old", "new", "needle", "reason"), [m[1:] for m in MALFORMED], ids=[m[0] for m in MALFORMED]
)
def test_malformed_file_names_file_line_reason(
    old: str, new: str, needle: str, reason: str
) -> None:
    assert VALID.count(old) >= 1
    text = VALID.replace(old, new, 1)
    expected_line = (
        line_of(text, needle.split("\n")[0])
        if "\n" not in needle
        else _line_of_block(text, needle)
    )
    with pytest.raises(FisError) as info:
        parse_fis(text, "bad.fis")
    err = info.value
    assert err.path == "bad.fis"
    assert err.line == expected_line, str(err)
    assert str(err).startswith(f"bad.fis:{expected_line}: ")
    assert re.search(reason, str(err)), str(err)


def _line_of_block(text: str, block: str) -> int:
    """Line number of the first line of the first occurrence of a multi-line ``block``."""
    return text[: text.index(block)].count("\n") + 1


def test_missing_system_and_rules_sections() -> None:
    no_rules = VALID[: VALID.index("[Rules]")]
    with pytest.raises(FisError, match=r"bad.fis:1: expected one \[Rules\] section, found 0"):
        parse_fis(no_rules, "bad.fis")
    no_system = VALID[VALID.index("[Input1]") :]
    with pytest.raises(
        FisError, match=r"bad.fis:1: expected exactly one \[System\] section, found 0"
    ):
        parse_fis(no_system, "bad.fis")


def test_unreadable_file_names_it(tmp_path) -> None:
    missing = tmp_path / "nope.fis"
    with pytest.raises(FisError, match=rf"{re.escape(str(missing))}: cannot read"):
        read_fis(missing)
    with pytest.raises(FisError, match="cannot read"):
        read_fis(tmp_path)  # a directory


# --- the parser raises nothing but FisError ------------------------------------------

FIS_ALPHABET = st.sampled_from(
    [
        *"[]='():,.-+ 0123456789eE#%\n\t",
        "MF1",
        "Name",
        "Range",
        "NumMFs",
        "inf",
        "nan",
        "trimf",
        "[Input1]",
        "[Rules]",
        "[System]",
        "1e999",
    ]
)


def _parse_or_fis_error(text: str) -> Mamdani | None:
    try:
        return parse_fis(text, "random.fis")
    except FisError as exc:
        assert str(exc).startswith("random.fis")
        return None


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=400))
def test_random_text_raises_only_fis_error(text: str) -> None:
    _parse_or_fis_error(text)


@settings(max_examples=150, deadline=None)
@given(st.lists(FIS_ALPHABET, max_size=120).map("".join))
def test_random_fis_like_text_raises_only_fis_error(text: str) -> None:
    _parse_or_fis_error(VALID[: VALID.index("[Input1]")] + text)


@st.composite
def mutations(draw) -> str:
    """The valid file with a few random edits: characters, tokens or whole lines."""
    lines = VALID.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["char", "token", "delete", "duplicate", "swap"]))
        i = draw(st.integers(0, len(lines) - 1))
        line = lines[i]
        if kind == "char":
            j = draw(st.integers(0, len(line)))
            lines[i] = line[:j] + draw(FIS_ALPHABET) + line[j + 1 :]
        elif kind == "token":
            tokens = re.split(r"(\W)", line)
            if tokens:
                k = draw(st.integers(0, len(tokens) - 1))
                tokens[k] = draw(
                    st.sampled_from(
                        ["0", "-1", "99", "1e308", "inf", "nan", "", "x", "'", "]", "1.5", "-0"]
                    )
                )
                lines[i] = "".join(tokens)
        elif kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, line)
        else:
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        if not lines:
            break
    return "\n".join(lines)


@settings(max_examples=200, deadline=None)
@given(mutations())
@example(VALID.replace("NumMFs=2", "NumMFs=1e999", 1))
@example(VALID.replace("NumInputs=2", "NumInputs=-inf", 1))
@example(VALID.replace("NumRules=2", "NumRules=99999999999999999999", 1))
@example(VALID.replace("[Input2]", "[Input99999999999999999999]", 1))
def test_mutated_files_raise_only_fis_error_or_round_trip(text: str) -> None:
    fis = _parse_or_fis_error(text)
    if fis is not None:
        assert parse_fis(format_fis(fis)) == fis


# --- linear time, bounded numbers, short quotes ------------------------------------------

#: Size of the pathological inputs [characters]; the reader used to be quadratic in it
#: (hours).  How long they take is measured by ``tests/bench_readers.py``, not here.
HUGE = 1_000_000


def _refused(text: str) -> FisError:
    with pytest.raises(FisError) as info:
        parse_fis(text, "bad.fis")
    return info.value


#: Lines the reader once took hours on: (name, text, what the refusal says).
PATHOLOGICAL = (
    ("open header", "[Input" + "1" * HUGE + "x", r"expected a section header"),
    (
        "rule with spaces",
        VALID.replace("2 0, -1 (1) : 2", "1" + " " * HUGE + "x"),
        r"a rule must look like",
    ),
    (
        "rule with spaces and a comma",
        VALID.replace("2 0, -1 (1) : 2", "1" + " " * HUGE + ", 1 (1) : 1 x"),
        r"a rule must look like",
    ),
    (
        "open MF name",
        VALID.replace("MF1='slow':'trapmf',[0 0 2 6]", "MF1='slow'" + " " * HUGE + ":x"),
        r"MF1 must look like",
    ),
)


@pytest.mark.parametrize(
    ("text", "reason"), [pytest.param(t, r, id=name) for name, t, r in PATHOLOGICAL]
)
def test_pathological_lines_are_refused_with_a_short_excerpt(text: str, reason: str) -> None:
    err = _refused(text)
    assert re.search(reason, str(err)), str(err)[:300]
    assert len(str(err)) < 400, "the message must quote a short excerpt, not the whole line"
    assert "..." in str(err)


@pytest.mark.parametrize(
    ("old", "new", "needle", "reason"),
    [
        pytest.param(
            "2 0, -1 (1) : 2",
            "2 " + "9" * 400 + ", -1 (1) : 2",
            "999",
            r"input 2 .*names term 9{5}.*, but it has only 2 terms",
            id="400-digit rule index",
        ),
        pytest.param(
            "2 0, -1 (1) : 2",
            "2 0, -" + "9" * 5000 + " (1) : 2",
            "999",
            r"output 1 .*names term",
            id="5000-digit rule index",
        ),
        pytest.param(
            "2 0, -1 (1) : 2",
            "2 " + "9" * 330 + ".5, -1 (1) : 2",
            "999",
            r"term indices must be whole numbers",
            id="rule index overflowing a float",
        ),
        pytest.param(
            "MF2='fast'",
            "MF" + "2" * 5000 + "='fast'",
            "MF222",
            r"MF number 2{20}.*is too large",
            id="5000-digit MF number",
        ),
        pytest.param(
            "[Input2]",
            "[Input" + "2" * 5000 + "]",
            "[Input222",
            r"section number 2{5}.* is too large",
            id="5000-digit section number",
        ),
        pytest.param(
            "NumRules=2",
            "NumRules=" + "9" * 5000,
            "NumRules=",
            r"NumRules must be a non-negative whole number, got '9{20}9*'\.\.\. \(5000 char",
            id="5000-digit count",
        ),
        pytest.param(
            "(0.5)",
            "(" + "1" * 400 + ")",
            "111",
            r"rule weight inf must lie in \[0, 1\]",
            id="400-digit weight",
        ),
    ],
)
def test_huge_numbers_raise_fis_error(old: str, new: str, needle: str, reason: str) -> None:
    text = VALID.replace(old, new, 1)
    with pytest.raises(FisError) as info:
        parse_fis(text, "bad.fis")
    err = info.value
    assert err.line == line_of(text, needle), str(err)[:300]
    assert re.search(reason, str(err)), str(err)[:300]
    assert len(str(err)) < 400, str(err)[:300]


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        pytest.param("Range=[0 10]", "Range=[0 10]\nRange=[0 5]", "Range", id="Range"),
        pytest.param(
            "MF1='neg':'gaussmf',[0.4 -1]",
            "MF1='neg':'gaussmf',[0.4 -1]\nMF1='pos':'gaussmf',[0.4 1]",
            "MF1",
            id="MF1",
        ),
        pytest.param("NumRules=2", "NumRules=2\nNumRules=2", "NumRules", id="NumRules same"),
        pytest.param("Name='demo'", "Name='demo'\nName='other'", "Name", id="system Name"),
    ],
)
def test_duplicate_keys_in_a_section_are_rejected(old: str, new: str, key: str) -> None:
    text = VALID.replace(old, new, 1)
    first = line_of(text, new.split("\n")[0])
    second = first + 1
    with pytest.raises(FisError) as info:
        parse_fis(text, "bad.fis")
    err = info.value
    assert err.line == second, str(err)
    assert f"{key}= is given twice in" in str(err), str(err)
    assert f"lines {first} and {second}" in str(err), str(err)


def test_same_key_in_different_sections_is_fine() -> None:
    fis = parse_fis(VALID, "demo.fis")
    assert [v.name for v in fis.inputs] == ["speed", "angle"]


def test_oversized_and_special_files_are_refused_before_reading(tmp_path, monkeypatch) -> None:
    import fuzzytrack.controller.fis as fis_module

    big = tmp_path / "big.fis"
    big.write_text(VALID + "%" * 100)
    monkeypatch.setattr(fis_module, "MAX_FIS_BYTES", len(VALID))
    with pytest.raises(
        FisError, match=rf"big\.fis: .*larger than the limit of {len(VALID)} bytes"
    ):
        read_fis(big)
    with pytest.raises(FisError, match=r"^/dev/zero: cannot read: not a regular file$"):
        read_fis("/dev/zero")


def test_a_variable_of_many_terms_with_a_repeated_name() -> None:
    many = 20_000  # the name check used to be quadratic in it (16 s)
    mfs = "".join(f"MF{k}='t{k}':'trimf',[0 0.5 1]\n" for k in range(1, many))
    body = f"NumMFs={many}\n{mfs}MF{many}='t7':'trimf',[0 0.5 1]\n"
    text = VALID.replace(
        "NumMFs=2\nMF1='low':'trimf',[0 0.25 0.5]\nMF2='high':'trimf',[0.5 0.75 1]\n", body
    )
    err = _refused(text)
    assert re.search(r"variable 'power': duplicate term names \['t7'\]$", str(err)), str(err)[:300]


def test_a_universe_wider_than_the_largest_float_is_refused() -> None:
    text = VALID.replace("Range=[0 1]", "Range=[-1.7976931348623157e308 1.7976931348623157e308]")
    with pytest.raises(FisError, match=r"range .* is wider than the largest float") as info:
        parse_fis(text, "bad.fis")
    assert info.value.line == line_of(text, "Range=[-1.79")


def test_many_extra_sections_and_long_method_names_are_quoted_briefly() -> None:
    extra = "".join(f"[Input{k}]\nName='x'\n" for k in range(3, 3_000))
    with pytest.raises(FisError, match=r"declares 2 inputs but the file has sections") as info:
        parse_fis(VALID + extra, "bad.fis")
    assert len(str(info.value)) <= 500, str(info.value)[:600]
    method = "x" * 300
    text = VALID.replace("DefuzzMethod='centroid'", f"DefuzzMethod='{method}'")
    with pytest.raises(FisError, match=r"DefuzzMethod 'xxx.*\.\.\. \(300 characters\)") as info:
        parse_fis(text, "bad.fis")
    assert len(str(info.value)) <= 500, str(info.value)[:600]
    assert info.value.line == line_of(text, "DefuzzMethod=")
