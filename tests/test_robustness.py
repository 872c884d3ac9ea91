"""The graded robustness scenes: seeded terrain geometry, the progress success rule, and the
robustness table built from them (issue 33, item 2)."""

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest

from mlpcpg.envs.simulator import pybullet as p
from mlpcpg.envs.terrain import make_terrain
from mlpcpg.evaluation import robustness
from mlpcpg.evaluation.robustness_table import write_robustness_table
from mlpcpg.evaluation.table_files import write_table
from mlpcpg.seeds import robustness_trial_seed
from mlpcpg.settings.env_config import TERRAINS, EnvConfig
from mlpcpg.settings.evaluation_settings import EvalSettings
from mlpcpg.settings.robustness_scenes import (
    GRADED_SCENES,
    PAPER_SCENES,
    SCENE_SETS,
    SCENES,
    commanded_distance,
    robustness_success,
)
from mlpcpg.settings.terrain_specs import (
    TERRAIN_SPECS,
    BlockField,
    Flat,
    SmoothBumpField,
    Stairs,
)

FIELDS = {name: spec for name, spec in TERRAIN_SPECS.items()
          if isinstance(spec, BlockField | SmoothBumpField)}


def heights(name: str, seed: int) -> np.ndarray:
    return TERRAIN_SPECS[name].generate(np.random.default_rng(seed))


# ---------------------------------------------------------------- geometry, without physics


def test_the_graded_terrains_are_named_and_known_to_the_env_config():
    assert {"blocks_2cm", "blocks_5cm", "bumps", "smooth_bumps_2cm", "smooth_bumps_5cm",
            "smooth_bumps_10cm", "stairs", "flat"} == set(TERRAINS)
    assert {spec.max_height for spec in FIELDS.values()} == {0.02, 0.05, 0.10}
    for name in TERRAINS:
        assert EnvConfig(terrain=name).terrain == name


@pytest.mark.parametrize("name", sorted(FIELDS))
def test_field_heights_lie_in_their_range_and_use_it(name):
    spec, h = FIELDS[name], heights(name, 3)
    assert h.min() >= 0.0 and h.max() <= spec.max_height + 1e-12
    assert h.max() > 0.8 * spec.max_height  # the range is used, not only its bottom
    points = np.random.default_rng(0).uniform([0, -5], [26, 5], size=(500, 2))
    under = [spec.height_at(h, x, y) for x, y in points]
    assert min(under) >= 0.0 and max(under) <= spec.max_height + 1e-12


@pytest.mark.parametrize("name", sorted(FIELDS))
def test_a_field_is_deterministic_for_its_seed(name):
    np.testing.assert_array_equal(heights(name, 11), heights(name, 11))
    assert not np.array_equal(heights(name, 11), heights(name, 12))


def test_one_seed_gives_the_same_field_at_every_grade():
    """Block fields of one seed differ in height only: the same uniform draws, scaled."""
    np.testing.assert_allclose(heights("blocks_2cm", 5) / 0.02, heights("bumps", 5) / 0.1,
                               atol=1e-12)
    np.testing.assert_allclose(heights("smooth_bumps_5cm", 5) / 0.05,
                               heights("smooth_bumps_10cm", 5) / 0.1, atol=1e-12)


def test_the_paper_height_block_field_is_the_projects_first_field():
    """`bumps` draws U(0, 0.1) per 0.4 m cell in the order of the first field and rounds to
    5 mm, so the committed bump results stand on the same blocks."""
    rng = np.random.default_rng(9)
    first = np.round(rng.uniform(0.0, 0.1, size=(60, 20)) / 0.005) * 0.005
    np.testing.assert_array_equal(heights("bumps", 9), first)
    spec = TERRAIN_SPECS["bumps"]
    assert (spec.cell, spec.start_x, spec.cells_x, spec.cells_y) == (0.4, 1.0, 60, 20)


def test_blocks_are_flat_topped_tiles_in_height_classes():
    spec, h = TERRAIN_SPECS["blocks_5cm"], heights("blocks_5cm", 2)
    levels = h / spec.quantum
    np.testing.assert_allclose(levels, np.round(levels), atol=1e-9)
    # constant over a tile, a step at its border
    x0, y0 = spec.origin + 0.4 * np.array([3, 4])
    tops = [spec.height_at(h, x0 + dx, y0 + dy) for dx in (0.01, 0.2, 0.39)
            for dy in (0.01, 0.39)]
    assert len(set(tops)) == 1 and tops[0] == h[3, 4]
    assert spec.height_at(h, 0.99, 0.0) == 0.0 and spec.height_at(h, 1.01, 0.0) == h[0, 10]


def test_smooth_bumps_are_raised_cosines_that_meet_the_ground_without_a_step():
    spec = TERRAIN_SPECS["smooth_bumps_10cm"]
    rng = np.random.default_rng(4)
    peaks = spec.peaks(rng)
    h = spec.generate(np.random.default_rng(4))
    assert h.shape == spec.samples == (601, 201)
    # zero on every cell border, the peak at the cell centre
    borders = h[::10, :], h[:, ::10]
    assert max(np.abs(b).max() for b in borders) < 1e-12
    np.testing.assert_allclose(h[5::10, 5::10], peaks, atol=1e-12)
    # smooth: no jump between neighbouring samples beyond the steepest slope pi h / cell
    steepest = np.pi * spec.max_height / spec.cell
    assert np.abs(np.diff(h, axis=0)).max() <= steepest * spec.resolution * 1.001
    assert np.abs(np.diff(h, axis=1)).max() <= steepest * spec.resolution * 1.001
    # height_at interpolates the samples: within res^2 / 8 x (curvature along x + along y)
    # of the analytic surface, 5 mm at 0.1 m
    points = np.random.default_rng(1).uniform(spec.origin, spec.origin + spec.size, (400, 2))
    exact = spec.surface(peaks, points[:, 0], points[:, 1])
    under = np.array([spec.height_at(h, x, y) for x, y in points])
    assert np.abs(under - exact).max() < 0.005
    assert spec.height_at(h, 0.5, 0.0) == 0.0 and spec.height_at(h, 30.0, 0.0) == 0.0


def test_stairs_rise_in_paper_steps_and_end_at_their_landing():
    spec = Stairs()
    under = [spec.height_at(np.zeros(0), x, 0.0) for x in np.arange(0.0, 26.0, 0.01)]
    rises = np.unique(np.round(np.diff(under), 6))
    assert set(rises) == {0.0, 0.05, -0.6}  # up 12 steps, down off the landing's far end
    assert max(under) == pytest.approx(12 * 0.05)
    assert spec.height_at(np.zeros(0), 2.0, 4.5) == 0.0  # beside the 8 m wide flight


def test_terrain_specs_are_typed_and_checked():
    with pytest.raises(ValueError, match="max_height"):
        BlockField(-0.1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        TERRAIN_SPECS["bumps"].max_height = 0.2
    assert Flat().height_at(Flat().generate(np.random.default_rng(0)), 3.0, 1.0) == 0.0


# ---------------------------------------------------------------- the PyBullet bodies


@pytest.mark.parametrize("name", TERRAINS)
def test_the_built_ground_is_where_height_at_says(name):
    """Rays cast down onto the PyBullet bodies hit the ground at height_at (within the 3 mm
    by which a heightfield's triangles depart from its bilinear reading), on and off the
    patch."""
    client = p.connect(p.DIRECT)
    try:
        terrain = make_terrain(name, client, 1.0, np.random.default_rng(8))
        points = np.random.default_rng(2).uniform([-1, -5], [27, 5], size=(600, 2))
        hits = p.rayTestBatch([[x, y, 1.0] for x, y in points],
                              [[x, y, -1.0] for x, y in points], physicsClientId=client)
        ground = np.array([hit[3][2] for hit in hits])
        under = np.array([terrain.height_at(x, y) for x, y in points])
        tolerance = 0.003 if isinstance(terrain.spec, SmoothBumpField) else 1e-5
        assert np.abs(ground - under).max() < tolerance
        assert set(hit[0] for hit in hits) <= set(terrain.body_ids)
    finally:
        p.disconnect(client)


# ---------------------------------------------------------------- the success rule


def test_success_needs_no_fall_and_seventy_percent_of_the_commanded_distance():
    commanded = commanded_distance(1.0, 10.0)
    assert commanded == 10.0
    assert robustness_success(False, 7.0, commanded)
    assert not robustness_success(False, 6.99, commanded)  # survived, stalled: the old pass
    assert not robustness_success(True, 9.5, commanded)  # fell
    assert not robustness_success(False, 0.0, commanded)  # stood still
    assert robustness_success(False, 5.0, commanded, fraction=0.5)


def test_the_scene_sets_keep_the_papers_tests_first():
    assert tuple(PAPER_SCENES) == ("uneven_terrain", "perturbation", "stairs", "load")
    assert SCENE_SETS["all"][:4] == tuple(PAPER_SCENES)
    assert set(SCENE_SETS["all"]) == set(PAPER_SCENES) | set(GRADED_SCENES)
    assert {"uneven_terrain", "stairs"} <= set(GRADED_SCENES)
    assert SCENES["uneven_terrain"].env_overrides(7) == {"terrain": "bumps", "terrain_seed": 7}
    assert SCENES["smooth_bumps_5cm"].env_overrides(3) == {"terrain": "smooth_bumps_5cm",
                                                           "terrain_seed": 3}
    assert SCENES["stairs"].env_overrides(3) == {"terrain": "stairs"}
    assert SCENES["flat"].env_overrides(3) == {}
    assert SCENES["load"].env_overrides(3) == {"payload_kg": 20.0}


def test_robustness_trial_seeds_stay_apart():
    assert robustness_trial_seed(1, 9) == 1009
    with pytest.raises(ValueError, match="trial"):
        robustness_trial_seed(1, 1000)


def test_settings_name_the_scene_set_and_the_fraction():
    assert EvalSettings().robustness_scenes == "all"
    assert EvalSettings().progress_fraction == 0.7
    with pytest.raises(ValueError, match="robustness_scenes"):
        EvalSettings(robustness_scenes="lava")
    with pytest.raises(ValueError, match="progress_fraction"):
        EvalSettings(progress_fraction=1.5)


def test_the_robustness_table_reads_both_rules(monkeypatch):
    """A fake rollout that stands still on flat ground, walks 8 of 10 m on the block fields,
    stalls at 5 m on the smooth bumps and falls on the stairs: each row's success and no_fall
    follow, and every trial of a seeded scene walks its own field."""
    seen = []

    def fake_rollout(actor, env, seed, command):
        cfg = env.config
        seen.append((cfg.terrain, cfg.terrain_seed, seed))
        x = {"flat": 0.0, "stairs": 9.0}.get(cfg.terrain,
                                             5.0 if cfg.terrain.startswith("smooth") else 8.0)
        return pd.DataFrame({"x": [0.0, x], "fell": [False, cfg.terrain == "stairs"],
                             "cmd_vx": command[0], "vx": [0.0, 1.0]})

    monkeypatch.setattr(robustness, "rollout", fake_rollout)
    settings = EvalSettings(seed=1, trials=2, robustness_seconds=10.0,
                            robustness_scenes="graded")
    table = robustness.robustness(None, settings)
    assert tuple(table["scenario"].unique()) == tuple(GRADED_SCENES)
    assert (table["commanded_distance"] == 10.0).all()
    assert table["trial_seed"].tolist() == [1000, 1001] * len(GRADED_SCENES)
    by_scene = table.groupby("scenario")[["success", "no_fall"]].all()
    assert by_scene.loc["flat"].tolist() == [False, True]  # stood still: old pass, new fail
    assert by_scene.loc["blocks_5cm"].tolist() == [True, True]
    assert by_scene.loc["smooth_bumps_2cm"].tolist() == [False, True]
    assert by_scene.loc["stairs"].tolist() == [False, False]
    assert ("blocks_2cm", 1000, 1000) in seen and ("blocks_2cm", 1001, 1001) in seen


def test_the_robustness_table_gives_both_rules_with_intervals_for_new_and_old_tables(tmp_path):
    """A new robustness.csv and one from before the progress rule (its `success` meant no
    fall; its settings in provenance.json) read into one table, the paper's scenes first."""
    new = pd.DataFrame({"scenario": ["blocks_2cm"] * 2 + ["stairs"] * 2, "trial": [0, 1] * 2,
                        "trial_seed": [1000, 1001] * 2, "success": [True, False, False, False],
                        "no_fall": [True, True, True, False], "distance": [9.0, 3.0, 1.0, 1.0],
                        "commanded_distance": 10.0, "velocity_tracking_error": 0.1})
    old = new[["scenario", "trial", "trial_seed", "distance", "velocity_tracking_error"]]\
        .assign(success=[True, True, True, False])  # no fall, the old rule
    write_table(tmp_path / "new", "robustness.csv", new, "fixed-3hz", 0)
    (tmp_path / "old").mkdir()  # as the code before wrote it: no no_fall column
    old.assign(configuration="adaptive-curve", seed=1).to_csv(
        tmp_path / "old" / "robustness.csv", index=False)
    (tmp_path / "old" / "provenance.json").write_text(json.dumps({"config": {"settings": {
        "robustness_speed": 1.0, "robustness_seconds": 10.0}}, "git_commit": "abc"}))
    md, js = write_robustness_table([tmp_path / "new", tmp_path / "old"], tmp_path / "t.md",
                                    "Graded", "python -m x")
    text = md.read_text()
    success, no_fall = text.split("## No fall")
    stairs = next(line for line in success.splitlines() if "stairs" in line)
    assert stairs.startswith("| **stairs") and stairs.endswith(
        "| 0/2 [0.00, 0.66] | 0/2 [0.00, 0.66] |")  # the paper's scene, bold, first
    assert success.index("**stairs") < success.index("blocks U(0, 0.02) m")
    blocks = next(line for line in no_fall.splitlines() if "blocks U(0, 0.02)" in line)
    assert blocks.endswith("| 2/2 [0.34, 1.00] | 2/2 [0.34, 1.00] |")
    record = json.loads(js.read_text())
    assert record["config"]["command"] == "python -m x" and "git_commit" in record
    first, second = record["results"]  # sorted: adaptive-curve (old) first
    assert (first["configuration"], first["made"]["git_commit"]) == ("adaptive-curve", "abc")
    assert first["scenes"]["blocks_2cm"]["success"]["count"] == 1  # 9 m of 10 m
    assert second["scenes"]["blocks_2cm"]["no_fall"] == {"count": 2, "ci": [
        pytest.approx(0.342, abs=1e-3), 1.0]}
