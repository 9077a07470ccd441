"""Lyapunov-derivative maps: V-dot on a grid, worst case over the target's motion.

For each candidate the derivative along the correct error dynamics comes from
:mod:`fuzzytrack.proofs.callables` and is evaluated with the controller's actual commands:
``Omega = Omega_F(d, phi)`` from the sampled surface and ``V`` the controller's
(:meth:`~fuzzytrack.controller.tracking.TrackingController.velocity`: the velocity
rule ``nu_R sat((d - d_s)/b)``, or its fuzzy speed output), before wheel
saturation; the fraction of the grid where the wheel limit would be active is
reported beside the map.

* **paper**: ``V_L = phi^2/2 + lambda d`` with
  :func:`fuzzytrack.proofs.callables.paper_vdot`; it is affine in the target velocity
  ``(w_r, w_t)``, so its supremum over the box ``|w_r|, |w_t| <= nu_T`` (the
  disturbance terms at their bounds with the worst sign) is the largest of the
  four vertex values, and over the disc ``w_r^2 + w_t^2 <= nu_T^2`` it is the
  nominal value plus ``nu_T`` times the norm of the coefficients (both computed by
  :func:`worst_case` from calls of the callable).
* **corrected**: ``W = phi^2/2 + lambda/2 (d - d_s)^2`` with
  :func:`fuzzytrack.proofs.callables.corrected_vdot_worst` directly (the velocity
  rule), or its form for any ``V`` (:func:`fuzzytrack.analysis.any_speed.worst_vdot`)
  with a fuzzy speed output.

What a grid shows
-----------------
A node with ``V-dot >= 0`` is a fact (up to rounding): the candidate does not
decrease there for some admissible target motion.  A node with ``V-dot < 0``
says nothing about the rest of its cell.  :func:`cell_margin` estimates how much
``V-dot`` can vary over a node's cell, ``SAFETY`` times the local difference
quotients times the half-widths; nodes with ``V-dot + margin < 0`` are "robustly
negative", the others "undecided".  The margin is estimated from the same
samples, not bounded (a kink or a narrow feature between nodes can beat it), so
the map is evidence, not proof; certified regions need a rigorous bound (interval
arithmetic or a proven Lipschitz constant).  ``d = 0`` is excluded: (16) is
singular there.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from fuzzytrack.analysis.any_speed import worst_vdot
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.analysis.surface.sector import Box, boxes, fraction, node_cells
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.tracking import TrackingController, saturate_wheels
from fuzzytrack.proofs import callables as pc
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: Factor on the local difference quotients in :func:`cell_margin`.
SAFETY = 2.0
DISTURBANCE_MODELS = ("box", "disc")


def worst_case(
    vdot: Callable[[Array, Array], Array], nu_T: float, disturbance: str = "box"
) -> Array:
    """Supremum over the target's velocity of a V-dot affine in ``(w_r, w_t)``.

    Parameters
    ----------
    vdot : callable
        ``vdot(w_r, w_t) -> ndarray``, affine in its arguments [m/s].
    nu_T : float
        Target speed bound [m/s].
    disturbance : {"box", "disc"}
        ``|w_r|, |w_t| <= nu_T`` (max over the four vertices), or
        ``w_r^2 + w_t^2 <= nu_T^2`` (nominal + ``nu_T * |coefficients|``).
    """
    if disturbance == "box":
        vertices = [vdot(s * nu_T, t * nu_T) for s in (-1.0, 1.0) for t in (-1.0, 1.0)]
        return np.max(vertices, axis=0)
    if disturbance == "disc":
        nominal = vdot(0.0, 0.0)
        c_r = vdot(1.0, 0.0) - nominal
        c_t = vdot(0.0, 1.0) - nominal
        return nominal + nu_T * np.hypot(c_r, c_t)
    raise InputError(f"disturbance must be one of {DISTURBANCE_MODELS}, got {disturbance!r}")


def cell_margin(values: Array, d: Array, phi: Array) -> Array:
    """Estimated variation of ``values`` over each node's cell, ``(nd, nphi)``.

    ``SAFETY * (L_d * h_d + L_phi * h_phi)`` with ``L`` the larger of the two
    adjacent difference quotients along each axis and ``h`` the largest distance from
    the node to its cell's edge (:func:`fuzzytrack.analysis.surface.sector.node_cells`).
    """

    def local_slope(axis: int, x: Array) -> Array:
        q = np.abs(np.diff(values, axis=axis)) / np.expand_dims(np.diff(x), 1 - axis)
        pad = np.zeros_like(np.take(q, [0], axis=axis))
        before = np.concatenate([pad, q], axis=axis)
        after = np.concatenate([q, pad], axis=axis)
        return np.maximum(before, after)

    def half(x: Array) -> Array:
        lo, hi = node_cells(x)
        return np.maximum(x - lo, hi - x)

    L_d, L_phi = local_slope(0, d), local_slope(1, phi)
    return SAFETY * (L_d * half(d)[:, None] + L_phi * half(phi)[None, :])


@dataclass(frozen=True)
class VdotMap:
    """A worst-case Lyapunov-derivative map on a grid with ``d > 0``.

    Attributes
    ----------
    name : str
        ``"paper"`` or ``"corrected"``.
    candidate : str
        The candidate function.
    d, phi : ndarray, (nd,), (nphi,)
        Grid [m], [rad].
    vdot : ndarray, (nd, nphi)
        Worst-case derivative [rad^2/s].
    margin : ndarray, (nd, nphi)
        :func:`cell_margin` of ``vdot``.
    disturbance : str
    excluded_d0 : int
        Grid rows dropped at ``d = 0``.
    wheel_saturation : float
        Area fraction where the wheel limit would scale the commands.
    """

    name: str
    candidate: str
    d: Array
    phi: Array
    vdot: Array
    margin: Array
    disturbance: str
    excluded_d0: int
    wheel_saturation: float

    @property
    def nonnegative(self) -> NDArray[np.bool_]:
        """``V-dot >= 0`` (or undefined) at the node."""
        return ~(self.vdot < 0)

    @property
    def robust(self) -> NDArray[np.bool_]:
        """``V-dot + margin < 0``: negative beyond the cell's estimated variation."""
        return self.vdot + self.margin < 0

    def fractions(self) -> dict[str, float]:
        """Area fractions: negative, robustly negative, undecided, non-negative."""
        neg = ~self.nonnegative
        return {
            "negative": fraction(neg, self.d, self.phi),
            "robustly_negative": fraction(self.robust, self.d, self.phi),
            "undecided": fraction(neg & ~self.robust, self.d, self.phi),
            "nonnegative": fraction(self.nonnegative, self.d, self.phi),
        }

    def nonnegative_boxes(self) -> list[Box]:
        """Boxes (m, rad) of the cells whose node has ``V-dot >= 0``."""
        return boxes(self.nonnegative, self.d, self.phi)

    def statement(self) -> str:
        """What the grid does and does not show, with its spacing."""
        f = self.fractions()
        dd = float(np.max(np.diff(self.d)))
        dp = float(np.degrees(np.max(np.diff(self.phi))))
        excluded = " (d = 0 excluded: (16) is singular there)" if self.excluded_d0 else ""
        return (
            f"{self.candidate}: worst-case V-dot ({self.disturbance} disturbance model) sampled "
            f"at {self.vdot.size} nodes, d in [{self.d[0]:g}, {self.d[-1]:g}] m{excluded}, "
            f"spacing up to {dd:.3g} m x {dp:.3g} deg. V-dot >= 0 (or undefined) at nodes "
            f"covering {100 * f['nonnegative']:.1f}% of the area: there the candidate does not "
            f"decrease for some admissible target motion (a fact at those nodes). V-dot < 0 at "
            f"{100 * f['negative']:.1f}%, of which {100 * f['robustly_negative']:.1f}% beyond "
            f"the estimated variation over the cell ({SAFETY:g} x the local difference "
            f"quotients x the half-cell) and {100 * f['undecided']:.1f}% within it. The "
            "margin is estimated from the same samples, not bounded: a set where V-dot >= 0 "
            "narrower than the spacing can be missed, so negative nodes are evidence, not "
            "proof (the certified-regions analysis makes this rigorous)."
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: fractions, boxes where V-dot >= 0, the statement, the extremes."""
        finite = np.isfinite(self.vdot)
        return {
            "candidate": self.candidate,
            "disturbance": self.disturbance,
            "fractions": self.fractions(),
            "vdot_max": float(np.max(self.vdot[finite])) if finite.any() else None,
            "vdot_min": float(np.min(self.vdot[finite])) if finite.any() else None,
            "nonnegative_boxes": self.nonnegative_boxes(),
            "wheel_saturation_fraction": self.wheel_saturation,
            "statement": self.statement(),
        }


def _grid(surface: Surface) -> tuple[Array, Array, Array, int]:
    """``(d, phi, omega)`` restricted to ``d > 0``, and the number of rows dropped."""
    keep = surface.d > 0
    if keep.sum() < 2:
        raise InputError(
            f"the grid has {int(keep.sum())} distance node(s) with d > 0, at least 2 are "
            "needed: the error dynamics (16) are singular at d = 0"
        )
    return surface.d[keep], surface.phi, surface.omega[keep], int((~keep).sum())


def _saturation(controller: TrackingController, V: Array, omega: Array, d, phi) -> float:
    p = controller.wheel_params
    _, _, saturated = saturate_wheels(V, omega, p.r_w, p.l, p.wheel_speed_max)
    return fraction(saturated, d, phi)


def paper_vdot_map(
    surface: Surface,
    controller: TrackingController,
    lam: float,
    disturbance: str = "box",
) -> VdotMap:
    """Worst-case ``d/dt (phi^2/2 + lambda d)`` on the surface's grid (``d > 0``).

    Parameters
    ----------
    surface : Surface
        Omega_F sampled on the grid.
    controller : TrackingController
        Gives ``V`` (the velocity rule or its fuzzy speed output) and the target
        speed bound ``params.nu_T`` [m/s].
    lam : float
        lambda [1/m], > 0.
    disturbance : {"box", "disc"}
    """
    d, phi, omega, dropped = _grid(surface)
    D, P = np.meshgrid(d, phi, indexing="ij")
    V = controller.velocity(D, P)
    vdot = worst_case(
        lambda w_r, w_t: pc.paper_vdot(D, P, V, omega, w_r, w_t, lam=lam),
        controller.params.nu_T,
        disturbance,
    )
    return VdotMap(
        name="paper",
        candidate="V = phi^2/2 + lambda d (the paper's)",
        d=d,
        phi=phi,
        vdot=vdot,
        margin=cell_margin(vdot, d, phi),
        disturbance=disturbance,
        excluded_d0=dropped,
        wheel_saturation=_saturation(controller, V, omega, d, phi),
    )


def corrected_vdot_map(
    surface: Surface,
    controller: TrackingController,
    lam: float,
    disturbance: str = "box",
) -> VdotMap:
    """Worst-case ``dW/dt``, ``W = phi^2/2 + lambda/2 (d - d_s)^2``, on the grid (``d > 0``).

    Parameters are those of :func:`paper_vdot_map` (``lambda`` in 1/m^2 here); ``d_s``,
    ``nu_R``, ``nu_T`` and ``b`` come from ``controller.params``.
    """
    d, phi, omega, dropped = _grid(surface)
    D, P = np.meshgrid(d, phi, indexing="ij")
    p = controller.params
    V = controller.velocity(D, P)
    if controller.uses_speed_rule:
        vdot = pc.corrected_vdot_worst(
            D, P, omega, lam=lam, d_s=p.d_s, nu_R=p.nu_R, nu_T=p.nu_T, b=p.b,
            disturbance=disturbance,
        )  # fmt: skip
    else:
        vdot = worst_vdot(
            "corrected", disturbance, D, P, V, omega, lam_=lam, d_s_=p.d_s, nu_T_=p.nu_T
        )
    return VdotMap(
        name="corrected",
        candidate="W = phi^2/2 + lambda/2 (d - d_s)^2 (corrected)",
        d=d,
        phi=phi,
        vdot=vdot,
        margin=cell_margin(vdot, d, phi),
        disturbance=disturbance,
        excluded_d0=dropped,
        wheel_saturation=_saturation(controller, V, omega, d, phi),
    )
