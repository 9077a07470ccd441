"""The gain check of ``fuzzytrack check-gains``: one function, one typed result.

:func:`check_gains` samples ``Omega_F`` on a grid and checks the hypotheses of the
paper's Theorem 1 with the functions of :mod:`fuzzytrack.analysis.surface`:

* (19): ``k = Omega_F / phi > 0`` (``k > 0`` steers towards the target under the
  convention of docs/design.md; the paper's (19) writes ``-k phi``), ``k_min``, ``k_max``
  and the boxes where ``k <= k_bound`` (:mod:`~fuzzytrack.analysis.surface.sector`,
  :mod:`~fuzzytrack.analysis.surface.gain`), and the share of the domain where
  ``k = 0``, exact from the rule base where it decides it
  (:mod:`~fuzzytrack.analysis.surface.dead_zone`); Remark 3's epsilon, the distance of
  the law from the best reference law ``k phi`` with a constant ``k``
  (:mod:`~fuzzytrack.analysis.surface.remark3`); the fitted smooth model of ``k`` and
  its spline fit error (a different quantity);
* Lemma 1: its conditions, the centroid denominator, continuity; ``|Omega_F|`` against
  the output range;
* the proof's gain bound ``k > k_min(d)`` and the corrected condition
  ``k > k_req(d, phi)`` with the annulus the grid supports
  (:mod:`~fuzzytrack.analysis.surface.gain_bounds`);
* worst-case V-dot maps of both candidates
  (:mod:`~fuzzytrack.analysis.surface.lyapunov_maps`);
* the rest point's poles and the Euler loop (20) at period ``T``
  (:mod:`~fuzzytrack.analysis.surface.local`).

It returns a :class:`GainCheck` (no figures, files or text):
:meth:`GainCheck.to_dict` is the JSON document of the command (without the file
paths the command adds) and :meth:`GainCheck.plot` the gain map.

Its stages are public, so that the sweeps compute a point with the same code:
:func:`gain_surface` (engine only: the surface, its ``phi -> 0`` slopes and ``k``)
and :func:`gain_conditions` (the gain bounds on a :class:`GainSurface`).

Concurrency (two cores): by default the engine stage runs in a forked child
(:class:`fuzzytrack.controller.background.Background`) while this process imports
sympy and builds the proofs' callables; later a child computes the gain bounds and
the V-dot maps while this process linearises at the rest point.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.limits import check_grid_nodes
from fuzzytrack.analysis.surface.sampling import Surface, default_grid, sample_surface
from fuzzytrack.controller.background import Background
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.errors import ConfigError, InputError
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import NDArray

if TYPE_CHECKING:  # imported at first use (scipy, python-control, sympy)
    from fuzzytrack.analysis.surface.dead_zone import DeadZone
    from fuzzytrack.analysis.surface.gain import FitResiduals, GainFit, ZeroSlope
    from fuzzytrack.analysis.surface.gain_bounds import ConditionMap
    from fuzzytrack.analysis.surface.local import Linearisation, SampledAnalysis
    from fuzzytrack.analysis.surface.lyapunov_maps import VdotMap
    from fuzzytrack.analysis.surface.remark3 import Remark3
    from fuzzytrack.analysis.surface.sector import ContinuityCheck, SectorCheck
    from matplotlib.figure import Figure

__all__ = [
    "CONVENTION",
    "DEFAULT_GRID",
    "DEFAULT_K_BOUND",
    "DEFAULT_LAMBDA",
    "STAGES",
    "FitCheck",
    "GainCheck",
    "GainConditions",
    "GainSurface",
    "Lemma1Check",
    "LocalCheck",
    "Timer",
    "check_gains",
    "check_grid",
    "gain_conditions",
    "gain_surface",
]

Array = NDArray[np.float64]

#: Nodes ``(n_d, n_phi)`` of the default grid: 0.1 m by 1 deg on the paper's ranges.
DEFAULT_GRID = (201, 361)
#: Default weight lambda of both Lyapunov candidates, the paper's V_L = phi^2/2 + lambda d
#: and the corrected W (the paper leaves it open; any lambda > 0 gives V_L's counterexamples).
DEFAULT_LAMBDA = 1.0
#: Default bound of the flagged set ``k <= k_bound`` [1/s] (0: where (19) fails).
DEFAULT_K_BOUND = 0.0

CONVENTION = (
    "k = Omega_F / phi [1/s]; k > 0 steers towards the target (stabilising) under "
    "the convention of docs/design.md (phi > 0: target on the left; Omega > 0: turn left). The "
    "paper's (19) writes Omega_F = -k phi with k > 0, which under (4) and (11) turns away "
    "from the target (see the proofs' verdict on (19))."
)

#: The stages a :data:`Timer` is given, in the order of the document.
STAGES = (
    "surface",
    "zero_slope",
    "sector",
    "continuity",
    "fit",
    "gain_bounds",
    "vdot_maps",
    "local",
)

#: Wraps one stage of :data:`STAGES` (called with its name), e.g. to time it; a stage
#: may be entered more than once (``"gain_bounds"``: the required gains, then the maps).
Timer = Callable[[str], AbstractContextManager[Any]]


def _untimed(name: str) -> AbstractContextManager[Any]:
    return nullcontext()


@dataclass(frozen=True)
class GainSurface:
    """The sampled control surface and its gain ``k = Omega_F / phi``.

    Attributes
    ----------
    surface : Surface
        ``Omega_F`` [rad/s] on the grid ``d`` (nd,) [m], ``phi`` (nphi,) [rad].
    slope : ZeroSlope
        The ``phi -> 0`` slopes ``k(d, 0)`` per distance (nd,) [1/s].
    k : ndarray, shape (nd, nphi)
        ``k(d, phi)`` [1/s] (:func:`fuzzytrack.analysis.surface.gain.gain_grid`).
    """

    surface: Surface
    slope: ZeroSlope
    k: Array


@dataclass(frozen=True)
class FitCheck:
    """The smooth model of ``k`` and its residuals on held-out nodes (the spline fit error).

    Not Remark 3's epsilon, whose reference law has a constant gain
    (:mod:`fuzzytrack.analysis.surface.remark3`).

    Attributes
    ----------
    fit : GainFit or None
        The fitted model (None when the grid is too small for one: ``note`` says why).
    residuals : FitResiduals or None
    note : str
        What the fit error is, or why there is no model.
    """

    fit: GainFit | None
    residuals: FitResiduals | None
    note: str

    def to_dict(self) -> dict[str, Any]:
        """The ``fit`` block of the document."""
        if self.fit is None or self.residuals is None:
            return {"model": None, "fit_error": None, "note": self.note}
        res = self.residuals
        return {
            "model": self.fit.model,
            "fit_error": res.omega_max,
            "fit_error_rms": res.omega_rms,
            "fit_error_at": list(res.at),
            "k_residual_max": res.k_max,
            "k_residual_rms": res.k_rms,
            "n_holdout": res.n_points,
            "note": self.note,
        }


@dataclass(frozen=True)
class Lemma1Check:
    """Lemma 1 on the grid: its structural conditions, the centroid, continuity.

    Attributes
    ----------
    conditions : dict
        :func:`fuzzytrack.analysis.surface.sector.lemma1_structure` (conditions 1-5).
    centroid_denominator : dict
        :func:`fuzzytrack.analysis.surface.sector.centroid_denominator`.
    continuity : ContinuityCheck
    """

    conditions: dict[str, dict[str, Any]]
    centroid_denominator: dict[str, Any]
    continuity: ContinuityCheck

    @property
    def holds(self) -> bool:
        """All conditions hold, some rule fires everywhere, and no jump was found."""
        return bool(
            all(c["holds"] for c in self.conditions.values())
            and self.centroid_denominator["holds"]
            and self.continuity.holds
        )

    def to_dict(self) -> dict[str, Any]:
        """The ``lemma1`` block of the document."""
        cont = self.continuity
        return {
            "conditions": self.conditions,
            "centroid_denominator": self.centroid_denominator,
            "continuity": {
                "holds": cont.holds,
                "lipschitz_d": cont.lipschitz_d,
                "lipschitz_phi": cont.lipschitz_phi,
                "max_jump_d": cont.max_jump_d,
                "max_jump_phi": cont.max_jump_phi,
                "residual_jump": cont.residual_jump,
                "discontinuities": cont.discontinuities,
                "pairs_tested": cont.pairs_tested,
                "bisections": cont.bisections,
                "wrap_jump": cont.wrap_jump,
            },
            "holds": self.holds,
        }


@dataclass(frozen=True)
class GainConditions:
    """The proof's gain bound and the corrected condition on the grid's ``d > 0`` part.

    Attributes
    ----------
    paper : ConditionMap
        ``k > k_min(d)`` of the proof of Theorem 1.
    corrected : ConditionMap
        ``k > k_req(d, phi)`` of the corrected candidate ``W``.
    annulus : dict
        :func:`fuzzytrack.analysis.surface.gain_bounds.sampled_annulus` of ``corrected``.
    paper_required_at_d_s : float
        ``k_min(d_s)`` [1/s] (``inf`` for ``nu_T >= nu_R``).
    """

    paper: ConditionMap
    corrected: ConditionMap
    annulus: dict[str, Any]
    paper_required_at_d_s: float


@dataclass(frozen=True)
class LocalCheck:
    """The rest point's linearisation and the sampled-time loop (20).

    Attributes
    ----------
    linearisation : Linearisation or None
        None when there is no rest point (``note`` says why).
    sampled : SampledAnalysis or None
    note : str or None
    """

    linearisation: Linearisation | None
    sampled: SampledAnalysis | None
    note: str | None

    def to_dict(self) -> dict[str, Any]:
        """The ``local`` block of the document."""
        from fuzzytrack.analysis.surface.local import local_document

        if self.linearisation is None or self.sampled is None:
            return {"verdict": "no rest point", "notes": [self.note]}
        return local_document(self.linearisation, self.sampled)


@dataclass(frozen=True)
class GainCheck:
    """Everything :func:`check_gains` found (sampled evidence, not proof).

    Attributes
    ----------
    config : Config
        The configuration checked (its ``params`` are the speeds used).
    lam : float
        lambda of both candidates.
    k_bound : float
        Bound of the flagged set ``k <= k_bound`` [1/s].
    disturbance : str
        Disturbance model of the corrected condition and the V-dot maps (``"box"``,
        ``"disc"``).
    gains : GainSurface
        ``Omega_F``, the ``phi -> 0`` slopes and ``k`` on the grid.
    sector : SectorCheck
        (19): ``k_min``, ``k_max``, the set ``k <= k_bound`` on the grid.
    dead_zone : DeadZone
        The share of the domain where ``k <= k_bound``: exact from the rule cells where
        they decide it, else the grid's (the document's ``sector_violation_fraction``).
    remark3 : Remark3 or None
        Remark 3's epsilon and the best constant gain (None when no node has an output
        at ``phi != 0``).
    fit : FitCheck
        The smooth model of ``k`` and its spline fit error.
    lemma1 : Lemma1Check
    output_range : dict
        :func:`fuzzytrack.analysis.surface.sector.output_range`.
    conditions : GainConditions
        The paper's and the corrected gain conditions and the annulus.
    vdot : dict of str to VdotMap
        Worst-case V-dot maps, ``"paper"`` (``V``) and ``"corrected"`` (``W``).
    local : LocalCheck
    """

    config: Config
    lam: float
    k_bound: float
    disturbance: str
    gains: GainSurface
    sector: SectorCheck
    dead_zone: DeadZone
    remark3: Remark3 | None
    fit: FitCheck
    lemma1: Lemma1Check
    output_range: dict[str, Any]
    conditions: GainConditions
    vdot: dict[str, VdotMap]
    local: LocalCheck

    @property
    def k_positive_everywhere(self) -> bool:
        """(19) holds at every node and on the ``phi -> 0`` line."""
        return bool((self.gains.k > 0).all() and (self.gains.slope.k0 > 0).all())

    def to_dict(self) -> dict[str, Any]:
        """The document of ``fuzzytrack check-gains`` (JSON-ready, without ``files``)."""
        from fuzzytrack.analysis.surface.sector import line_boxes

        p = self.config.params
        surface, slope = self.gains.surface, self.gains.slope
        sc, cond = self.sector, self.conditions
        keep = surface.d > 0
        return to_jsonable({
            "command": "check-gains",
            "config": self.config.source,
            "config_hash": self.config.hash(),
            speeds.FLAG: speeds.target_not_slower(p.nu_R, p.nu_T),
            "convention": CONVENTION,
            "units": {"d": "m", "phi": "rad", "k": "1/s", "omega": "rad/s"},
            "params": {
                "nu_R": p.nu_R, "nu_T": p.nu_T, "lambda": self.lam, "d_s": p.d_s, "b": p.b,
                "K_omega": p.K_omega, "T": p.T,
            },
            "grid": {
                "nd": int(surface.d.size),
                "nphi": int(surface.phi.size),
                "d": [float(surface.d[0]), float(surface.d[-1])],
                "phi": [float(surface.phi[0]), float(surface.phi[-1])],
                "excluded": (
                    f"{int((~keep).sum())} node row(s) at d = 0 excluded from the gain bounds "
                    "and V-dot maps: (16) is singular there" if (~keep).any() else "none"
                ),
            },
            "k_min": sc.k_min,
            "k_min_at": list(sc.k_min_at),
            "k_max": sc.k_max,
            "k_max_at": list(sc.k_max_at),
            "k_positive_everywhere": self.k_positive_everywhere,
            "k_bound": self.k_bound,
            "sector_violations": self.dead_zone.boxes,
            "sector_violation_fraction": self.dead_zone.share,
            "dead_zone": self.dead_zone.as_dict(),
            "k_zero_limit": {
                "k0_min": float(np.nanmin(slope.k0)),
                "k0_max": float(np.nanmax(slope.k0)),
                "k0_nonpositive_for_d_in": line_boxes(~(slope.k0 > 0), surface.d),
                "asymmetric_at_d": surface.d[slope.asymmetric].tolist(),
                "omega0_nonzero_at_d": surface.d[np.isneginf(slope.k0)].tolist(),
                "max_slope_error": float(np.nanmax(slope.error)),
            },
            "remark3": None if self.remark3 is None else self.remark3.as_dict(),
            "fit": self.fit.to_dict(),
            "lemma1": self.lemma1.to_dict(),
            "output_range": self.output_range,
            "paper_condition": cond.paper.as_dict() | {
                "k_min_required_at_d_s": float(cond.paper_required_at_d_s),
            },
            "corrected_condition": cond.corrected.as_dict() | {"annulus": cond.annulus},
            "lyapunov": {key: m.as_dict() for key, m in self.vdot.items()},
            "local": self.local.to_dict(),
        })  # fmt: skip

    def plot(self) -> Figure:
        """The gain map: ``k(d, phi)`` with the set ``k <= k_bound`` hatched and outlined.

        Returns
        -------
        matplotlib.figure.Figure
            One heat-map axes (``d`` [m] across, ``phi`` [deg] up) and its colour bar.
        """
        from fuzzytrack.analysis.figures import plain_text
        from fuzzytrack.analysis.surface.figures import gain_map_figure

        surface = self.gains.surface
        return gain_map_figure(
            surface.d, surface.phi, self.gains.k, self.sector.flagged, self.k_bound,
            rf"$k(d, \varphi) = \Omega_F/\varphi$ of '{plain_text(self.config.fis.name)}', "
            rf"$k \leq$ {self.k_bound:g} outlined",
            self.config.params.d_s, self.dead_zone.share,
        )  # fmt: skip


def check_grid(grid: tuple[int, int]) -> tuple[int, int]:
    """``grid`` as a pair ``(n_d, n_phi)`` of integers, each at least 2, within the limit.

    Parameters
    ----------
    grid : (int, int)
        Number of nodes along ``d`` and along ``phi`` (Python or numpy integers).

    Returns
    -------
    (int, int)
        ``(n_d, n_phi)`` as Python integers.

    Raises
    ------
    InputError
        Not two integers of at least 2.
    ConfigError
        More nodes than :data:`fuzzytrack.analysis.limits.MAX_GRID_NODES`.
    """
    if len(grid) != 2 or not all(isinstance(n, int | np.integer) for n in grid):
        raise InputError(f"grid {grid!r} must be two integers (n_d, n_phi)")
    nd, nphi = (int(n) for n in grid)
    if nd < 2 or nphi < 2:
        raise InputError(f"grid {nd} x {nphi}: n_d and n_phi must both be at least 2")
    check_grid_nodes(nd, nphi, f"grid {nd} x {nphi}", "fewer nodes along d or phi")
    return nd, nphi


def gain_surface(
    controller: TrackingController, grid: tuple[int, int], timer: Timer = _untimed
) -> GainSurface:
    """``Omega_F``, its ``phi -> 0`` slopes and ``k`` on the default grid of ``grid`` nodes.

    Parameters
    ----------
    controller : TrackingController
    grid : (int, int)
        Nodes along ``d`` (the distance input's range) and ``phi`` (``[-pi, pi]``).
    timer : Timer, optional
        Wraps the stages ``"surface"`` and ``"zero_slope"``.

    Returns
    -------
    GainSurface
        ``Omega_F`` [rad/s] on the grid, the slopes ``k(d, 0)`` [1/s] and
        ``k(d, phi)`` (nd, nphi) [1/s].
    """
    from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope

    d, phi = default_grid(controller, *check_grid(grid))
    with timer("surface"):
        surface = sample_surface(controller, d, phi)
    with timer("zero_slope"):
        slope = zero_slope(controller, surface.d)
    return GainSurface(surface, slope, gain_grid(surface, slope))


def _fit(gains: GainSurface) -> FitCheck:
    from fuzzytrack.analysis.surface.gain import fit_gain, fit_residuals

    try:
        fit = fit_gain(gains.surface, gains.k)
        res = fit_residuals(fit, gains.surface, gains.k)
    except InputError as exc:
        return FitCheck(None, None, str(exc))
    return FitCheck(
        fit,
        res,
        "spline fit error = max |Omega_F - k_fit phi| [rad/s] over the held-out nodes, "
        "k_fit a smooth model of k(d, phi) (not Remark 3's epsilon: see remark3)",
    )


def _engine_stage(
    config: Config, grid: tuple[int, int], k_bound: float, timer: Timer
) -> tuple[
    GainSurface, SectorCheck, DeadZone, Remark3 | None, Lemma1Check, dict[str, Any], FitCheck
]:
    """Everything that needs only the engine (the forked child's work)."""
    from fuzzytrack.analysis.surface import sector
    from fuzzytrack.analysis.surface.dead_zone import dead_zone

    ctl = config.controller
    gains = gain_surface(ctl, grid, timer)
    with timer("sector"):
        sc = sector.sector_check(gains.surface, gains.k, gains.slope, k_bound)
        zone = dead_zone(ctl, gains.surface, sc.flagged, sc.violations, k_bound)
    with timer("continuity"):
        cont = sector.continuity(ctl, gains.surface)
    lemma1 = Lemma1Check(
        sector.lemma1_structure(config.fis), sector.centroid_denominator(gains.surface), cont
    )
    output = sector.output_range(gains.surface, ctl)
    with timer("fit"):
        fit = _fit(gains)
        remark3 = _remark3(gains.surface)
    return gains, sc, zone, remark3, lemma1, output, fit


def _remark3(surface: Surface) -> Remark3 | None:
    from fuzzytrack.analysis.surface.remark3 import remark3_error

    try:
        return remark3_error(surface)
    except InputError:  # no output at phi != 0: no reference law to compare with
        return None


def _required(
    config: Config, grid: tuple[int, int], lam: float, disturbance: str
) -> tuple[Array, Array]:
    """The required gains on the grid's ``d > 0`` part (needs only the grid).

    This is where the sympy expressions behind :mod:`fuzzytrack.proofs.callables` are
    built, while the engine stage runs.  With a fuzzy speed output ``k_req`` needs the
    sampled ``V``: the second is None then (:func:`gain_conditions` computes it).
    """
    from fuzzytrack.analysis.surface import gain_bounds as gb

    p = config.params
    d, phi = default_grid(config.controller, *grid)
    dpos = d[d > 0]
    paper = gb.paper_required(dpos, p.nu_R, p.nu_T, lam)
    if not config.controller.uses_speed_rule:
        return paper, None
    return paper, gb.corrected_required(dpos, phi, p.d_s, p.b, p.nu_R, p.nu_T, lam, disturbance)


def gain_conditions(
    gains: GainSurface,
    config: Config,
    lam: float,
    disturbance: str = "box",
    required: tuple[Array, Array] | None = None,
) -> GainConditions:
    """The paper's gain bound, the corrected condition and its annulus on ``d > 0``.

    Parameters
    ----------
    gains : GainSurface
    config : Config
        ``nu_R``, ``nu_T`` [m/s], ``d_s``, ``b`` [m] from its parameters.
    lam : float
        lambda of the candidates, > 0.
    disturbance : {"box", "disc"}
        Disturbance model of the corrected condition.
    required : (ndarray (nd+,), ndarray (nd+, nphi) or None), optional
        ``k_min(d)`` and ``k_req(d, phi)`` [1/s] on the ``d > 0`` rows, if computed
        (``k_req`` with the controller's ``V``: the surface's fuzzy speed output, or
        the velocity rule).

    Returns
    -------
    GainConditions
        The paper's condition ``k > k_min(d)``, the corrected ``k > k_req(d, phi)``, the
        sampled annulus of the latter and ``k_min(d_s)`` [1/s].

    Raises
    ------
    ConfigError
        ``nu_R <= 0``, ``nu_T < 0`` or ``lambda <= 0``
        (:func:`fuzzytrack.analysis.surface.gain_bounds.check_speeds`).
    """
    from fuzzytrack.analysis.surface import gain_bounds as gb

    p = config.params
    gb.check_speeds(p.nu_R, p.nu_T, lam)
    paper_req, corrected_req = (None, None) if required is None else required
    surface = gains.surface
    keep = surface.d > 0
    d, phi, k = surface.d[keep], surface.phi, gains.k[keep]
    velocity = None if surface.velocity is None else surface.velocity[keep]
    paper = gb.paper_condition(k, d, phi, p.nu_R, p.nu_T, lam, paper_req, velocity is None)
    corrected = gb.corrected_condition(
        k, d, phi, p.d_s, p.b, p.nu_R, p.nu_T, lam, disturbance, corrected_req, velocity
    )
    return GainConditions(
        paper,
        corrected,
        gb.sampled_annulus(corrected, p.d_s, p.b, p.nu_R, p.nu_T, lam, velocity is None),
        float(gb.paper_required(np.array([p.d_s]), p.nu_R, p.nu_T, lam)[0]),
    )


def _bounds_and_maps(
    gains: GainSurface, config: Config, lam: float, disturbance: str, required, timer: Timer
) -> tuple[GainConditions, dict[str, VdotMap]]:
    from fuzzytrack.analysis.surface import lyapunov_maps as lm

    with timer("gain_bounds"):
        conditions = gain_conditions(gains, config, lam, disturbance, required)
    ctl = config.controller
    with timer("vdot_maps"):
        maps = {
            "paper": lm.paper_vdot_map(gains.surface, ctl, lam, disturbance),
            "corrected": lm.corrected_vdot_map(gains.surface, ctl, lam, disturbance),
        }
    return conditions, maps


def _local(controller: TrackingController, timer: Timer) -> LocalCheck:
    from fuzzytrack.analysis.surface.local import linearise, sampled_analysis

    with timer("local"):
        try:
            lin = linearise(controller)
        except InputError as exc:
            return LocalCheck(None, None, str(exc))
        return LocalCheck(lin, sampled_analysis(controller, lin), None)


def check_gains(
    config: Config,
    *,
    grid: tuple[int, int] = DEFAULT_GRID,
    k_bound: float = DEFAULT_K_BOUND,
    lam: float = DEFAULT_LAMBDA,
    disturbance: str = "box",
    overlap: bool = True,
    progress: Callable[[str], None] | None = None,
    timer: Timer | None = None,
) -> GainCheck:
    """Check the hypotheses of Theorem 1 on the sampled control surface of ``config``.

    Parameters
    ----------
    config : Config
        The controller; its parameters give ``nu_R``, ``nu_T`` [m/s], ``d_s``, ``b`` [m],
        ``K_omega`` and ``T`` [s]. ``nu_T >= nu_R`` is accepted: the gain conditions
        then say that they do not apply (:mod:`fuzzytrack.analysis.speeds`).
    grid : (int, int)
        Nodes ``(n_d, n_phi)`` along ``d`` (the distance input's range) and ``phi``
        (``[-pi, pi]``), each at least 2; ``d = 0`` is dropped where (16) is used.
    k_bound : float
        Report the set where ``k <= k_bound`` [1/s] (0: where (19) fails).
    lam : float
        lambda of ``V = phi^2/2 + lambda d`` [1/m] and
        ``W = phi^2/2 + lambda/2 (d - d_s)^2`` [1/m^2], > 0.
    disturbance : {"box", "disc"}
        Disturbance model of the corrected condition and the V-dot maps.
    overlap : bool
        Run stages in forked children on the second core (same results).
    progress : callable, optional
        Called with a line of text as the main stages start.
    timer : Timer, optional
        Wraps each of :data:`STAGES` run in this process (``overlap=False``: all of them).

    Returns
    -------
    GainCheck

    Raises
    ------
    InputError
        A grid of fewer than 2 nodes along an axis.
    ConfigError
        Too many nodes, a non-finite ``k_bound``, ``nu_R <= 0``, ``nu_T < 0`` or
        ``lambda <= 0``.
    """
    grid = check_grid(grid)
    if not math.isfinite(k_bound):
        raise ConfigError(f"k_bound = {k_bound} must be finite")
    say = progress or (lambda message: None)
    timed = timer or _untimed
    run = Background if overlap else _Inline
    engine = run(_engine_stage, config, grid, k_bound, timed)
    bounds = None
    try:
        from fuzzytrack.analysis.surface.gain_bounds import check_speeds

        p = config.params
        check_speeds(p.nu_R, p.nu_T, lam)
        say(f"sampling Omega_F on {grid[0]} x {grid[1]} nodes; building the proofs' callables")
        with timed("gain_bounds"):
            required = _required(config, grid, lam, disturbance)
        gains, sc, zone, remark3, lemma1, output, fit = engine.result()
        say("gain bounds and V-dot maps; rest point and the Euler loop (python-control)")
        bounds = run(_bounds_and_maps, gains, config, lam, disturbance, required, timed)
        local = _local(config.controller, timed)
        conditions, maps = bounds.result()
    except BaseException:
        engine.cancel()
        if bounds is not None:
            bounds.cancel()
        raise
    return GainCheck(
        config, lam, k_bound, disturbance, gains, sc, zone, remark3, fit, lemma1, output,
        conditions, maps, local,
    )  # fmt: skip


class _Inline:
    """:class:`~fuzzytrack.controller.background.Background`'s interface, computed in this
    process when the result is asked for."""

    def __init__(self, fn: Callable[..., Any], *args: Any) -> None:
        self._work = (fn, args)

    def result(self) -> Any:
        fn, args = self._work
        return fn(*args)

    def cancel(self) -> None:
        """Nothing to stop."""
