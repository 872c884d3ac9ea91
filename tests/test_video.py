"""Rollout videos (`mlpcpg video`): a GIF of the whole episode at the asked frame rate, with a
sidecar saying whether and when the robot fell; bad settings fail before any simulation."""

from __future__ import annotations

import json

import numpy as np
import pybullet as p
import pytest
from helpers import gif_frames, policy_file
from PIL import Image

from mlpcpg.checkpoint import CheckpointError
from mlpcpg.cli import main
from mlpcpg.evaluation.rollout import rollout
from mlpcpg.figures.catalog import SCENARIOS
from mlpcpg.figures.scene import (
    FOLLOW_DISTANCE,
    follow_targets,
    following_camera,
    scene_env,
)
from mlpcpg.figures.video import END_HOLD_S, record_video
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.video_settings import VideoSettings, frame_stride

TINY = {"width": 64, "height": 48}  # [px]


def test_video_shows_the_whole_episode_at_the_frame_rate(tmp_path):
    """0.4 s at 25 fps: the state after reset and after each of the 10 policy steps, each
    frame shown for 40 ms; the untrained policy stands, so nothing ends it early. The run
    trained without filters is filmed without them."""
    checkpoint = policy_file(tmp_path / "policy.pt", filters=False)
    settings = VideoSettings(seconds=0.4, fps=25.0, **TINY)
    gif = record_video(checkpoint, "flat", tmp_path / "videos", settings)
    assert gif == tmp_path / "videos" / "flat.gif"
    frames = gif_frames(gif)
    assert len(frames) == round(settings.seconds * settings.fps) + 1
    assert frames[0].shape == (48, 64, 3)
    assert any(not np.array_equal(frames[0], frame) for frame in frames[1:])
    meta = json.loads((tmp_path / "videos" / "flat.json").read_text())
    assert meta["fell"] is False and meta["fall_time_s"] is None
    assert meta["episode_s"] == pytest.approx(0.4)
    assert meta["frame_times_s"] == pytest.approx(np.arange(11) * 0.04)
    assert meta["config"]["env_overrides"] == {"observation_filter_hz": None,
                                              "action_filter_hz": None}
    assert meta["config"]["scenario"] == "flat" and meta["seed"] == 0
    assert {"package_version", "git_commit", "started", "finished"} <= set(meta)
    assert sorted(p.name for p in (tmp_path / "videos").iterdir()) == ["flat.gif", "flat.json"]


def test_a_fall_ends_the_video_on_the_fall_and_is_recorded(tmp_path):
    """A wild untrained policy falls after 0.64 s (16 steps); at 8.33 fps (every 3rd step)
    the frames are steps 0, 3, ..., 15 and the fall at 16, shown until the loop restarts."""
    checkpoint = policy_file(tmp_path / "wild.pt", weight_scale=5.0)
    settings = VideoSettings(seconds=3.0, fps=25 / 3, **TINY)
    gif = record_video(checkpoint, "flat", tmp_path, settings)
    meta = json.loads(gif.with_suffix(".json").read_text())
    assert meta["fell"] is True
    assert meta["fall_time_s"] == pytest.approx(0.64) == meta["episode_s"]
    assert meta["frame_times_s"] == pytest.approx([0.0, 0.12, 0.24, 0.36, 0.48, 0.6, 0.64])
    with Image.open(gif) as image:
        assert image.n_frames == meta["frames"] == 7
        delays = []
        for i in range(image.n_frames):
            image.seek(i)
            delays.append(image.info["duration"])
    assert delays == [120] * 5 + [40, END_HOLD_S * 1000]


@pytest.mark.parametrize(("settings", "message"), [
    ({"fps": 30.0}, "video.fps must be a finite number in (0, 25] [Hz], got 30.0"),
    ({"fps": 10.0}, "video.fps must be the policy rate of 25 Hz divided by a whole number "
                    "(25, 12.5, 8.333, 6.25, 5, ...), got 10"),
    ({"seconds": 0.0}, "video.seconds must be a finite number > 0 [s], got 0.0"),
    ({"width": 8}, "video.width must be an integer >= 16, got 8"),
], ids=["fps-above-policy-rate", "fps-not-a-divisor", "no-time", "too-narrow"])
def test_bad_settings_fail_naming_the_field_and_allowed_values(settings, message):
    with pytest.raises(ValueError) as error:
        VideoSettings(**settings)
    assert str(error.value) == message


def test_bad_inputs_fail_before_any_simulation(tmp_path, capsys):
    out = tmp_path / "videos"
    with pytest.raises(ValueError, match="unknown scenario 'moon'; allowed: " +
                       ", ".join(SCENARIOS)):
        record_video(tmp_path / "policy.pt", "moon", out)
    with pytest.raises(CheckpointError, match=r"checkpoint not found: .*missing\.pt"):
        record_video(tmp_path / "missing.pt", "flat", out)
    # the command line: one line of error, nothing written
    checkpoint = str(policy_file(tmp_path / "policy.pt"))
    for argv, says in [
        (["--checkpoint", checkpoint, "--fps", "50"],
         "video.fps must be a finite number in (0, 25]"),
        (["--checkpoint", str(tmp_path / "nope.pt")], "checkpoint not found"),
    ]:
        assert main(["video", "--out", str(out), *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("mlpcpg video: error:") and says in err, err
        assert len(err.strip().splitlines()) == 1
        assert not out.exists() or not any(out.iterdir())
    with pytest.raises(SystemExit):  # argparse names --scenario and the allowed scenes
        main(["video", "--checkpoint", checkpoint, "--out", str(out), "--scenario", "moon"])
    err = capsys.readouterr().err
    assert "argument --scenario: invalid choice: 'moon'" in err
    assert all(name in err.splitlines()[-1] for name in SCENARIOS)


def test_frame_stride_at_the_rate_of_the_trained_env():
    assert frame_stride(25.0) == 1 and frame_stride(12.5) == 2 and frame_stride(5.0) == 5
    assert frame_stride(10.0, policy_dt=0.05) == 2  # a 20 Hz policy
    with pytest.raises(ValueError, match="policy rate of 20 Hz"):
        frame_stride(25.0, policy_dt=0.05)


def test_following_camera_goes_through_a_steady_walk_and_smooths_the_sway():
    """At 2 m/s the targets are the base positions, to both ends of the path (no lag); a
    2 Hz, 5 cm sway of the gait is all but gone (halved at the very ends, which see it on one
    side only); a fall (a 0.3 m drop) is eased in over several steps."""
    dt = 0.04
    t = np.arange(101) * dt
    walk = np.stack([2.0 * t, np.full_like(t, 0.1), np.full_like(t, 0.5)], axis=1)
    assert follow_targets(walk, dt) == pytest.approx(walk, abs=1e-9)
    sway = np.zeros_like(walk)
    sway[:, 1:] = 0.05 * np.sin(2 * np.pi * 2.0 * t)[:, None]
    error = np.abs(follow_targets(walk + sway, dt) - walk).max(axis=1)
    assert error[25:-25].max() < 0.001 and error.max() < 0.03
    drop = walk.copy()
    drop[50:, 2] -= 0.3
    heights = follow_targets(drop, dt)[:, 2]
    assert heights.min() > 0.2 - 0.02 and heights.max() < 0.5 + 0.02  # little overshoot
    assert np.count_nonzero(np.abs(np.diff(heights)) > 0.01) >= 5


def image_points(camera, client, points, width, height) -> np.ndarray:
    """Pixel (column, row) of world `points` (n, 3) in the camera's picture."""
    view, proj = (np.array(m).reshape(4, 4).T for m in camera.matrices(client, width, height))
    clip = (proj @ view @ np.c_[points, np.ones(len(points))].T).T
    ndc = clip[:, :2] / clip[:, 3:]
    return np.c_[(ndc[:, 0] + 1) / 2 * width, (1 - ndc[:, 1]) / 2 * height]


def test_the_video_camera_follows_the_base_from_2_m_with_the_feet_in_the_frame():
    """Along a 1 m/s walk the camera's target moves with the base, 2 m from it; in the
    default 640 x 360 frame the standing robot's feet, hips and trunk are inside the picture,
    the robot over a quarter of its height (a frame rendered to check the size)."""
    settings = VideoSettings()
    assert (settings.width, settings.height) == (640, 360)
    dt = 0.04
    env = scene_env("flat", {}, 1.0)
    try:
        env.reset(seed=0)
        base, _ = p.getBasePositionAndOrientation(env.robot, physicsClientId=env.client)
        feet = np.array([s[0] for s in p.getLinkStates(env.robot, env.foot_links,
                                                         physicsClientId=env.client)])
        hips = np.array([s[0] for s in p.getLinkStates(env.robot, env.hip_links,
                                                         physicsClientId=env.client)])
        t = np.arange(76) * dt
        walk = np.asarray(base) + np.c_[1.0 * t, np.zeros_like(t), np.zeros_like(t)]
        view = following_camera(walk, dt)
        for i in (0, 40, 75):
            camera = view({"time": t[i]})
            assert camera.distance == FOLLOW_DISTANCE
            assert camera.target[:2] == pytest.approx(tuple(walk[i, :2]), abs=1e-6)
            assert camera.target[2] < walk[i, 2]  # aimed below the trunk, toward the feet
        camera = view({"time": t[40]})
        shift = walk[40] - walk[0]
        trunk_top = np.asarray(base) + np.array([0.0, 0.0, 0.15])
        pixels = image_points(camera, env.client, np.vstack([feet, hips, trunk_top]) + shift,
                              settings.width, settings.height)
        margin = 0.05 * settings.height
        assert (pixels[:, 0] > margin).all() and (pixels[:, 0] < settings.width - margin).all()
        assert (pixels[:, 1] > margin).all() and (pixels[:, 1] < settings.height - margin).all()
        assert pixels[:4, 1].max() - pixels[-1, 1] > 0.25 * settings.height
        frame = camera.render(env.client, settings.width, settings.height)
        assert frame.shape == (360, 640, 3) and frame.std() > 10
    finally:
        env.close()


def test_rollout_observes_the_state_after_reset_first(tmp_path):
    """Frame 0 is the robot standing where reset put it (not where the world was built, 1 m
    up), then one observation per step."""
    spec = CONFIGURATIONS["adaptive-curve"].spec()
    seen = []
    env = scene_env("flat", {}, 1.0)
    try:
        trace = rollout(build_actor(spec).eval(), env, 0, np.array([1.0, 0.0, 0.0]), steps=3,
                        observe=lambda info: seen.append((info["time"],
                                                          float(info["base_position"][2]))))
    finally:
        env.close()
    assert [t for t, _ in seen] == pytest.approx([0.0, 0.04, 0.08, 0.12])
    assert seen[0][1] < 0.9 and len(trace) == 3
