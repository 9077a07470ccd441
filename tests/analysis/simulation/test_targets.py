"""Tests of fuzzytrack.analysis.simulation.targets: positions, velocities and speed bounds."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.targets import (
    Circle,
    FunctionTarget,
    Polyline,
    Spiral,
    Stationary,
    observed_max_speed,
    sudden_turns,
)
from fuzzytrack.controller.errors import ConfigError

NU_T = 0.5
TIMES = np.linspace(0.0, 120.0, 4801)


def moving_targets():
    return [
        Circle((1.0, -2.0), 4.0, NU_T, phase=0.3),
        Circle((0.0, 0.0), 5.0, NU_T, clockwise=True),
        Spiral((0.0, 0.0), 2.0, 0.1 * NU_T, NU_T),
        Spiral((3.0, 1.0), 1.0, 0.2, NU_T, clockwise=True),
        sudden_turns((0.0, 0.0), np.radians([0, 90, -45, 45, -90]), 15.0, NU_T),
        Polyline(((0, 0), (3, 4), (3, -1)), NU_T),
    ]


@pytest.mark.parametrize("target", [Stationary((1.0, 2.0)), *moving_targets()])
def test_speed_respects_the_bound(target):
    speed = np.linalg.norm(target.velocity(TIMES), axis=-1)
    assert speed.max() <= target.max_speed * (1 + 1e-12)
    assert target.max_speed <= NU_T
    assert observed_max_speed(target, TIMES) == pytest.approx(speed.max())


@pytest.mark.parametrize("target", moving_targets()[:4])
def test_smooth_targets_move_at_exactly_their_speed_and_velocity_is_dp_dt(target):
    speed = np.linalg.norm(target.velocity(TIMES), axis=-1)
    assert np.allclose(speed, NU_T, rtol=0, atol=1e-12)
    h = 1e-5
    fd = (target.position(TIMES + h) - target.position(TIMES - h)) / (2 * h)
    assert np.allclose(fd, target.velocity(TIMES), atol=1e-6)


@pytest.mark.parametrize("target", [Stationary(), *moving_targets()])
def test_vectorised_shapes(target):
    assert target.position(3.0).shape == (2,)
    assert target.velocity(np.zeros((3, 4))).shape == (3, 4, 2)
    grid = np.linspace(0, 10, 7).reshape(7, 1)
    assert np.allclose(target.position(grid)[:, 0], target.position(grid[:, 0]))


def test_circle_geometry():
    c = Circle((1.0, 2.0), 3.0, 0.6)
    r = np.linalg.norm(c.position(TIMES) - [1.0, 2.0], axis=-1)
    assert np.allclose(r, 3.0)
    assert np.allclose(c.position(0.0), [4.0, 2.0])
    # Counter-clockwise: at the start the velocity points +y.
    assert np.allclose(c.velocity(0.0), [0.0, 0.6])
    assert np.allclose(Circle(radius=3.0, speed=0.6, clockwise=True).velocity(0.0), [0.0, -0.6])


def test_spiral_radius_grows_linearly():
    s = Spiral((0.0, 0.0), 2.0, 0.05, 0.5)
    r = np.linalg.norm(s.position(TIMES), axis=-1)
    assert np.allclose(r, 2.0 + 0.05 * TIMES)


def test_polyline_visits_waypoints_then_stops():
    pts = ((0.0, 0.0), (3.0, 4.0), (3.0, -1.0))
    p = Polyline(pts, 0.5)
    arrive = p.arrival_times
    assert np.allclose(arrive, [0.0, 10.0, 20.0])
    assert np.allclose(p.position(arrive), pts)
    assert np.allclose(p.velocity(5.0), [0.3, 0.4])
    assert np.allclose(p.velocity(15.0), [0.0, -0.5])
    assert np.allclose(p.position(100.0), pts[-1])
    assert np.allclose(p.velocity(100.0), 0.0)


def test_sudden_turns_headings_jump_per_segment():
    headings = np.radians([0.0, 90.0, -45.0])
    path = sudden_turns((1.0, 1.0), headings, 10.0, 0.5)
    mid = np.array([5.0, 15.0, 25.0])
    v = path.velocity(mid)
    assert np.allclose(np.arctan2(v[:, 1], v[:, 0]), headings)
    assert np.allclose(path.position(10.0), [6.0, 1.0])
    assert path.arrival_times[-1] == pytest.approx(30.0)


def test_function_target_velocity_by_differences():
    f = FunctionTarget(lambda t: np.stack([0.3 * t, np.sin(0.2 * t)], axis=-1), 0.5)
    assert np.allclose(f.velocity(np.array([0.0, 5.0])), [[0.3, 0.2], [0.3, 0.2 * np.cos(1.0)]])
    g = FunctionTarget(lambda t: np.zeros(3), 1.0)
    with pytest.raises(ConfigError, match="returned shape"):
        g.position(np.zeros(2))


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: Circle(radius=-1.0), "radius = -1.0"),
        (lambda: Circle(radius=0.0), "radius = 0.0"),
        (lambda: Circle(speed=-0.5), "speed = -0.5"),
        (lambda: Spiral(radial_speed=0.6, speed=0.5), "radial_speed"),
        (lambda: Spiral(r0=-2.0), "r0 = -2.0"),
        (lambda: Polyline(((0, 0), (0, 0)), 0.5), "consecutive waypoints are equal"),
        (lambda: Polyline(((0, 0),), 0.5), "at least two"),
        (lambda: Polyline(((0, 0), (1, 0)), -1.0), "speed = -1.0"),
        (lambda: sudden_turns((0, 0), [0.0], -2.0, 0.5), "segment_time"),
        (lambda: Stationary((np.nan, 0.0)), "point"),
    ],
)
def test_bad_parameters_raise_config_error(build, match):
    with pytest.raises(ConfigError, match=match):
        build()
