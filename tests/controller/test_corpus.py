"""The corpus: real MATLAB ``.fis`` files from public repositories (``tests/corpus``).

``tests/corpus/README.md`` names each file's source and what it is.  Required:

* the README's table lists exactly the ``.fis`` files of the folder, with the
  ``Type=`` each file declares;
* every file the README marks ``reads`` is read by :func:`read_fis` and
  round-trips through :func:`format_fis`; every file marked ``refused: `REASON```
  raises a :class:`FisError` naming the file and giving ``REASON``;
* ``fuzzytrack fis-eval`` agrees with FuzzyLite's command-line tool (``fuzzylite``
  on ``PATH`` or ``$FUZZYLITE``) on a few hundred rows inside the input ranges,
  with the tolerances of ``test_conformance.py`` (relative to the output range):

  - ``--resolution 100`` against FuzzyLite reading the ``.fis`` (its default of 100
    midpoints): ``1e-6``;
  - ``--resolution 200`` against FuzzyLite with 200 midpoints: ``1e-6``;
  - the default exact defuzzification against FuzzyLite with 10000 midpoints:
    ``1e-3``.  (Against 200 midpoints, as the conformance data were made, the
    bisector of ``aidanob_FuzzyController.fis`` differs by 2.5e-3 of its range:
    that is FuzzyLite's sampling step, 0.01, not an error of the exact value.)

  Rows where no rule fires for an output must be ``nan`` in both.  Sugeno files
  are compared with ``--resolution 100`` at ``1e-6``: nothing is sampled, but the
  option drops the rules weaker than FuzzyLite's epsilon (1e-6) as FuzzyLite does;
  the default evaluation keeps them, as MATLAB does, and differs by about their
  weight (1.3e-6 of the range for ``cpowei_controlModel_trained.fis``).

FuzzyLite is given every integral defuzzifier's resolution through its FLL
format: the ``.fis`` is exported to FLL with 17 decimals and the resolutions in
its ``defuzzifier:`` lines replaced.  The corpus files themselves are never edited.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import zlib
from pathlib import Path

import fuzzytrack.reports.cli.main as cli
import numpy as np
import pytest
from fuzzy_reference import read_fld
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.fis import format_fis, parse_fis, read_fis

CORPUS = Path(__file__).resolve().parents[1] / "corpus"
README = CORPUS / "README.md"
FILES = sorted(CORPUS.glob("*.fis"))

FUZZYLITE = os.environ.get("FUZZYLITE") or shutil.which("fuzzylite")
NO_FUZZYLITE = (
    "FuzzyLite's command-line tool is not installed: put fuzzylite on PATH or set FUZZYLITE"
)

#: Random rows per file, besides the corners and the centre of the input box.
ROWS = 300

#: (fuzzytrack's --resolution, FuzzyLite's resolution, tolerance / output range).
#: FuzzyLite's resolution None: it reads the .fis itself (its default, 100 midpoints).
MAMDANI_MODES = [
    pytest.param(100, None, 1e-6, id="resolution-100"),
    pytest.param(200, 200, 1e-6, id="resolution-200"),
    pytest.param(None, 10000, 1e-3, id="exact"),
]

#: Files whose output term is too narrow for ``--resolution R``: rules fire, but no
#: midpoint of the range lies inside the aggregated set.  fis-eval refuses with an
#: error naming the output; FuzzyLite answers nan.  {file: (R, output name)}
SAMPLING_REFUSALS = {"nielsencastelo_tank.fis": (100, "Valvula")}


# --- the README -------------------------------------------------------------------------


def readme_rows() -> dict[str, list[str]]:
    """The README's table: {file name: its cells} for every row naming a ``.fis`` file."""
    rows: dict[str, list[str]] = {}
    if not README.is_file():
        return rows
    for line in README.read_text(encoding="utf-8").splitlines():
        match = re.match(r"^\| `([^`]+\.fis)` \|(.*)\|$", line)
        if match:
            assert match.group(1) not in rows, f"README lists {match.group(1)} twice"
            rows[match.group(1)] = [cell.strip() for cell in match.group(2).split("|")]
    return rows


def declared_type(path: Path) -> str:
    """The ``Type=`` a .fis file declares (lower case), read from its text."""
    match = re.search(r"^\s*Type\s*=\s*'(\w+)'", path.read_text(encoding="utf-8"), re.M)
    assert match, f"{path.name} declares no Type="
    return match.group(1).lower()


def refusal(name: str) -> str | None:
    """The reason the README says the reader gives for ``name``; None if it reads (or if
    the README does not list it, which the first test reports)."""
    cells = readme_rows().get(name)
    if cells is None or cells[1] == "reads":
        return None
    match = re.fullmatch(r"refused: `([^`]+)`", cells[1])
    assert match, f"README reader cell of {name} is neither 'reads' nor 'refused: `...`'"
    return match.group(1)


def test_readme_lists_exactly_the_corpus_files_and_their_types() -> None:
    assert README.is_file(), README
    rows = readme_rows()
    assert len(FILES) >= 10
    assert sorted(rows) == [p.name for p in FILES]
    for path in FILES:
        assert rows[path.name][0] == declared_type(path), path.name
        assert path.stat().st_size < 50_000, path.name


# --- reading -----------------------------------------------------------------------------


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_read_or_refused_as_recorded_and_round_trips(path: Path) -> None:
    reason = refusal(path.name)
    if reason is not None:
        with pytest.raises(FisError) as info:
            read_fis(path)
        assert str(path) in str(info.value)
        assert reason in str(info.value)
        return
    fis = read_fis(path)
    text = format_fis(fis)
    again = parse_fis(text, path.name)
    assert again == fis
    assert format_fis(again) == text


# --- fis-eval against FuzzyLite ----------------------------------------------------------


def input_rows(fis, name: str) -> np.ndarray:
    """The corners and the centre of the input box, then ROWS uniform rows inside it."""
    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    corners = np.array(np.meshgrid(*zip(lo, hi, strict=True), indexing="ij"))
    corners = corners.reshape(len(lo), -1).T
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    inside = lo + rng.random((ROWS, len(lo))) * (hi - lo)
    return np.vstack([corners, (lo + hi) / 2, inside])


def write_table(path: Path, names, rows: np.ndarray) -> None:
    """A whitespace table with a header, every value with all its digits."""
    lines = [" ".join(names)] + [" ".join(repr(float(v)) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


def fuzzylite(model: Path, table: Path, resolution: int | None, n_outputs: int, tmp: Path):
    """FuzzyLite's output columns on ``table``'s rows (``resolution``: see MAMDANI_MODES)."""
    engine, fmt = model, "fis"
    if resolution is not None:
        engine, fmt = tmp / "engine.fll", "fll"
        run([FUZZYLITE, "-i", model, "-if", "fis", "-o", engine, "-of", "fll", "-decimals", "17"])
        text, count = re.subn(
            r"^(\s*defuzzifier: \w+) \d+$", rf"\g<1> {resolution}", engine.read_text(), flags=re.M
        )
        assert count == n_outputs
        engine.write_text(text)
    out = tmp / "fuzzylite.fld"
    run([FUZZYLITE, "-i", engine, "-if", fmt, "-o", out, "-of", "fld", "-d", table,
         "-decimals", "12", "-dheader", "true", "-dinputs", "true"])  # fmt: skip
    _, data = read_fld(out)
    return data[:, -n_outputs:]


def run(args) -> None:
    proc = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def fis_eval(model: Path, table: Path, resolution: int | None, out: Path, capsys):
    """``fuzzytrack fis-eval``: (exit status, stderr, output columns or None)."""
    args = ["fis-eval", str(model), str(table), "--out", str(out)]
    if resolution is not None:
        args += ["--resolution", str(resolution)]
    status = cli.main(args)
    err = capsys.readouterr().err
    if status != 0:
        return status, err, None
    _, data = read_fld(out)
    return status, err, data


def compare_cases():
    cases = []
    for path in FILES:
        kind = declared_type(path)
        if kind == "mamdani" and refusal(path.name) is None:
            for mode in MAMDANI_MODES:
                cases.append(pytest.param(path, *mode.values, id=f"{path.name}-{mode.id}"))
        elif kind == "sugeno":
            cases.append(pytest.param(path, 100, None, 1e-6, id=f"{path.name}-resolution"))
    return cases


@pytest.mark.parametrize(("path", "resolution", "fl_resolution", "tolerance"), compare_cases())
def test_fis_eval_matches_fuzzylite(
    path: Path, resolution, fl_resolution, tolerance, monkeypatch, capsys, tmp_path
) -> None:
    if FUZZYLITE is None:
        pytest.skip(NO_FUZZYLITE)
    fis = read_fis(path)
    monkeypatch.setattr(cli, "COMMAND_MODULES", ("fuzzytrack.reports.cli.fis_eval",))
    rows = input_rows(fis, path.name)
    table = tmp_path / "inputs.txt"
    write_table(table, fis.input_names, rows)
    n_in, n_out = len(fis.inputs), len(fis.outputs)
    expected = fuzzylite(path, table, fl_resolution, n_out, tmp_path)
    assert expected.shape == (len(rows), n_out)
    status, err, data = fis_eval(path, table, resolution, tmp_path / "fuzzytrack.fld", capsys)
    refused = SAMPLING_REFUSALS.get(path.name)
    if refused is not None and refused[0] == resolution:
        output = refused[1]
        assert status == 2 and data is None
        match = re.search(
            rf"output '{output}', row (\d+): .*no area by resolution {resolution}", err
        )
        assert match, err
        row = int(match.group(1))
        column = fis.output_names.index(output)
        assert np.isnan(expected[row, column])  # FuzzyLite: no output
        exact = fis.evaluate(rows[row : row + 1])  # yet rules fired: MATLAB gives a value
        assert np.isfinite(exact[0, column])
        return
    assert status == 0, err
    np.testing.assert_allclose(data[:, :n_in], rows, rtol=0, atol=1e-9)  # 9 decimals
    got = data[:, n_in:]
    span = np.array([v.hi - v.lo for v in fis.outputs])
    np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
    error = np.where(np.isnan(expected), 0.0, np.abs(got - expected)) / span
    assert error.max() <= tolerance, (path.name, resolution, error.max(axis=0))
