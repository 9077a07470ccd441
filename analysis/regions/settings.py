"""The settings of the region analysis, and the names it accepts: defined here once.

:data:`TIERS` (how ``dW/dt < 0`` is established, :mod:`fuzzytrack.analysis.regions.tiers`) and
:data:`DISTURBANCES` (the target-motion sets of the worst case,
:mod:`fuzzytrack.analysis.regions.candidates`) are what the command line, the sweep
specification and the analysis accept.  :class:`RegionSettings` holds how finely
:func:`fuzzytrack.analysis.regions.pipeline.find_region` computes: the grid, the lambda
search, the branch-and-bound boxes, the simulation check and the gain curves, with the
two presets :meth:`RegionSettings.full` (the default of ``fuzzytrack region`` and of the
sweeps) and :meth:`RegionSettings.quick` (coarse, for a first look and the tests).

This module imports nothing heavy (no numpy at import time), so that ``fuzzytrack
--help`` stays fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fuzzytrack.controller.errors import ConfigError

__all__ = ["DISTURBANCES", "TIERS", "RegionSettings", "check_disturbance"]

#: Tiers of the region results, weakest first (:mod:`fuzzytrack.analysis.regions.tiers`).
TIERS = ("sampled", "optimised", "certified")
#: Target-motion sets: ``"box"`` ``|w_r|, |w_t| <= nu_T`` (the paper's bounds) or ``"disc"``
#: ``w_r^2 + w_t^2 <= nu_T^2`` (exact for (7)); the same as
#: :data:`fuzzytrack.proofs.corrected.DISTURBANCE_MODELS` (a test checks).
DISTURBANCES = ("box", "disc")
#: Gain-curve speeds of the full settings, as fractions of the top speed (nu_R for the rule).
GAIN_CURVE_FRACTIONS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.99)


def check_disturbance(disturbance: str) -> str:
    """``disturbance`` if it is one of :data:`DISTURBANCES`.

    Parameters
    ----------
    disturbance : str
        The target-motion set of the worst case: ``"box"`` or ``"disc"``.

    Returns
    -------
    str
        ``disturbance`` unchanged.

    Raises
    ------
    ConfigError
        Naming the accepted sets.
    """
    if disturbance not in DISTURBANCES:
        raise ConfigError(f"disturbance must be one of {DISTURBANCES}, got {disturbance!r}")
    return disturbance


@dataclass(frozen=True)
class RegionSettings:
    """How finely the region analysis computes, and for which target-motion set.

    Attributes
    ----------
    name : str
        ``"default"`` (:meth:`full`) or ``"quick"`` (:meth:`quick`); the ``settings``
        field of the region document.
    grid : (float, float)
        Node spacing of the exact-engine surface ``(d [m], phi [deg])``
        (:func:`fuzzytrack.analysis.regions.surrogate.region_grid`).
    lambdas : (float, float, int)
        The lambda search's candidates, geometric ``(lo, hi, num)`` [1/m^2].
    min_width : (float, float)
        Smallest branch-and-bound boxes for the corrected candidate ``(d [m], phi [rad])``.
    paper_min_width : (float, float)
        Smallest boxes for the paper's claim ``(d [m], phi [rad])``.
    sim_starts : int
        Simulation starts inside the region (and a third as many just outside).
    sim_duration : float
        Horizon of the simulation check [s].
    gain_fractions : tuple of float
        Target speeds of the gain curve, as fractions of the controller's top speed
        (``nu_R`` for the velocity rule, the speed output's range for a fuzzy speed).
    noise_fractions : tuple of float
        Amplitudes of the noise gain curve (fractions of the true ``d`` and ``|phi|``);
        empty: the curve is skipped.
    report_tier : str
        The tier the stability report runs with these settings (one of :data:`TIERS`).
    disturbance : str
        One of :data:`DISTURBANCES`.
    seed : int
        Seed of the optimised tier's multi-start search and of the simulation check.
    """

    name: str
    grid: tuple[float, float]
    lambdas: tuple[float, float, int]
    min_width: tuple[float, float]
    paper_min_width: tuple[float, float]
    sim_starts: int
    sim_duration: float
    gain_fractions: tuple[float, ...]
    noise_fractions: tuple[float, ...]
    report_tier: str
    disturbance: str = "box"
    seed: int = 0

    def __post_init__(self) -> None:
        check_disturbance(self.disturbance)
        if self.report_tier not in TIERS:
            raise ConfigError(f"tier must be one of {', '.join(TIERS)}, got {self.report_tier!r}")

    @classmethod
    def full(cls, **changes) -> RegionSettings:
        """The default settings (fine grid, 25 lambdas, boxes of 1/256, 8 starts over 40 s,
        the noise gain curve); the report runs them at the certified tier.

        Parameters
        ----------
        **changes
            Fields to change (e.g. ``disturbance``, ``seed``).
        """
        return cls(
            **{
                "name": "default",
                "grid": (0.025, 1.0),
                "lambdas": (0.02, 20.0, 25),
                "min_width": (1.0 / 256.0, 1.0 / 256.0),
                "paper_min_width": (1.0 / 32.0, 1.0 / 32.0),
                "sim_starts": 8,
                "sim_duration": 40.0,
                "gain_fractions": GAIN_CURVE_FRACTIONS,
                "noise_fractions": (0.0, 0.02, 0.05, 0.1, 0.2, 0.5),
                "report_tier": "certified",
            }
            | changes
        )

    @classmethod
    def quick(cls, **changes) -> RegionSettings:
        """Coarse settings for a first look (grid 0.1 m x 3 deg, 9 lambdas, boxes of 1/64,
        3 starts over 15 s, four gain-curve speeds, no noise gain curve); the report runs
        them at the optimised tier.

        Parameters
        ----------
        **changes
            Fields to change (e.g. ``disturbance``, ``seed``).
        """
        return cls(
            **{
                "name": "quick",
                "grid": (0.1, 3.0),
                "lambdas": (0.05, 5.0, 9),
                "min_width": (1.0 / 64.0, 1.0 / 64.0),
                "paper_min_width": (1.0 / 8.0, 1.0 / 8.0),
                "sim_starts": 3,
                "sim_duration": 15.0,
                "gain_fractions": (0.0, 0.25, 0.5, 0.75),
                "noise_fractions": (),
                "report_tier": "optimised",
            }
            | changes
        )

    @classmethod
    def of(cls, quick: bool, **changes) -> RegionSettings:
        """:meth:`quick` if ``quick``, else :meth:`full`."""
        return cls.quick(**changes) if quick else cls.full(**changes)

    @property
    def spacing(self) -> tuple[float, float]:
        """Node spacing of the surface ``(d [m], phi [rad])``."""
        return (self.grid[0], math.radians(self.grid[1]))

    def lambda_values(self) -> tuple[float, ...]:
        """The lambda search's candidates [1/m^2], geometric over :attr:`lambdas`."""
        import numpy as np

        return tuple(float(x) for x in np.geomspace(*self.lambdas))
