"""The options every analysis command shares: which controller, and how it is wired.

``--config FILE | --fis FILE`` chooses the controller (the paper's when neither is
given); the wiring options say which input of a ``.fis`` is the distance and
which the bearing, which output steers and which sets the speed, with units and
signs, and the robot model.  Each is also a key of a configuration's ``[roles]``
or ``[robot]`` table; what is not given is inferred from the system, and the
commands say what was inferred and why.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from fuzzytrack.controller.units import (
    ANGLE_UNITS,
    DISTANCE_UNITS,
    PLANTS,
    SIDES,
    SPEED_UNITS,
    STEER_KINDS,
    TURN_RATE_UNITS,
)

__all__ = ["add_source_arguments", "config_from_args"]

#: ``--option`` -> ``[roles]`` key, with the choices and the help of each.
_ROLE_OPTIONS: tuple[tuple[str, str, tuple[str, ...] | None, str], ...] = (
    ("--distance-input", "distance", None, "the input that is the distance d (name or number)"),
    ("--distance-unit", "distance_unit", tuple(DISTANCE_UNITS), "unit of the distance input"),
    ("--bearing-input", "bearing", None, "the input that is the bearing phi (name or number)"),
    ("--bearing-unit", "bearing_unit", tuple(ANGLE_UNITS), "unit of the bearing input"),
    (
        "--bearing-sign",
        "bearing_sign",
        SIDES,
        "where a positive bearing puts the target: on the robot's left or right",
    ),
    ("--steer-output", "steer", None, "the output that steers (name or number)"),
    (
        "--steer-kind",
        "steer_kind",
        STEER_KINDS,
        "heading: a heading correction, Omega = K_omega * output (the paper's); turn_rate: "
        "Omega itself; wheel_angle: a car-like robot's front-wheel angle (--plant bicycle)",
    ),
    (
        "--steer-unit",
        "steer_unit",
        tuple(ANGLE_UNITS) + tuple(TURN_RATE_UNITS),
        "unit of the steering output (deg, rad; deg/s, rad/s for a turn rate)",
    ),
    ("--steer-sign", "steer_sign", SIDES, "which way a positive steering output turns"),
    (
        "--speed-output",
        "speed",
        None,
        "the output that sets the forward speed (name or number; 'none': the velocity rule)",
    ),
    ("--speed-unit", "speed_unit", tuple(SPEED_UNITS), "unit of the speed output (nu_R: a "
     "fraction of the top speed)"),
)  # fmt: skip


def add_source_arguments(parser: argparse.ArgumentParser) -> None:
    """``--config FILE | --fis FILE`` and the wiring options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.

    Returns
    -------
    None
    """
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--config", metavar="FILE", help="a fuzzytrack TOML configuration")
    source.add_argument(
        "--fis",
        metavar="FILE",
        help="a MATLAB .fis as the fuzzy part, with the default tracking law; its roles, "
        "units and signs are inferred where the options below do not give them",
    )
    wiring = parser.add_argument_group(
        "wiring of a .fis controller (also [roles] and [robot] keys of a configuration)"
    )
    for option, key, choices, text in _ROLE_OPTIONS:
        metavar = "NAME" if choices is None else None
        wiring.add_argument(
            option, dest=f"role_{key}", choices=choices, metavar=metavar, help=text
        )
    wiring.add_argument(
        "--hold",
        metavar="NAME=VALUE",
        action="append",
        dest="role_hold",
        help="hold an input with no role in tracking at VALUE (its own unit); repeatable",
    )
    wiring.add_argument(
        "--plant", choices=PLANTS, help="the robot: unicycle (differential drive, the default) "
        "or bicycle (car-like; needs --wheelbase)"
    )  # fmt: skip
    wiring.add_argument("--wheelbase", metavar="L", type=float, help="the bicycle's L [m]")


def _hold(values: list[str] | None) -> dict[str, float] | None:
    from fuzzytrack.controller.errors import ConfigError

    if not values:
        return None
    held = {}
    for item in values:
        name, sep, number = item.partition("=")
        try:
            value = float(number)
        except ValueError:
            value = math.nan
        if not sep or not name or not math.isfinite(value):
            raise ConfigError(f"--hold {item!r}: give NAME=VALUE with a finite number")
        held[name] = value
    return held


def config_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~fuzzytrack.controller.config.Config` the options ask for.

    A ``.fis`` file given to ``--config`` is read as ``--fis``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of :func:`add_source_arguments`.

    Returns
    -------
    Config
        From :func:`fuzzytrack.controller.config.resolve_config`; what was inferred
        about the wiring is printed on stderr, one ``inferred:`` line each, and
        :attr:`~fuzzytrack.controller.config.Config.warnings` as ``warning:`` lines.
    """
    from fuzzytrack.controller.config import resolve_config

    roles = {key: getattr(args, f"role_{key}") for _, key, _, _ in _ROLE_OPTIONS}
    roles["hold"] = _hold(args.role_hold)
    robot = {"plant": args.plant, "wheelbase": args.wheelbase}
    config, fis = args.config, args.fis
    if config and config.lower().endswith(".fis"):
        config, fis = None, config
    resolved = resolve_config(config, fis, roles, robot)
    for note in resolved.inferred:
        print(f"inferred: {note}", file=sys.stderr)
    for warning in resolved.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return resolved
