"""Tests of fuzzytrack.reports.cli.fis_eval: ``fuzzytrack fis-eval MODEL.fis INPUTS``.

The model is a dimmer (one input, three triangles each way) whose outputs at
chosen inputs are computed by hand.  The CLI is run through ``fuzzytrack.reports.cli.main.main``
with only this subcommand registered, so the tests do not depend on the other
subcommands' modules.
"""

from __future__ import annotations

import re
from pathlib import Path

import fuzzytrack.reports.cli.main as cli
import pytest
from fis_text import DIMMER
from fuzzytrack.reports.cli import fis_eval as cmd_fis_eval
from fuzzytrack.reports.cli.fis_eval import format_fld, format_value

# Hand values: at 0.25 only DARK fires (fully) -> HIGH, a symmetric triangle: 0.75.
# At 0.5 only MEDIUM -> 0.5; at 0.75 only BRIGHT -> 0.25.  At 0.375 DARK = MEDIUM = 1/2:
# HIGH and MEDIUM cut at 1/2, a shape symmetric about 0.625.  At 0 nothing fires.
HAND = {"0.25": "0.750000000", "0.5": "0.500000000", "0.75": "0.250000000",
        "0.375": "0.625000000", "0": "nan", "1": "nan"}  # fmt: skip


@pytest.fixture
def fuzzytrack(monkeypatch, capsys):
    """Run ``fuzzytrack ARGS`` in-process; returns (exit status, stdout, stderr)."""
    monkeypatch.setattr(cli, "COMMAND_MODULES", ("fuzzytrack.reports.cli.fis_eval",))

    def run(*args: str) -> tuple[int, str, str]:
        status = cli.main(["fis-eval", *map(str, args)])
        out, err = capsys.readouterr()
        return status, out, err

    return run


@pytest.fixture
def model(tmp_path: Path) -> Path:
    path = tmp_path / "dimmer.fis"
    path.write_text(DIMMER)
    return path


def table(tmp_path: Path, text: str, name: str = "inputs.txt") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_hand_values_in_fld_layout(fuzzytrack, model, tmp_path) -> None:
    inputs = table(tmp_path, "Ambient\n" + "\n".join(HAND) + "\n")
    status, out, err = fuzzytrack(model, inputs)
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == "Ambient Power"
    expected = [f"{float(x):.9f} {y}" for x, y in HAND.items()]
    assert lines[1:] == expected


def test_resolution_mode(fuzzytrack, model, tmp_path) -> None:
    """200 midpoints are symmetric about 0.25, 0.5, 0.75: the symmetric cases stay exact."""
    inputs = table(tmp_path, "Ambient\n0.25\n0.5\n0.75\n0\n")
    status, out, _ = fuzzytrack(model, inputs, "--resolution", "200")
    assert status == 0
    values = [line.split()[1] for line in out.splitlines()[1:]]
    assert values == ["0.750000000", "0.500000000", "0.250000000", "nan"]


def test_extra_columns_order_comments_and_blank_lines(fuzzytrack, model, tmp_path) -> None:
    inputs = table(tmp_path, "# a comment\nPower Ambient note\n\n1.0 0.25 x\n# more\n2.0 0.5 y\n")
    status, out, _ = fuzzytrack(model, inputs)
    assert status == 0
    assert out == "Ambient Power\n0.250000000 0.750000000\n0.500000000 0.500000000\n"


def test_output_is_a_valid_input_and_out_file(fuzzytrack, model, tmp_path) -> None:
    inputs = table(tmp_path, "Ambient\n0.1\n0.3\n0.6\n")
    first = tmp_path / "first.fld"
    status, out, _ = fuzzytrack(model, inputs, "--out", first)
    assert status == 0 and out == ""
    status, again, _ = fuzzytrack(model, first)
    assert status == 0
    assert again == first.read_text()


def test_header_only_gives_header_only(fuzzytrack, model, tmp_path) -> None:
    status, out, _ = fuzzytrack(model, table(tmp_path, "Ambient\n"))
    assert (status, out) == (0, "Ambient Power\n")


def _error(fuzzytrack, *args) -> str:
    status, out, err = fuzzytrack(*args)
    assert status == 2 and out == ""
    assert err.startswith("fuzzytrack fis-eval: error: ")
    assert "Traceback" not in err
    return err


def test_missing_column_is_named(fuzzytrack, model, tmp_path) -> None:
    inputs = table(tmp_path, "service food tip\n1 2 3\n")
    err = _error(fuzzytrack, model, inputs)
    assert f"{inputs}:1: missing input column(s) Ambient" in err
    assert "header has service, food, tip" in err


@pytest.mark.parametrize(
    ("text", "where", "reason"),
    [
        ("Ambient x\n0.1 1\n0.2\n", ":3: ", "expected 2 values (one per header column), got 1"),
        ("x Ambient\n1 0.1\n2 abc\n", ":3: ", "column 2 (Ambient): 'abc' is not a number"),
        ("Ambient\n\n0.1\nnan\n", ":4: ", "column 1 (Ambient): input value 'nan' is not finite"),
        ("Ambient\n-inf\n", ":2: ", "input value '-inf' is not finite"),
        ("Ambient Ambient\n0.1 0.2\n", ":1: ", "column(s) Ambient appear more than once"),
        ("", "", "empty table, expected a header line"),
    ],
)
def test_bad_tables_name_file_line_column(
    fuzzytrack, model, tmp_path, text, where, reason
) -> None:
    inputs = table(tmp_path, text)
    err = _error(fuzzytrack, model, inputs)
    assert f"{inputs}{where}" in err
    assert reason in err


RAMPS = """\
[System]
Name='ramps'
Type='mamdani'
NumInputs=1
NumOutputs=1
NumRules=2

[Input1]
Name='x'
Range=[0 1]
NumMFs=2
MF1='B':'trimf',[-2 0 2]
MF2='A':'trimf',[0 2 4]

[Output1]
Name='y'
Range=[0 1]
NumMFs=2
MF1='LOW':'trimf',[0 0.25 0.5]
MF2='HIGH':'trimf',[0.5 0.75 1]

[Rules]
1, 1 (1) : 1
2, 2 (1) : 1
"""


def test_out_of_range_policies(fuzzytrack, tmp_path) -> None:
    """x = 1.5 is outside [0, 1]; the terms reach beyond the range.

    clip -> x = 1: B = A = 1/2, LOW and HIGH cut equally -> 0.5 by symmetry.
    extrapolate -> x = 1.5: B = 1/4, A = 3/4.  A base-1/2 unit triangle cut at h has
    area h/2 - h^2/4: 7/64 (LOW, centre 1/4) and 15/64 (HIGH, centre 3/4) -> 13/22.
    """
    model = tmp_path / "ramps.fis"
    model.write_text(RAMPS)
    inputs = table(tmp_path, "x\n0.5\n1.5\n")
    status, clipped, _ = fuzzytrack(model, inputs)
    assert status == 0
    assert clipped.splitlines()[2] == "1.500000000 0.500000000"
    status, extrapolated, _ = fuzzytrack(model, inputs, "--out-of-range", "extrapolate")
    assert status == 0
    assert extrapolated.splitlines()[2] == f"1.500000000 {13 / 22:.9f}"
    assert clipped.splitlines()[1] == extrapolated.splitlines()[1]  # inside: the same
    _, default, _ = fuzzytrack(model, inputs, "--out-of-range", "clip")
    assert default == clipped
    err = _error(fuzzytrack, model, inputs, "--out-of-range", "error")
    assert f"{inputs}:3: column 1 (x): 1.5 is outside the range [0, 1] of input 'x'" in err


def test_bad_model_and_missing_files(fuzzytrack, model, tmp_path) -> None:
    bad = tmp_path / "bad.fis"
    bad.write_text(
        DIMMER.replace("'trimf',[0.5 0.75 1]\n\n[Output1]", "'trimff',[0.5 0.75 1]\n\n[Output1]")
    )
    err = _error(fuzzytrack, bad, table(tmp_path, "Ambient\n0.1\n"))
    line = DIMMER.splitlines().index("MF3='BRIGHT':'trimf',[0.5 0.75 1]") + 1
    assert f"{bad}:{line}: " in err and "unknown membership function 'trimff'" in err
    err = _error(fuzzytrack, tmp_path / "absent.fis", table(tmp_path, "Ambient\n0.1\n"))
    assert "absent.fis: cannot read" in err
    err = _error(fuzzytrack, model, tmp_path / "absent.txt")
    assert "absent.txt: cannot read" in err


def test_bad_resolution_is_an_argument_error(fuzzytrack, model, tmp_path) -> None:
    with pytest.raises(SystemExit) as info:
        fuzzytrack(model, table(tmp_path, "Ambient\n0.1\n"), "--resolution", "0")
    assert info.value.code == 2


def test_format_value_is_fuzzylites() -> None:
    assert format_value(float("nan")) == "nan"
    assert format_value(float("inf")) == "inf"
    assert format_value(float("-inf")) == "-inf"
    assert format_value(-1e-12) == "0.000000000"  # never -0.000000000
    assert format_value(-0.0) == "0.000000000"
    assert format_value(-2e-9) == "-0.000000002"
    assert format_value(5.0757180974) == "5.075718097"
    assert format_value(-3.8419103785) == "-3.841910379"
    assert format_fld(("a", "b"), [[1.0, float("nan")]]) == "a b\n1.000000000 nan\n"
    assert re.fullmatch(r"-?\d+\.\d{9}", format_value(123456.7))


def test_an_endless_or_too_large_inputs_file_is_refused(
    fuzzytrack, model, tmp_path, monkeypatch
) -> None:
    err = _error(fuzzytrack, model, "/dev/zero")
    assert "/dev/zero: cannot read: not a regular file" in err
    text = "Ambient\n0.1\n0.2\n"
    inputs = table(tmp_path, text)
    monkeypatch.setattr(cmd_fis_eval, "MAX_INPUTS_BYTES", len(text) - 1)
    err = _error(fuzzytrack, model, inputs)
    assert f"{inputs}: larger than the limit of {len(text) - 1} bytes ({len(text)} bytes)" in err
    monkeypatch.setattr(cmd_fis_eval, "MAX_INPUTS_BYTES", len(text))
    status, out, _ = fuzzytrack(model, inputs)
    assert status == 0 and len(out.splitlines()) == 3


def test_resolution_above_the_limit_names_the_option_and_the_limit(
    fuzzytrack, model, tmp_path, capsys
) -> None:
    """--resolution 1e10 would need 74.5 GiB per row: refused before anything runs."""
    with pytest.raises(SystemExit) as info:
        fuzzytrack(model, table(tmp_path, "Ambient\n0.1\n"), "--resolution", "10000000000")
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "--resolution" in err and "1000000" in err


def _one_output_model(tmp_path: Path, out_range: str, mf: str) -> Path:
    text = DIMMER.split("[Output1]")[0] + (
        f"[Output1]\nName='Power'\nRange=[{out_range}]\nNumMFs=1\nMF1='ONLY':{mf}\n\n"
        "[Rules]\n1, 1 (1) : 1\n2, 1 (1) : 1\n3, 1 (0.5) : 1\n"
    )
    path = tmp_path / "one.fis"
    path.write_text(text)
    return path


def test_output_gaussian_too_narrow_is_a_named_error(fuzzytrack, tmp_path) -> None:
    """sigma = 1e-200 in the output: a clear error at load, never nan with exit 0."""
    model = _one_output_model(tmp_path, "0 1", "'gaussmf',[1e-200 0.5]")
    status, out, err = fuzzytrack(model, table(tmp_path, "Ambient\n0.25\n"))
    assert status == 2 and out == ""
    assert "term 'ONLY'" in err and "gaussmf" in err and "narrower" in err


def test_input_gaussian_sigma_1e_200_is_a_step(fuzzytrack, tmp_path) -> None:
    """sigma = 1e-200 in the input: degree 1 exactly at the centre (was 0/0 = nan)."""
    text = DIMMER.replace(
        "MF2='MEDIUM':'trimf',[0.25 0.5 0.75]", "MF2='MEDIUM':'gaussmf',[1e-200 0.5]", 1
    )
    model = tmp_path / "spike.fis"
    model.write_text(text)
    status, out, _ = fuzzytrack(model, table(tmp_path, "Ambient\n0.5\n"))
    assert status == 0
    assert out.splitlines()[1] == "0.500000000 0.500000000"  # MEDIUM -> MEDIUM: 0.5


@pytest.mark.parametrize("resolution", [(), ("--resolution", "200")])
def test_output_range_near_the_float_limit(fuzzytrack, tmp_path, resolution) -> None:
    """A right triangle over [-8e307, 8e307]: centroid (a + b + c) / 3, not nan.

    The width 1.6e308 is a float, but the centroid's moments (x^2 ~ 1e615) are not.
    """
    model = _one_output_model(tmp_path, "-8e307 8e307", "'trimf',[-8e307 8e307 8e307]")
    status, out, _ = fuzzytrack(model, table(tmp_path, "Ambient\n0.25\n"), *resolution)
    assert status == 0
    value = float(out.splitlines()[1].split()[1])
    assert value == pytest.approx(8e307 / 3, rel=1e-4)


def test_output_range_wider_than_a_float_is_refused(fuzzytrack, tmp_path) -> None:
    model = _one_output_model(tmp_path, "-1e308 1e308", "'trimf',[-1e308 1e308 1e308]")
    status, out, err = fuzzytrack(model, table(tmp_path, "Ambient\n0.25\n"))
    assert status == 2 and out == ""
    assert "wider than the largest float" in err and len(err.strip().splitlines()) == 1


def test_help_states_the_engines_resolution_limit(fuzzytrack, capsys) -> None:
    from fuzzytrack.controller.engine import MAX_RESOLUTION

    with pytest.raises(SystemExit):
        fuzzytrack("--help")
    text = " ".join(capsys.readouterr().out.split())
    assert f"R <= {MAX_RESOLUTION}" in text


def test_json_has_the_frame_and_the_same_values_as_the_table(fuzzytrack, model, tmp_path) -> None:
    import json

    inputs = table(tmp_path, "Ambient\n" + "\n".join(HAND) + "\n")
    out_file = tmp_path / "o.fld"
    status, out, err = fuzzytrack(model, inputs, "--json", "--out", out_file)
    assert status == 0 and err == ""
    doc = json.loads(out)
    assert list(doc)[:4] == ["command", "version", "config_hash", "files"]
    assert doc["command"] == "fis-eval" and doc["files"] == {"fld": str(out_file)}
    assert (doc["inputs"], doc["outputs"]) == (["Ambient"], ["Power"])
    rows = out_file.read_text().splitlines()[1:]
    table_y = [line.split()[1] for line in rows]
    assert [x for (x,) in doc["x"]] == [float(x) for x in HAND]
    assert [format_value(float(y)) for (y,) in doc["y"]] == table_y  # "nan" strings too


# --- Sugeno models ---------------------------------------------------------------------


def test_sugeno_model_hand_values(fuzzytrack, tmp_path) -> None:
    """Only rule 1 of the first-order system fires at (e, de) = (-1, 0): z = 2 e - de + 0.5;
    e = -3 is clipped to -1 (in the memberships and in the linear function).  Extrapolated,
    e = -3 lies outside 'neg': only rule 4 (NOT neg, function a) fires, at the raw value."""
    from sugeno_systems import FIRST

    model = tmp_path / "first.fis"
    model.write_text(FIRST)
    inputs = table(tmp_path, "e de\n-1 0\n-3 0\n")
    status, out, err = fuzzytrack(model, inputs)
    assert status == 0 and err == ""
    assert out.splitlines() == [
        "e de u",
        "-1.000000000 0.000000000 -1.500000000",
        "-3.000000000 0.000000000 -1.500000000",
    ]
    status, out, _ = fuzzytrack(model, inputs, "--out-of-range", "extrapolate")
    assert out.splitlines()[2] == "-3.000000000 0.000000000 -5.500000000"


@pytest.mark.parametrize("name", ["zero", "first", "wtsum", "tipper", "mixed"])
def test_sugeno_model_matches_the_fuzzylite_tool(fuzzytrack, tmp_path, name) -> None:
    """fis-eval --resolution 200 on 300 rows prints what ``fuzzylite`` prints for the same
    .fis (imported by FuzzyLite itself), digit for digit, nan where no rule fired."""
    import shutil
    import subprocess

    import numpy as np
    from fuzzytrack.controller.fis import parse_fis
    from sugeno_systems import SYSTEMS

    exe = shutil.which("fuzzylite")
    if exe is None:
        pytest.skip("the C++ FuzzyLite tool 'fuzzylite' is not on the PATH (Debian: fuzzylite)")
    model = tmp_path / "model.fis"
    model.write_text(SYSTEMS[name])
    fis = parse_fis(SYSTEMS[name])
    rng = np.random.default_rng(21)
    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    x = rng.uniform(lo, hi, (300, lo.size))
    inputs = table(tmp_path, format_fld(fis.input_names, x), "inputs.fld")
    status, out, err = fuzzytrack(model, inputs, "--resolution", "200")
    assert status == 0 and err == ""
    command = [exe, "-i", "model.fis", "-if", "fis", "-of", "fld", "-d", "inputs.fld"]
    subprocess.run(
        [*command, "-o", "ref.fld", "-decimals", "9"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
        timeout=300,
    )
    ref = (tmp_path / "ref.fld").read_text().split("\n")
    n = len(fis.inputs)
    got = [line.split()[n:] for line in out.splitlines()]
    want = [line.split()[n:] for line in ref if line.strip()]
    assert got == want
