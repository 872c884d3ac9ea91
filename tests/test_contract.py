"""The env-policy contract (mlpcpg/contract.py): one definition of layout and time step."""

import subprocess
import sys

import numpy as np
import pytest

from mlpcpg import contract
from mlpcpg.cpg import CPGConstants
from mlpcpg.envs.jueying import JueyingEnv
from mlpcpg.policies.phase_mlp import PhaseMLPActor
from mlpcpg.settings.env_config import EnvConfig, InitDistribution


def test_the_cpg_steps_with_the_policy_time_step():
    assert EnvConfig().policy_dt == contract.POLICY_DT == CPGConstants().dt == 0.04
    assert PhaseMLPActor(contract.OBS_DIM).dt == contract.POLICY_DT


@pytest.mark.parametrize("rates", [{"action_repeat": 20}, {"physics_dt": 0.002},
                                   {"physics_dt": 0.0005, "action_repeat": 40}])
def test_a_policy_step_other_than_the_cpgs_is_refused(rates):
    """The CPG integrates one Euler step of POLICY_DT per env step, so an env whose physics
    step x action repeat differs from it would desynchronise the oscillators from the robot."""
    with pytest.raises(ValueError, match=r"env\.physics_dt x env\.action_repeat must be the "
                                         r"policy step mlpcpg\.contract\.POLICY_DT = 0\.04 s"):
        EnvConfig(**rates)


def test_a_policy_step_of_other_rates_with_the_same_product_is_kept():
    config = EnvConfig(physics_dt=0.002, action_repeat=20)
    assert config.policy_dt == contract.POLICY_DT and config.max_episode_steps == 250


def test_observation_slices_tile_the_observation_of_the_env():
    env = JueyingEnv(EnvConfig(init=InitDistribution.preset("forward")))
    try:
        obs, _ = env.reset(seed=0, options={"command": [1.0, 0.2, -0.3]})
        assert obs.shape == (contract.OBS_DIM,)
        parts = (contract.BASE_VELOCITY, contract.ANGULAR_VELOCITY, contract.GRAVITY,
                 contract.JOINT_ANGLES, contract.JOINT_VELOCITIES, contract.GOAL)
        covered = np.concatenate([np.arange(contract.OBS_DIM)[s] for s in parts])
        assert covered.tolist() == list(range(contract.OBS_DIM))
        assert np.allclose(obs[contract.GOAL], [1.0, 0.2, -0.3])
        assert np.allclose(obs[contract.PLANAR_COMMAND], [1.0, 0.2])
        assert np.allclose(obs[contract.GRAVITY], [0.0, 0.0, -1.0], atol=0.05)  # upright
        assert np.allclose(obs[contract.JOINT_ANGLES], env.nominal_q, atol=0.5)
    finally:
        env.close()


def test_policies_and_learners_do_not_import_the_simulator():
    code = ("import sys; import mlpcpg.policies.mlp_cpg, mlpcpg.policies.phase_mlp, "
            "mlpcpg.rl.sac, mlpcpg.cpg; print('pybullet' in sys.modules)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "False"


def test_commands_print_no_simulator_banner(tmp_path):
    result = subprocess.run([sys.executable, "-m", "mlpcpg.cli", "walk-check", "--checkpoint",
                             str(tmp_path / "missing.pt")], capture_output=True, text=True,
                            check=False)
    assert result.returncode == 2
    assert "checkpoint not found" in result.stderr
    assert "pybullet build time" not in result.stdout + result.stderr
