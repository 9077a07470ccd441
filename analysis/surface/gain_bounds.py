"""The gain bounds of the proof: where the fuzzy controller's k meets them.

Two conditions, both from :mod:`fuzzytrack.proofs.callables` (derived there with sympy,
nothing re-derived here), compared with ``k(d, phi) = Omega_F / phi``
(:mod:`fuzzytrack.analysis.surface.gain`; ``k > 0`` steers towards the target under the sign
convention
of docs/design.md, the sign the paper's (19) misprints):

**Paper.**  The inequality before the end of the proof of Theorem 1,
``V-dot <= (nu_R/d - k_min + lambda nu_R/2) phi^2 + (nu_T/d)|phi| - lambda (nu_R - nu_T)``,
is negative for ``0 < |phi| < pi/2`` (the proof's stated range) iff
``k_min > k_min(d)`` = :func:`fuzzytrack.proofs.callables.paper_kmin` with ``phi_max = pi/2``.
The condition at a node is ``k(d, phi) > k_min(d)`` with ``|phi| < pi/2``; nodes
with ``|phi| >= pi/2`` are outside the proof's range and count as not meeting it.

**Corrected.**  For ``W = phi^2/2 + lambda/2 (d - d_s)^2`` with the velocity rule,
the worst-case ``dW/dt`` (disturbances at their bounds, box model by default) is
negative iff ``k(d, phi) > k_req(d, phi)`` =
:func:`fuzzytrack.proofs.callables.corrected_k_required`; at ``phi = 0`` the gain drops out
(``k_req = -inf`` outside the band ``|d - d_s| <= b nu_T / nu_R``, ``+inf`` inside).
With a fuzzy speed output the same threshold is taken with the controller's ``V``
at each node (:func:`corrected_required` with ``velocity``): the worst case is
``A(d, phi, V) - k phi^2`` for any ``V``, and the band is where ``A(d, 0, V(d, 0))
>= 0``, no longer ``b nu_T / nu_R`` (that closed form, and the level ``c_min`` built
on it, hold for the velocity rule only).  The corrected statement
(:mod:`fuzzytrack.proofs.corrected`) needs it on an annulus
``c_in <= W <= c_out`` with ``c_min < c_in < c_out < c_max``;
:func:`sampled_annulus` reports the annulus the grid supports.

``d = 0`` is excluded (``k_min(d)`` and (16) are singular there), and every result
is on grid nodes: evidence, not proof.

Both statements need Theorem 1's hypothesis ``nu_T < nu_R``.  For ``nu_T >= nu_R``
(accepted, :mod:`fuzzytrack.analysis.speeds`) they do not apply: no ``k_min`` makes the
proof's bound negative near ``phi = 0`` (``k_min(d) = +inf``), and at ``phi = 0``
the worst-case ``dW/dt`` is ``>= 0`` at every distance, so no annulus exists.  The
maps then say so (``applies`` false, with the ``reason``) and claim nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from fuzzytrack.analysis.any_speed import worst_vdot
from fuzzytrack.analysis.speeds import reason, target_not_slower
from fuzzytrack.analysis.surface.sector import Box, boxes, fraction
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.proofs import callables as pc
from numpy.typing import NDArray

Array = NDArray[np.float64]


def check_speeds(nu_R: float, nu_T: float, lam: float) -> None:
    """The parameters the gain bounds are defined for.

    ``nu_T >= nu_R`` is accepted (:mod:`fuzzytrack.analysis.speeds`): the conditions then say
    that they do not apply.

    Raises
    ------
    ConfigError
        ``nu_R <= 0``, ``nu_T < 0`` or ``lambda <= 0`` (the candidates need
        ``lambda > 0``), naming the argument.
    """
    for name, value in (("nu_R (--nu-r)", nu_R), ("nu_T (--nu-t)", nu_T), ("lambda", lam)):
        if not math.isfinite(value):
            raise ConfigError(f"{name} = {value} must be finite")
    if not nu_R > 0:
        raise ConfigError(f"nu_R (--nu-r) = {nu_R} must be positive")
    if nu_T < 0:
        raise ConfigError(f"nu_T (--nu-t) = {nu_T} must be non-negative")
    if not lam > 0:
        raise ConfigError(f"lambda (--lambda) = {lam} must be positive (V = phi^2/2 + lambda d)")


@dataclass(frozen=True)
class ConditionMap:
    """Where a gain condition ``k > k_required`` holds on the grid (``d > 0``).

    Attributes
    ----------
    name : str
        ``"paper"`` or ``"corrected"``.
    statement : str
        The condition in words.
    d, phi : ndarray, (nd,), (nphi,)
        The grid [m], [rad] (``d > 0``).
    required : ndarray, (nd, nphi)
        The required gain [1/s] (``+-inf`` where no gain matters or none suffices).
    holds : ndarray of bool, (nd, nphi)
    in_scope : ndarray of bool, (nd, nphi)
        Nodes the condition speaks about.
    reason : str or None
        Why the condition does not apply (``nu_T >= nu_R``), or None when it does.
    """

    name: str
    statement: str
    d: Array
    phi: Array
    required: Array
    holds: NDArray[np.bool_]
    in_scope: NDArray[np.bool_]
    reason: str | None = None

    @property
    def fraction(self) -> float:
        """Area fraction of the grid where the condition holds."""
        return fraction(self.holds, self.d, self.phi)

    @property
    def fraction_in_scope(self) -> float:
        """Area fraction of the in-scope part where it holds."""
        scope = fraction(self.in_scope, self.d, self.phi)
        return self.fraction / scope if scope > 0 else math.nan

    @property
    def failing(self) -> NDArray[np.bool_]:
        """In scope and not holding."""
        return self.in_scope & ~self.holds

    def failing_boxes(self) -> list[Box]:
        """Boxes (m, rad) of the failing in-scope cells
        (:func:`fuzzytrack.analysis.surface.sector.boxes`)."""
        return boxes(self.failing, self.d, self.phi)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: statement, whether it applies (and why not), fractions, failing boxes."""
        return {
            "statement": self.statement,
            "applies": self.reason is None,
            "reason": self.reason,
            "fraction": self.fraction,
            "fraction_in_scope": self.fraction_in_scope,
            "holds_everywhere": bool(self.holds.all()),
            "failing_boxes": self.failing_boxes(),
        }


def paper_required(d: Array, nu_R: float, nu_T: float, lam: float) -> Array:
    """The paper's required ``k_min(d)`` [1/s] on ``0 < |phi| < pi/2``, shape of ``d``.

    ``+inf`` when ``nu_T >= nu_R``: the bound's ``(nu_T/d)|phi| - lambda (nu_R - nu_T)``
    is then positive for small ``|phi| > 0`` whatever ``k_min`` is.
    """
    if target_not_slower(nu_R, nu_T):
        return np.full(np.shape(d), np.inf)
    return pc.paper_kmin(d, lam=lam, nu_R=nu_R, nu_T=nu_T, phi_max=math.pi / 2)


def _not_applicable(name: str, statement: str, k: Array, d: Array, phi: Array, why: str):
    """A condition that does not apply: in scope nowhere, holding nowhere, ``required = +inf``."""
    nowhere = np.zeros(k.shape, dtype=bool)
    return ConditionMap(name, statement, d, phi, np.full(k.shape, np.inf), nowhere, nowhere, why)


def paper_condition(
    k: Array,
    d: Array,
    phi: Array,
    nu_R: float,
    nu_T: float,
    lam: float,
    required: Array | None = None,
    speed_rule: bool = True,
) -> ConditionMap:
    """Where ``k(d, phi) > k_min(d)`` of the proof of Theorem 1, ``|phi| < pi/2``.

    Parameters
    ----------
    k : ndarray, (nd, nphi)
        The controller's gain on the grid [1/s]
        (:func:`fuzzytrack.analysis.surface.gain.gain_grid`).
    d : ndarray, (nd,)
        Distances [m], all > 0.
    phi : ndarray, (nphi,)
        Angles [rad].
    nu_R, nu_T : float
        Speeds [m/s]; for ``nu_T >= nu_R`` the condition does not apply (``reason``).
    lam : float
        lambda of ``V = phi^2/2 + lambda d`` [1/m], > 0.
    required : ndarray, (nd,), optional
        :func:`paper_required` at ``d`` if already computed.
    speed_rule : bool
        False for a fuzzy speed output: the statement then says that the proof's bound
        is built on the velocity rule at full speed, so the condition is the paper's
        hypothesis on ``k``, not a sufficient condition for this controller.

    Returns
    -------
    ConditionMap
    """
    check_speeds(nu_R, nu_T, lam)
    statement = (
        "k(d, phi) > k_min(d), the least k_min making the proof's bound "
        "(nu_R/d - k_min + lambda nu_R/2) phi^2 + (nu_T/d)|phi| - lambda (nu_R - nu_T) "
        "negative for 0 < |phi| < pi/2 (fuzzytrack.proofs.callables.paper_kmin); |phi| >= pi/2 is "
        "outside the proof's range and counts as failing in 'fraction'"
    )
    if not speed_rule:
        statement += (
            "; the proof's bound takes V at nu_R (the velocity rule, saturated): with a fuzzy "
            "speed output this is the paper's hypothesis on k, not a sufficient condition"
        )
    if target_not_slower(nu_R, nu_T):
        return _not_applicable("paper", statement, k, d, phi, reason(nu_R, nu_T))
    if required is None:
        required = paper_required(d, nu_R, nu_T, lam)
    required = np.broadcast_to(required[:, None], k.shape)
    in_scope = np.broadcast_to((np.abs(phi) < math.pi / 2)[None, :], k.shape)
    return ConditionMap(
        name="paper",
        statement=statement,
        d=d,
        phi=phi,
        required=np.array(required),
        holds=in_scope & (k > required),
        in_scope=np.array(in_scope),
    )


def corrected_required(
    d: Array,
    phi: Array,
    d_s: float,
    b: float,
    nu_R: float,
    nu_T: float,
    lam: float,
    disturbance: str = "box",
    velocity: Array | None = None,
) -> Array:
    """``k_req(d, phi)`` [1/s] of the corrected statement on the grid, ``(nd, nphi)``.

    Parameters
    ----------
    d : ndarray, (nd,)
        Distances [m], all > 0.
    phi : ndarray, (nphi,)
        Angles [rad].
    d_s, b : float
        Safe distance and velocity band [m].
    nu_R, nu_T : float
        Speeds [m/s].
    lam : float
        lambda of ``W`` [1/m^2], > 0.
    disturbance : {"box", "disc"}
    velocity : ndarray, (nd, nphi), optional
        The controller's ``V`` at the nodes [m/s] (a fuzzy speed output); None: the
        velocity rule (:func:`fuzzytrack.proofs.callables.corrected_k_required`).

    Returns
    -------
    ndarray, (nd, nphi)
        ``A / phi^2`` off ``phi = 0``; at ``phi = 0``, ``-inf`` where ``A < 0`` and
        ``+inf`` otherwise (``A``, the worst case at ``Omega = 0``; NaN ``V``: NaN).
    """
    D, P = np.meshgrid(d, phi, indexing="ij")
    if velocity is None:
        return pc.corrected_k_required(
            D, P, lam=lam, d_s=d_s, nu_R=nu_R, nu_T=nu_T, b=b, disturbance=disturbance
        )
    A = worst_vdot("corrected", disturbance, D, P, velocity, 0.0, lam_=lam, d_s_=d_s, nu_T_=nu_T)
    square = P**2
    with np.errstate(divide="ignore", invalid="ignore"):
        at_zero = np.where(A < 0.0, -np.inf, np.where(np.isnan(A), np.nan, np.inf))
        return np.where(square != 0.0, A / np.where(square != 0.0, square, 1.0), at_zero)


def corrected_condition(
    k: Array,
    d: Array,
    phi: Array,
    d_s: float,
    b: float,
    nu_R: float,
    nu_T: float,
    lam: float,
    disturbance: str = "box",
    required: Array | None = None,
    velocity: Array | None = None,
) -> ConditionMap:
    """Where ``k(d, phi) > k_req(d, phi)``: the worst-case ``dW/dt`` is negative there.

    Parameters are those of :func:`paper_condition`, plus the safe distance ``d_s``
    [m], the velocity band ``b`` [m] and the ``disturbance`` model (``"box"``: the
    paper's separate bounds on ``w_r`` and ``w_t``; ``"disc"``: the exact set of (7)).
    ``lambda`` weighs ``(d - d_s)^2`` here [1/m^2].  Nodes where ``k`` is undefined
    (no rule fired) fail.  ``required`` is :func:`corrected_required` on the grid if
    already computed.  ``velocity`` is the controller's ``V`` on the grid [m/s] for a
    fuzzy speed output (None: the velocity rule).  For ``nu_T >= nu_R`` the
    condition does not apply (``reason``).
    """
    check_speeds(nu_R, nu_T, lam)
    if velocity is None:
        law = (
            "with the velocity rule is negative; at phi = 0 it holds outside the band "
            "|d - d_s| <= b nu_T/nu_R whatever k is"
        )
    else:
        law = (
            "with the controller's fuzzy speed output V(d, phi) is negative; at phi = 0 "
            "it holds where lambda (d - d_s) V(d, 0) > lambda |d - d_s| nu_T, whatever k is"
        )
    statement = (
        "k(d, phi) > k_req(d, phi) (fuzzytrack.proofs.callables.corrected_k_required, "
        f"{disturbance} disturbance model): the worst-case dW/dt of "
        f"W = phi^2/2 + lambda/2 (d - d_s)^2 {law}"
    )
    if target_not_slower(nu_R, nu_T):
        return _not_applicable("corrected", statement, k, d, phi, reason(nu_R, nu_T))
    if required is None:
        required = corrected_required(d, phi, d_s, b, nu_R, nu_T, lam, disturbance, velocity)
    with np.errstate(invalid="ignore"):
        holds = (k > required) | ((required == -np.inf) & np.isfinite(k))
    return ConditionMap(
        name="corrected",
        statement=statement,
        d=d,
        phi=phi,
        required=required,
        holds=holds,
        in_scope=np.ones(k.shape, dtype=bool),
    )


def sampled_annulus(
    condition: ConditionMap,
    d_s: float,
    b: float,
    nu_R: float,
    nu_T: float,
    lam: float,
    speed_rule: bool = True,
) -> dict[str, Any]:
    """The annulus ``c_in <= W <= c_out`` of the corrected statement the grid supports.

    ``c_out = c_max`` (:func:`fuzzytrack.proofs.callables.corrected_levels`: the largest level
    whose sublevel set stays in ``d > 0`` and ``|phi| < pi``) and ``c_in`` is the
    largest ``W`` at a failing node below ``c_out`` (at least ``c_min``).  If
    ``c_in < c_out``, every node of the annulus meets the condition; on the grid this
    supports: solutions starting in ``W <= c_out`` end up in ``W <= c_in``, i.e.
    ``|phi| <= sqrt(2 c_in)`` and ``|d - d_s| <= sqrt(2 c_in / lambda)``.

    For ``nu_T >= nu_R`` no annulus exists (``found`` false, with the ``reason``).

    ``c_min = lambda (b nu_T / nu_R)^2 / 2`` is the closed form for the velocity rule;
    for a fuzzy speed output (``speed_rule`` false) it does not apply: ``c_min`` is
    None (``c_min_note`` says why) and ``c_in`` comes from the failing nodes alone
    (those on ``phi = 0`` inside the controller's band among them).

    Parameters
    ----------
    condition : ConditionMap
        The corrected condition on the grid.
    d_s, b : float
        Safe distance and velocity band [m].
    nu_R, nu_T : float
        Speeds [m/s].
    lam : float
        lambda [1/m^2], > 0.
    speed_rule : bool
        True when ``V`` is the velocity rule.

    Returns
    -------
    dict
        ``c_min``, ``c_max``, ``c_in``, ``c_out``, ``found`` (bool), the ultimate
        bounds ``phi_bound`` [rad] and ``d_bound`` [m] (None if not found), and
        ``reason`` (None, or why the statement does not apply); for a fuzzy speed
        output also ``c_min_note``.
    """
    c_min, c_max = pc.corrected_levels(lam=lam, d_s=d_s, nu_R=nu_R, nu_T=nu_T, b=b)
    note = {}
    if not speed_rule:
        c_min = None
        note = {
            "c_min_note": "lambda (b nu_T/nu_R)^2/2 holds for the velocity rule only; with a "
            "fuzzy speed output the band at phi = 0 is where the grid's nodes fail"
        }
    if target_not_slower(nu_R, nu_T):
        return {
            "c_min": c_min,
            "c_max": c_max,
            "c_in": None,
            "c_out": None,
            "found": False,
            "phi_bound": None,
            "d_bound": None,
            "reason": reason(nu_R, nu_T),
            **note,
        }
    D, P = np.meshgrid(condition.d, condition.phi, indexing="ij")
    W = pc.corrected_lyapunov(D, P, lam=lam, d_s=d_s)
    inside = condition.failing & (W < c_max)
    floor = 0.0 if c_min is None else c_min
    c_in = max(float(W[inside].max()) if inside.any() else floor, floor)
    found = c_in < c_max
    return {
        "c_min": c_min,
        "c_max": c_max,
        "c_in": c_in,
        "c_out": c_max,
        "found": bool(found),
        "phi_bound": math.sqrt(2 * c_in) if found else None,
        "d_bound": math.sqrt(2 * c_in / lam) if found else None,
        "reason": None,
        **note,
    }


def achieved_gain(k: Array, phi: Array, phi_max: float = math.pi / 2) -> Array:
    """``min over |phi| < phi_max`` of ``k(d, phi)`` per distance [1/s], shape ``(nd,)``.

    The controller's own ``k_min(d)``, to set against the required curves.
    """
    cols = np.abs(phi) < phi_max
    with np.errstate(invalid="ignore"):
        return np.min(np.where(np.isnan(k[:, cols]), -np.inf, k[:, cols]), axis=1)
