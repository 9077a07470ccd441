"""Benchmark of the fuzzy engine against its peers (a benchmark, not a test).

:func:`bench_engine` evaluates one Mamdani system (by default the paper's
controller) on a grid of its two inputs (41 x 73 nodes: d in [0, 20] m, phi in
[-180, 180] deg: 2993 evaluations) with

* fuzzytrack, exact mode on its numpy path (``kernel="numpy"``: closed-form centroid of
  the piecewise-linear aggregate), the reference of the deviations;
* fuzzytrack's compiled kernel (``kernel="compiled"``, numba): the same centroid in
  machine code.  Its first call (numba's import and the compilation, or the load of
  the machine code from numba's cache) is timed apart, in this process and in a fresh
  one, and not counted in the time per evaluation.  Its time is compared with the C++
  tool's: the target is :data:`KERNEL_TARGET` times faster per evaluation;
* fuzzytrack, ``resolution=R`` mode (FuzzyLite's midpoint rule, R samples);
* pyfuzzylite (its vectorised API: the whole batch as one array), read from the
  ``.fll`` text of :func:`fuzzytrack.controller.fll.format_fll`, centroid resolution R;
* scikit-fuzzy's ``ControlSystem`` / ``ControlSystemSimulation`` with array
  inputs; its output universe has R + 1 samples (it inserts the cut points and
  integrates the piecewise-linear interpolant);
* the C++ FuzzyLite command-line tool (``fuzzylite``, Debian), on the ``.fll``
  model and an ``.fld`` data set written to a temporary folder: the time is the
  tool's own ``benchmark`` mode, which times only the evaluation loop (set the
  inputs, ``process()``, read the outputs) with a monotonic clock, so process
  start-up and file parsing are not counted; its outputs for the deviation come
  from ``fuzzylite -i model.fll -d inputs.fld`` (all digits).  The wall time of
  that export (N rows minus a 1-row run, so start-up cancels) is also reported.

The exact mode and the kernel always run (the kernel's row says "not installed" without
numba, "unsupported" for a system it does not take).  Every timing is the best of
``repeats`` runs (more for a fast engine, until its runs took a second, since on a busy
machine the best of many short runs is the least disturbed; fewer when a peer is so slow
that the runs would exceed ``budget`` seconds; at least one).  Each row reports the time
per evaluation, the ratio of its time to fuzzytrack's exact mode, and the largest
deviation from fuzzytrack's exact centroid (output units and as a fraction of the output
range).  A peer that is not installed is reported as
such, not as an error.

Nothing is printed here: :func:`format_engine_table` renders the result, the
command ``fuzzytrack bench`` prints it.
"""

from __future__ import annotations

import importlib.util
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import FisError, InputError
from fuzzytrack.controller.fis import write_fis
from fuzzytrack.controller.fll import format_fld, format_fll, parse_fld
from fuzzytrack.controller.kernel import compile_stats
from fuzzytrack.controller.lifetime import run_bound
from fuzzytrack.controller.sugeno import FuzzySystem, Sugeno

#: Nodes along the two inputs (41 x 73: 0.5 m and 5 deg steps over the default universes).
DEFAULT_GRID = (41, 73)
#: Centroid resolution of the sampled engines (as in the C++ FuzzyLite tool's benchmark).
DEFAULT_RESOLUTION = 1000
DEFAULT_REPEATS = 5
#: Seconds of repeated runs one engine may take before it stops repeating.
DEFAULT_BUDGET = 20.0
#: A fast engine repeats (up to MAX_RUNS times) until its runs took this long [s].
MIN_SECONDS = 1.0
MAX_RUNS = 200
#: The engines, in table order.
ENGINES = (
    "fuzzytrack-exact",
    "fuzzytrack-kernel",
    "fuzzytrack-sampled",
    "pyfuzzylite",
    "scikit-fuzzy",
    "fuzzylite-cli",
)
PEERS = ENGINES[3:]
#: The compiled kernel should be this many times faster per evaluation than the C++ tool.
KERNEL_TARGET = 20.0
#: Reference times per evaluation measured on a 2-core CI-class machine [s].
REFERENCE_SECONDS = {"fuzzylite-cli": 19e-6, "pyfuzzylite": 75e-6, "scikit-fuzzy": 650e-6}

_CLI_TIMEOUT = 600.0


def grid_inputs(fis: FuzzySystem, grid: tuple[int, int] = DEFAULT_GRID) -> np.ndarray:
    """The ``(n1 * n2, 2)`` input rows of a uniform grid over both input ranges.

    Rows run over the second input fastest (``d`` major, ``phi`` minor for the paper).

    Raises
    ------
    FisError
        If the system does not have exactly two inputs or a grid size is below 2.
    """
    if len(fis.inputs) != 2:
        raise FisError(f"the engine benchmark needs a 2-input system, got {len(fis.inputs)}")
    n1, n2 = grid
    if n1 < 2 or n2 < 2:
        raise FisError(f"grid sizes must be at least 2, got {n1} x {n2}")
    a, b = (np.linspace(v.lo, v.hi, n) for v, n in zip(fis.inputs, grid, strict=True))
    mesh_a, mesh_b = np.meshgrid(a, b, indexing="ij")
    return np.column_stack([mesh_a.ravel(), mesh_b.ravel()])


def best_time(
    fn: Callable[[], Any],
    repeats: int,
    budget: float = DEFAULT_BUDGET,
    min_seconds: float = MIN_SECONDS,
) -> tuple[float, int, Any]:
    """Run ``fn`` and return ``(best seconds, runs, last result)``.

    Runs ``repeats`` times, and a fast ``fn`` more often (up to :data:`MAX_RUNS`)
    until the runs took ``min_seconds``: on a busy machine the best of many short
    runs is the one least disturbed.  Stops early once the runs took more than
    ``budget`` seconds (always runs once).
    """
    best, runs, result, spent = np.inf, 0, None, 0.0
    while runs < max(repeats, 1) or (spent < min_seconds and runs < MAX_RUNS):
        start = time.perf_counter()
        result = fn()
        seconds = time.perf_counter() - start
        best, runs, spent = min(best, seconds), runs + 1, spent + seconds
        if spent > budget:
            break
    return float(best), runs, result


def deviation(y: np.ndarray, reference: np.ndarray, span: float) -> dict[str, Any]:
    """Largest ``|y - reference|`` where both are finite, in output units and over ``span``.

    Also counts the rows where exactly one of the two is NaN (no rule fired in one only).
    """
    y = np.asarray(y, dtype=float).reshape(reference.shape)
    both = np.isfinite(y) & np.isfinite(reference)
    dev = float(np.max(np.abs(y[both] - reference[both]), initial=0.0))
    return {
        "max_abs": dev,
        "max_rel_range": dev / span,
        "nan_mismatches": int((np.isnan(y) != np.isnan(reference)).sum()),
    }


# --- the peers ------------------------------------------------------------------------


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def pyfuzzylite_engine(fis: FuzzySystem, resolution: int):
    """The system as a pyfuzzylite ``Engine`` (imported from its ``.fll`` text)."""
    import fuzzylite as fl

    return fl.FllImporter().from_string(format_fll(fis, resolution=resolution))


def pyfuzzylite_evaluate(engine, x: np.ndarray) -> np.ndarray:
    """Outputs ``(N, n_outputs)`` of a pyfuzzylite engine for the rows ``x`` (one batch)."""
    engine.input_values = x
    engine.process()
    return np.asarray(engine.output_values, dtype=float).reshape(x.shape[0], -1)


def _skfuzzy_unsupported(fis: FuzzySystem) -> str | None:
    if isinstance(fis, Sugeno):
        return "scikit-fuzzy's control API has no Sugeno systems"
    if fis.imp_method != "min" or fis.agg_method != "max":
        return "scikit-fuzzy's control API implies by min and aggregates by max only"
    if any(r.weight != 1.0 for r in fis.rules):
        return "scikit-fuzzy's rules have no weights"
    if any(c < 0 for r in fis.rules for c in r.consequent):
        return "scikit-fuzzy cannot negate a consequent"
    return None


def skfuzzy_simulation(fis: Mamdani, points: int):
    """The system as a scikit-fuzzy ``ControlSystemSimulation``.

    The input universes are the term knots plus 201 uniform samples (its linear
    interpolation of a triangle or trapezoid between knots is exact); each
    output universe has ``points`` uniform samples.  Membership functions are
    scikit-fuzzy's own (same names and parameter order as MATLAB).

    Raises
    ------
    FisError
        If the system uses something scikit-fuzzy's control API lacks.
    """
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    reason = _skfuzzy_unsupported(fis)
    if reason:
        raise FisError(reason)

    def universe(var, n):
        knots = [p for t in var.terms for p in t.params if var.lo <= p <= var.hi]
        return np.union1d(np.linspace(var.lo, var.hi, n), knots)

    def add_terms(fv, var):
        for term in var.terms:
            fv[term.name] = getattr(fuzz, term.shape)(fv.universe, list(term.params))
        return fv

    ants = [add_terms(ctrl.Antecedent(universe(v, 201), v.name), v) for v in fis.inputs]
    cons = [
        add_terms(
            ctrl.Consequent(
                np.linspace(v.lo, v.hi, points), v.name, defuzzify_method=fis.defuzz_method
            ),
            v,
        )
        for v in fis.outputs
    ]
    and_func = np.fmin if fis.and_method == "min" else np.multiply
    or_func = np.fmax if fis.or_method == "max" else (lambda a, b: a + b - a * b)
    rules = []
    for rule in fis.rules:
        parts = []
        for ant, var, code in zip(ants, fis.inputs, rule.antecedent, strict=True):
            if code:
                term = ant[var.terms[abs(code) - 1].name]
                parts.append(~term if code < 0 else term)
        expr = parts[0]
        for part in parts[1:]:
            expr = (expr & part) if rule.connective == "and" else (expr | part)
        then = [
            con[var.terms[code - 1].name]
            for con, var, code in zip(cons, fis.outputs, rule.consequent, strict=True)
            if code
        ]
        rules.append(ctrl.Rule(expr, then, and_func=and_func, or_func=or_func))
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def skfuzzy_evaluate(sim, fis: Mamdani, x: np.ndarray) -> np.ndarray:
    """Outputs ``(N, n_outputs)`` of a scikit-fuzzy simulation for the rows ``x`` (array input)."""
    for i, var in enumerate(fis.inputs):
        sim.input[var.name] = np.ascontiguousarray(x[:, i])
    sim.compute()
    return np.column_stack([np.asarray(sim.output[v.name], dtype=float) for v in fis.outputs])


def fuzzylite_cli_version(exe: str) -> str:
    """The version the C++ tool prints in its banner (``"6.0"``), or ``"?"``."""
    try:
        text = run_bound(
            [exe, "--help"], capture_output=True, text=True, timeout=30, check=False
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return "?"
    match = re.search(r"version:\s*(\S+)", text)
    return match.group(1) if match else "?"


def parse_cli_benchmark(text: str, runs: int) -> list[float]:
    """Per-run times [s] from the tab-separated table of ``fuzzylite benchmark``.

    The body row ends with ``units, sum(t), mean(t), sd(t), t1 .. t<runs>``.

    Raises
    ------
    FisError
        If the table does not have that shape.
    """
    rows = [ln.split("\t") for ln in text.splitlines() if ln.strip()]
    factor = {"nanoseconds": 1e-9, "microseconds": 1e-6, "milliseconds": 1e-3, "seconds": 1.0}
    for row in reversed(rows):
        units = [i for i, v in enumerate(row) if v.strip() in factor]
        if units and len(row) >= units[-1] + 4 + runs:
            i = units[-1]
            times = [float(v) for v in row[i + 4 : i + 4 + runs]]
            return [t * factor[row[i].strip()] for t in times]
    raise FisError(f"cannot read the times of 'fuzzylite benchmark' from {text[:200]!r}")


def _run(cmd: list[str], cwd: Path, timeout: float = _CLI_TIMEOUT) -> subprocess.CompletedProcess:
    done = run_bound(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, check=False)
    if done.returncode != 0:
        tail = (done.stderr or done.stdout)[-300:]
        shown = " ".join(c if len(c) < 80 else c[:20] + "..." for c in cmd)
        raise FisError(f"{shown} failed (exit {done.returncode}): {tail}")
    return done


def fuzzylite_cli(
    fis: FuzzySystem,
    x: np.ndarray,
    resolution: int,
    repeats: int,
    exe: str = "fuzzylite",
    min_seconds: float = MIN_SECONDS,
) -> dict[str, Any]:
    """Time and run the C++ FuzzyLite tool on ``fis`` for the rows ``x``.

    Returns
    -------
    dict
        ``seconds`` (best per-run time of ``fuzzylite benchmark``, all rows),
        ``runs``, ``output`` (``(N, n_outputs)`` from ``-i model.fll -d inputs.fld``),
        ``export_seconds`` (wall time of that export for N rows minus a 1-row one).
    """
    with tempfile.TemporaryDirectory(prefix="fuzzytrack-bench-") as tmp:
        folder = Path(tmp)
        (folder / "model.fll").write_text(format_fll(fis, resolution=resolution))
        (folder / "inputs.fld").write_text(format_fld(fis.input_names, x))
        (folder / "one.fld").write_text(format_fld(fis.input_names, x[:1]))
        # As best_time does: more runs when one run is short.
        runs = max(repeats, 1)
        probe = [exe, "benchmark", "model.fll", "inputs.fld", "1", "times.tsv"]
        _run(probe, folder)
        once = parse_cli_benchmark((folder / "times.tsv").read_text(), 1)[0]
        runs = max(runs, min(MAX_RUNS, int(min_seconds / max(once, 1e-9))))
        _run([exe, "benchmark", "model.fll", "inputs.fld", str(runs), "times.tsv"], folder)
        times = parse_cli_benchmark((folder / "times.tsv").read_text(), runs)

        def export(data: str, out: str) -> float:
            start = time.perf_counter()
            _run(
                [exe, "-i", "model.fll", "-of", "fld", "-d", data, "-o", out, "-decimals", "17"],
                folder,
            )
            return time.perf_counter() - start

        one = min(export("one.fld", "one_out.fld") for _ in range(3))
        full = export("inputs.fld", "outputs.fld")
        names, values = parse_fld((folder / "outputs.fld").read_text(), "outputs.fld")
    columns = [names.index(v.name) for v in fis.outputs]
    return {
        "seconds": min(times),
        "runs": len(times),
        "output": values[:, columns],
        "export_seconds": max(full - one, 0.0),
    }


# --- the compiled kernel's first call -----------------------------------------------------

_FRESH_PROCESS = """
import json, sys, time
start = time.perf_counter()
import numba
imported = time.perf_counter()
import numpy as np
from fuzzytrack.controller.fis import read_fis
from fuzzytrack.controller.kernel import compile_stats
fis = read_fis(sys.argv[1])
row = np.array([[v.lo for v in fis.inputs]])
ready = time.perf_counter()
fis.evaluate(row, kernel="compiled")
done = time.perf_counter()
print(json.dumps({"import_seconds": imported - start, "first_call_seconds": done - ready,
                  **compile_stats()}))
"""


def kernel_first_call(fis: Mamdani, x: np.ndarray) -> dict[str, Any]:
    """Time the compiled kernel's first call in this process (one row of ``x``).

    Parameters
    ----------
    fis : Mamdani
        A system the kernel supports.
    x : ndarray, shape (N, n_inputs)
        Input rows (the first is evaluated).

    Returns
    -------
    dict
        ``seconds`` (numba's import, if not done yet, and the compilation or cache load),
        ``already_loaded`` (True if this process had run the kernel before: then the
        time is that of a warm call), and :func:`~fuzzytrack.controller.kernel.compile_stats`.
    """
    already = "fuzzytrack.controller.kernel_jit" in sys.modules
    start = time.perf_counter()
    fis.evaluate(x[:1], kernel="compiled")
    seconds = time.perf_counter() - start
    return {"seconds": seconds, "already_loaded": already, **compile_stats()}


def kernel_fresh_process(fis: Mamdani, timeout: float = _CLI_TIMEOUT) -> dict[str, Any]:
    """Time numba's import and the kernel's first call in a fresh Python process.

    The system goes to the process as a ``.fis`` file; the cache is the one this
    process filled, so this is the warm-cache first call of every later process.

    Parameters
    ----------
    fis : Mamdani
        A system the kernel supports.
    timeout : float
        Seconds the process may take.

    Returns
    -------
    dict
        ``import_seconds`` (``import numba``), ``first_call_seconds`` (the first
        evaluation: cache load or compilation) and the process's
        :func:`~fuzzytrack.controller.kernel.compile_stats`.

    Raises
    ------
    FisError
        If the process fails.
    """
    with tempfile.TemporaryDirectory(prefix="fuzzytrack-bench-") as tmp:
        path = Path(tmp) / "system.fis"
        write_fis(fis, path)
        cmd = [sys.executable, "-c", _FRESH_PROCESS, str(path)]
        done = _run(cmd, Path(tmp), timeout)
    return json.loads(done.stdout.strip().splitlines()[-1])


# --- the benchmark ----------------------------------------------------------------------


def _row(name: str, **fields: Any) -> dict[str, Any]:
    return {"engine": name, "status": "ok", **fields}


def bench_engine(
    fis: FuzzySystem | None = None,
    *,
    grid: tuple[int, int] = DEFAULT_GRID,
    resolution: int = DEFAULT_RESOLUTION,
    repeats: int = DEFAULT_REPEATS,
    budget: float = DEFAULT_BUDGET,
    min_seconds: float = MIN_SECONDS,
    engines: tuple[str, ...] = ENGINES,
    skfuzzy_points: int | None = None,
    fuzzylite_exe: str | None = None,
    fresh_process: bool = True,
) -> dict[str, Any]:
    """Time ``fis`` (default: the paper's controller) in fuzzytrack and in its peers.

    Parameters
    ----------
    fis : Mamdani, optional
        A two-input system; default ``fuzzytrack.controller.config.default_config().fis``.
    grid : (int, int)
        Nodes along each input range.
    resolution : int
        Centroid resolution of the sampled engines (fuzzytrack's ``resolution=``,
        pyfuzzylite, the C++ tool; scikit-fuzzy's universe has ``resolution + 1``
        samples unless ``skfuzzy_points`` is given).
    repeats : int
        Best of this many runs per engine.
    budget : float
        An engine stops repeating once its runs took this many seconds.
    min_seconds : float
        A fast engine repeats until its runs took this long (see :func:`best_time`).
    engines : tuple of str
        Which of :data:`ENGINES` to run (fuzzytrack's exact mode always runs: it
        is the reference).
    skfuzzy_points : int, optional
        Samples of scikit-fuzzy's output universe (default ``resolution + 1``).
    fuzzylite_exe : str, optional
        The C++ tool (default: ``fuzzylite`` on the PATH).
    fresh_process : bool
        Also time the kernel's first call in a fresh Python process
        (:func:`kernel_fresh_process`, a few seconds).

    Returns
    -------
    dict
        ``system``, ``evaluations``, ``grid``, ``resolution``, ``repeats``,
        ``output_range``, ``machine``, ``reference_seconds`` and ``results``:
        one dict per engine with ``engine``, ``status`` (``"ok"``, ``"not
        installed"``, ``"unsupported"`` or ``"failed"``), and when ok
        ``seconds_per_eval``, ``runs``, ``resolution``, ``ratio_to_exact``
        (its time over fuzzytrack exact's), ``deviation``
        (:func:`deviation` from the exact centroid, worst output), ``note``.
    """
    if fis is None:
        from fuzzytrack.controller.config import default_config

        fis = default_config().fis
    unknown = sorted(set(engines) - set(ENGINES))
    if unknown:
        raise FisError(f"unknown engine(s) {unknown} (known: {', '.join(ENGINES)})")
    x = grid_inputs(fis, grid)
    n = x.shape[0]
    spans = np.array([v.hi - v.lo for v in fis.outputs])
    numpy_path = {"kernel": "numpy"} if isinstance(fis, Mamdani) else {}
    kernel_status = _kernel_status(fis)
    # before anything else evaluates the kernel: the true first call
    first_call = kernel_first_call(fis, x) if kernel_status is None else None
    fis.evaluate(x[:2], **numpy_path)  # build the cached plans outside the timing
    t_exact, runs, exact = best_time(
        lambda: fis.evaluate(x, **numpy_path), repeats, budget, min_seconds
    )

    def dev(y: np.ndarray) -> dict[str, Any]:
        per = [deviation(y[:, o], exact[:, o], float(spans[o])) for o in range(len(spans))]
        return max(per, key=lambda d: d["max_rel_range"])

    results = [
        _row(
            "fuzzytrack-exact",
            seconds_per_eval=t_exact / n,
            runs=runs,
            resolution="exact",
            ratio_to_exact=1.0,
            deviation=dev(exact),
            note="closed-form centroid, numpy path (the reference of the deviations)",
        )
    ]

    def timed(name: str, fn: Callable[[], np.ndarray], res: Any, note: str) -> None:
        seconds, k, y = best_time(fn, repeats, budget, min_seconds)
        results.append(
            _row(
                name,
                seconds_per_eval=seconds / n,
                runs=k,
                resolution=res,
                ratio_to_exact=seconds / t_exact,
                deviation=dev(np.asarray(y, dtype=float).reshape(n, -1)),
                note=note,
            )
        )

    def attempt(name: str, body: Callable[[], None]) -> None:
        try:
            body()
        except FisError as exc:
            results.append({"engine": name, "status": "unsupported", "note": str(exc)})
        except Exception as exc:  # a peer's own failure is a result, not a crash
            results.append(
                {"engine": name, "status": "failed", "note": f"{type(exc).__name__}: {exc}"}
            )

    if kernel_status is not None:
        results.append({"engine": "fuzzytrack-kernel", **kernel_status})
    else:
        fresh = kernel_fresh_process(fis) if fresh_process else None
        in_fresh = (
            f", {fresh['first_call_seconds']:.2f} s in a fresh one (+ "
            f"{fresh['import_seconds']:.2f} s to import numba; {_how_loaded(fresh)})"
            if fresh
            else ""
        )
        timed(
            "fuzzytrack-kernel",
            lambda: fis.evaluate(x, kernel="compiled"),
            "exact",
            f"numba {_numba_version()}: compiled closed-form centroid; first call "
            f"{first_call['seconds']:.2f} s in this process (numba's import included; "
            f"{_how_loaded(first_call)})"
            f"{in_fresh}",
        )
        results[-1]["first_call"] = first_call
        results[-1]["fresh_process"] = fresh
    if "fuzzytrack-sampled" in engines:
        timed(
            "fuzzytrack-sampled",
            lambda: fis.evaluate(x, resolution=resolution),
            resolution,
            "FuzzyLite's midpoint rule",
        )
    if "pyfuzzylite" in engines:
        if not _installed("fuzzylite"):
            results.append({"engine": "pyfuzzylite", "status": "not installed"})
        else:

            def run_pyfuzzylite() -> None:
                import fuzzylite as fl

                engine = pyfuzzylite_engine(fis, resolution)
                timed(
                    "pyfuzzylite",
                    lambda: pyfuzzylite_evaluate(engine, x),
                    resolution,
                    f"pyfuzzylite {fl.__version__}, array input",
                )

            attempt("pyfuzzylite", run_pyfuzzylite)
    if "scikit-fuzzy" in engines:
        if not (_installed("skfuzzy") and _installed("networkx")):
            missing = "scikit-fuzzy" if not _installed("skfuzzy") else "networkx (for skfuzzy)"
            results.append(
                {"engine": "scikit-fuzzy", "status": "not installed", "note": f"{missing}"}
            )
        else:

            def run_skfuzzy() -> None:
                import skfuzzy

                points = skfuzzy_points or resolution + 1
                sim = skfuzzy_simulation(fis, points)
                timed(
                    "scikit-fuzzy",
                    lambda: skfuzzy_evaluate(sim, fis, x),
                    f"{points} points",
                    f"scikit-fuzzy {skfuzzy.__version__}, ControlSystemSimulation, array input",
                )

            attempt("scikit-fuzzy", run_skfuzzy)
    if "fuzzylite-cli" in engines:
        exe = fuzzylite_exe or shutil.which("fuzzylite")
        if exe is None:
            results.append({"engine": "fuzzylite-cli", "status": "not installed"})
        else:

            def run_cli() -> None:
                out = fuzzylite_cli(fis, x, resolution, repeats, exe, min_seconds)
                results.append(
                    _row(
                        "fuzzylite-cli",
                        seconds_per_eval=out["seconds"] / n,
                        runs=out["runs"],
                        resolution=resolution,
                        ratio_to_exact=out["seconds"] / t_exact,
                        deviation=dev(out["output"]),
                        export_seconds_per_eval=out["export_seconds"] / n,
                        note=(
                            f"C++ FuzzyLite {fuzzylite_cli_version(exe)}: its benchmark mode "
                            "(evaluation loop only); the -d export took "
                            f"{out['export_seconds'] / n * 1e6:.1f} us/eval with text I/O"
                        ),
                    )
                )

            attempt("fuzzylite-cli", run_cli)
    return {
        "section": "engine",
        "system": fis.name,
        "kernel_target": kernel_target(results),
        "inputs": list(fis.input_names),
        "outputs": list(fis.output_names),
        "grid": list(grid),
        "evaluations": n,
        "resolution": resolution,
        "repeats": repeats,
        "min_seconds": min_seconds,
        "output_range": [[v.lo, v.hi] for v in fis.outputs],
        "machine": machine(),
        "reference_seconds": REFERENCE_SECONDS,
        "results": results,
    }


def _kernel_status(fis: FuzzySystem) -> dict[str, str] | None:
    """None if the compiled kernel can run ``fis``, else its row's status and note."""
    if not isinstance(fis, Mamdani):
        return {"status": "unsupported", "note": "Sugeno systems run on numpy"}
    try:
        fis.kernel_for("compiled")
    except InputError as exc:
        installed = _installed("numba")
        return {"status": "unsupported" if installed else "not installed", "note": str(exc)}
    return None


def _numba_version() -> str:
    import numba

    return numba.__version__


def _how_loaded(stats: dict[str, Any]) -> str:
    """``"compiled"``, ``"from the cache"`` or ``"already loaded"``, from compile stats."""
    if stats.get("already_loaded"):
        return "already loaded"
    if stats["cache_misses"]:
        return "compiled" if stats["cache_path"] else "compiled, no cache folder writable"
    return "from the cache"


def kernel_target(results: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The compiled kernel against the C++ tool in one run, or None if either is missing.

    Parameters
    ----------
    results : list of dict
        The rows of :func:`bench_engine`.

    Returns
    -------
    dict or None
        ``speedup`` (the C++ tool's time per evaluation over the kernel's), ``target``
        (:data:`KERNEL_TARGET`) and ``met`` (``speedup >= target``).
    """
    rows = {r["engine"]: r for r in results if r.get("status") == "ok"}
    if "fuzzytrack-kernel" not in rows or "fuzzylite-cli" not in rows:
        return None
    speedup = (
        rows["fuzzylite-cli"]["seconds_per_eval"] / rows["fuzzytrack-kernel"]["seconds_per_eval"]
    )
    return {"speedup": speedup, "target": KERNEL_TARGET, "met": speedup >= KERNEL_TARGET}


def machine() -> dict[str, Any]:
    """What the timings were taken on."""
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "load_average_1min": load,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def format_engine_table(result: dict[str, Any]) -> str:
    """The result of :func:`bench_engine` as a plain-text table."""
    n = result["evaluations"]
    grid = " x ".join(str(g) for g in result["grid"])
    lines = [
        f"engine benchmark: system {result['system']!r}, {grid} grid = {n} evaluations, "
        f"best of {result['repeats']}",
        "",
        f"{'engine':<20} {'resolution':>11} {'us/eval':>9} {'x exact':>8} "
        f"{'max dev':>11} {'dev/range':>10}",
    ]
    for row in result["results"]:
        if row["status"] != "ok":
            lines.append(f"{row['engine']:<20} {row['status']}: {row.get('note', '')}".rstrip())
            continue
        dev = row["deviation"]
        nan = f"  ({dev['nan_mismatches']} NaN mismatches)" if dev["nan_mismatches"] else ""
        lines.append(
            f"{row['engine']:<20} {row['resolution']!s:>11} "
            f"{row['seconds_per_eval'] * 1e6:>9.2f} {row['ratio_to_exact']:>8.2f} "
            f"{dev['max_abs']:>11.3e} {dev['max_rel_range']:>10.2e}{nan}"
        )
    lines.append("")
    lines.append(
        "  x exact: time over fuzzytrack-exact's; max dev: largest |output - exact centroid| "
        "in the output's units (deg for the paper's dtheta)"
    )
    for row in result["results"]:
        if row["status"] == "ok" and row.get("note"):
            lines.append(f"  {row['engine']}: {row['note']} ({row['runs']} runs)")
    target = result.get("kernel_target")
    if target is not None:
        verdict = "met" if target["met"] else "NOT met"
        lines.append(
            f"  fuzzytrack-kernel is {target['speedup']:.1f}x faster than the C++ tool per "
            f"evaluation in this run: target {target['target']:g}x {verdict}"
        )
    else:
        lines.append("  fuzzytrack-kernel vs the C++ tool: not measured (one of them did not run)")
    ref = ", ".join(f"{k} {v * 1e6:g} us" for k, v in result["reference_seconds"].items())
    load = result["machine"].get("load_average_1min")
    lines.append(f"  reference (2-core CI-class machine, resolution 1000): {ref}")
    lines.append(
        f"  machine: {result['machine']['cpus']} CPUs, load {load:.2f}"
        if load is not None
        else f"  machine: {result['machine']['cpus']} CPUs"
    )
    return "\n".join(lines)
