"""The robustness scenes and the success rule (section IV-E), without the physics.

The paper's four tests (`PAPER_SCENES`, its reading of each: the headline rows) and the graded
terrain scenes of issue 33 (`GRADED_SCENES`, not from the paper: how far below the paper's
field a policy still copes). Terrain geometry, and which of it the paper's words support, is
in mlpcpg/settings/terrain_specs.py.

Success rule (`robustness_success`): a trial succeeds when the robot does not fall AND covers at
least `PROGRESS_FRACTION` (70 %) of the commanded distance (commanded speed x episode length)
along its initial heading. The rule before issue 33 counted "no fall for the whole episode",
which a policy standing still, or stalling at the first stair, passes; that reading is kept
beside it as `no_fall` so that earlier results stay comparable. The 70 % is the project's
choice (the paper says only that the policies "traverse" the terrain): at 1 m/s for 10 s it
asks for 7 m, the walk check's distance (mlpcpg.evaluation.rollout.WALK_DISTANCE_PER_SPEED).
"""

from __future__ import annotations

from dataclasses import dataclass

PROGRESS_FRACTION = 0.7  # of the commanded distance a successful trial covers
CUBE_INTERVAL_S = 4.0  # [s] the paper: a 5 kg cube every 4 s
PAYLOAD_KG = 20.0  # [kg] the paper: 20 kg, 50 % of the robot's mass


@dataclass(frozen=True)
class Scene:
    """One robustness scene: the EnvConfig it adds to the env the policy trained in.

    `terrain`: an EnvConfig.terrain name (terrain_specs.TERRAIN_SPECS); `seeded_terrain`: the
    terrain's random heights are drawn from the trial seed (every trial walks another field);
    `cube_interval_s`, `payload_kg`: the disturbances of mlpcpg/envs/scenarios.py."""

    title: str  # how a table names it
    terrain: str = "flat"
    seeded_terrain: bool = False
    cube_interval_s: float | None = None
    payload_kg: float = 0.0

    def env_overrides(self, trial_seed: int) -> dict:
        """The EnvConfig overrides of this scene for trial seed `trial_seed`."""
        overrides: dict = {}
        if self.terrain != "flat":
            overrides["terrain"] = self.terrain
        if self.seeded_terrain:
            overrides["terrain_seed"] = trial_seed
        if self.cube_interval_s is not None:
            overrides["cube_interval_s"] = self.cube_interval_s
        if self.payload_kg:
            overrides["payload_kg"] = self.payload_kg
        return overrides


#: The paper's four tests, in its order; `uneven_terrain` and `stairs` are also the top grades
#: of the terrain ladder below.
PAPER_SCENES: dict[str, Scene] = {
    "uneven_terrain": Scene("blocks U(0, 0.1) m (the paper's uneven terrain, project's blocks)",
                            "bumps", seeded_terrain=True),
    "perturbation": Scene("5 kg cube every 4 s", cube_interval_s=CUBE_INTERVAL_S),
    "stairs": Scene("stairs, 0.05 m rise (the paper's stairs)", "stairs"),
    "load": Scene("20 kg payload", payload_kg=PAYLOAD_KG),
}

#: The graded terrain scenes (not from the paper), easiest first within each kind.
GRADED_SCENES: dict[str, Scene] = {
    "flat": Scene("flat ground"),
    "blocks_2cm": Scene("blocks U(0, 0.02) m", "blocks_2cm", seeded_terrain=True),
    "blocks_5cm": Scene("blocks U(0, 0.05) m", "blocks_5cm", seeded_terrain=True),
    "uneven_terrain": PAPER_SCENES["uneven_terrain"],
    "smooth_bumps_2cm": Scene("smooth bumps U(0, 0.02) m", "smooth_bumps_2cm",
                              seeded_terrain=True),
    "smooth_bumps_5cm": Scene("smooth bumps U(0, 0.05) m", "smooth_bumps_5cm",
                              seeded_terrain=True),
    "smooth_bumps_10cm": Scene("smooth bumps U(0, 0.1) m", "smooth_bumps_10cm",
                               seeded_terrain=True),
    "stairs": PAPER_SCENES["stairs"],
}

#: Every scene, the paper's first (the headline rows).
SCENES: dict[str, Scene] = {**PAPER_SCENES, **GRADED_SCENES}

#: EvalSettings.robustness_scenes -> the scenes it runs, in table order.
SCENE_SETS: dict[str, tuple[str, ...]] = {
    "paper": tuple(PAPER_SCENES), "graded": tuple(GRADED_SCENES), "all": tuple(SCENES),
}


def commanded_distance(speed: float, seconds: float) -> float:
    """[m] the distance a trial commands: forward speed [m/s] x episode length [s]."""
    return speed * seconds


def robustness_success(fell: bool, distance: float, commanded: float,
                       fraction: float = PROGRESS_FRACTION) -> bool:
    """The success rule: no fall, and at least `fraction` of the `commanded` distance [m]
    covered along the initial heading (`distance` [m])."""
    return (not fell) and distance >= fraction * commanded
