"""Where no rule fires: the uncovered part of the (d, phi) plane and the rules it lacks.

A Mamdani system whose rules leave part of its input space uncovered has no
output there (the engine returns NaN, Lemma 1 condition 5 fails): that is a
finding against the controller, not a failure of the analysis.  :func:`coverage`
finds it on a sampled surface (its ``fired`` mask), as boxes of grid cells, and
names what would cover it: at an unfired point every term of the distance input and
every term of the bearing input (:class:`~fuzzytrack.controller.roles.Wiring`; other
inputs are held at their values) with a non-zero membership there is known, and any
AND rule naming one of each would fire, so each such pair is an antecedent
combination the rule base lacks (:class:`MissingRule`).  Where one input has no
non-zero term at all, no rule can cover the point: the input's terms leave a gap
(``gaps``).

:func:`gain_finding` says why ``k = Omega_F / phi`` is not finite (no rule fires
somewhere, ``Omega_F(d, 0) != 0``) as a
:class:`~fuzzytrack.analysis.findings.ControllerFinding` naming the place in the plane.
Ranges are written in the inputs' own units and signs and, where they differ, in SI
(:func:`range_text`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from fuzzytrack.analysis.findings import ControllerFinding
from fuzzytrack.analysis.surface.gain import PHI_ZERO, ZeroSlope
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.analysis.surface.sector import Box, boxes, fraction, largest_boxes, line_boxes
from fuzzytrack.controller.roles import Signal, Wiring
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import NDArray

__all__ = [
    "Coverage",
    "MissingRule",
    "box_text",
    "coverage",
    "gain_finding",
    "range_text",
]

Array = NDArray[np.float64]

#: Boxes named in a message or a verdict; the rest are counted.
SHOWN_BOXES = 3


@dataclass(frozen=True)
class MissingRule:
    """An antecedent combination no rule covers, where it would be needed.

    Attributes
    ----------
    terms : dict of str to str
        Input name -> term name (the fuzzy system's own names).
    text : str
        ``"Distance is far and Angle is rb"``.
    nodes : int
        Unfired grid nodes where both terms are non-zero.
    """

    terms: dict[str, str]
    text: str
    nodes: int

    def as_dict(self) -> dict:
        """Plain data for JSON."""
        return {"terms": dict(self.terms), "text": self.text, "nodes": self.nodes}


@dataclass(frozen=True)
class Coverage:
    """Where no rule fires on a sampled surface.

    Attributes
    ----------
    boxes : list of dict
        ``{"d": [lo, hi], "phi": [lo, hi], "rules": [...]}`` [m, rad]: the cells of the
        unfired nodes, merged (:func:`fuzzytrack.analysis.surface.sector.boxes`), largest
        first, each with the texts of the antecedent combinations missing inside it.
    mask : ndarray of bool, shape (nd, nphi)
        True at the unfired nodes.
    fraction : float
        Area fraction of the grid's rectangle they cover.
    missing : list of MissingRule
        The antecedent combinations that would cover them, most nodes first.
    gaps : dict of str to list of dict
        Input name -> boxes where none of its terms is non-zero (no rule can cover them).
    resolution : (float, float)
        Largest grid spacing ``(d [m], phi [rad])``: the boxes' edges are within it.
    wiring : Wiring
        The controller's (its inputs' units, for :func:`box_text`).
    """

    boxes: list[Box]
    mask: NDArray[np.bool_]
    fraction: float
    missing: list[MissingRule]
    gaps: dict[str, list[Box]]
    resolution: tuple[float, float]
    wiring: Wiring = field(repr=False)

    @property
    def complete(self) -> bool:
        """Some rule fires at every node."""
        return not bool(self.mask.any())

    def where(self) -> str:
        """The largest boxes in words (SI and the system's units), and how many more."""
        shown = "; ".join(box_text(b, self.wiring) for b in self.boxes[:SHOWN_BOXES])
        more = len(self.boxes) - SHOWN_BOXES
        return shown + (f" and {more} smaller box(es)" if more > 0 else "")

    def as_dict(self) -> dict:
        """Plain data for JSON (no mask)."""
        return {
            "complete": self.complete,
            "n_unfired_nodes": int(self.mask.sum()),
            "fraction": self.fraction,
            "boxes": self.boxes,
            "missing_rules": [m.as_dict() for m in self.missing],
            "term_gaps": self.gaps,
            "resolution": list(self.resolution),
            "units": {"d": "m", "phi": "rad"},
        }


def range_text(name: str, lo: float, hi: float, si_unit: str, signal: Signal) -> str:
    """``"phi in [-180, -135] deg ([-3.142, -2.356] rad)"``: a range in words.

    Parameters
    ----------
    name : str
        The quantity (``"d"``, ``"phi"``).
    lo, hi : float
        The range in SI units.
    si_unit : str
        ``"m"`` or ``"rad"``.
    signal : Signal
        The fuzzy-system input that receives it (:class:`~fuzzytrack.controller.roles.Wiring`):
        the range is written in its unit and sign first, then in SI where they differ.

    Returns
    -------
    str
    """
    own = sorted(float(v) for v in signal.from_si([lo, hi]))
    si = f"[{lo:.4g}, {hi:.4g}] {si_unit}"
    if signal.unit == si_unit and own == [lo, hi]:
        return f"{name} in {si}"
    return f"{name} in [{own[0]:.4g}, {own[1]:.4g}] {signal.unit} ({si})"


def box_text(box: Box, wiring: Wiring) -> str:
    """``"d in [3.5, 20] m, phi in [-180, -135] deg ([-3.142, -2.356] rad)"``.

    Parameters
    ----------
    box : dict
        ``{"d": [lo, hi], "phi": [lo, hi]}`` [m, rad].
    wiring : Wiring
        The controller's (its distance and bearing inputs' units and signs).

    Returns
    -------
    str
    """
    return (
        f"{range_text('d', *box['d'], 'm', wiring.distance)}, "
        f"{range_text('phi', *box['phi'], 'rad', wiring.bearing)}"
    )


def _inputs(controller: TrackingController, d: Array, phi: Array):
    """The distance and bearing variables and their values at ``d`` [m], ``phi`` [rad]."""
    w = controller.wiring
    x = w.fis_inputs(np.ravel(d), np.ravel(phi))
    fis = controller.fis
    return (
        (fis.inputs[w.distance.index], x[:, w.distance.index]),
        (fis.inputs[w.bearing.index], x[:, w.bearing.index]),
    )


def _missing(controller: TrackingController, d: Array, phi: Array) -> list[MissingRule]:
    """The antecedent pairs non-zero at unfired points ``d`` [m], ``phi`` [rad] (n,),
    most points first."""
    (a, xa), (b, xb) = _inputs(controller, d, phi)
    on_d = np.stack([t.membership(xa) > 0 for t in a.terms], axis=1)
    on_p = np.stack([t.membership(xb) > 0 for t in b.terms], axis=1)
    counts = on_d.T.astype(np.int64) @ on_p.astype(np.int64)
    pairs = sorted(np.argwhere(counts > 0).tolist(), key=lambda ij: (-counts[ij[0], ij[1]], ij))
    return [
        MissingRule(
            {a.name: a.terms[i].name, b.name: b.terms[j].name},
            f"{a.name} is {a.terms[i].name} and {b.name} is {b.terms[j].name}",
            int(counts[i, j]),
        )
        for i, j in pairs
    ]


def _gaps(controller: TrackingController, surface: Surface, mask: NDArray[np.bool_]):
    """Input name -> boxes of unfired nodes where none of its terms is non-zero."""
    D, P = surface.mesh()
    gaps = {}
    for var, x in _inputs(controller, D, P):
        on = np.zeros(D.size, dtype=bool)
        for term in var.terms:
            on |= term.membership(x) > 0
        dead = mask & ~on.reshape(surface.shape)
        if dead.any():
            gaps[var.name] = largest_boxes(boxes(dead, surface.d, surface.phi))
    return gaps


def coverage(controller: TrackingController, surface: Surface) -> Coverage:
    """Where no rule fires on ``surface``, and the antecedents that would cover it.

    Parameters
    ----------
    controller : TrackingController
        The controller sampled (its fuzzy system's two inputs: distance, angle).
    surface : Surface
        ``Omega_F`` on a grid, with its ``fired`` mask.

    Returns
    -------
    Coverage
        Each box also lists, under ``"rules"``, the texts of the combinations missing
        inside it.
    """
    mask = ~surface.fired
    D, P = surface.mesh()
    found = []
    for box in largest_boxes(boxes(mask, surface.d, surface.phi)):
        inside = (
            mask
            & (D >= box["d"][0]) & (D <= box["d"][1])
            & (P >= box["phi"][0]) & (P <= box["phi"][1])
        )  # fmt: skip
        rules = [m.text for m in _missing(controller, D[inside], P[inside])]
        found.append(box | {"rules": rules})
    return Coverage(
        boxes=found,
        mask=mask,
        fraction=fraction(mask, surface.d, surface.phi),
        missing=_missing(controller, D[mask], P[mask]),
        gaps=_gaps(controller, surface, mask),
        resolution=(float(np.max(np.diff(surface.d))), float(np.max(np.diff(surface.phi)))),
        wiring=controller.wiring,
    )


def gain_finding(
    controller: TrackingController, surface: Surface, slope: ZeroSlope, k: Array
) -> ControllerFinding | None:
    """Why ``k = Omega_F / phi`` is not finite on a grid, and where; None if it is.

    Parameters
    ----------
    controller : TrackingController
    surface : Surface
        ``Omega_F`` on the grid ``d`` (nd,) [m] x ``phi`` (nphi,) [rad].
    slope : ZeroSlope
        The ``phi -> 0`` slopes at ``surface.d``.
    k : ndarray, shape (nd, nphi)
        :func:`fuzzytrack.analysis.surface.gain.gain_grid` of the two [1/s].

    Returns
    -------
    ControllerFinding or None
        Naming each cause found: no rule fires (the boxes, the antecedent combinations
        that would cover them), ``Omega_F(d, 0) != 0`` (the distances, the largest
        ``|Omega_F(d, 0)|``), or another non-finite value (where).
    """
    bad = ~np.isfinite(k)
    if not bad.any():
        return None
    causes, places = [], []
    found = coverage(controller, surface)
    if not found.complete:
        rules = "; ".join(f"'{m.text}'" for m in found.missing[:SHOWN_BOXES])
        causes.append(
            f"no rule fires at {found.where()}" + (f" (no rule covers {rules})" if rules else "")
        )
        places.append(found.where())
        bad &= surface.fired
    pole = np.isneginf(slope.k0)
    if pole.any():
        lines = line_boxes(pole, surface.d)
        where = "; ".join(
            range_text("d", *b["d"], "m", controller.wiring.distance) for b in lines[:SHOWN_BOXES]
        )
        causes.append(
            f"Omega_F(d, 0) != 0 (up to {float(np.max(np.abs(slope.omega0[pole]))):.3g} "
            f"rad/s) at phi = 0, {where}: the law is not of the form k phi there"
        )
        places.append(f"phi = 0, {where}")
        bad[pole, :] &= np.abs(surface.phi) > PHI_ZERO
    if bad.any():
        where = box_text(largest_boxes(boxes(bad, surface.d, surface.phi))[0], controller.wiring)
        causes.append(f"k is not finite at {where}")
        places.append(where)
    return ControllerFinding(
        "the fuzzy gain k = Omega_F / phi is not finite on the grid: " + "; and ".join(causes),
        "; ".join(places),
    )
