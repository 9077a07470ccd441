"""The names of the wiring: units, steering kinds, sides, robot models, ``[roles]`` keys.

Plain tables without numpy, so that the command line can offer them as choices
without importing the numerical code (:mod:`fuzzytrack.controller.roles` uses them).
"""

from __future__ import annotations

import math

__all__ = [
    "ANGLE_UNITS",
    "DISTANCE_UNITS",
    "PER_SI",
    "PLANTS",
    "ROLE_KEYS",
    "SIDES",
    "SPEED_UNITS",
    "STEER_KINDS",
    "TURN_RATE_UNITS",
]

#: Distance units and their size [m].
DISTANCE_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: Angle units and their size [rad].
ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
#: Turn-rate units and their size [rad/s].
TURN_RATE_UNITS = {"deg/s": math.pi / 180.0, "rad/s": 1.0}
#: Speed units and their size [m/s]; ``"nu_R"`` is a fraction of the robot's top speed.
SPEED_UNITS = {"m/s": 1.0, "cm/s": 0.01, "mm/s": 0.001, "nu_R": math.nan}
#: The exact inverse of a unit's size where it matters (``np.degrees`` multiplies by it).
PER_SI = {"deg": 180.0 / math.pi, "deg/s": 180.0 / math.pi, "m": 1.0, "rad": 1.0}
#: Kinds of steering command (:mod:`fuzzytrack.controller.roles` describes each).
STEER_KINDS = ("heading", "turn_rate", "wheel_angle")
#: Robot models: a differential drive (unicycle) or a car-like robot (bicycle).
PLANTS = ("unicycle", "bicycle")
#: Where a positive value points: ``"left"`` (counter-clockwise) or ``"right"``.
SIDES = ("left", "right")
#: The keys of a configuration's ``[roles]`` table, each also a command-line option.
ROLE_KEYS = (
    "distance",
    "distance_unit",
    "bearing",
    "bearing_unit",
    "bearing_sign",
    "steer",
    "steer_kind",
    "steer_unit",
    "steer_sign",
    "speed",
    "speed_unit",
    "hold",
)
