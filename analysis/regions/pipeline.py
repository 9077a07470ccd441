"""Where the closed loop provably converges: the region analysis as one library call.

:func:`find_region` runs, for the corrected candidate
``W = phi^2/2 + lambda/2 (d - d_s)^2`` (the actual fuzzy controller, its actual
linear velocity: the velocity rule or its fuzzy speed output, the worst target motion
with speed ``<= nu_T``) at one tier of
:mod:`fuzzytrack.analysis.regions.tiers`:

1. the exact-engine surface on the region grid and, above the sampled tier, its
   surrogate (:func:`region_surfaces`);
2. the lambda search and the choice of lambda (:func:`choose_lambda`);
3. the region at the tier, the certified tier refining around the optimised levels
   (:func:`corrected_region`): the ROA level ``c*``, the ultimate bound ``b*`` and
   the guaranteed bands on ``d`` and ``phi``;
4. the counterexamples to the paper's Theorem 1 (its ``V_L`` does not decrease);
5. the simulation check from inside and just outside the region (Euler loop (20));
6. the ISS-style gain curves against ``nu_T`` (fractions of the controller's top speed,
   ``nu_R`` for the velocity rule) and bounded measurement noise;
7. whether the wheel-speed limit can ever act (:func:`wheel_saturation`).

It returns a :class:`RegionAnalysis`: data only, no figures, files or text;
:meth:`RegionAnalysis.to_dict` is the document ``fuzzytrack region`` writes and
:meth:`RegionAnalysis.plot` (and its siblings) draw the figures.  The sweeps'
region task runs steps 1-3 with the same functions.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.regions import tiers as R
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import Certificate
from fuzzytrack.analysis.regions.enclosure import UnsupportedSystemError, check_controller
from fuzzytrack.analysis.regions.levels import Domain, Levels, default_domain, domain_bounds
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.regions.surrogate import (
    COARSE_D_SPACING,
    Surrogate,
    build_surrogate,
    region_grid,
    surrogate_unavailable,
)
from fuzzytrack.analysis.regions.worst_case import LambdaSearch
from fuzzytrack.analysis.surface.sampling import Surface, sample_surface
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.tracking import TrackingController

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "NOISE_SKIPPED",
    "NO_REGION",
    "SEARCHED",
    "STAGE_COSTS",
    "RegionAnalysis",
    "Stages",
    "WheelSaturation",
    "check_lambda",
    "check_region_sizes",
    "choose_lambda",
    "corrected_region",
    "find_region",
    "region_surfaces",
    "usable_tier",
    "wheel_saturation",
]

#: ``lambda_choice`` when the search picked lambda, and when no lambda gave a region.
SEARCHED = "smallest guaranteed distance band of the lambda search"
NO_REGION = "no lambda of the search gave a region; lambda = 1 shown"
#: What the noise gain curve says when the settings have no noise amplitudes.
NOISE_SKIPPED = "not computed with --quick (run without it)"


#: The expected cost of each stage of :func:`find_region` by tier (the seconds each took
#: for the paper's system on a 2-core machine, with the settings the report uses:
#: quick for the sampled and optimised tiers, full for the certified one; only their
#: ratios matter).  The fraction done that :class:`Stages` reports is the share of the
#: stages finished, an estimate.
STAGE_COSTS: dict[str, dict[str, float]] = {
    "sampled": {
        "derivation": 2.1, "surface": 0.2, "lambda_search": 0.5, "sampled": 0.2,
        "paper_claim": 0.2, "simulation": 2.2, "gain_curve": 0.1, "noise_gain_curve": 0.1,
    },
    "optimised": {
        "derivation": 2.1, "surface": 0.2, "surrogate": 0.2, "lambda_search": 0.6,
        "optimised": 1.1, "paper_claim": 0.7, "simulation": 2.2, "gain_curve": 0.1,
        "noise_gain_curve": 0.1,
    },
    "certified": {
        "derivation": 2.1, "surface": 1.6, "surrogate": 1.3, "lambda_search": 2.2,
        "optimised": 2.2, "certified": 3.9, "paper_claim": 5.4, "simulation": 4.4,
        "gain_curve": 4.6, "noise_gain_curve": 7.3,
    },
}  # fmt: skip


class Stages:
    """Progress messages and wall-clock laps of a multi-step computation.

    Parameters
    ----------
    progress : callable, optional
        ``progress(fraction, message)`` as each stage starts (and within a long one,
        :meth:`within`): the fraction is the expected share of the stages done
        (``costs``; NaN without them); None: quiet.
    costs : mapping of str to float, optional
        The expected cost of each stage, by the name its :meth:`lap` records (e.g. a
        row of :data:`STAGE_COSTS`).

    Attributes
    ----------
    timings : dict of str to float
        Seconds of each step so far, in order [s].
    started : float
        :func:`time.perf_counter` at the start [s].
    """

    def __init__(
        self,
        progress: Callable[[float, str], None] | None = None,
        costs: Mapping[str, float] | None = None,
    ) -> None:
        self.progress = progress
        self.costs = dict(costs or {})
        self._reached = 0.0
        self.timings: dict[str, float] = {}
        self.started = time.perf_counter()
        self._since = self.started

    def fraction(self, within: float = 0.0, stage: str | None = None) -> float:
        """The expected share of the work done: the stages lapped, and ``within`` of ``stage``.

        Parameters
        ----------
        within : float
            The fraction done of the stage under way, in [0, 1].
        stage : str, optional
            Its name (None: no stage under way counts).

        Returns
        -------
        float
            In [0, 1], never less than a fraction given before (work a stage repeats,
            such as a second branch and bound, does not set it back); NaN without
            ``costs``.
        """
        total = sum(self.costs.values())
        if total <= 0:
            return math.nan
        done = sum(self.costs.get(name, 0.0) for name in self.timings)
        if stage is not None and stage not in self.timings:
            done += within * self.costs.get(stage, 0.0)
        self._reached = max(self._reached, min(done / total, 1.0))
        return self._reached

    def say(self, message: str) -> None:
        """Report ``message`` (what starts now)."""
        if self.progress is not None:
            self.progress(self.fraction(), message)

    def within(self, stage: str, message: str) -> Callable[[float, str], None] | None:
        """The progress callback of the long work of ``stage`` (None when quiet).

        Parameters
        ----------
        stage : str
            The stage's name (as :meth:`lap` will record it).
        message : str
            What the stage does; the work's own message follows it.

        Returns
        -------
        callable or None
            ``progress(fraction, detail)`` with the fraction of the stage's work.
        """
        if self.progress is None:
            return None
        progress = self.progress

        def report(fraction: float, detail: str) -> None:
            share = 0.0 if math.isnan(fraction) else fraction
            progress(self.fraction(share, stage), f"{message}: {detail}")

        return report

    def lap(self, name: str) -> None:
        """Record the time since the last lap [s] as ``timings[name]``."""
        now = time.perf_counter()
        self.timings[name] = now - self._since
        self._since = now

    def elapsed(self) -> float:
        """Seconds since the start [s]."""
        return time.perf_counter() - self.started


def check_lambda(lam: float | None, name: str = "lambda") -> float | None:
    """``lam`` if it is None or a positive finite number.

    Parameters
    ----------
    lam : float or None
        [1/m^2]
    name : str
        How the message names it (``"--lambda"`` on the command line).

    Returns
    -------
    float or None
        ``lam`` unchanged.

    Raises
    ------
    ConfigError
        ``lam`` is zero, negative, infinite or NaN.
    """
    if lam is not None and not (math.isfinite(lam) and lam > 0):
        raise ConfigError(f"{name} must be a positive number, got {lam}")
    return lam


def _nodes(lo: float, hi: float, spacing: float) -> float:
    """Nodes of :func:`fuzzytrack.analysis.regions.surrogate.region_grid` over ``[lo, hi]``
    (inf if too many)."""
    steps = (hi - lo) / spacing - 1e-9
    return max(2, math.ceil(steps)) + 1 if math.isfinite(steps) else math.inf


def check_region_sizes(config: Config, settings: RegionSettings) -> None:
    """Refuse a configuration whose analysis would be over the limits of
    :mod:`fuzzytrack.analysis.limits`.

    The region grid's nodes along ``d`` follow the distance universe and ``d_s``
    (the grid's spacing up to ``2 d_s``, a coarser one beyond); the simulation
    check's robot-steps follow ``T``.  Cheap: checked before any work starts.

    Parameters
    ----------
    config : Config
    settings : RegionSettings

    Raises
    ------
    ConfigError
        Naming the configuration keys, the size and the limit.
    """
    from fuzzytrack.analysis.limits import check_grid_nodes, check_robot_steps

    params, domain = config.params, Domain(domain_bounds(config.controller))
    (d_lo, d_hi), spacing = domain.d, settings.grid
    split = min(max(2.0 * params.d_s, d_lo), d_hi)
    n_d = _nodes(d_lo, split, spacing[0]) + _nodes(split, d_hi, max(COARSE_D_SPACING, spacing[0]))
    n_phi = _nodes(*domain.phi, math.radians(spacing[1]))
    name = config.fis.inputs[config.controller.wiring.distance.index].name
    check_grid_nodes(
        n_d,
        n_phi,
        f"the region grid over d in [{d_lo:g}, {d_hi:g}] m (fuzzy.inputs.{name}.range, "
        f"tracking.d_s = {params.d_s:g} m) and phi",
        f"a smaller distance universe (fuzzy.inputs.{name}.range) in the configuration",
    )
    check_robot_steps(
        settings.sim_starts + max(2, settings.sim_starts // 3),
        settings.sim_duration,
        params.T,
        "the simulation check from inside and outside the region",
        "a larger tracking.T in the configuration",
    )


@dataclass(frozen=True)
class WheelSaturation:
    """Whether the wheel-speed limit can ever be active (the analysis ignores it).

    ``|V| <= nu_R`` and ``|Omega_F| <= K_omega * max |output universe|``, so the
    faster wheel turns at most ``(nu_R + Omega_max l / 2) / r_w``.

    Attributes
    ----------
    wheel_speed_bound : float
        That bound [rad/s].
    wheel_speed_max : float
        The wheels' limit [rad/s].
    never_saturates : bool
        ``wheel_speed_bound <= wheel_speed_max``: ignoring the limit is exact.
    """

    wheel_speed_bound: float
    wheel_speed_max: float
    never_saturates: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the three fields."""
        return {
            "wheel_speed_bound": self.wheel_speed_bound,
            "wheel_speed_max": self.wheel_speed_max,
            "never_saturates": self.never_saturates,
        }


def wheel_saturation(controller: TrackingController) -> WheelSaturation:
    """The bound on the wheel speeds of ``controller`` against its limit.

    ``|Omega_F|`` is bounded by the steering output's
    :meth:`~fuzzytrack.controller.engine.Mamdani.output_bounds` (its range for a
    Mamdani system; for a Sugeno system the range of its consequents).

    Parameters
    ----------
    controller : TrackingController

    Returns
    -------
    WheelSaturation
    """
    p = controller.params
    track = controller.wheel_params.l  # 0 for a bicycle, whose driven wheels share one speed
    bound = (controller.speed_limit + controller.omega_limit * track / 2.0) / p.r_w
    return WheelSaturation(bound, p.wheel_speed_max, bool(bound <= p.wheel_speed_max))


def usable_tier(controller: TrackingController, tier: str) -> str:
    """``tier``, or ``"sampled"`` for the optimised tier of a controller without a surrogate.

    For a caller that picks a tier for a first look (the report's ``--quick``)
    rather than a user who asked for one (:func:`find_region` refuses that).

    Parameters
    ----------
    controller : TrackingController
    tier : str
        One of :data:`fuzzytrack.analysis.regions.settings.TIERS`.

    Returns
    -------
    str
        The tier to run (its label says which it is).
    """
    if R.check_tier(tier) == "optimised" and surrogate_unavailable(controller) is not None:
        return "sampled"
    return tier


def region_surfaces(
    controller: TrackingController,
    domain: Domain,
    spacing: tuple[float, float],
    tier: str,
    stages: Stages | None = None,
) -> tuple[Surface, Surrogate | None]:
    """The exact-engine surface on the region grid and, above the sampled tier, its surrogate.

    Parameters
    ----------
    controller : TrackingController
    domain : Domain
    spacing : (float, float)
        Node spacing ``(d [m], phi [rad])`` (:attr:`RegionSettings.spacing`).
    tier : str
        One of :data:`fuzzytrack.analysis.regions.settings.TIERS`.
    stages : Stages, optional
        Progress and laps (``"surface"``, ``"surrogate"``).

    Returns
    -------
    surface : Surface
        :func:`fuzzytrack.analysis.surface.sampling.sample_surface` on
        :func:`fuzzytrack.analysis.regions.surrogate.region_grid`.
    surrogate : Surrogate or None
        :func:`fuzzytrack.analysis.regions.surrogate.build_surrogate`; None for ``"sampled"``,
        and for ``"certified"`` on a controller with a fuzzy speed output
        (:func:`fuzzytrack.analysis.regions.surrogate.surrogate_unavailable`).

    Raises
    ------
    ConfigError
        ``"optimised"`` on a controller with a fuzzy speed output.
    """
    stages = Stages() if stages is None else stages
    stages.say("sampling the fuzzy surface with the exact engine ...")
    surface = sample_surface(controller, *region_grid(controller, domain, spacing))
    stages.lap("surface")
    if R.check_tier(tier) == "sampled":
        return surface, None
    if tier == "certified" and surrogate_unavailable(controller) is not None:
        return surface, None
    stages.say("building the surrogate ...")
    surrogate = build_surrogate(controller, surface)
    stages.lap("surrogate")
    return surface, surrogate


def choose_lambda(
    lam: float | None, search: LambdaSearch | None, given: str = "given"
) -> tuple[float, str]:
    """The lambda of the region, and why.

    Parameters
    ----------
    lam : float or None
        A given lambda [1/m^2]; None: the one of ``search`` with the smallest band.
    search : LambdaSearch or None
        The tier's lambda search (needed when ``lam`` is None).
    given : str
        The reason given for a given ``lam``.

    Returns
    -------
    lam : float
        [1/m^2]; 1 when no lambda of the search gave a region.
    choice : str
        ``given``, :data:`SEARCHED` or :data:`NO_REGION`.
    """
    if lam is not None:
        return float(lam), given
    if search is None:
        raise ValueError("choose_lambda needs the lambda search when no lambda is given")
    if search.best_bound is not None:
        return search.best_bound, SEARCHED
    return 1.0, NO_REGION


def corrected_region(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    surface: Surface,
    surrogate: Surrogate | None,
    tier: str,
    *,
    seed: int = 0,
    min_width: tuple[float, float] = RegionSettings.full().min_width,
    stages: Stages | None = None,
) -> tuple[R.RegionResult, Certificate | None]:
    """The corrected candidate's region at ``tier``.

    ``"sampled"``: :func:`fuzzytrack.analysis.regions.tiers.sampled_region` on ``surface``;
    ``"optimised"``: :func:`fuzzytrack.analysis.regions.tiers.optimised_region` on
    ``surrogate``; ``"certified"``: the optimised levels, then
    :func:`fuzzytrack.analysis.regions.tiers.certified_region` refined around them (their
    ``b*`` and ``c*`` kept in ``details["optimised_hint"]``).  Without a surrogate (a
    fuzzy speed output) the certified tier refines around the sampled levels instead
    (``details["sampled_hint"]``, and ``details["surrogate"]`` says why).  For a
    bicycle the result carries :func:`fuzzytrack.analysis.regions.tiers.standstill_note`.

    Parameters
    ----------
    controller : TrackingController
    candidate : Candidate
        The corrected candidate with its lambda.
    domain : Domain
    surface : Surface
    surrogate : Surrogate or None
        Needed by the optimised tier.
    tier : str
    seed : int
        Seed of the optimised tier's multi-start search.
    min_width : (float, float)
        Smallest boxes of the certified tier ``(d [m], phi [rad])``.
    stages : Stages, optional
        Progress and laps (``"optimised"`` before the branch and bound).

    Returns
    -------
    result : RegionResult
    certificate : Certificate or None
        The branch and bound's boxes (certified tier only).
    """
    stages = Stages() if stages is None else stages
    result, cert = _tier_region(
        controller, candidate, domain, surface, surrogate, tier, seed, min_width, stages
    )
    note = R.standstill_note(controller)
    return (replace(result, note=note) if note else result), cert


def _tier_region(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    surface: Surface,
    surrogate: Surrogate | None,
    tier: str,
    seed: int,
    min_width: tuple[float, float],
    stages: Stages,
) -> tuple[R.RegionResult, Certificate | None]:
    """:func:`corrected_region` before the controller's note."""
    if R.check_tier(tier) == "sampled":
        return R.sampled_region(candidate, domain, surface), None
    if surrogate is None:
        reason = surrogate_unavailable(controller) or "the optimised tier needs a surrogate"
        if tier == "optimised":
            raise ConfigError(reason)
        return _certified_from_sampled(
            controller, candidate, domain, surface, reason, min_width, stages
        )
    stages.say(f"optimised levels at lambda = {candidate.lam:.4g} ...")
    optimised = R.optimised_region(controller, surrogate, candidate, domain, seed=seed)
    if tier == "optimised":
        return optimised, None
    stages.lap("optimised")
    stages.say("interval branch and bound (corrected candidate) ...")
    result, cert = R.certified_region(
        controller, candidate, domain, hint=optimised.levels, min_width=min_width,
        progress=stages.within(tier, "branch and bound (corrected W)"),
    )  # fmt: skip
    result.details["optimised_hint"] = {
        "ultimate_bound": optimised.levels.ultimate_bound,
        "roa_level": optimised.levels.roa_level,
    }
    return result, cert


def _certified_from_sampled(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    surface: Surface,
    reason: str,
    min_width: tuple[float, float],
    stages: Stages,
) -> tuple[R.RegionResult, Certificate]:
    """The certified tier refined around the sampled levels (no surrogate: ``reason``)."""
    sampled = R.sampled_region(candidate, domain, surface)
    stages.say("interval branch and bound (corrected candidate) ...")
    result, cert = R.certified_region(
        controller, candidate, domain, hint=sampled.levels, min_width=min_width,
        progress=stages.within("certified", "branch and bound (corrected W)"),
    )  # fmt: skip
    result.details["sampled_hint"] = {
        "ultimate_bound": sampled.levels.ultimate_bound,
        "roa_level": sampled.levels.roa_level,
    }
    result.details["surrogate"] = reason
    return result, cert


@dataclass(frozen=True)
class RegionAnalysis:
    """The region analysis of one configuration at one tier (:func:`find_region`).

    Attributes
    ----------
    config : Config
        The configuration analysed.
    settings : RegionSettings
        How finely (and for which disturbance set and seed).
    tier : str
        One of :data:`fuzzytrack.analysis.regions.settings.TIERS`.
    domain : Domain
        The analysed ``(d, phi)`` box.
    lam : float
        lambda of the corrected candidate [1/m^2].
    lambda_choice : str
        Why this lambda (given, :data:`SEARCHED` or :data:`NO_REGION`).
    candidate : Candidate
        The corrected candidate with ``lam``.
    surface : Surface
        The exact-engine surface on the region grid (for the maps).
    search : LambdaSearch
        The tier's lambda search.
    region : RegionResult
        ``c*``, ``b*``, the bands, the limiting points, the undecided boxes.
    certificate : Certificate or None
        The branch-and-bound boxes (certified tier only).
    paper_claim : dict
        :func:`fuzzytrack.analysis.regions.tiers.paper_counterexamples`.
    simulation : dict
        :func:`fuzzytrack.analysis.regions.tiers.simulation_check` (with the trajectories).
    gain_curve : dict
        :func:`fuzzytrack.analysis.regions.tiers.gain_curve` against ``nu_T``.
    noise_gain_curve : dict
        :func:`fuzzytrack.analysis.regions.tiers.noise_gain_curve`, or ``{"skipped": why}``.
    wheel_saturation : WheelSaturation
    timings : dict of str to float
        Seconds per step [s].
    elapsed_seconds : float
        Seconds of the whole analysis [s].
    """

    config: Config
    settings: RegionSettings
    tier: str
    domain: Domain
    lam: float
    lambda_choice: str
    candidate: Candidate
    surface: Surface
    search: LambdaSearch
    region: R.RegionResult
    certificate: Certificate | None
    paper_claim: dict
    simulation: dict
    gain_curve: dict
    noise_gain_curve: dict
    wheel_saturation: WheelSaturation
    timings: dict[str, float] = field(default_factory=dict)
    elapsed_seconds: float = 0.0

    @property
    def tier_label(self) -> str:
        """The tier's label (says whether it is a proof)."""
        return R.TIER_LABELS[self.tier]

    @property
    def is_proof(self) -> bool:
        """True only for the certified tier with a region that applies."""
        return self.region.is_proof

    @property
    def tag(self) -> str:
        """``region_<tier>``: the stem of the document's and the figures' file names."""
        return f"region_{self.tier}"

    def to_dict(self) -> dict[str, Any]:
        """The document of ``fuzzytrack region`` (JSON-ready; without the file names).

        Returns
        -------
        dict
            ``tier``, ``tier_label``, ``is_proof``, ``config_source``, ``params``, the
            speed flag, ``disturbance``, ``settings``, ``domain``, ``lambda``,
            ``lambda_choice``, ``roa_level``, ``ultimate_bound``, ``distance_band``,
            ``roa_band``, ``statement``, ``counterexamples``, ``undecided_boxes``,
            ``region``, ``paper_claim``, ``lambda_search``, ``simulation`` (without the
            trajectories), ``gain_curve``, ``noise_gain_curve``, ``wheel_saturation``,
            ``timings`` and ``elapsed_seconds``.  Non-finite numbers are the strings
            ``"inf"``, ``"-inf"``, ``"nan"``.
        """
        params = self.config.params
        region = self.region.as_dict()
        return to_jsonable(
            {
                "tier": self.tier,
                "tier_label": self.tier_label,
                "is_proof": self.is_proof,
                "config_source": self.config.source,
                "params": self.config.describe()["params"],
                speeds.FLAG: speeds.target_not_slower(params.nu_R, params.nu_T),
                "disturbance": self.settings.disturbance,
                "settings": self.settings.name,
                "domain": self.domain.as_dict(),
                "lambda": self.lam,
                "lambda_choice": self.lambda_choice,
                "roa_level": region["roa_level"],
                "ultimate_bound": region["ultimate_bound"],
                "distance_band": region["distance_band"],
                "roa_band": region["roa_band"],
                "statement": region["statement"],
                "counterexamples": self.paper_claim["counterexamples"],
                "undecided_boxes": region["undecided_boxes"],
                "region": region,
                "paper_claim": self.paper_claim,
                "lambda_search": self.search.as_dict(),
                "simulation": {k: v for k, v in self.simulation.items() if k != "trajectories"},
                "gain_curve": self.gain_curve,
                "noise_gain_curve": self.noise_gain_curve,
                "wheel_saturation": self.wheel_saturation,
                "timings": self.timings,
                "elapsed_seconds": self.elapsed_seconds,
            }
        )

    def plot(self) -> Figure:
        """The main figure: the corrected derivative's sign with the regions and the
        simulated trajectories (circle target).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from fuzzytrack.analysis.regions.figures import sign_map_figure

        D, P = self.surface.mesh()
        return sign_map_figure(
            self.surface.d,
            self.surface.phi,
            self.candidate.vdot(D, P, self.surface.omega, self.surface.velocity),
            self.candidate,
            self.domain,
            self.region.levels,
            f"Corrected W, lambda = {self.lam:.3g}, {self.settings.disturbance} disturbance "
            f"model: regions\n[{self.tier_label}]\ncolours: worst-case dW/dt on the "
            "exact-engine grid; trajectories: simulated, circle target at nu_T",
            sim=self.simulation,
        )

    def plot_paper(self) -> Figure:
        """The paper's ``dV_L/dt`` on the grid with its counterexamples to Theorem 1."""
        from fuzzytrack.analysis.regions.figures import sign_map_figure

        paper = Candidate("paper", R.PAPER_LAMBDA, self.config.params, self.settings.disturbance)
        D, P = self.surface.mesh()
        return sign_map_figure(
            self.surface.d,
            self.surface.phi,
            paper.vdot(D, P, self.surface.omega, self.surface.velocity),
            paper,
            self.domain,
            Levels(None, None, 0.0, 0.0),
            f"Paper's V_L = phi^2/2 + lambda d (lambda = {R.PAPER_LAMBDA:g}): counterexamples to "
            f"Theorem 1\n[{self.tier_label}]\ncolours: worst-case dV_L/dt on the exact-engine "
            "grid",
            points=self.paper_claim["counterexamples"],
        )

    def plot_lambda_search(self) -> Figure:
        """The guaranteed band and the region's area against lambda."""
        from fuzzytrack.analysis.regions.figures import lambda_search_figure

        return lambda_search_figure(self.search.as_dict(), f"Lambda search\n[{self.tier_label}]")

    def plot_levels(self) -> Figure | None:
        """``W`` along the simulated runs; None when the simulation was not run (no region)."""
        from fuzzytrack.analysis.regions.figures import level_traces_figure

        if not self.simulation.get("checked"):
            return None
        return level_traces_figure(
            self.simulation,
            self.candidate,
            self.region.levels,
            f"W along simulated runs (Euler loop (20), T = {self.config.params.T:g} s); region "
            f"[{self.tier_label}]",
        )

    def plot_gain_curve(self) -> Figure:
        """The guaranteed bands against the target speed ``nu_T`` (sampled tier)."""
        from fuzzytrack.analysis.regions.figures import gain_curve_figure

        nu_R = self.config.params.nu_R
        return gain_curve_figure(
            self.gain_curve,
            "ISS-style gain: guaranteed band vs target speed (best lambda per speed)\n"
            f"[{R.TIER_LABELS['sampled']}]",
            limit=(nu_R, f"nu_R = {nu_R:g} m/s"),
        )

    def plot_noise_curve(self) -> Figure | None:
        """The guaranteed bands against bounded relative noise; None when skipped."""
        from fuzzytrack.analysis.regions.figures import gain_curve_figure

        if "skipped" in self.noise_gain_curve:
            return None
        return gain_curve_figure(
            self.noise_gain_curve,
            "Guaranteed band vs bounded relative noise on d and phi (nu_T = "
            f"{self.config.params.nu_T:g} m/s)\n[{R.TIER_LABELS['sampled']}; rigorous in the "
            "noise at each node]",
            x="fraction",
            x_label="noise amplitude (fraction of the true d and |phi|, uniform)",
        )

    def plot_certificate(self) -> Figure | None:
        """The branch-and-bound boxes by status; None below the certified tier."""
        from fuzzytrack.analysis.regions.figures import certificate_figure

        if self.certificate is None:
            return None
        return certificate_figure(
            self.certificate,
            self.region.levels,
            f"Branch-and-bound boxes, corrected W, lambda = {self.lam:.3g}\n[{self.tier_label}]",
            sim=self.simulation,
        )


def find_region(
    config: Config,
    settings: RegionSettings | None = None,
    *,
    tier: str = "certified",
    lam: float | None = None,
    given: str = "given",
    progress: Callable[[float, str], None] | None = None,
) -> RegionAnalysis:
    """The region analysis of ``config`` at ``tier`` (see the module docstring).

    Parameters
    ----------
    config : Config
    settings : RegionSettings, optional
        Default :meth:`RegionSettings.full`.
    tier : str
        One of :data:`fuzzytrack.analysis.regions.settings.TIERS`.
    lam : float, optional
        lambda of the corrected candidate [1/m^2]; None: the search's smallest band.
        The search runs either way (its result is part of the analysis).
    given : str
        ``lambda_choice`` for a given ``lam``.
    progress : callable, optional
        ``progress(fraction, message)`` as each stage starts, and as the branch and bound
        of the certified tier advances: ``fraction`` estimates the share of the analysis
        done (:data:`STAGE_COSTS`); None: quiet.

    Returns
    -------
    RegionAnalysis

    Raises
    ------
    ConfigError
        An unknown tier, a ``lam`` that is not positive and finite, a configuration
        over the limits (:func:`check_region_sizes`).
        The optimised tier on a controller with a fuzzy speed output
        (:func:`fuzzytrack.analysis.regions.surrogate.surrogate_unavailable`).
    UnsupportedSystemError
        The certified tier on a fuzzy system the interval enclosure cannot bound.
    """
    settings = RegionSettings.full() if settings is None else settings
    R.check_tier(tier)
    check_lambda(lam)
    check_region_sizes(config, settings)
    stages = Stages(progress, STAGE_COSTS[tier])
    controller, params = config.controller, config.params
    if tier == "certified":
        check_controller(controller)
    if tier == "optimised" and surrogate_unavailable(controller) is not None:
        raise ConfigError(surrogate_unavailable(controller))
    domain = default_domain(controller)
    stages.say("deriving the Lyapunov derivatives (proofs) ...")
    base = Candidate("corrected", 1.0, params, settings.disturbance)
    base.vdot(np.array([params.d_s]), 0.1, 0.0)
    stages.lap("derivation")
    surface, surrogate = region_surfaces(controller, domain, settings.spacing, tier, stages)
    stages.say("searching lambda ...")
    lambdas = settings.lambda_values()
    search = R.search(tier, base, domain, surface, surrogate, lambdas)
    lam, choice = choose_lambda(lam, search, given)
    candidate = base.with_lam(lam)
    stages.lap("lambda_search")
    result, cert = corrected_region(
        controller, candidate, domain, surface, surrogate, tier,
        seed=settings.seed, min_width=settings.min_width, stages=stages,
    )  # fmt: skip
    stages.lap(tier)
    stages.say("counterexamples to the paper's Theorem 1 ...")
    paper = R.paper_counterexamples(
        controller, params, domain, tier, surface=surface, surrogate=surrogate,
        disturbance=settings.disturbance,
        certify_options={
            "min_width": settings.paper_min_width,
            "progress": stages.within("paper_claim", "branch and bound (paper's V_L)"),
        },
    )  # fmt: skip
    stages.lap("paper_claim")
    stages.say("simulating from inside and just outside the region ...")
    sim = R.simulation_check(
        controller, result, seed=settings.seed, n_starts=settings.sim_starts,
        duration=settings.sim_duration,
    )  # fmt: skip
    stages.lap("simulation")
    stages.say("gain curve against nu_T ...")
    targets = np.array([f * controller.speed_limit for f in settings.gain_fractions])
    curve = R.gain_curve(base, domain, surface, targets, lambdas)
    stages.lap("gain_curve")
    noise_curve: dict = {"skipped": NOISE_SKIPPED}
    if settings.noise_fractions:
        stages.say("gain curve against bounded measurement noise ...")
        try:
            check_controller(controller)
            noise_curve = R.noise_gain_curve(
                controller, base, domain, np.array(settings.noise_fractions)
            )
        except UnsupportedSystemError as exc:
            noise_curve = {"skipped": str(exc)}
    stages.lap("noise_gain_curve")
    return RegionAnalysis(
        config=config, settings=settings, tier=tier, domain=domain, lam=lam,
        lambda_choice=choice, candidate=candidate, surface=surface, search=search,
        region=result, certificate=cert, paper_claim=paper, simulation=sim, gain_curve=curve,
        noise_gain_curve=noise_curve, wheel_saturation=wheel_saturation(controller),
        timings=stages.timings, elapsed_seconds=stages.elapsed(),
    )  # fmt: skip
