"""Resource limits: how large a simulation batch or a (d, phi) grid a command may allocate.

Every number a user gives that sets an allocation (a command's option, a
configuration key such as ``tracking.T``, a sweep's key) is checked against
these limits before any work starts.  A larger request raises
:class:`~fuzzytrack.controller.errors.ConfigError` naming the option or key, the size
asked for, the limit and what to change; the work is not chunked, because a
simulation keeps every step of every run and a grid every node (the plots,
metrics and regions use them all).

A robot-step is one run advanced by one sampling period ``T``: a batch of
``runs`` runs over ``duration`` seconds is ``runs * ceil(duration / T)``
robot-steps.  A grid node is one ``(d, phi)`` point of a sampled surface.
"""

from __future__ import annotations

import math

from fuzzytrack.controller.errors import ConfigError

#: Most robot-steps of one simulation batch, ``runs * ceil(duration / T)``
#: (its trajectories and metrics take about 130 bytes each: 1.3 GB).
MAX_ROBOT_STEPS = 10_000_000
#: Most nodes of one ``(d, phi)`` grid, ``nd * nphi`` (a sampled surface and the
#: maps computed on it take about 800 bytes each: 3 GB, and a few minutes).
MAX_GRID_NODES = 4_000_000


def check_robot_steps(runs: int, duration: float, period: float, what: str, fix: str) -> None:
    """Refuse a simulation batch of more than :data:`MAX_ROBOT_STEPS` robot-steps.

    Parameters
    ----------
    runs : int
        Runs of the batch (starts times controllers or seeds).
    duration : float
        Horizon [s].
    period : float
        Sampling period ``T`` [s].
    what : str
        What sets the runs, for the message (``"--starts 9 x 3 controllers"``).
    fix : str
        What to change, for the message (``"fewer --starts or a shorter --duration"``).

    Raises
    ------
    ConfigError
        If the batch is larger than the limit.
    """
    ratio = duration / period
    steps = math.ceil(ratio) if math.isfinite(ratio) else ratio
    if not runs * steps <= MAX_ROBOT_STEPS:
        raise ConfigError(
            f"{what}: {runs} runs x {steps:.6g} steps (duration {duration:g} s / "
            f"T = {period:g} s, tracking.T) = {runs * steps:.6g} robot-steps, more than "
            f"the limit of {MAX_ROBOT_STEPS}: {fix}"
        )


def check_grid_nodes(n_d: float, n_phi: float, what: str, fix: str) -> None:
    """Refuse a ``(d, phi)`` grid of more than :data:`MAX_GRID_NODES` nodes.

    Parameters
    ----------
    n_d, n_phi : int or float
        Nodes along ``d`` and along ``phi`` (``inf`` for more than a float counts).
    what : str
        What sets the grid, for the message (``"--grid"``).
    fix : str
        What to change, for the message.

    Raises
    ------
    ConfigError
        If the grid is larger than the limit.
    """
    if n_d * n_phi > MAX_GRID_NODES:
        raise ConfigError(
            f"{what}: {n_d} x {n_phi} = {n_d * n_phi} nodes, more than the limit of "
            f"{MAX_GRID_NODES}: {fix}"
        )
