"""The sampled-data certificate against the sampling period: band, region, largest ``T``.

For one candidate (the lambda the region analysis chose), one domain and one model of
the target's motion, :func:`sampled_point` runs :func:`certify_sampled` (the Euler loop
(20) with the wheel limit) at one period and :func:`sampled_sweep` at a list of periods
(:data:`DEFAULT_PERIODS` and the configuration's own ``T``), beside the continuous-time
certificate of the same candidate at the same box widths (the limit ``T -> 0``).  The
largest certifiable period is then bracketed by bisection on ``log T`` between the
largest certified period of the list and the next one that is not, until the bracket's
ratio is at most ``1 + tolerance``; when no period of the list is certified, periods of
a quarter of the last are tried first, down to :data:`DOWNWARD_LIMIT` times below the
list's smallest.  Whether a period is certified need not be monotone in ``T``: the
result is a certified period with an uncertified one within the tolerance above it,
not a proof that no larger period is certifiable.

The cost is set by :class:`SampledSettings`: the box widths, the sectors covering the
disc of target displacements and a budget of box evaluations per period (a period whose
branch and bound exhausts it is *undecided*, never certified).  Measured on the default
configuration (disc model, 2 shared cores): :meth:`SampledSettings.quick` 0.6-1 s per
period and the sweep 8-12 s; :meth:`SampledSettings.full` 2-6 s per period and the
sweep 30-35 s (up to about a minute while other work shares the cores).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from fuzzytrack.analysis import palette
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import certify
from fuzzytrack.analysis.regions.levels import Domain, band
from fuzzytrack.analysis.regions.sampled_data import certify_sampled, check_period
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController
from matplotlib.figure import Figure

__all__ = [
    "DEFAULT_PERIODS",
    "DOWNWARD_LIMIT",
    "SampledPoint",
    "SampledSettings",
    "SampledSweep",
    "sampled_point",
    "sampled_sweep",
    "statement_label",
]

#: Sampling periods of the sweep [s] (the configuration's own ``T`` is added).
DEFAULT_PERIODS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5)
#: Without a certified period in the list, periods down to the smallest over this are
#: tried (each a quarter of the last).
DOWNWARD_LIMIT = 64.0


@dataclass(frozen=True)
class SampledSettings:
    """How finely each sampled-data certificate is computed.

    Attributes
    ----------
    name : str
        ``"quick"`` or ``"full"``.
    min_width : (float, float)
        Smallest boxes (d [m], phi [rad]).
    sectors : int
        Sectors covering the disc of target displacements.
    max_boxes : int
        Box evaluations per period; a branch and bound that needs more is undecided.
    tolerance : float
        The bisection stops when the bracket's ratio is at most ``1 + tolerance`` [-].
    """

    name: str
    min_width: tuple[float, float]
    sectors: int
    max_boxes: int
    tolerance: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tolerance) and self.tolerance > 0.0):
            raise ConfigError(f"tolerance must be positive and finite, got {self.tolerance!r}")
        if not (isinstance(self.max_boxes, int) and self.max_boxes >= 1):
            raise ConfigError(f"max_boxes must be a positive integer, got {self.max_boxes!r}")

    @classmethod
    def quick(cls) -> SampledSettings:
        """Boxes of 1/64, 64 sectors, 400 000 evaluations, bisection to 50 %."""
        return cls("quick", (1.0 / 64.0, 1.0 / 64.0), 64, 400_000, 0.5)

    @classmethod
    def full(cls) -> SampledSettings:
        """Boxes of 1/128, 64 sectors, 1 000 000 evaluations, bisection to 25 %."""
        return cls("full", (1.0 / 128.0, 1.0 / 128.0), 64, 1_000_000, 0.25)

    @classmethod
    def of(cls, quick: bool) -> SampledSettings:
        """:meth:`quick` if ``quick``, else :meth:`full`."""
        return cls.quick() if quick else cls.full()

    def as_dict(self) -> dict[str, Any]:
        """The settings as JSON-ready values."""
        return {
            "name": self.name,
            "min_width": list(self.min_width),
            "sectors": self.sectors,
            "max_boxes": self.max_boxes,
            "tolerance": self.tolerance,
        }


def statement_label(T: float | None, disturbance: str, wheel_limit: bool = True) -> str:
    """The model a statement is about, e.g. ``sampled T = 0.05 s, with wheel limits, ...``.

    Parameters
    ----------
    T : float or None
        Sampling period [s]; None: the continuous-time loop.
    disturbance : {"box", "disc"}
        The model of the target's motion.
    wheel_limit : bool
        Whether the wheel-speed limit is part of the model.

    Returns
    -------
    str
        ``"<loop>, with|without wheel limits, target model <disturbance>"``.
    """
    loop = "continuous-time" if T is None else f"sampled T = {T:g} s"
    wheels = "with wheel limits" if wheel_limit else "without wheel limits"
    return f"{loop}, {wheels}, target model {disturbance}"


@dataclass(frozen=True)
class SampledPoint:
    """The sampled-data certificate at one period (:func:`sampled_point`).

    Attributes
    ----------
    T : float
        Sampling period [s].
    disturbance : str
        The model of the target's motion.
    lam : float
        lambda of the corrected candidate [1/m^2].
    outcome : {"certified", "no certificate", "undecided"}
        ``"undecided"``: the box budget ran out before the levels were settled.
    roa_level, ultimate_bound : float or None
        ``c*`` and ``m = max(b*, c_bar)`` [-] when certified.
    band, roa_band : dict or None
        :func:`fuzzytrack.analysis.regions.levels.band` of ``m`` and of ``c*``.
    boxes : int
        Box evaluations of the branch and bound.
    min_width : (float, float)
        Its smallest boxes (d [m], phi [rad]).
    seconds : float
        Wall-clock time [s].
    """

    T: float
    disturbance: str
    lam: float
    outcome: str
    roa_level: float | None
    ultimate_bound: float | None
    band: dict | None
    roa_band: dict | None
    boxes: int
    min_width: tuple[float, float]
    seconds: float

    @property
    def exists(self) -> bool:
        """True if the period is certified."""
        return self.outcome == "certified"

    @property
    def label(self) -> str:
        """``certified, sampled T = ... s, with wheel limits, target model ...``."""
        return f"certified, {statement_label(self.T, self.disturbance)}"

    @property
    def statement(self) -> str:
        """What is proven (or that nothing is), in plain text with the numbers."""
        if not self.exists:
            why = (
                "the box budget ran out before the levels were settled (undecided)"
                if self.outcome == "undecided"
                else "no annulus of decrease of W over one period with a bounded jump"
            )
            return f"No sampled-data region is certified at T = {self.T:g} s: {why}."
        b, r = self.band, self.roa_band
        return (
            f"With lambda = {self.lam:.3g}, every run of the loop (20) starting in W < c* = "
            f"{self.roa_level:.3g} (|d - d_s| < {r['distance_error']:.3g} m at phi = 0) ends, "
            f"after finitely many periods, in W <= {self.ultimate_bound:.3g} and stays there: "
            f"|d - d_s| <= {b['distance_error']:.3g} m, |phi| <= "
            f"{math.degrees(b['phi'][1]):.3g} deg."
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields, with ``label``, ``statement`` and ``exists``."""
        return {
            "T": self.T,
            "label": self.label,
            "outcome": self.outcome,
            "exists": self.exists,
            "lambda": self.lam,
            "disturbance": self.disturbance,
            "wheel_limit": True,
            "roa_level": self.roa_level,
            "ultimate_bound": self.ultimate_bound,
            "distance_band": self.band,
            "roa_band": self.roa_band,
            "statement": self.statement,
            "boxes_evaluated": self.boxes,
            "min_width": list(self.min_width),
            "seconds": self.seconds,
        }


def sampled_point(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    T: float,
    settings: SampledSettings,
) -> SampledPoint:
    """:func:`certify_sampled` at ``T`` with the wheel limit, summarised.

    Parameters
    ----------
    controller : TrackingController
        The fuzzy controller (its wheel-speed limit is applied).
    candidate : Candidate
        The corrected candidate and the model of the target's motion.
    domain : Domain
    T : float
        Sampling period [s], > 0.
    settings : SampledSettings

    Returns
    -------
    SampledPoint

    Raises
    ------
    ConfigError
        ``T`` not positive and finite.
    """
    T = check_period(T)
    start = time.perf_counter()
    cert = certify_sampled(
        controller, candidate, domain, T, wheel_limit=True, sectors=settings.sectors,
        min_width=settings.min_width, max_boxes=settings.max_boxes,
    )  # fmt: skip
    if cert.exists:
        outcome = "certified"
    elif cert.certificate.stats.get("truncated"):
        outcome = "undecided"
    else:
        outcome = "no certificate"
    return SampledPoint(
        T, candidate.disturbance, candidate.lam, outcome, cert.roa_level, cert.ultimate_bound,
        cert.band(), cert.roa_band(), int(cert.certificate.stats["boxes_evaluated"]),
        settings.min_width, time.perf_counter() - start,
    )  # fmt: skip


@dataclass(frozen=True)
class SampledSweep:
    """The sampled-data certificate against ``T`` (:func:`sampled_sweep`).

    Attributes
    ----------
    points : tuple of SampledPoint
        The periods of the list, increasing, then the smaller ones tried when none of
        the list is certified and the bisection's, in the order run.
    continuous : dict or None
        The continuous-time certificate of the same candidate at the same widths:
        ``{"roa_level", "ultimate_bound", "distance_band", "roa_band"}``, None without one.
    config_T : float
        The configuration's period [s].
    largest_T : float or None
        The largest certified period found [s] (None: none tried is certified).
    above_T : float or None
        The smallest uncertified period above it [s] (None: every period of the list is
        certified, ``largest_T`` is a lower bound only; or none is, and ``above_T`` is
        the smallest period tried).
    settings : SampledSettings
    seconds : float
        Wall-clock time of the sweep [s].
    """

    points: tuple[SampledPoint, ...]
    continuous: dict | None
    config_T: float
    largest_T: float | None
    above_T: float | None
    settings: SampledSettings
    seconds: float = 0.0

    @property
    def disturbance(self) -> str:
        return self.points[0].disturbance

    @property
    def lam(self) -> float:
        return self.points[0].lam

    def at(self, T: float) -> SampledPoint:
        """The point at period ``T`` [s] (KeyError if it was not run)."""
        for p in self.points:
            if p.T == T:
                return p
        raise KeyError(T)

    def sorted_points(self) -> list[SampledPoint]:
        """Every point run, by increasing ``T``."""
        return sorted(self.points, key=lambda p: p.T)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields: ``points`` by increasing ``T``, the limits, the settings."""
        return {
            "label": f"certified, sampled T swept, with wheel limits, target model "
            f"{self.disturbance}",
            "lambda": self.lam,
            "disturbance": self.disturbance,
            "wheel_limit": True,
            "config_T": self.config_T,
            "largest_T": self.largest_T,
            "above_T": self.above_T,
            "tolerance": self.settings.tolerance,
            "continuous": self.continuous,
            "points": [p.to_dict() for p in self.sorted_points()],
            "settings": self.settings.as_dict(),
            "seconds": self.seconds,
        }

    def plot(self) -> Figure:
        """The certified distance band against ``T`` (log axis).

        Returns
        -------
        Figure
            The band ``|d - d_s| <= r`` [m] of each certified period (dots), the
            continuous-time band (horizontal line; the legend says when there is none),
            the configuration's ``T`` and the largest certified ``T`` (vertical lines)
            and the periods without a certificate (crosses at zero; undecided ones as
            triangles); the legend right of the axes.
        """
        pts = self.sorted_points()
        fig = Figure(figsize=(9.0, 4.2), layout="constrained")
        ax = fig.subplots()
        ok = [p for p in pts if p.exists]
        ax.plot(
            [p.T for p in ok], [p.band["distance_error"] for p in ok], "o-",
            color=palette.NEUTRAL, label="sampled-data band (with wheel limits)",
        )  # fmt: skip
        if self.continuous is not None:
            ax.axhline(
                self.continuous["distance_band"]["distance_error"], color=palette.PASSING,
                linestyle="--", label="continuous-time band (same box widths)",
            )  # fmt: skip
        else:
            ax.plot([], [], " ", label="no continuous-time certificate at these box widths")
        for outcome, marker, colour in (
            ("no certificate", "x", palette.FAILING),
            ("undecided", "^", palette.UNDECIDED),
        ):
            bad = [p.T for p in pts if p.outcome == outcome]
            if bad:
                ax.plot(bad, [0.0] * len(bad), marker, color=colour, ms=8, ls="", label=outcome)
        ax.axvline(
            self.config_T, color=palette.LIMIT, linestyle=":",
            label=f"configuration's T = {self.config_T:g} s",
        )  # fmt: skip
        if self.largest_T is not None:
            ax.axvline(
                self.largest_T, color=palette.FAILING, linestyle="-.", alpha=0.6,
                label=f"largest certified T = {self.largest_T:.3g} s",
            )  # fmt: skip
        ax.set_xscale("log")
        ax.set_ylim(-0.05, max(ax.get_ylim()[1], 1.0))
        ax.set_xlabel("sampling period T [s]")
        ax.set_ylabel("certified distance band r [m]")
        ax.set_title(
            "certified (interval branch and bound, proof): sampled-data loop (20), "
            f"with wheel limits,\ntarget model {self.disturbance}, lambda = {self.lam:.3g}",
            fontsize=9,
        )
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.grid(True, alpha=0.3, which="both")
        return fig


def _continuous(
    controller: TrackingController, candidate: Candidate, domain: Domain, settings: SampledSettings
) -> dict | None:
    """The continuous-time certificate's levels and bands at the settings' widths."""
    levels = certify(
        controller, candidate, domain, min_width=settings.min_width,
        max_boxes=settings.max_boxes, levels_only=True,
    ).levels  # fmt: skip
    if not levels.exists:
        return None
    return {
        "roa_level": levels.roa_level,
        "ultimate_bound": levels.ultimate_bound,
        "distance_band": band(candidate, levels.ultimate_bound),
        "roa_band": band(candidate, levels.roa_level),
    }


def sampled_sweep(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    settings: SampledSettings,
    periods: Sequence[float] | None = None,
) -> SampledSweep:
    """The sampled-data certificate at each period and the largest certifiable ``T``.

    Parameters
    ----------
    controller : TrackingController
        The fuzzy controller (its wheel-speed limit is applied).
    candidate : Candidate
        The corrected candidate (the region analysis's lambda) and the model of the
        target's motion; ``candidate.params.T`` is the configuration's period.
    domain : Domain
    settings : SampledSettings
    periods : sequence of float, optional
        Periods [s], each > 0; default :data:`DEFAULT_PERIODS`.  The configuration's
        ``T`` is always added.

    Returns
    -------
    SampledSweep

    Raises
    ------
    ConfigError
        A period not positive and finite.
    """
    start = time.perf_counter()
    config_T = check_period(candidate.params.T)
    listed = DEFAULT_PERIODS if periods is None else periods
    grid = sorted({check_period(T) for T in listed} | {config_T})
    points = [sampled_point(controller, candidate, domain, T, settings) for T in grid]
    certified = [p.T for p in points if p.exists]
    largest = max(certified) if certified else None
    above = None if largest is None else min((T for T in grid if T > largest), default=None)
    low = grid[0]
    while largest is None and low > grid[0] / DOWNWARD_LIMIT:
        point = sampled_point(controller, candidate, domain, low / 4.0, settings)
        points.append(point)
        largest, above = (point.T, low) if point.exists else (None, point.T)
        low = point.T
    while largest is not None and above is not None and above > largest * (1 + settings.tolerance):
        middle = math.sqrt(largest * above)
        point = sampled_point(controller, candidate, domain, middle, settings)
        points.append(point)
        largest, above = (middle, above) if point.exists else (largest, middle)
    return SampledSweep(
        tuple(points), _continuous(controller, candidate, domain, settings), config_T,
        largest, above, settings, time.perf_counter() - start,
    )  # fmt: skip
