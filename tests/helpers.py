"""Helpers only the tests use: a plain Gaussian MLP actor (to check SAC on a generic task),
the readings of one MLP-CPG step, neuron by neuron, the distance of points to a path, an
untrained policy file, the frames of a rollout GIF and the budget of the tiny training runs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import torch
from PIL import Image
from torch import nn

from mlpcpg.checkpoint import save_checkpoint
from mlpcpg.cpg import TWO_PI
from mlpcpg.evaluation.interpret import JOINT_NAMES
from mlpcpg.figures.video import END_HOLD_S
from mlpcpg.policies.base import ActorOutput, bounded, mlp
from mlpcpg.policies.build import build_actor
from mlpcpg.policies.mlp_cpg import N_OSC, MLPCPGActor
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.sac_config import SACConfig
from mlpcpg.settings.train_config import TrainConfig

LOG_STD_BOUNDS = (-5.0, 1.0)
# The tiny training runs of the tests check files, determinism and resume, not learning: one
# update of 32 transitions per step keeps them cheap (the defaults, 4 updates of 128, made
# the learner most of the default suite's time) and exercises the same code.
TINY_RUN = TrainConfig(steps=240, learning_starts=80, log_interval=40, eval_interval=120,
                       eval_episodes=1, checkpoint_interval=60, replay_capacity=1000,
                       sac=SACConfig(batch_size=32, updates_per_step=1))


def budget_flags(config: TrainConfig) -> list[str]:
    """The `mlpcpg train` options that give a run started from the command line the budget
    and cadence of `config` (steps, learning start, log, evaluation and checkpoint intervals,
    evaluation episodes, replay capacity, batch size, updates per step), so that a test's
    subprocess trains what its in-process twin trains."""
    values = {"steps": config.steps, "learning-starts": config.learning_starts,
              "log-interval": config.log_interval, "eval-interval": config.eval_interval,
              "eval-episodes": config.eval_episodes,
              "checkpoint-interval": config.checkpoint_interval,
              "replay-capacity": config.replay_capacity, "batch-size": config.sac.batch_size,
              "updates-per-step": config.sac.updates_per_step}
    return [word for flag, value in values.items() for word in (f"--{flag}", str(value))]


class GaussianMLPActor(nn.Module):
    """A tanh-Gaussian MLP actor with no recurrent state, for generic gymnasium tasks (it
    keeps the locomotion actors' contract, with an empty state), so that SAC can be checked on
    a known task such as Pendulum-v1."""

    state_dim = 0

    def __init__(self, obs_dim: int, action_dim: int, hidden: int = 256):
        super().__init__()
        self.action_dim = action_dim
        self.net = mlp(obs_dim, 2 * action_dim, hidden)
        self.register_buffer("obs_scale", torch.ones(obs_dim))

    def cpg_parameters(self) -> list[nn.Parameter]:
        return []

    def state_features(self, state: torch.Tensor) -> torch.Tensor:
        return state

    def initial_state(self, batch: int, generator: torch.Generator | None = None) -> torch.Tensor:
        return torch.zeros(batch, 0)

    def forward(self, obs: torch.Tensor, state: torch.Tensor) -> ActorOutput:
        mean, log_std = self.net(obs * self.obs_scale).split(self.action_dim, dim=-1)
        return ActorOutput(
            mean=mean, log_std=bounded(log_std, *LOG_STD_BOUNDS), next_state=state,
            frequency=torch.zeros_like(mean[..., :1]), setpoint=mean,
        )


def neuron_readings(actor: MLPCPGActor, obs: np.ndarray, state: np.ndarray) -> pd.DataFrame:
    """What each CPG neuron of a trained policy does at one state, read off the network.

    `obs`: environment observation (36,); `state`: CPG state [r (12), theta (12)]. One row per
    joint: `frequency` [Hz] = theta_dot_i / 2 pi of eq. 1 (f plus the coupling and xi terms),
    `intrinsic_frequency` f [Hz], `target_amplitude` eta_i + kappa_i, `amplitude` r_i and
    `phase` theta_i [rad, wrapped] after this step, and the setpoint feedback chi_i.
    """
    with torch.no_grad():
        obs_t = torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0)
        state_t = torch.as_tensor(state, dtype=torch.float32).unsqueeze(0)
        feedback = actor.feedback_terms(obs_t, state_t)
        out = actor(obs_t, state_t)
    theta = state_t[0, N_OSC:]
    theta_new = out.next_state[0, N_OSC:]
    step = torch.remainder(theta_new - theta + np.pi, TWO_PI) - np.pi  # in (-pi, pi]
    return pd.DataFrame({
        "joint": JOINT_NAMES,
        "frequency": (step / (TWO_PI * actor.constants.dt)).numpy(),
        "intrinsic_frequency": float(feedback["frequency"][0, 0]),
        "target_amplitude": (actor.amplitude + feedback["kappa"][0]).numpy(),
        "amplitude": out.next_state[0, :N_OSC].numpy(),
        "phase": theta_new.numpy(),
        "chi": feedback["chi"][0].numpy(),
    })


def distance_to_path(points: np.ndarray, path: np.ndarray, chunk: int = 64) -> np.ndarray:
    """Shortest distance [m] from each point (n, 2) to the polyline `path` (m, 2); points are
    processed `chunk` at a time to bound memory."""
    a, ab = path[:-1], np.diff(path, axis=0)
    length2 = np.maximum((ab**2).sum(axis=1), 1e-12)
    out = np.empty(len(points))
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk, None, :]
        t = np.clip(((p - a) * ab).sum(axis=2) / length2, 0.0, 1.0)
        out[start:start + chunk] = np.linalg.norm(p - (a + t[..., None] * ab), axis=2).min(1)
    return out


def policy_file(path, weight_scale: float = 1.0, **train):
    """An untrained adaptive-curve policy.pt (weights drawn with seed 0); `weight_scale` > 1
    makes its actions wild."""
    spec = CONFIGURATIONS["adaptive-curve"].spec()
    with torch.random.fork_rng():
        torch.manual_seed(0)
        actor = build_actor(spec)
    state = {name: value * weight_scale for name, value in actor.state_dict().items()}
    return save_checkpoint(path, {
        "kind": "policy", "actor_spec": spec.to_dict(), "actor": state,
        "train_config": TrainConfig(configuration="adaptive-curve", **train).to_dict(),
    })


def gif_frames(path) -> list[np.ndarray]:
    """The RGB frames of a GIF, each checked to be shown 40 ms (25 fps), the last
    END_HOLD_S."""
    with Image.open(path) as gif:
        frames = []
        for i in range(gif.n_frames):
            gif.seek(i)
            frames.append(np.asarray(gif.convert("RGB")))
            assert gif.info["duration"] == (END_HOLD_S * 1000 if i == gif.n_frames - 1 else 40)
        return frames
