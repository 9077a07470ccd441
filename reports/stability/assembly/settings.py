"""The stability report's settings, quick and full, in one place."""

from __future__ import annotations

from dataclasses import dataclass

from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.simulation.names import (
    NOISE_LEVELS,
    QUICK_NOISE_LEVELS,
    QUICK_REPORT_STARTS,
    REPORT_STARTS,
)
from fuzzytrack.analysis.surface.pipeline import DEFAULT_GRID, DEFAULT_LAMBDA
from fuzzytrack.controller.config import Config

__all__ = ["ReportSettings", "check_sizes"]


@dataclass(frozen=True)
class ReportSettings:
    """How finely the report looks: ``ReportSettings.quick()`` or ``ReportSettings.full()``.

    Attributes
    ----------
    name : {"quick", "full"}
        Which of the two.
    gains_grid : tuple of int
        Nodes ``(n_d, n_phi)`` of the surface and gain analysis.
    lam : float
        Weight lambda of both Lyapunov candidates in the gain analysis [1/m^2].
    starts : int
        Starts per simulated scenario: the four named ones, plus random ones.
    plotted : tuple of str or None
        Scenarios whose figures the report shows; None: every scenario.
    noise_levels : tuple of float
        Noise fractions of the robustness study.
    region : RegionSettings
        The region analysis (its tier for the report: ``region.report_tier``).
    """

    name: str
    gains_grid: tuple[int, int]
    lam: float
    starts: int
    plotted: tuple[str, ...] | None
    noise_levels: tuple[float, ...]
    region: RegionSettings

    @classmethod
    def full(cls, seed: int = 0) -> ReportSettings:
        """The full report: the command's grid, 12 starts, six noise levels, certified regions.

        Parameters
        ----------
        seed : int
            Seed of the region analysis' random choices.

        Returns
        -------
        ReportSettings
        """
        return cls(
            "full",
            DEFAULT_GRID,
            DEFAULT_LAMBDA,
            REPORT_STARTS,
            None,
            NOISE_LEVELS,
            RegionSettings.full(seed=seed),
        )

    @classmethod
    def quick(cls, seed: int = 0) -> ReportSettings:
        """A fast look: a coarser grid, the four named starts, three noise levels.

        Parameters
        ----------
        seed : int
            Seed of the region analysis' random choices.

        Returns
        -------
        ReportSettings
        """
        return cls(
            "quick",
            (101, 181),
            DEFAULT_LAMBDA,
            QUICK_REPORT_STARTS,
            ("circle",),
            QUICK_NOISE_LEVELS,
            RegionSettings.quick(seed=seed),
        )

    @classmethod
    def of(cls, quick: bool, seed: int = 0) -> ReportSettings:
        """:meth:`quick` or :meth:`full`.

        Parameters
        ----------
        quick : bool
            Which of the two.
        seed : int
            Seed of the region analysis' random choices.

        Returns
        -------
        ReportSettings
        """
        return cls.quick(seed) if quick else cls.full(seed)


def check_sizes(config: Config, settings: ReportSettings) -> None:
    """Refuse a configuration whose report would be over the limits of
    :mod:`fuzzytrack.analysis.limits`.

    Checked before the first step: the scenario simulations (every start with the
    three controllers) and the region analysis
    (:func:`fuzzytrack.analysis.regions.pipeline.check_region_sizes`).

    Parameters
    ----------
    config : Config
        The system to report on.
    settings : ReportSettings
        The report's settings.

    Raises
    ------
    ConfigError
        Naming the configuration keys, the size and the limit.
    """
    from fuzzytrack.analysis.limits import check_robot_steps
    from fuzzytrack.analysis.regions.pipeline import check_region_sizes
    from fuzzytrack.analysis.simulation.baselines import CONTROLLERS
    from fuzzytrack.analysis.simulation.scenarios import SCENARIOS, build_scenario

    starts, n = settings.starts, len(CONTROLLERS)
    for name in SCENARIOS:
        check_robot_steps(
            starts * n,
            build_scenario(name, config.params, 1).duration,
            config.params.T,
            f"the report's {name} scenario ({starts} starts x {n} controllers)",
            "a larger tracking.T in --config",
        )
    check_region_sizes(config, settings.region)
