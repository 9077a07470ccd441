"""Tests of ``fuzzytrack check-gains``: every number traceable to a tested function."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from fuzzytrack.analysis.limits import MAX_GRID_NODES
from fuzzytrack.analysis.surface import gain_bounds as gb
from fuzzytrack.analysis.surface import lyapunov_maps as lm
from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope
from fuzzytrack.analysis.surface.local import linearise, sampled_analysis
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.analysis.surface.sector import sector_check
from fuzzytrack.controller.background import Background
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.cli.main import main

GRID = ("21", "37")

USER_FIS = """[System]
Name='user'
Type='mamdani'
NumInputs=2
NumOutputs=1
NumRules=6
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='dist'
Range=[0.5 10]
NumMFs=2
MF1='near':'trimf',[0.5 0.5 4]
MF2='far':'trimf',[1 10 10]

[Input2]
Name='angle'
Range=[-180 180]
NumMFs=3
MF1='right':'trimf',[-180 -180 0]
MF2='front':'trimf',[-90 0 90]
MF3='left':'trimf',[0 180 180]

[Output1]
Name='steer'
Range=[-45 45]
NumMFs=3
MF1='r':'trimf',[-40 -20 0]
MF2='z':'trimf',[-10 0 10]
MF3='l':'trimf',[0 20 40]

[Rules]
1 1, 1 (1) : 1
1 2, 2 (1) : 1
1 3, 3 (1) : 1
2 1, 1 (1) : 1
2 2, 2 (1) : 1
2 3, 3 (1) : 1
"""


def run_json(capsys, *args) -> dict:
    assert main(["check-gains", "--json", *args]) == 0
    captured = capsys.readouterr()
    assert "check-gains: [" in captured.err  # progress on stderr
    return json.loads(captured.out)  # and exactly one JSON document on stdout


@pytest.fixture(scope="module")
def default_doc(tmp_path_factory):
    out = tmp_path_factory.mktemp("cg")
    pytest.importorskip("control")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert main(["check-gains", "--json", "--grid", *GRID, "--out", str(out)]) == 0
    return json.loads(buf.getvalue()), out


def assert_lists_the_svg_copies(files: dict[str, str]) -> None:
    """``files`` (a document's) lists the SVG copy of each PNG figure, and they exist."""
    pngs = [Path(f) for f in files.values() if f.endswith(".png")]
    svgs = {Path(f) for f in files.values() if f.endswith(".svg")}
    assert pngs and svgs == {p.with_suffix(".svg") for p in pngs}
    assert all(f.stat().st_size > 0 for f in svgs)


def test_required_keys_and_box_format(default_doc):
    doc, out = default_doc
    for key in (
        "k_min",
        "k_max",
        "k_positive_everywhere",
        "sector_violations",
        "paper_condition",
        "corrected_condition",
    ):
        assert key in doc
    assert doc["k_positive_everywhere"] is False
    for cond in ("paper_condition", "corrected_condition"):
        assert 0 <= doc[cond]["fraction"] <= 1 and isinstance(doc[cond]["failing_boxes"], list)
    for box in doc["sector_violations"] + doc["paper_condition"]["failing_boxes"]:
        assert set(box) == {"d", "phi"} and box["d"][0] <= box["d"][1]
        assert -math.pi <= box["phi"][0] <= box["phi"][1] <= math.pi
    for name in ("gain_map", "required_gain", "vdot_paper", "vdot_corrected", "json"):
        assert (out / doc["files"][name].split("/")[-1]).exists()
    assert_lists_the_svg_copies(doc["files"])
    assert json.loads((out / "check_gains.json").read_text()) == doc


def test_numbers_trace_to_the_analysis_functions(default_doc):
    doc, _ = default_doc
    config = default_config()
    ctl, p = config.controller, config.params
    d, phi = default_grid(ctl, int(GRID[0]), int(GRID[1]))
    s = sample_surface(ctl, d, phi)
    slope = zero_slope(ctl, d)
    k = gain_grid(s, slope)
    sc = sector_check(s, k, slope)
    assert doc["k_min"] == sc.k_min and doc["k_max"] == sc.k_max
    assert doc["sector_violations"] == sc.violations
    keep = d > 0
    paper = gb.paper_condition(k[keep], d[keep], phi, p.nu_R, p.nu_T, 1.0)
    corrected = gb.corrected_condition(k[keep], d[keep], phi, p.d_s, p.b, p.nu_R, p.nu_T, 1.0)
    assert doc["paper_condition"]["fraction"] == paper.fraction
    assert doc["paper_condition"]["failing_boxes"] == paper.failing_boxes()
    assert doc["corrected_condition"]["fraction"] == corrected.fraction
    vmap = lm.corrected_vdot_map(s, ctl, 1.0)
    assert doc["lyapunov"]["corrected"]["fractions"] == vmap.fractions()
    lin = linearise(ctl)
    assert doc["local"]["largest_stable_T"] == sampled_analysis(ctl, lin).T_max
    assert doc["grid"]["excluded"].startswith("1 node row(s) at d = 0")


def test_user_fis_even_grid_and_options(tmp_path, capsys):
    fis = tmp_path / "user.fis"
    fis.write_text(USER_FIS)
    doc = run_json(
        capsys, "--fis", str(fis), "--grid", "12", "20", "--out", str(tmp_path / "out"),
        "--nu-r", "1.5", "--nu-t", "0.3", "--lambda", "0.5", "--k-bound", "0.2",
    )  # fmt: skip
    assert doc["config"] == str(fis)
    assert doc["params"]["nu_R"] == 1.5 and doc["params"]["nu_T"] == 0.3
    assert doc["params"]["lambda"] == 0.5 and doc["k_bound"] == 0.2
    assert doc["grid"]["excluded"] == "none" and doc["grid"]["d"][0] == 0.5
    # an even NPHI has no phi = 0 node: the phi -> 0 limit is still checked
    assert "k0_min" in doc["k_zero_limit"]
    assert doc["local"]["verdict"] in ("asymptotically stable", "unstable", "inconclusive")


def test_text_verdict(tmp_path, capsys):
    assert main(["check-gains", "--grid", "11", "19", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "(19) k > 0 everywhere: NO" in text
    assert "Paper's gain bound" in text and "Corrected condition" in text
    assert "Euler loop (20)" in text and "evidence, not proof" in text


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--lambda", "0"], "lambda (--lambda) = 0.0 must be positive"),
        (["--lambda", "-1"], "must be positive"),
        (["--grid", "1", "30"], "--grid 1 30: ND and NPHI must both be at least 2"),
        (["--k-bound", "nan"], "--k-bound = nan must be finite"),
        (["--grid", "1000000", "1000000"], f"more than the limit of {MAX_GRID_NODES}"),
        (["--grid", "1000000000000", "2"], "--grid 1000000000000 2: 1000000000000 x 2 = "),
    ],
)
def test_bad_input_is_a_clear_error(tmp_path, capsys, args, message):
    assert main(["check-gains", "--out", str(tmp_path), "--grid", "5", "9", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


THREE_INPUT_FIS = """[System]
Name='three'
Type='mamdani'
NumInputs=3
NumOutputs=1
NumRules=1
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='d'
Range=[0 10]
NumMFs=1
MF1='a':'trimf',[0 0 10]

[Input2]
Name='phi'
Range=[-180 180]
NumMFs=1
MF1='a':'trimf',[-180 0 180]

[Input3]
Name='x'
Range=[0 1]
NumMFs=1
MF1='a':'trimf',[0 0 1]

[Output1]
Name='steer'
Range=[-45 45]
NumMFs=1
MF1='z':'trimf',[-10 0 10]

[Rules]
1 1 1, 1 (1) : 1
"""


def test_fis_with_three_inputs_is_refused(tmp_path, capsys):
    fis = tmp_path / "three.fis"
    fis.write_text(THREE_INPUT_FIS)
    assert main(["check-gains", "--fis", str(fis), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "has 3 input(s)" in err and "--distance-input" in err and "Traceback" not in err


CORPUS = Path(__file__).resolve().parents[2] / "corpus"


@pytest.mark.parametrize("name", ["auvsl_controller.fis", "wentaobi_ts.fis"])
def test_real_radian_controllers_get_their_text(tmp_path, capsys, name):
    """Two real radian controllers whose results hold infinities and NaNs in JSON form.

    Both set their own speed, which never vanishes (V(d, 0) stays in [0.075, 0.2] m/s
    and [0.29, 1.21] m/s): neither has a rest point for a stationary target.
    """
    local = "Local: no rest point: the fuzzy speed output V(d, 0) has no zero"
    out = tmp_path / "out"
    assert main(["check-gains", "--fis", str(CORPUS / name), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "inferred: the bearing input" in captured.err and "read as rad" in captured.err
    assert local in captured.out and "Traceback" not in captured.err
    doc = json.loads((out / "check_gains.json").read_text())
    assert doc["config"] == str(CORPUS / name)


def test_background_returns_values_and_raises_errors():
    work = Background(sum, [1, 2, 3])
    assert work.seconds is None
    assert work.result() == 6
    assert work.seconds is not None and work.seconds >= 0.0
    with pytest.raises(ZeroDivisionError):
        Background(divmod, 1, 0).result()


def test_unwritable_out_is_a_clear_error(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["check-gains", "--out", str(blocker / "sub"), "--grid", "5", "9"]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "cannot create the folder" in err
