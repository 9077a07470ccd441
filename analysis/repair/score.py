"""A controller's numbers for the repair: region, gain, wheel speeds and effort, at two tiers.

:class:`DesignScore` holds them.  Two tiers compute it with the region analysis's own
functions (:mod:`fuzzytrack.analysis.regions`):

* :func:`sampled_score`, the search's inner loop (evidence): the exact-engine surface on
  a coarse region grid (:class:`ScoreGrid`), the sampled lambda search
  (:func:`fuzzytrack.analysis.regions.tiers.sampled_lambda_search`, the grid cells'
  levels cached across designs) and the sampled levels of the chosen lambda; ``k_min``
  and the dead-zone share on the same grid's nodes off ``phi = 0``.
* :func:`certified_score` (proof): the minimal chain of
  :func:`fuzzytrack.analysis.regions.pipeline.find_region` at the certified tier (surface,
  surrogate, lambda search, optimised levels, interval branch and bound), without the
  paper's claim, the simulations and the gain curves; ``k_min`` and the exact dead-zone
  share of the gain check's grid (:func:`fuzzytrack.analysis.surface.pipeline.gain_surface`,
  :func:`fuzzytrack.analysis.surface.dead_zone.dead_zone`); and ``k >= k_lo`` proven by
  interval branch and bound outside the strip ``|phi| < phi_0``
  (:func:`fuzzytrack.analysis.regions.gain_certified.certify_gain`).

The lambda is the one of the objective: the smallest distance band (``"band"``,
``"effort"``) or the largest region (``"roa"``) of the tier's lambda search.

Constraints (each failure one sentence in :attr:`DesignScore.violations`):

* ``k(d, phi) = Omega_F / phi >= k_lo`` over the domain (no dead zone, (19) with margin):
  on the grid's nodes at both tiers, and at the certified tier also at every point outside
  the strip ``|phi| < phi_0`` (a counterexample or an undecided box is a violation);
* ``Omega_F(d, 0) = 0`` at every distance of the grid (to
  :data:`~fuzzytrack.analysis.surface.gain.OMEGA0_TOLERANCE` of the output's range,
  :func:`~fuzzytrack.analysis.surface.gain.offset_at_zero`): otherwise the law is not of
  the form ``k phi`` (19) and the region analysis does not apply (at the certified tier
  its surrogate refuses it, a :class:`~fuzzytrack.analysis.findings.ControllerFinding`
  that becomes the violation);
* the corrected gain condition ``k > k_req(d, phi)`` holds on an annulus
  ``{b* < W < c*}``: a region exists at the tier;
* the peak wheel speed ``(|V| + |Omega_F| l / 2) / r_w`` over the domain's grid stays
  within the wheel-speed limit (the analysis ignores saturation, so a limit that binds
  voids it).

Effort is the RMS of ``Omega_F`` over the domain [rad/s]: each grid node weighted by
the area of its cell, so the coarse part of the grid counts as much as its area.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from fuzzytrack.analysis.findings import ControllerFinding
from fuzzytrack.analysis.regions import tiers as R
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.gain_certified import GainCertificate, certify_gain
from fuzzytrack.analysis.regions.levels import Domain, default_domain
from fuzzytrack.analysis.regions.pipeline import corrected_region, region_surfaces
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.regions.surrogate import region_grid
from fuzzytrack.analysis.repair.space import rule_twins
from fuzzytrack.analysis.surface.dead_zone import dead_zone
from fuzzytrack.analysis.surface.gain import offset_at_zero
from fuzzytrack.analysis.surface.pipeline import DEFAULT_GRID, gain_surface
from fuzzytrack.analysis.surface.sampling import Surface, evaluate_omega, sample_surface
from fuzzytrack.analysis.surface.sector import fraction, node_cells, sector_check
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.tracking import TrackingController, peak_wheel_speed, velocity_rule
from numpy.typing import NDArray

__all__ = [
    "OBJECTIVES",
    "DesignScore",
    "ScoreGrid",
    "certified_score",
    "objective_lambda",
    "sampled_score",
    "score_grid",
    "surface_of",
    "with_gain_certificate",
    "zero_offset",
]

Array = NDArray[np.float64]

#: What the repair improves: the certified distance band, the region's area, the effort.
OBJECTIVES = ("band", "roa", "effort")


@dataclass(frozen=True)
class DesignScore:
    """One controller's numbers at one tier.

    Attributes
    ----------
    tier : str
        ``"sampled"`` (the search's inner loop) or ``"certified"``.
    band : float or None
        The distance error of the ultimate bound, max ``|d - d_s|`` [m]; None: no region.
    phi_band : float or None
        Max ``|phi|`` of the ultimate bound [rad].
    roa_area : float or None
        Area of the region of attraction ``{W < c*}`` in the domain [m rad].
    roa_band : float or None
        Max ``|d - d_s|`` of the region of attraction [m].
    lam : float or None
        lambda of the certificate [1/m^2].
    k_min : float
        Min of ``k(d, phi)`` over the domain's grid [1/s] (``-inf`` where a node has no
        output or ``Omega_F(d, 0) != 0``).
    dead_zone : float
        Share of the domain with ``k <= 0`` (0..1).
    effort : float
        RMS of ``Omega_F`` over the domain [rad/s] (module docstring).
    feasible : bool
        Every constraint holds.
    violations : tuple of str
        Which constraints fail, one sentence each.
    peak_wheel_speed : float
        Max of the faster wheel's speed over the grid [rad/s].
    k_certified : bool or None
        ``k >= k_lo`` is proven by interval branch and bound at every point of the domain
        outside the strip ``|phi| < k_strip`` (certified tier; None at the sampled tier).
    k_strip : float or None
        Half-width ``phi_0`` of the strip the certified gain check leaves out [rad]
        (None at the sampled tier).
    """

    tier: str
    band: float | None
    phi_band: float | None
    roa_area: float | None
    roa_band: float | None
    lam: float | None
    k_min: float
    dead_zone: float
    effort: float
    feasible: bool
    violations: tuple[str, ...]
    peak_wheel_speed: float = math.nan
    k_certified: bool | None = None
    k_strip: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every field (non-finite numbers as strings)."""
        return to_jsonable(
            {
                "tier": self.tier,
                "band": self.band,
                "phi_band": self.phi_band,
                "roa_area": self.roa_area,
                "roa_band": self.roa_band,
                "lambda": self.lam,
                "k_min": self.k_min,
                "dead_zone": self.dead_zone,
                "effort": self.effort,
                "peak_wheel_speed": self.peak_wheel_speed,
                "k_certified": self.k_certified,
                "k_strip": self.k_strip,
                "feasible": self.feasible,
                "violations": list(self.violations),
            }
        )


@dataclass(frozen=True)
class ScoreGrid:
    """The inner loop's fixed data: domain, coarse grid, lambdas and the cells' levels.

    Attributes
    ----------
    domain : Domain
    d, phi : ndarray
        The region grid's nodes [m], [rad].
    lambdas : tuple of float
        The lambda search's candidates [1/m^2].
    disturbance : str
    mirrored : bool
        ``phi`` is symmetric about 0 (exactly) and every design of the space has
        ``Omega_F(d, -phi) = -Omega_F(d, phi)``: the engine runs on ``phi >= 0`` only
        (:func:`surface_of`).
    cells : dict
        lambda -> the grid cells' level ranges (they depend on lambda and ``d_s`` only).
    """

    domain: Domain
    d: Array
    phi: Array
    lambdas: tuple[float, ...]
    disturbance: str
    mirrored: bool = False
    cells: dict = field(default_factory=dict)


def score_grid(config: Config, settings: RegionSettings | None = None) -> ScoreGrid:
    """The inner loop's grid over ``config``'s domain (default :meth:`RegionSettings.quick`).

    For a controller whose rule base is mirror-symmetric (:func:`rule_twins`, which the
    space keeps for every design) the ``phi`` nodes are made exactly symmetric about 0
    (they move by at most a rounding error) and the grid is :attr:`ScoreGrid.mirrored`
    once the surface is checked to be odd in ``phi``.

    Parameters
    ----------
    config : Config
        Its distance universe and ``d_s`` fix the domain, which no design changes.
    settings : RegionSettings, optional
        Grid spacing, lambdas and disturbance model.

    Returns
    -------
    ScoreGrid
    """
    settings = RegionSettings.quick() if settings is None else settings
    ctl = config.controller
    domain = default_domain(ctl)
    d, phi = region_grid(ctl, domain, settings.spacing)
    grid = ScoreGrid(domain, d, phi, settings.lambda_values(), settings.disturbance)
    if not (domain.full_circle and rule_twins(ctl) is not None):
        return grid
    positive = phi[phi > 0.0]
    phi = np.concatenate([-positive[::-1], [0.0], positive])
    mirrored = replace(grid, phi=phi, mirrored=True, cells={})
    full = sample_surface(ctl, d, phi)
    half = surface_of(ctl, mirrored)
    tol = 1e-9 * max(ctl.omega_span, 1.0)
    same = np.array_equal(np.isnan(full.omega), np.isnan(half.omega)) and bool(
        np.nanmax(np.abs(full.omega - half.omega), initial=0.0) <= tol
    )
    return mirrored if same else grid


def surface_of(controller: TrackingController, grid: ScoreGrid) -> Surface:
    """The exact-engine surface on the grid; for a mirrored grid from ``phi >= 0`` only.

    Parameters
    ----------
    controller : TrackingController
    grid : ScoreGrid

    Returns
    -------
    Surface
        On ``grid.d x grid.phi``; for :attr:`ScoreGrid.mirrored` the nodes ``phi < 0``
        are the images of ``phi > 0``: ``Omega_F`` negated, the rest (fired, area,
        a fuzzy speed) equal.
    """
    if not grid.mirrored:
        return sample_surface(controller, grid.d, grid.phi)
    zero = int(np.flatnonzero(grid.phi == 0.0)[0])
    half = sample_surface(controller, grid.d, grid.phi[zero:])

    def mirror(a: NDArray, negate: bool = False) -> NDArray:
        image = a[:, :0:-1]
        return np.concatenate([-image if negate else image, a], axis=1)

    velocity = None if half.velocity is None else mirror(half.velocity)
    return Surface(
        grid.d, grid.phi, mirror(half.omega, negate=True), mirror(half.fired),
        mirror(half.area), velocity,
    )  # fmt: skip


def objective_lambda(search, objective: str) -> float:
    """The lambda of the objective from a lambda search (1 when none gave a region).

    Parameters
    ----------
    search : LambdaSearch
    objective : str
        One of :data:`OBJECTIVES`.

    Returns
    -------
    float
        ``best_region`` for ``"roa"``, ``best_bound`` otherwise [1/m^2].
    """
    lam = search.best_region if objective == "roa" else search.best_bound
    return 1.0 if lam is None else float(lam)


def _gain_numbers(surface: Surface) -> tuple[float, float]:
    """``k_min`` [1/s] and the share of ``k <= 0`` on the nodes off ``phi = 0``."""
    off = np.abs(surface.phi) > 1e-12
    with np.errstate(invalid="ignore", divide="ignore"):
        k = surface.omega[:, off] / surface.phi[off]
    k = np.where(np.isnan(k), -np.inf, k)
    flagged = np.zeros(surface.shape, dtype=bool)
    flagged[:, off] = ~(k > 0)
    return float(np.min(k)), fraction(flagged, surface.d, surface.phi)


def zero_offset(controller: TrackingController, d: Array) -> float:
    """The largest ``|Omega_F(d, 0)|`` over ``d`` above the tolerance [rad/s], else 0.

    Parameters
    ----------
    controller : TrackingController
    d : ndarray, shape (nd,)
        Distances [m].

    Returns
    -------
    float
        0 where ``Omega_F(d, 0) = 0`` at every distance to ``OMEGA0_TOLERANCE`` of the
        output's range, the largest offset otherwise.
    """
    omega, fired, _ = evaluate_omega(controller, d, np.zeros_like(d))
    offset = np.where(fired & offset_at_zero(controller, omega), np.abs(omega), 0.0)
    return float(np.max(offset, initial=0.0))


def _wheel_and_effort(config: Config, surface: Surface) -> tuple[float, float]:
    """Peak wheel speed [rad/s] and RMS ``Omega_F`` [rad/s] over the surface's grid."""
    ctl, p = config.controller, config.params
    D, _ = surface.mesh()
    V = velocity_rule(D, p.d_s, p.nu_R, p.b) if surface.velocity is None else surface.velocity
    wp = ctl.wheel_params
    omega = np.where(np.isnan(surface.omega), 0.0, surface.omega)
    peak = float(np.nanmax(peak_wheel_speed(V, omega, wp.r_w, wp.l)))
    d_lo, d_hi = node_cells(surface.d)
    p_lo, p_hi = node_cells(surface.phi)
    area = np.outer(d_hi - d_lo, p_hi - p_lo)
    return peak, float(math.sqrt(np.sum(area * omega**2) / np.sum(area)))


def _violations(
    k_min: float,
    k_lo: float,
    share: float,
    region: bool,
    peak: float,
    limit: float,
    offset: float = 0.0,
) -> tuple[str, ...]:
    out = []
    if offset > 0.0:
        out.append(
            f"Omega_F(d, 0) != 0 (up to {offset:.3g} rad/s): the law is not of the form "
            "k phi and the region analysis does not apply"
        )
    if not k_min >= k_lo:
        out.append(
            f"k_min = {k_min:.3g} 1/s is below k_lo = {k_lo:g} 1/s"
            + (f" (k <= 0 on {100 * share:.3g} % of the domain)" if share > 0 else "")
        )
    if not region:
        out.append(
            "the corrected gain condition k > k_req holds on no annulus {b* < W < c*}: "
            "no region of attraction"
        )
    if not peak <= limit:
        out.append(
            f"the peak wheel speed {peak:.3g} rad/s over the domain exceeds the limit "
            f"{limit:g} rad/s: the limit binds, and the analysis (which ignores it) does "
            "not apply"
        )
    return tuple(out)


def _score(
    tier: str,
    result: R.RegionResult | None,
    k_min: float,
    share: float,
    peak: float,
    effort: float,
    k_lo: float,
    limit: float,
    roa_area: float | None = None,
    offset: float = 0.0,
) -> DesignScore:
    """The score of a region result (None: the analysis refused the controller)."""
    claimed = result is not None and result.claimed
    bands = result.bands() if claimed else {}
    if claimed and roa_area is None:
        roa_area = result.as_dict()["roa_area"]
    violations = _violations(k_min, k_lo, share, claimed, peak, limit, offset)
    return DesignScore(
        tier,
        bands["ultimate"]["distance_error"] if claimed else None,
        bands["ultimate"]["phi"][1] if claimed else None,
        roa_area if claimed else None,
        bands["region"]["distance_error"] if claimed else None,
        result.candidate.lam if claimed else None,
        k_min,
        share,
        effort,
        not violations,
        violations,
        peak,
    )


def sampled_score(
    config: Config, grid: ScoreGrid, objective: str, k_lo: float, limit: float
) -> DesignScore:
    """The inner loop's score of ``config`` (sampled tier: evidence).

    Parameters
    ----------
    config : Config
    grid : ScoreGrid
        From :func:`score_grid` on the original configuration (its cell levels are
        filled in as lambdas are met).
    objective : str
        One of :data:`OBJECTIVES` (which lambda is kept).
    k_lo : float
        Least gain ``k`` [1/s].
    limit : float
        Wheel-speed limit [rad/s].

    Returns
    -------
    DesignScore
        With ``tier = "sampled"``.
    """
    surface = surface_of(config.controller, grid)
    base = Candidate("corrected", 1.0, config.params, grid.disturbance)
    search = R.sampled_lambda_search(base, grid.domain, surface, grid.lambdas, grid.cells)
    lam = objective_lambda(search, objective)
    row = next((r for r in search.results if r.lam == lam), None)
    levels = (
        row.levels
        if row is not None
        else R.sampled_levels(base.with_lam(lam), grid.domain, surface)[0]
    )
    result = R.RegionResult("sampled", base.with_lam(lam), grid.domain, levels)
    k_min, share = _gain_numbers(surface)
    peak, effort = _wheel_and_effort(config, surface)
    area = row.roa_area if row is not None else None
    offset = zero_offset(config.controller, grid.d)
    return _score("sampled", result, k_min, share, peak, effort, k_lo, limit, area, offset)


def certified_score(
    config: Config,
    objective: str,
    k_lo: float,
    limit: float,
    settings: RegionSettings | None = None,
) -> DesignScore:
    """The certified score of ``config``: the region proven by interval branch and bound.

    Parameters
    ----------
    config : Config
    objective : str
        One of :data:`OBJECTIVES` (which lambda of the search is certified).
    k_lo : float
        Least gain ``k`` [1/s].
    limit : float
        Wheel-speed limit [rad/s].
    settings : RegionSettings, optional
        Grid, lambdas, boxes and seed of the region analysis (default
        :meth:`RegionSettings.full`, as ``find_region``).

    Returns
    -------
    DesignScore
        With ``tier = "certified"``; its band, region and lambda are those
        ``find_region(config, settings, tier="certified")`` reports for the band
        objective; ``k_certified`` from
        :func:`~fuzzytrack.analysis.regions.gain_certified.certify_gain` over the same
        domain (its default strip, widths and budget), whose failure is a violation.
    """
    settings = RegionSettings.full() if settings is None else settings
    ctl = config.controller
    domain = default_domain(ctl)
    base = Candidate("corrected", 1.0, config.params, settings.disturbance)
    refused = None
    try:
        surface, surrogate = region_surfaces(ctl, domain, settings.spacing, "certified")
        search = R.search("certified", base, domain, surface, surrogate, settings.lambda_values())
        lam = objective_lambda(search, objective)
        result, _ = corrected_region(
            ctl, base.with_lam(lam), domain, surface, surrogate, "certified",
            seed=settings.seed, min_width=settings.min_width,
        )  # fmt: skip
    except ControllerFinding as finding:  # no law k phi: no region, and the reason why
        surface = sample_surface(ctl, *region_grid(ctl, domain, settings.spacing))
        result, refused = None, f"the region analysis refuses the controller: {finding}"
    gains = gain_surface(ctl, DEFAULT_GRID)
    sector = sector_check(gains.surface, gains.k, gains.slope, 0.0)
    zone = dead_zone(ctl, gains.surface, sector.flagged, sector.violations, 0.0)
    peak, effort = _wheel_and_effort(config, surface)
    score = _score("certified", result, sector.k_min, zone.share, peak, effort, k_lo, limit)
    if refused is not None:
        score = replace(score, feasible=False, violations=(refused, *score.violations))
    return with_gain_certificate(score, certify_gain(ctl, k_lo, domain))


def with_gain_certificate(score: DesignScore, gain: GainCertificate) -> DesignScore:
    """``score`` with the certified gain check: its outcome, its strip, its violation.

    Parameters
    ----------
    score : DesignScore
    gain : GainCertificate
        From :func:`~fuzzytrack.analysis.regions.gain_certified.certify_gain` with the
        score's ``k_lo``.

    Returns
    -------
    DesignScore
        ``k_certified`` and ``k_strip`` set; where the check is not proven (a
        counterexample, or undecided boxes) its sentence is added to the violations
        and the design is infeasible.
    """
    failure = gain.failure()
    violations = score.violations + (() if failure is None else (failure,))
    return replace(
        score,
        feasible=not violations,
        violations=violations,
        k_certified=gain.proven,
        k_strip=gain.phi_0,
    )
