"""Sector and hypothesis checks of (19) and Lemma 1 on a sampled surface.

The proof of Theorem 1 assumes (19): the fuzzy law is ``k(d, phi) phi`` with a
positive continuous gain (``k > 0`` stabilising under the convention of docs/design.md,
see :mod:`fuzzytrack.analysis.surface.gain`), and Lemma 1 for the continuity of the fuzzy map.
This module measures, on a grid:

* ``k_min`` and ``k_max`` and where they are reached, over the grid and the
  ``phi -> 0`` limit line ``k(d, 0)`` (included even when the grid has no
  ``phi = 0`` node);
* the set where ``k <= bound`` (``bound = 0``: where (19) fails; no rule fired
  counts as failing) as a node map and as boxes (:func:`boxes`);
* Lemma 1's conditions: the structural ones 1-5 (:func:`lemma1_structure`), the
  centroid denominator over the grid (:func:`centroid_denominator`) and
  continuity of the sampled map (:func:`continuity`);
* the largest ``|Omega_F|`` against the output range (:func:`output_range`).

Cells and boxes
---------------
Grid node ``(i, j)`` stands for the cell ``[d_lo_i, d_hi_i] x [phi_lo_j, phi_hi_j]``
bounded by the midpoints to its neighbours (the outer cells end at the grid's
ends), :func:`node_cells`.  These cells tile the grid's rectangle, so a set of
flagged nodes is a union of cells; :func:`boxes` merges them into rectangles
``{"d": [lo, hi], "phi": [lo, hi]}`` (m, rad) that cover exactly the flagged
cells and do not overlap.  A sampled flag is evidence, not proof: a violation
narrower than the spacing can fall between nodes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from fuzzytrack.analysis.surface.gain import PHI_ZERO, ZeroSlope
from fuzzytrack.analysis.surface.sampling import Surface, evaluate_omega
from fuzzytrack.controller.sugeno import FuzzySystem, Sugeno
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term, Variable
from numpy.typing import NDArray

Array = NDArray[np.float64]
Box = dict[str, list[float]]


def node_cells(x: Array) -> tuple[Array, Array]:
    """Lower and upper ends of each node's cell along one axis, each ``(n,)``."""
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([x[:1], mid]), np.concatenate([mid, x[-1:]])


def _runs(row: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Maximal runs of True in a 1-D mask as inclusive ``(start, stop)`` index pairs."""
    edges = np.diff(np.concatenate([[0], row.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def cell_boxes(mask: NDArray[np.bool_], d_edges: Array, phi_edges: Array) -> list[Box]:
    """Merge flagged cells of a rectangular tiling into non-overlapping boxes.

    Each row of the mask (fixed ``d``) is cut into maximal runs along ``phi``; a run
    continues a box of the previous row when it has exactly the same ``phi`` extent.

    Parameters
    ----------
    mask : ndarray of bool, shape (n, m)
        Flagged cells.
    d_edges : ndarray, shape (n + 1,)
        Cell edges along ``d`` [m], increasing.
    phi_edges : ndarray, shape (m + 1,)
        Cell edges along ``phi`` [rad], increasing.

    Returns
    -------
    list of dict
        ``{"d": [lo, hi], "phi": [lo, hi]}`` in m and rad, ordered by ``d`` then ``phi``.
    """
    open_: dict[tuple[int, int], int] = {}
    closed: list[tuple[int, int, int, int]] = []
    for i in range(mask.shape[0]):
        runs = set(_runs(mask[i]))
        for run in [r for r in open_ if r not in runs]:
            closed.append((open_.pop(run), i - 1, *run))
        for run in runs:
            open_.setdefault(run, i)
    closed += [(i0, mask.shape[0] - 1, *run) for run, i0 in open_.items()]
    closed.sort(key=lambda b: (b[0], b[2]))
    return [
        {
            "d": [float(d_edges[i0]), float(d_edges[i1 + 1])],
            "phi": [float(phi_edges[j0]), float(phi_edges[j1 + 1])],
        }
        for i0, i1, j0, j1 in closed
    ]


def boxes(mask: NDArray[np.bool_], d: Array, phi: Array) -> list[Box]:
    """Merge the flagged nodes' cells (:func:`node_cells`) into non-overlapping boxes.

    Parameters
    ----------
    mask : ndarray of bool, shape (nd, nphi)
        Flagged nodes.
    d : ndarray, shape (nd,)
        [m]
    phi : ndarray, shape (nphi,)
        [rad]

    Returns
    -------
    list of dict
        ``{"d": [lo, hi], "phi": [lo, hi]}`` in m and rad, ordered by ``d`` then ``phi``
        (:func:`cell_boxes`).
    """
    d_lo, d_hi = node_cells(d)
    p_lo, p_hi = node_cells(phi)
    return cell_boxes(mask, np.append(d_lo, d_hi[-1]), np.append(p_lo, p_hi[-1]))


def line_boxes(mask: NDArray[np.bool_], d: Array, phi0: float = 0.0) -> list[Box]:
    """Boxes of zero ``phi`` width at ``phi0`` for flagged distances of a line, ``mask (nd,)``."""
    d_lo, d_hi = node_cells(d)
    return [
        {"d": [float(d_lo[i0]), float(d_hi[i1])], "phi": [phi0, phi0]} for i0, i1 in _runs(mask)
    ]


def largest_boxes(found: list[Box], limit: int | None = None) -> list[Box]:
    """``found`` by decreasing area (m x rad), at most ``limit`` of them.

    Reports list the largest boxes first: they say most about where a condition fails.
    """
    ordered = sorted(found, key=lambda b: -(b["d"][1] - b["d"][0]) * (b["phi"][1] - b["phi"][0]))
    return ordered if limit is None else ordered[:limit]


def fraction(mask: NDArray[np.bool_], d: Array, phi: Array) -> float:
    """Area fraction of the grid's rectangle covered by the cells of the flagged nodes."""
    d_lo, d_hi = node_cells(d)
    p_lo, p_hi = node_cells(phi)
    area = np.outer(d_hi - d_lo, p_hi - p_lo)
    return float(area[mask].sum() / area.sum())


@dataclass(frozen=True)
class SectorCheck:
    """Where ``k <= bound`` on the grid and on the ``phi -> 0`` limit line.

    Attributes
    ----------
    bound : float
        The bound [1/s] (0 for the sector condition of (19)).
    k_min, k_max : float
        Extremes of ``k`` over the grid and the limit line [1/s] (``-inf`` if
        ``Omega_F(d, 0) != 0`` somewhere; NaN nodes ignored, NaN if all are).
    k_min_at, k_max_at : tuple of float
        ``(d, phi)`` [m, rad] where they are reached (first in grid order).
    flagged : ndarray of bool, shape (nd, nphi)
        ``k <= bound`` or ``k`` undefined (no rule fired).
    flagged_zero_line : ndarray of bool, shape (nd,)
        ``k(d, 0) <= bound`` or undefined.
    violations : list of dict
        Boxes of the flagged cells, plus zero-width boxes at ``phi = 0`` for flagged
        points of the limit line when the grid has no ``phi = 0`` node.
    fraction : float
        Area fraction of the flagged cells.
    """

    bound: float
    k_min: float
    k_max: float
    k_min_at: tuple[float, float]
    k_max_at: tuple[float, float]
    flagged: NDArray[np.bool_]
    flagged_zero_line: NDArray[np.bool_]
    violations: list[Box]
    fraction: float

    @property
    def holds_everywhere(self) -> bool:
        """True if no node and no point of the limit line is flagged."""
        return not (self.flagged.any() or self.flagged_zero_line.any())


def sector_check(surface: Surface, k: Array, slope: ZeroSlope, bound: float = 0.0) -> SectorCheck:
    """Measure ``k_min``, ``k_max`` and the set where ``k <= bound``.

    Parameters
    ----------
    surface : Surface
    k : ndarray, shape (nd, nphi)
        From :func:`fuzzytrack.analysis.surface.gain.gain_grid` [1/s].
    slope : ZeroSlope
        At ``surface.d``; gives the limit line ``k(d, 0)``.
    bound : float
        Flag ``k <= bound`` [1/s].
    """
    d, phi = surface.d, surface.phi
    flagged = ~(k > bound)
    flagged_line = ~(slope.k0 > bound)
    has_zero = bool((np.abs(phi) <= PHI_ZERO).any())
    violations = boxes(flagged, d, phi)
    if not has_zero and phi[0] < 0 < phi[-1]:
        violations += line_boxes(flagged_line, d)
    D, P = surface.mesh()
    values = np.concatenate([k.ravel(), slope.k0])
    where_d = np.concatenate([D.ravel(), d])
    where_phi = np.concatenate([P.ravel(), np.zeros(d.size)])
    defined = ~np.isnan(values)
    imin = int(np.argmin(np.where(defined, values, np.inf)))
    imax = int(np.argmax(np.where(defined, values, -np.inf)))
    if not defined.any():  # no rule fires anywhere: no extreme to report
        values = np.full_like(values, np.nan)
    return SectorCheck(
        bound=float(bound),
        k_min=float(values[imin]),
        k_max=float(values[imax]),
        k_min_at=(float(where_d[imin]), float(where_phi[imin])),
        k_max_at=(float(where_d[imax]), float(where_phi[imax])),
        flagged=flagged,
        flagged_zero_line=flagged_line,
        violations=violations,
        fraction=fraction(flagged, d, phi),
    )


# --- Lemma 1 ---------------------------------------------------------------------------


def _steps(term: Term, var: Variable) -> list[float]:
    """Points inside ``var``'s universe where ``term`` jumps (a step membership)."""
    p = term.params
    inside = [x for x in _step_points(term.shape, p) if var.lo < x < var.hi]
    return sorted(set(inside))


def _step_points(shape: str, p: tuple[float, ...]) -> list[float]:
    """Where a membership function of ``shape`` with parameters ``p`` is discontinuous."""
    if shape == "trimf":
        return [x for x, flat in ((p[0], p[0] == p[1]), (p[2], p[1] == p[2])) if flat]
    if shape == "trapmf":
        return [x for x, flat in ((p[0], p[0] == p[1]), (p[3], p[2] == p[3])) if flat]
    if shape in ("smf", "zmf"):
        return [(p[0] + p[1]) / 2.0] if p[0] >= p[1] else []
    if shape == "pimf":
        return _step_points("smf", p[:2]) + _step_points("zmf", p[2:])
    return []


def lemma1_structure(fis: FuzzySystem) -> dict[str, dict[str, Any]]:
    """Lemma 1's conditions 1-5 read off the system's definition.

    Condition 5's "denominator non-zero" part needs the grid
    (:func:`centroid_denominator`); here it checks the defuzzifier only.
    Lemma 1 is about Mamdani inference: for a Sugeno system conditions 3-5 do not
    hold (it has no implied sets, no aggregation and no centroid), and say so;
    condition 1 reads its input membership functions only.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The system.

    Returns
    -------
    dict
        ``{"1": {"holds": bool, "detail": str}, ..., "5": ...}``.
    """
    steps = [
        f"{var.name}.{t.name} jumps at {x:g}"
        for var in (*fis.inputs, *(() if isinstance(fis, Sugeno) else fis.outputs))
        for t in var.terms
        for x in _steps(t, var)
    ]
    n_or = sum(r.connective == "or" for r in fis.rules)
    sugeno = (
        f"Sugeno system ({fis.defuzz_method}): rule outputs are functions of the inputs, "
        "not sets; Lemma 1 covers Mamdani inference only"
        if isinstance(fis, Sugeno)
        else None
    )
    return {
        "1": {
            "holds": not steps,
            "detail": "membership functions continuous and bounded on their universes"
            if not steps
            else "discontinuous membership: " + "; ".join(steps),
        },
        "2": {
            "holds": fis.and_method in ("min", "prod") and n_or == 0,
            "detail": f"AND = {fis.and_method}"
            + (f"; {n_or} rules use OR, which Lemma 1 does not cover" if n_or else ""),
        },
        "3": {
            "holds": sugeno is None and fis.imp_method in ("min", "prod"),
            "detail": sugeno or f"Mamdani implication = {fis.imp_method}",
        },
        "4": {
            "holds": sugeno is None and fis.agg_method == "max",
            "detail": sugeno or f"aggregation = {fis.agg_method}",
        },
        "5": {
            "holds": fis.defuzz_method == "centroid",
            "detail": sugeno or f"defuzzification = {fis.defuzz_method}",
        },
    }


def centroid_denominator(surface: Surface) -> dict[str, Any]:
    """Lemma 1 condition 5 on the grid: the aggregated set's area is positive everywhere.

    Returns
    -------
    dict
        ``holds`` (bool), ``min_area`` (output unit) and where (``at``: d [m],
        phi [rad]), ``n_not_fired`` and up to 10 ``not_fired_at`` points.
    """
    D, P = surface.mesh()
    idx = np.unravel_index(int(np.argmin(surface.area)), surface.shape)
    dead = ~surface.fired | ~(surface.area > 0)
    return {
        "holds": not bool(dead.any()),
        "min_area": float(surface.area[idx]),
        "at": [float(D[idx]), float(P[idx])],
        "n_not_fired": int(dead.sum()),
        "not_fired_at": [
            [float(a), float(b)] for a, b in zip(D[dead][:10], P[dead][:10], strict=True)
        ],
    }


@dataclass(frozen=True)
class ContinuityCheck:
    """Numerical continuity check of the sampled map Omega_F.

    Attributes
    ----------
    lipschitz_d : float
        Largest ``|dOmega_F| / dd`` between neighbouring nodes [rad/s per m].
    lipschitz_phi : float
        Largest ``|dOmega_F| / dphi`` between neighbouring nodes [1/s].
    max_jump_d, max_jump_phi : float
        Largest ``|dOmega_F|`` between neighbours along each axis [rad/s].
    residual_jump : float
        Largest ``|dOmega_F|`` left after bisecting the steepest neighbour pairs
        down to width ``spacing * 2**-bisections`` [rad/s]; a jump discontinuity keeps
        its size, a Lipschitz map shrinks it with the width.
    discontinuities : list of list of float
        ``[d, phi, jump]`` where a jump survived the bisection (empty if continuous).
    wrap_jump : float
        ``max_d |Omega_F(d, pi) - Omega_F(d, -pi)|`` [rad/s]: ``phi`` is an angle and
        the map jumps there on the circle (not a neighbour pair of the grid).
    pairs_tested, bisections : int
    """

    lipschitz_d: float
    lipschitz_phi: float
    max_jump_d: float
    max_jump_phi: float
    residual_jump: float
    discontinuities: list[list[float]]
    wrap_jump: float
    pairs_tested: int
    bisections: int

    @property
    def holds(self) -> bool:
        """No jump discontinuity found between neighbouring nodes."""
        return not self.discontinuities


def _bisect(
    controller: TrackingController,
    a: Array,
    b: Array,
    wa: Array,
    wb: Array,
    steps: int,
) -> tuple[Array, Array, Array]:
    """Halve segments ``a -> b`` (points ``(n, 2)``), keeping the half with the larger jump."""
    for _ in range(steps):
        m = 0.5 * (a + b)
        wm, _, _ = evaluate_omega(controller, m[:, 0], m[:, 1])
        left = np.abs(wm - wa) >= np.abs(wb - wm)
        b = np.where(left[:, None], m, b)
        wb = np.where(left, wm, wb)
        a = np.where(left[:, None], a, m)
        wa = np.where(left, wa, wm)
    return a, b, np.abs(wb - wa)


def continuity(
    controller: TrackingController,
    surface: Surface,
    n_pairs: int = 32,
    bisections: int = 30,
) -> ContinuityCheck:
    """Lemma 1's conclusion, checked numerically on the sampled surface.

    The ``n_pairs`` neighbour pairs with the largest ``|dOmega_F|`` along each axis are
    bisected ``bisections`` times, following the half with the larger jump.  For a
    Lipschitz map the jump left shrinks to ``L * spacing * 2**-bisections``; a jump
    above ``1e-6`` of the output's range in rad/s after that is reported as a
    discontinuity.  Evidence, not proof: the pairs not bisected are only covered by
    the grid's Lipschitz estimate.
    """
    w, d, phi = surface.omega, surface.d, surface.phi
    D, P = surface.mesh()
    dw_d = np.abs(np.diff(w, axis=0))
    dw_p = np.abs(np.diff(w, axis=1))
    slope_d = dw_d / np.diff(d)[:, None]
    slope_p = dw_p / np.diff(phi)[None, :]
    pairs = []
    for jumps, axis in ((dw_d, 0), (dw_p, 1)):
        flat = np.nan_to_num(jumps, nan=-1.0).ravel()
        top = np.argsort(flat)[::-1][: min(n_pairs, flat.size)]
        top = top[flat[top] >= 0]
        i, j = np.unravel_index(top, jumps.shape)
        i2, j2 = (i + 1, j) if axis == 0 else (i, j + 1)
        pairs.append(
            (
                np.stack([D[i, j], P[i, j]], 1),
                np.stack([D[i2, j2], P[i2, j2]], 1),
                w[i, j],
                w[i2, j2],
            )
        )
    a, b, wa, wb = (np.concatenate(parts) for parts in zip(*pairs, strict=True))
    a, b, jump = _bisect(controller, a, b, wa, wb, bisections)
    found = jump > 1e-6 * controller.omega_span
    mid = 0.5 * (a + b)
    w_pi, _, _ = evaluate_omega(controller, d, np.full(d.size, math.pi))
    w_mpi, _, _ = evaluate_omega(controller, d, np.full(d.size, -math.pi))
    return ContinuityCheck(
        lipschitz_d=_largest(slope_d),
        lipschitz_phi=_largest(slope_p),
        max_jump_d=_largest(dw_d),
        max_jump_phi=_largest(dw_p),
        residual_jump=_largest(jump) if jump.size else 0.0,
        discontinuities=[
            [float(x), float(y), float(j)]
            for (x, y), j in zip(mid[found], jump[found], strict=True)
        ],
        wrap_jump=_largest(np.abs(w_pi - w_mpi)),
        pairs_tested=int(a.shape[0]),
        bisections=int(bisections),
    )


def _largest(x: Array) -> float:
    """The largest defined value of ``x``; NaN (without a warning) where none is defined.

    NaN marks where no rule fires, so an all-NaN array (no rule fires at phi = +-pi,
    say) has no largest jump: the result says so rather than numpy warning.
    """
    defined = x[~np.isnan(x)]
    return float(defined.max()) if defined.size else math.nan


def output_range(surface: Surface, controller: TrackingController) -> dict[str, Any]:
    """The largest ``|Omega_F|`` on the grid against the output's range.

    Returns
    -------
    dict
        ``max_abs_omega`` [rad/s] and where (``at``: d [m], phi [rad]),
        ``range_limit`` = the controller's ``omega_limit`` [rad/s] (from the steering
        output's :meth:`~fuzzytrack.controller.engine.Mamdani.output_bounds`: its range
        for a Mamdani system), and ``ratio`` of the two (a centroid never reaches the
        range's ends).
    """
    limit = controller.omega_limit
    mag = np.abs(surface.omega)
    idx = np.unravel_index(int(np.argmax(np.where(np.isnan(mag), -np.inf, mag))), surface.shape)
    D, P = surface.mesh()
    return {
        "max_abs_omega": float(mag[idx]),
        "at": [float(D[idx]), float(P[idx])],
        "range_limit": float(limit),
        "ratio": float(mag[idx] / limit),
    }
