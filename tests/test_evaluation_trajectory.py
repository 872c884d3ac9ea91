"""Target following: curves, the bounded command law, distance to the path, tracking error."""

import math

import numpy as np
import pandas as pd
import pytest
from helpers import distance_to_path

from mlpcpg.evaluation import curves, target_following


@pytest.mark.parametrize("name", list(target_following.CURVES))
def test_named_curves_start_at_the_origin_and_are_finite(name):
    resolved, curve = target_following.resolve_curve(name)
    assert resolved == name
    points = curve(np.linspace(0, 1, 101))
    assert points.shape == (101, 2) and np.all(np.isfinite(points))
    np.testing.assert_allclose(points[0], [0.0, 0.0], atol=1e-12)


def test_unknown_curve_names_the_allowed_ones():
    with pytest.raises(ValueError, match=r"unknown trajectory 'spiral'.*square_wave.*clover"):
        target_following.resolve_curve("spiral")


def test_any_callable_curve_works():
    def line(u):
        return np.stack([4.0 * u, np.zeros_like(u)], axis=-1)

    name, curve = target_following.resolve_curve(line)
    assert name == "line" and curve is line
    target = target_following.MovingTarget(line, speed=0.5)
    assert target.arc[-1] == pytest.approx(4.0)
    np.testing.assert_allclose(target.position(2.0), [1.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(target.position(100.0), [4.0, 0.0])  # stops at the end
    with pytest.raises(ValueError, match="planar points"):
        target_following.MovingTarget(lambda u: u, 1.0)


def test_square_wave_target_moves_at_constant_speed_along_corners():
    target = target_following.MovingTarget(curves.square_wave, speed=1.0)
    assert target.arc[-1] == pytest.approx(12.0, abs=0.01)
    np.testing.assert_allclose(target.position(2.5), [2.0, 0.5], atol=0.01)


def test_command_moves_toward_the_target_and_is_bounded():
    ahead = target_following.command_toward([2.0, 0.0], [0.0, 0.0], 0.0)
    np.testing.assert_allclose(ahead, [2.0, 0.0, 0.0])
    left = target_following.command_toward([0.5, 0.5], [0.0, 0.0], 0.0)
    assert left[0] == pytest.approx(0.5) and left[1] == pytest.approx(0.5)
    assert left[2] == pytest.approx(math.pi / 4)  # turn left, toward the target
    # the target is expressed in the base frame: robot facing +y, target at +y is ahead
    turned = target_following.command_toward([0.0, 3.0], [0.0, 1.0, 0.5], math.pi / 2)
    np.testing.assert_allclose(turned, [2.0, 0.0, 0.0], atol=1e-12)
    far = target_following.command_toward([10.0, -30.0], [0.0, 0.0], 0.0)
    np.testing.assert_allclose(far, [4.0, -0.75, -1.0])
    behind = target_following.command_toward([-5.0, 0.1], [0.0, 0.0], 0.0)
    np.testing.assert_allclose(behind, [-1.0, 0.1, 1.0])


def test_distance_to_a_polyline():
    path = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 2.0]])
    points = np.array([[1.0, 0.5], [5.0, 1.0], [4.0, 3.0], [2.0, 0.0]])
    np.testing.assert_allclose(distance_to_path(points, path, chunk=2),
                               [0.5, 1.0, 1.0, 0.0])


def test_straight_line_walker_has_known_tracking_and_path_completed():
    """Walking parallel to a straight 8 m path 0.2 m to its side at 0.8 m/s under a 1 m/s
    forward and 0.3 m/s lateral command, the target moving at 0.8 m/s just ahead: tracking
    error 0.2 m, velocity errors 0.2 and 0.3 m/s, half the path done in 5 s; a fall at 2 s
    stops the credit there."""
    def line(u):
        return np.stack([8.0 * u, np.zeros_like(u)], axis=-1)

    t = np.arange(0, 5, 0.04)
    rows = pd.DataFrame({
        "trajectory": "line", "time": t, "x": 0.8 * t, "y": 0.2, "target_x": 0.8 * t,
        "target_y": 0.0, "command_vx": 1.0, "command_vy": 0.3, "vx": 0.8, "vy": 0.0,
        "fell": False,
    })
    summary = target_following.summarise(rows, line, target_speed=0.8)
    assert summary["trajectory"] == "line"
    assert summary["tracking_error"] == pytest.approx(0.2)
    assert summary["path_completed"] == pytest.approx(0.5, abs=0.01)  # 4 of 8 m in 5 s
    assert math.isnan(summary["fall_time"]) and summary["fell"] is False
    assert summary["velocity_tracking_error"] == pytest.approx(math.hypot(0.2, 0.3))
    fallen = rows[rows["time"] < 2.0].assign(fell=lambda r: r["time"] >= 1.96)
    summary = target_following.summarise(fallen, line, target_speed=0.8)
    assert summary["fall_time"] == pytest.approx(2.0) and summary["fell"] is True
    assert summary["path_completed"] == pytest.approx(0.2, abs=0.01)  # 1.6 of 8 m


def test_a_robot_left_behind_is_not_credited_with_the_path():
    """A robot standing at the start while the target walks away: the error grows with the
    target's distance (not small because the target stopped), no path beyond the start."""
    def line(u):
        return np.stack([8.0 * u, np.zeros_like(u)], axis=-1)

    t = np.arange(0, 20, 0.04)
    target = np.minimum(0.8 * t, 8.0)
    rows = pd.DataFrame({
        "trajectory": "line", "time": t, "x": 0.0, "y": 0.0, "target_x": target,
        "target_y": 0.0, "command_vx": 1.0, "command_vy": 0.0, "vx": 0.0, "vy": 0.0,
        "fell": False,
    })
    summary = target_following.summarise(rows, line, target_speed=0.8)
    moving = target[0.8 * t < 8.0]
    assert summary["tracking_error"] == pytest.approx(np.sqrt(np.mean(moving**2)))
    assert summary["path_completed"] == pytest.approx(0.3 / 8.0, abs=0.005)
