"""Side-by-side rollout videos (`mlpcpg video-grid`): one GIF of labelled panels, one episode
of each policy from the same seed, on one clock; bad arguments fail before any simulation."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import gif_frames, policy_file

from mlpcpg.cli import main
from mlpcpg.figures.video_grid import (
    GAP,
    label_height,
    label_strip,
    on_one_clock,
    panel_origins,
    record_video_grid,
)
from mlpcpg.settings.video_settings import VideoSettings

W, H = 64, 48  # [px] of a panel


def test_a_two_panel_grid_shows_both_labelled_panels_frame_by_frame(tmp_path):
    """Two policies for 0.04 s at 25 fps (the state after reset and after one step): two
    frames of two panels side by side, each under its own label, the same episode seed in
    both (the same policy twice gives identical panels)."""
    checkpoint = policy_file(tmp_path / "policy.pt")
    settings = VideoSettings(seconds=0.04, fps=25.0, width=W, height=H)
    out = tmp_path / "grid" / "both.gif"
    gif = record_video_grid([checkpoint, checkpoint], out, ["left one", "right"], "flat",
                            settings)
    assert gif == out
    strip = label_height(H)
    frames = gif_frames(gif)
    assert len(frames) == 2
    assert frames[0].shape == (GAP + strip + H + GAP, GAP + 2 * (W + GAP), 3)
    for frame in frames:
        for (top, left), label in zip(panel_origins(2, 2, W, strip + H), ["left one", "right"],
                                      strict=True):
            drawn = frame[top:top + strip, left:left + W].astype(int)
            expected = label_strip(label, W, strip).astype(int)
            assert (expected < 128).any()  # the label has ink
            assert np.abs(drawn - expected).max() < 40  # (GIF palette)
        left = frame[GAP + strip:GAP + strip + H, GAP:GAP + W]
        right = frame[GAP + strip:GAP + strip + H, 2 * GAP + W:2 * GAP + 2 * W]
        assert left.std() > 10 and np.array_equal(left, right)
    assert not np.array_equal(frames[0], frames[1])
    meta = json.loads(out.with_suffix(".json").read_text())
    assert [panel["label"] for panel in meta["panels"]] == ["left one", "right"]
    assert [panel["configuration"] for panel in meta["panels"]] == ["adaptive-curve"] * 2
    assert meta["size_px"] == [frames[0].shape[1], frames[0].shape[0]] and meta["frames"] == 2
    assert meta["frame_times_s"] == pytest.approx([0.0, 0.04]) and meta["seed"] == 0


def test_five_panels_in_three_columns_are_3_plus_2_the_last_row_centred():
    origins = panel_origins(5, 3, 100, 60)
    assert [top for top, _ in origins] == [GAP] * 3 + [2 * GAP + 60] * 2
    assert [left for _, left in origins[:3]] == [GAP, 2 * GAP + 100, 3 * GAP + 200]
    row_width = 3 * 100 + 2 * GAP
    second = origins[3][1], origins[4][1] + 100
    assert second[0] - GAP == pytest.approx(GAP + row_width - second[1], abs=1)


def test_panels_share_one_clock_and_a_fallen_one_holds_its_last_frame():
    class Film:
        def __init__(self, times):
            self.times = times

    times, indices = on_one_clock([Film([0.0, 0.08, 0.16, 0.24]), Film([0.0, 0.08, 0.12])])
    assert times == [0.0, 0.08, 0.12, 0.16, 0.24]
    assert indices == [[0, 0], [1, 1], [1, 2], [2, 2], [3, 2]]


@pytest.mark.parametrize(("argv", "says"), [
    (["--labels", "a", "b"], "video grid: 2 labels for 1 checkpoints"),
    (["--columns", "0"], "video grid: columns must be >= 1, got 0"),
    (["--fps", "10"], "video.fps must be the policy rate"),
], ids=["labels-miscounted", "no-columns", "bad-fps"])
def test_bad_grid_arguments_are_one_line_of_error_and_nothing_written(argv, says, tmp_path,
                                                                       capsys):
    out = tmp_path / "grid" / "g.gif"
    assert main(["video-grid", "--checkpoints", str(tmp_path / "p.pt"), "--out", str(out),
                 *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mlpcpg video-grid: error:") and says in err, err
    assert len(err.strip().splitlines()) == 1
    assert not out.parent.exists()
    with pytest.raises(ValueError, match=r"must be a \.gif"):
        record_video_grid([tmp_path / "p.pt"], tmp_path / "g.png")
    with pytest.raises(ValueError, match="checkpoint not found"):
        record_video_grid([tmp_path / "p.pt"], out)
