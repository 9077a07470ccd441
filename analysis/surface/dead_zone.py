"""The dead zone: where ``k = Omega_F / phi`` is 0 (or undefined), exactly from the rule base.

Where (19) fails the steering is zero: every rule that fires there concludes a term
centred on 0, so the aggregated set is symmetric about 0 and its centroid is exactly
0.  For piecewise-linear input terms that set is a union of *rule cells*: the
rectangles between consecutive breakpoints of the distance and bearing terms, on each
of which the same rules fire (a membership, or one minus it, is linear between two
breakpoints, so it is positive on the whole open cell or nowhere on it).
:func:`rule_cells` finds them and :func:`dead_zone` measures their share of the
analysis domain exactly, checked against the sampled set ``k <= 0`` at every grid
node inside a cell.  Where the rule base does not decide the set (other membership
shapes, a ``k`` bound other than 0, a set ``k <= 0`` that is not a union of cells)
the share is the sampled one, with its grid named.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.analysis.surface.sector import Box, cell_boxes, fraction
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.roles import Signal
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term, Variable
from numpy.typing import NDArray

__all__ = ["DeadZone", "RuleCells", "dead_zone", "rule_cells", "zero_centred"]

Array = NDArray[np.float64]

#: Operators under which a firing strength is positive exactly when the memberships say
#: so (every one for AND, one for OR), and the defuzzifiers that map a set symmetric
#: about 0 to 0.
_AND, _OR, _DEFUZZ = ("min", "prod"), ("max", "probor"), ("centroid", "bisector", "mom")
#: Steering kinds whose ``Omega`` is 0 exactly when the steering output is.
_KINDS = ("heading", "turn_rate")


@dataclass(frozen=True)
class RuleCells:
    """Rule cells of the ``(d, phi)`` domain and which of them are dead.

    Attributes
    ----------
    d_edges : ndarray, shape (n + 1,)
        Cell edges along ``d`` [m], increasing.
    phi_edges : ndarray, shape (m + 1,)
        Cell edges along ``phi`` [rad], increasing.
    dead : ndarray of bool, shape (n, m)
        ``Omega_F = 0`` (or no output) on the whole open cell.
    """

    d_edges: Array
    phi_edges: Array
    dead: NDArray[np.bool_]

    @property
    def share(self) -> float:
        """Area fraction of the domain covered by dead cells."""
        area = np.outer(np.diff(self.d_edges), np.diff(self.phi_edges))
        return float(area[self.dead].sum() / area.sum())

    def boxes(self) -> list[Box]:
        """The dead cells merged into non-overlapping boxes (m, rad)."""
        return cell_boxes(self.dead, self.d_edges, self.phi_edges)


def zero_centred(term: Term, var: Variable) -> bool:
    """Whether a clipped or scaled copy of ``term`` on ``var`` has its centroid at 0.

    Parameters
    ----------
    term : Term
        An output term.
    var : Variable
        Its output variable.

    Returns
    -------
    bool
        True for a piecewise-linear term symmetric about 0 whose support lies in the
        part of the universe symmetric about 0.
    """
    if not term.is_piecewise_linear:
        return False
    xs, ys = (np.asarray(v, dtype=float) for v in term.knots())
    reach = min(-var.lo, var.hi)
    return bool(
        np.array_equal(xs, -xs[::-1])
        and np.array_equal(ys, ys[::-1])
        and reach >= 0.0
        and xs[0] >= -reach
        and xs[-1] <= reach
    )


def _edges(var: Variable, signal: Signal, lo: float, hi: float) -> Array | None:
    """Breakpoints of ``var``'s terms in SI inside ``[lo, hi]``, with the ends; None if a
    term is not piecewise linear."""
    if not all(t.is_piecewise_linear for t in var.terms):
        return None
    knots = np.concatenate([np.asarray(t.knots()[0], dtype=float) for t in var.terms])
    si = signal.to_si(knots)
    return np.unique(np.concatenate([[lo, hi], si[(si > lo) & (si < hi)]]))


def _why_not(controller: TrackingController) -> str | None:
    """Why the rule base alone cannot decide the dead zone, or None."""
    fis, w = controller.fis, controller.wiring
    if not isinstance(fis, Mamdani):
        return "not a Mamdani system"
    if w.steer_kind not in _KINDS:
        return f"a {w.steer_kind.replace('_', ' ')} steering output"
    if fis.and_method not in _AND or fis.or_method not in _OR:
        return f"AND = {fis.and_method}, OR = {fis.or_method}"
    if fis.defuzz_method not in _DEFUZZ:
        return f"defuzzification = {fis.defuzz_method}"
    return None


def rule_cells(
    controller: TrackingController, d_range: tuple[float, float], phi_range: tuple[float, float]
) -> RuleCells | str:
    """The rule cells of ``d_range x phi_range`` and the dead ones, from the rule base.

    Parameters
    ----------
    controller : TrackingController
    d_range : (float, float)
        [m], inside the distance input's universe.
    phi_range : (float, float)
        [rad], inside the bearing input's universe.

    Returns
    -------
    RuleCells or str
        The cells, or why the rule base does not decide them (a sentence).
    """
    reason = _why_not(controller)
    if reason:
        return reason
    fis, w = controller.fis, controller.wiring
    d_edges = _edges(fis.inputs[w.distance.index], w.distance, *d_range)
    phi_edges = _edges(fis.inputs[w.bearing.index], w.bearing, *phi_range)
    if d_edges is None or phi_edges is None:
        return "an input term is not piecewise linear"
    D, P = np.meshgrid(
        0.5 * (d_edges[1:] + d_edges[:-1]), 0.5 * (phi_edges[1:] + phi_edges[:-1]), indexing="ij"
    )
    fires = fis.firing(w.fis_inputs(D.ravel(), P.ravel())) > 0
    out = fis.outputs[w.steer.index]
    codes = np.array([r.consequent[w.steer.index] for r in fis.rules])
    steers = codes != 0
    centred = np.array([c > 0 and zero_centred(out.terms[c - 1], out) for c in codes], dtype=bool)
    active = fires & steers
    silent = ~active.any(axis=1)
    default = fis.defaults[w.steer.index]
    if silent.any() and not (np.isnan(default) or default == 0.0):
        return f"no rule fires somewhere and the output's default is {default:g}"
    dead = ~(active & ~centred).any(axis=1)  # vacuous where nothing fires: no output
    return RuleCells(d_edges, phi_edges, dead.reshape(D.shape))


def _inside(x: Array, edges: Array) -> tuple[NDArray[np.bool_], NDArray[np.intp]]:
    """Nodes strictly inside a cell (not on an edge) and their cell index."""
    tol = 1e-9 * max(1.0, float(np.max(np.abs(edges))))
    on_edge = (np.abs(x[:, None] - edges[None, :]) <= tol).any(axis=1)
    cell = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2)
    return ~on_edge, cell


@dataclass(frozen=True)
class DeadZone:
    """The share of the domain where ``k <= 0`` or undefined: one number and its basis.

    Attributes
    ----------
    share : float
        Area fraction of ``domain`` (exact from the rule cells when ``exact``, else the
        sampled cells of ``grid``).
    exact : bool
    method : str
        How ``share`` was found, in words.
    domain : dict
        ``{"d": [lo, hi], "phi": [lo, hi]}`` [m, rad].
    boxes : list of dict
        The set as boxes (exact cells, or the grid's).
    grid : tuple of int
        ``(n_d, n_phi)`` of the sampled surface.
    grid_share : float
        The share of the flagged grid cells (each node's cell reaches halfway to its
        neighbours, so it overstates a set with edges on nodes): a different quantity
        from an exact ``share``.
    """

    share: float
    exact: bool
    method: str
    domain: dict[str, list[float]]
    boxes: list[Box]
    grid: tuple[int, int]
    grid_share: float

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready (the ``dead_zone`` block of the gain check's document).

        Returns
        -------
        dict
            The attributes.
        """
        return {
            "share": self.share,
            "exact": self.exact,
            "method": self.method,
            "domain": self.domain,
            "boxes": self.boxes,
            "grid": list(self.grid),
            "grid_share": self.grid_share,
        }


def dead_zone(
    controller: TrackingController,
    surface: Surface,
    flagged: NDArray[np.bool_],
    grid_boxes: list[Box],
    bound: float = 0.0,
) -> DeadZone:
    """The share of the sampled domain where ``k <= bound``: exact where the rule base decides it.

    Parameters
    ----------
    controller : TrackingController
    surface : Surface
        The sampled surface (its grid's rectangle is the domain).
    flagged : ndarray of bool, shape (nd, nphi)
        ``k <= bound`` or undefined at each node
        (:attr:`fuzzytrack.analysis.surface.sector.SectorCheck.flagged`).
    grid_boxes : list of dict
        The flagged grid cells as boxes (used when the share is the sampled one).
    bound : float
        The bound [1/s]; the rule base decides only ``bound = 0``.

    Returns
    -------
    DeadZone
    """
    d, phi = surface.d, surface.phi
    domain = {"d": [float(d[0]), float(d[-1])], "phi": [float(phi[0]), float(phi[-1])]}
    grid = (int(d.size), int(phi.size))
    grid_share = fraction(flagged, d, phi)
    cells = (
        rule_cells(controller, (d[0], d[-1]), (phi[0], phi[-1]))
        if bound == 0.0
        else f"the bound is k <= {bound:g}, not the set k = 0"
    )
    if isinstance(cells, RuleCells):
        in_d, i = _inside(d, cells.d_edges)
        in_p, j = _inside(phi, cells.phi_edges)
        inner = np.outer(in_d, in_p)
        expected = cells.dead[np.ix_(i, j)]
        mismatch = int((inner & (expected != flagged)).sum())
        if mismatch == 0:
            return DeadZone(
                cells.share,
                True,
                "exact: the union of rule cells where every rule that fires concludes a "
                f"term centred on 0 (checked at the {int(inner.sum())} nodes of the "
                f"{grid[0]} x {grid[1]} grid inside a cell)",
                domain,
                cells.boxes(),
                grid,
                grid_share,
            )
        cells = f"the sampled set differs from the rule cells at {mismatch} nodes"
    return DeadZone(
        grid_share,
        False,
        f"sampled: the cells of the flagged nodes of the {grid[0]} x {grid[1]} grid "
        f"(the rule base does not decide it: {cells})",
        domain,
        grid_boxes,
        grid,
        grid_share,
    )
