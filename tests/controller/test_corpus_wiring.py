"""Real controllers from the corpus are wired as their authors meant, or refused with a reason.

The expected roles are a reading of each file and its repository (tests/corpus/README.md),
made independently of :func:`fuzzytrack.controller.roles.infer_wiring`: which input is
the distance and which the bearing, which output steers and which sets the speed, and
the unit of the bearing.  The signs are checked through the loop: for the tracking
controllers, a target a little to the robot's left, far away, makes it turn left (the
product of the two signs is what the rules say).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.controller.config import load_fis_config
from fuzzytrack.controller.errors import ConfigError, FisError

CORPUS = Path(__file__).resolve().parents[1] / "corpus"

#: file -> (distance input, bearing input, steering output, speed output, bearing unit,
#: which way it turns for a target on its left), indices 0-based.  ``auvsl`` names its
#: sets so that a "left" bearing concludes a "right" wheel angle: read by its names it
#: turns away, and the inference says so rather than guessing another meaning.
TRACKERS = {
    "auvsl_controller.fis": (0, 1, 1, 0, "rad", "away"),
    "wentaobi_ts.fis": (1, 0, 1, 0, "rad", "towards"),
    "arash-salemi_FLC.fis": (0, 1, 1, 0, "rad", "towards"),
    "cmhart2_Mamdani_Fuzzy_Logic.fis": (0, 1, 1, 0, "rad", "towards"),
    "ihcenebenaicha_goal_v5.fis": (0, 1, 0, 1, "rad", "towards"),
}

#: file -> a part of the reason it is refused.
REFUSED = {
    "nielsencastelo_tank.fis": r"not a tracking controller: it has 1 input \('Erro'\)",
    "thekana_MTRN4010_ang.fis": r"not a tracking controller: it has 1 input \('dq'\)",
    "wentaobi_fbs.fis": r"no input is a bearing: the ranges of 'dmin', 'dot' are both non-neg",
    "ihcenebenaicha_smoother_v4.fis": r"its only output 'K' spans \[0, 1\], one sign only",
    "dhruv2423_FCproject.fis": r"has 4 input\(s\).*declare them \(--distance-input, --bearing",
    "montjoile_mobile_robot.fis": r"has 3 input\(s\) \('FOD', 'ROD', 'LOD'\)",
    "cpowei_truck_fuzzyParameter_model.fis": r"sigma must be non-zero",
    "cpowei_controlModel_trained.fis": r"'Phi' spans \[-90, 270\], not centred on 0",
    "firiusz123_fuzzy_controller.fis": r"no input is a bearing: the ranges of 'Velocity_diff",
    "jwarcholc_robot.fis": r"has 4 input\(s\) \('dist_left', 'dist_right'",
    "thesidjway_part1.fis": r"no output can steer both ways: the ranges of 'VR', 'VL'",
    "aidanob_FuzzyController.fis": r"no output can steer both ways: the ranges of 'speed', 'tu",
}


@pytest.mark.parametrize("name", sorted(TRACKERS))
def test_tracking_controller_is_wired_as_its_author_meant(name: str) -> None:
    distance, bearing, steer, speed, unit, turn = TRACKERS[name]
    config = load_fis_config(CORPUS / name)
    w = config.controller.wiring
    assert (w.distance.index, w.bearing.index) == (distance, bearing)
    assert (w.steer.index, w.speed.index) == (steer, speed)
    assert w.bearing.unit == unit
    assert config.inferred, "every inference is reported"
    ctl = config.controller
    d_far = 0.8 * ctl.distance_range[1]
    left, right = ctl.omega(np.array([d_far, d_far]), np.array([0.5, -0.5]))
    if turn == "towards":
        assert left > 0 > right, "it turns towards a target on its left, and on its right"
    else:
        assert left < 0 < right
        assert any("the rules turn away from the target" in note for note in config.inferred)


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_what_is_not_a_tracking_controller_is_refused_with_one_reason(name: str) -> None:
    with pytest.raises((ConfigError, FisError), match=REFUSED[name]) as info:
        load_fis_config(CORPUS / name)
    message = str(info.value)
    assert message.startswith(str(CORPUS / name)) and "\n" not in message


def test_a_declared_wiring_maps_the_four_input_navigator() -> None:
    """Refused as it is; mapped by the user, its two extra inputs held, it is analysable."""
    path = CORPUS / "dhruv2423_FCproject.fis"
    roles = {
        "distance": "Distance_Dg_Meters",
        "bearing": "Relative_Angle_Degrees",
        "hold": {"Radial_Velocity_m/sec": 0.5, "Rotation_Velocity_deg/sec": 0.0},
    }
    with pytest.raises(ConfigError, match=r"which of the outputs 'Radial_Acc', 'Rotational_Acc'"):
        load_fis_config(path, roles=roles)
    roles |= {"steer": "Rotational_Acc", "speed": "none", "steer_kind": "turn_rate"}
    config = load_fis_config(path, roles=roles)
    w = config.controller.wiring
    assert (w.distance.unit, w.bearing.unit, w.steer.unit) == ("m", "deg", "deg/s")
    assert w.held == ((2, 0.5), (3, 0.0)) and w.speed is None
    d, phi = np.array([10.0]), np.array([0.3])
    x = np.array([[10.0, math.degrees(0.3), 0.5, 0.0]])
    expected = w.steer.sign * math.radians(config.fis.evaluate(x)[0, 1])
    assert config.controller.omega(d, phi)[0] == pytest.approx(expected, rel=1e-12)
