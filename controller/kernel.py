"""A compiled kernel for the exact Mamdani evaluation (numba), behind :meth:`Mamdani.evaluate`.

:meth:`fuzzytrack.controller.engine.Mamdani.evaluate` (and ``infer``) take
``kernel="auto" | "numpy" | "compiled"``. Their default (``kernel=None``) is
:func:`default_kernel`: the environment variable ``FUZZYTRACK_KERNEL`` when set (one
path for a whole run), else the innermost :func:`use_kernel` block's choice, else
``"numpy"``. The compiled kernel costs a second or two at its first call in a process
(importing numba and loading its machine code, more when it compiles), which a short
command would not win back, so the work that evaluates the system millions of times (the
stability report's sections, the repair's search) asks for ``"auto"`` with
:func:`use_kernel`, and a user may do the same around any code. The numpy path is the
reference; this module runs the same computation row by row in machine code:

1. fuzzify each input in every term (``trimf``/``trapmf``, the formulas of
   :mod:`fuzzytrack.controller.membership`), fire each rule (AND min/prod, OR
   max/probor, NOT, "don't care", weights) as :func:`~fuzzytrack.controller.engine.fire_rules`
   (a system with other input shapes is fuzzified and fired by that numpy function);
2. per output, the cut level of each implied set (max of its rules' strengths under max
   aggregation), the row's knots from the engine's static exact plan (static knots plus
   the closed-form candidate breakpoints, sorted within each static interval), the
   aggregate at the quarter points of each segment, and the closed-form centroid of
   the piecewise-linear aggregate (the mirror-paired sums of
   :func:`~fuzzytrack.controller.defuzz.centroid_exact`).

The floating-point operations are those of the numpy path, in the same order, with two
exceptions that change only rounding: a segment's ``w**3`` is ``w * w * w`` (numpy calls
``pow``), and a static interval where every implied set is cut at 0 is skipped (its
segments' areas and moments are exactly 0 either way).  So the kernel agrees with numpy
to rounding (within 1e-15 of the output range on the paper's controller, usually
bitwise), and a mirrored system still gives exactly negated outputs.

Supported (:func:`unsupported_reason` says why not otherwise): inputs of any shape (step
1 compiled when all are ``trimf``/``trapmf``); every output exact (``trimf``/``trapmf``
terms, aggregation max or sum); implication min or prod; defuzzification ``centroid``;
no ``resolution``.  Any other system, or ``resolution=R``, runs on numpy under
``"auto"``.

The kernels are compiled once per process at their first call (``@njit(cache=True)``:
numba keeps the machine code in ``__pycache__`` beside this file, or in its user-wide
cache when that folder is read-only, and compiles without a cache when neither can be
written).  numba is optional (the ``fast`` extra): without it :data:`AVAILABLE` is False
and ``"auto"`` means numpy.
"""

from __future__ import annotations

import contextlib
import contextvars
import importlib.util
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from fuzzytrack.controller.errors import InputError
from numpy.typing import NDArray

__all__ = [
    "AVAILABLE",
    "KERNELS",
    "KERNEL_VARIABLE",
    "KernelPlan",
    "build_plan",
    "choose_kernel",
    "compile_stats",
    "default_kernel",
    "run_plan",
    "unsupported_reason",
    "use_kernel",
]

Array = NDArray[np.float64]

#: The values of ``kernel=``.
KERNELS = ("auto", "numpy", "compiled")
#: The environment variable that sets the default of ``kernel=`` for a whole run.
KERNEL_VARIABLE = "FUZZYTRACK_KERNEL"
#: The default of ``kernel=`` set by :func:`use_kernel` (None: outside every block).
_PREFERRED: contextvars.ContextVar[str | None] = contextvars.ContextVar(
    "fuzzytrack_kernel", default=None
)
#: True when numba can be imported (checked without importing it).
AVAILABLE = importlib.util.find_spec("numba") is not None
_TINY = float(np.finfo(float).tiny)


def unsupported_reason(fis: Any) -> str | None:
    """Why the compiled kernel cannot evaluate ``fis`` exactly, or None if it can.

    Parameters
    ----------
    fis : Mamdani
        The system.

    Returns
    -------
    str or None
        A sentence naming what the kernel lacks, or None.
    """
    if fis.defuzz_method != "centroid":
        return f"the kernel defuzzifies by centroid only, not {fis.defuzz_method}"
    for o, var in enumerate(fis.outputs):
        if not fis.is_exact(o):
            return (
                f"output {var.name!r} is not integrated exactly (aggregation "
                f"{fis.agg_method}, or a term that is not trimf/trapmf)"
            )
    return None


def _check_kernel(kernel: str, what: str) -> str:
    if kernel not in KERNELS:
        raise InputError(f"{what} must be one of {KERNELS}, got {kernel!r}")
    return kernel


def default_kernel() -> str:
    """The kernel ``kernel=None`` means here and now.

    Returns
    -------
    str
        :data:`KERNEL_VARIABLE` when set, else the innermost :func:`use_kernel` block's
        kernel, else ``"numpy"``.

    Raises
    ------
    InputError
        :data:`KERNEL_VARIABLE` set to a value not in :data:`KERNELS`.
    """
    env = os.environ.get(KERNEL_VARIABLE)
    if env:
        return _check_kernel(env, KERNEL_VARIABLE)
    return _PREFERRED.get() or "numpy"


@contextlib.contextmanager
def use_kernel(kernel: str) -> Iterator[None]:
    """Make ``kernel`` the default of :meth:`Mamdani.evaluate` inside a ``with`` block.

    :data:`KERNEL_VARIABLE`, when set, still takes precedence (the user's choice for the
    whole run).  Blocks nest; each thread and task keeps its own (a context variable).

    Parameters
    ----------
    kernel : {"auto", "numpy", "compiled"}

    Yields
    ------
    None

    Raises
    ------
    InputError
        ``kernel`` not in :data:`KERNELS`.
    """
    token = _PREFERRED.set(_check_kernel(kernel, "kernel"))
    try:
        yield
    finally:
        _PREFERRED.reset(token)


def choose_kernel(fis: Any, kernel: str | None, resolution: int | None) -> str:
    """The path :meth:`Mamdani.evaluate` takes: ``"compiled"`` or ``"numpy"``.

    Parameters
    ----------
    fis : Mamdani
        The system.
    kernel : {"auto", "numpy", "compiled"} or None
        What was asked for: ``"auto"`` is compiled when numba is installed and the
        system and mode are supported, else numpy.  None: :func:`default_kernel`.
    resolution : int or None
        The sampling resolution asked for (the kernel is exact only: None).

    Returns
    -------
    str
        ``"compiled"`` or ``"numpy"``.

    Raises
    ------
    InputError
        An unknown ``kernel``, or ``"compiled"`` without numba or for a system or
        mode the kernel does not support (the message says which).
    """
    kernel = default_kernel() if kernel is None else _check_kernel(kernel, "kernel")
    if kernel == "numpy":
        return "numpy"
    reason = unsupported_reason(fis)
    if resolution is not None:
        reason = f"the kernel is exact only: resolution={resolution} runs on numpy"
    if not AVAILABLE:
        reason = "numba is not installed (pip install 'fuzzytrack[fast]')"
    if reason is None:
        return "compiled"
    if kernel == "compiled":
        raise InputError(f"kernel='compiled' cannot evaluate system {fis.name!r}: {reason}")
    return "numpy"


@dataclass(frozen=True)
class KernelPlan:
    """Flat arrays the compiled kernel reads: a system's inputs, rules and exact plans.

    Attributes
    ----------
    fuzzify : bool
        True when every input term is a trimf or trapmf: the kernel fires the rules;
        otherwise numpy does (:func:`~fuzzytrack.controller.engine.fire_rules`), and
        ``ramps`` is empty.
    ramps : ndarray, shape (T, 4)
        Every input term as ``(a, b, c, d)``: ``min(rise a->b, fall c->d)`` (a trimf
        ``(a, b, c)`` is ``(a, b, b, c)``), all inputs' terms in order.
    term_start : ndarray of int, shape (n_inputs + 1,)
        Input ``i``'s terms are rows ``term_start[i]:term_start[i + 1]`` of ``ramps``.
    antecedent : ndarray of int, shape (n_rules, n_inputs)
        MATLAB term codes (1-based, negative for NOT, 0 "don't care").
    weight : ndarray, shape (n_rules,)
        Rule weights.
    is_or : ndarray of bool, shape (n_rules,)
        True for OR rules.
    and_prod, or_probor, imp_prod, agg_sum : bool
        The operators: AND prod (else min), OR probor (else max), implication prod
        (else min), aggregation sum (else max).
    outputs : tuple of tuple of ndarray
        Per output, the arrays of :func:`_output_arrays` (units, knots, candidates, lines).
    exponents : tuple of int
        :func:`~fuzzytrack.controller.engine.geometry_exponent` of each output.
    """

    fuzzify: bool
    ramps: Array
    term_start: NDArray[np.int64]
    antecedent: NDArray[np.int64]
    weight: Array
    is_or: NDArray[np.bool_]
    and_prod: bool
    or_probor: bool
    imp_prod: bool
    agg_sum: bool
    outputs: tuple[tuple[np.ndarray, ...], ...]
    exponents: tuple[int, ...]


def build_plan(fis: Any) -> KernelPlan:
    """The :class:`KernelPlan` of a supported system (see :func:`unsupported_reason`).

    Parameters
    ----------
    fis : Mamdani
        A system the kernel supports.

    Returns
    -------
    KernelPlan
        Its flat arrays, from the engine's rule matrices, unit layout and exact plans.
    """
    fuzzify = all(t.shape in ("trimf", "trapmf") for v in fis.inputs for t in v.terms)
    ramps, starts = [], [0]
    for var in fis.inputs:
        for term in var.terms if fuzzify else ():
            p = term.params
            ramps.append((p[0], p[1], p[1], p[2]) if term.shape == "trimf" else p)
        starts.append(len(ramps))
    antecedent, _, weight, is_or = fis._rule_arrays
    return KernelPlan(
        fuzzify=fuzzify,
        ramps=np.array(ramps, dtype=float).reshape(-1, 4),
        term_start=np.array(starts, dtype=np.int64),
        antecedent=np.ascontiguousarray(antecedent, dtype=np.int64),
        weight=np.ascontiguousarray(weight, dtype=float),
        is_or=np.ascontiguousarray(is_or, dtype=np.bool_),
        and_prod=fis.and_method == "prod",
        or_probor=fis.or_method == "probor",
        imp_prod=fis.imp_method == "prod",
        agg_sum=fis.agg_method == "sum",
        outputs=tuple(
            _output_arrays(units, plan)
            for units, plan in zip(fis._unit_layout, fis._exact_plans, strict=True)
        ),
        exponents=tuple(fis._exponents),
    )


def _output_arrays(units: tuple[Any, ...], plan: Any) -> tuple[np.ndarray, ...]:
    """One output's arrays for :func:`_centroids`, from its units and exact plan.

    Units are in compressed-row form (``unit_start``, ``unit_rules``).  The static
    intervals of the plan (``static_pos``: the knot index of each static knot) get their
    candidate columns (``cand_start``, ``cands``, from the plan's groups) and their
    lines (``line_start``, ``line_unit``, ``line_ym``, ``line_sl``: the dense slots at the
    interval's first segment, or the per-interval lines of a large plan; all-zero
    padding lines left out, as they add nothing to a max or a sum of non-negative parts).
    Candidates are one table: kind 0 (a level, unit ``u``, line ``ym_u``, ``sl_u``) or 1
    (a crossing of units ``u`` and ``v``), centre ``xc``, clipped to ``[lo, hi]``.
    """
    unit_start = np.cumsum([0, *(len(u.rules) for u in units)]).astype(np.int64)
    unit_rules = np.array([r for u in units for r in u.rules], dtype=np.int64)
    n_level, n_pair = plan.level_unit.size, plan.pair_u.size
    kind = np.concatenate([np.zeros(n_level), np.ones(n_pair)]).astype(np.int64)
    cu = np.concatenate([plan.level_unit, plan.pair_u]).astype(np.int64)
    cv = np.concatenate([np.zeros(n_level, dtype=np.intp), plan.pair_v]).astype(np.int64)
    ym_u = np.concatenate([plan.level_ym, plan.pair_ym_u])
    sl_u = np.concatenate([plan.level_sl, plan.pair_sl_u])
    ym_v = np.concatenate([np.zeros(n_level), plan.pair_ym_v])
    sl_v = np.concatenate([np.zeros(n_level), plan.pair_sl_v])
    xc = np.concatenate([plan.level_xc, plan.pair_xc])
    static_pos = plan.static_pos.astype(np.int64)
    interval_of = {int(p): i for i, p in enumerate(static_pos[:-1])}
    per_interval: list[list[int]] = [[] for _ in range(static_pos.size - 1)]
    for cols, positions in plan.groups:
        for g in range(cols.shape[0]):
            per_interval[interval_of[int(positions[g, 0]) - 1]] = [int(c) for c in cols[g]]
    lines: list[list[tuple[int, float, float]]] = []
    if plan.interval_slots is None:
        for p in static_pos[:-1]:
            rows = zip(plan.slot_unit[:, p], plan.slot_ym[:, p], plan.slot_sl[:, p], strict=True)
            lines.append([(int(k), float(y), float(s)) for k, y, s in rows])
    else:
        by_col = {col: (u, y, s) for col, _, u, y, s in plan.interval_slots}
        empty = (np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros(0))
        for p in static_pos[:-1]:
            u, y, s = by_col.get(int(p), empty)
            lines.append([(int(k), float(a), float(b)) for k, a, b in zip(u, y, s, strict=True)])
    lines = [[ln for ln in row if ln[1] != 0.0 or ln[2] != 0.0] for row in lines]
    flat = [ln for row in lines for ln in row]
    return (
        unit_start,
        unit_rules,
        static_pos,
        plan.static_x.astype(float),
        kind,
        cu,
        cv,
        ym_u,
        sl_u,
        ym_v,
        sl_v,
        xc,
        plan.cand_lo.astype(float),
        plan.cand_hi.astype(float),
        np.cumsum([0, *(len(c) for c in per_interval)]).astype(np.int64),
        np.array([c for cs in per_interval for c in cs], dtype=np.int64),
        np.cumsum([0, *(len(row) for row in lines)]).astype(np.int64),
        np.array([ln[0] for ln in flat], dtype=np.int64),
        np.array([ln[1] for ln in flat], dtype=float),
        np.array([ln[2] for ln in flat], dtype=float),
        plan.seg_xc.astype(float),
    )


def run_plan(
    plan: KernelPlan, x: Array, numpy_firing: Callable[[Array], Array]
) -> tuple[Array, list[tuple[Array, Array, NDArray[np.bool_], NDArray[np.bool_]]]]:
    """Evaluate a system with the compiled kernel (compiling it at the first call).

    Parameters
    ----------
    plan : KernelPlan
        The system's :func:`build_plan`.
    x : ndarray, shape (N, n_inputs)
        Prepared inputs (:func:`~fuzzytrack.controller.engine.prepare_inputs`).
    numpy_firing : callable
        ``numpy_firing(x) -> (N, n_rules)`` strengths, used when the kernel does not
        fuzzify the inputs (``plan.fuzzify`` False): the system's ``firing``.

    Returns
    -------
    firing : ndarray, shape (N, n_rules)
        Firing strength of every rule, after its weight.
    outputs : list of (value, area, positive, fired)
        Per output, each ``(N,)``: the centroid and the aggregate's area in the
        output's units (the centroid NaN where the area is 0), ``area > 0`` decided
        before rescaling to those units (see
        :func:`~fuzzytrack.controller.engine.geometry_exponent`), and True where a
        rule fired.
    """
    from fuzzytrack.controller import kernel_jit as jit

    xs = np.ascontiguousarray(x, dtype=float)
    n = xs.shape[0]
    if plan.fuzzify:
        firing = np.empty((n, plan.antecedent.shape[0]))
        jit.fire(
            xs,
            plan.ramps,
            plan.term_start,
            plan.antecedent,
            plan.weight,
            plan.is_or,
            plan.and_prod,
            plan.or_probor,
            firing,
        )
    else:
        firing = np.ascontiguousarray(numpy_firing(xs), dtype=float)
    results = []
    for arrays, e in zip(plan.outputs, plan.exponents, strict=True):
        value, area = np.empty(n), np.empty(n)
        fired = np.empty(n, dtype=np.bool_)
        jit.centroids(firing, *arrays, plan.imp_prod, plan.agg_sum, _TINY, value, area, fired)
        positive = area > 0  # decided before rescaling, where a tiny area can underflow
        if e:
            value, area = np.ldexp(value, e), np.ldexp(area, e)
        results.append((value, area, positive, fired))
    return firing, results


def compile_stats() -> dict[str, Any]:
    """How this process got the kernel's machine code: loaded from the cache or compiled.

    Imports (and so loads) the compiled module; counts only what was asked of it so far.

    Returns
    -------
    dict
        ``cache_hits`` (signatures loaded from numba's cache), ``cache_misses``
        (signatures compiled in this process), ``cache_path`` (the folder, or None
        without a cache).
    """
    from fuzzytrack.controller import kernel_jit as jit

    functions = (jit.ramp_membership, jit.fire, jit.centroids)
    return {
        "cache_hits": sum(sum(f.stats.cache_hits.values()) for f in functions),
        "cache_misses": sum(sum(f.stats.cache_misses.values()) for f in functions),
        "cache_path": jit.fire.stats.cache_path,
    }
