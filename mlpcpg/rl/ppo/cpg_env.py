"""The actor's recurrent (CPG) state carried step to step as part of the observation.

The paper's stateless reformulation (section III-C) exposes the CPG state as an input and an
output of the network. Under PPO that makes (s, c) the state of the decision process: this
wrapper holds c for every environment, hands it to the models as the observation group
"cpg_state" beside the env's "policy" group, and after each step replaces it with the actor's
next state c' = actor(s, c).next_state (deterministic given s and c: it does not depend on the
sampled action). c is a plain input of each stored sample, so PPO's update differentiates the
actor at (s, c) in one step (eq. 1-2 through psi), without back-propagation through time.
An environment that starts a new episode gets a fresh initial CPG state (section III-H, or the
actor's `cpg_start`).

Actions: rsl-rl's Gaussian samples the pre-tanh action u; the physics gets tanh(u) in (-1, 1),
as `policies.base.sample_squashed` squashes it (the tanh Jacobian cancels in PPO's ratio).

The trained actor is created by rsl-rl from the runner configuration after this env exists, so
it is attached with `bind(actor)` before the first step (`mlpcpg.rl.ppo.make_runner` does it).
Between training iterations `drain_log()` returns the means of everything logged through
extras["log"] since the last call (rsl-rl's own logger sees the same extras).
"""

from __future__ import annotations

from collections import defaultdict

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict
from torch import nn

from mlpcpg.envs.vec_env import OBS_GROUP, STATE_GROUP
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.actor_spec import ActorSpec
from mlpcpg.symmetry import observation_mirror


class CPGStateEnv(VecEnv):
    """`env` (a VecEnv with a "policy" group) with the actor's CPG state as a second group.

    Args:
        env: the physics VecEnv (mlpcpg.envs.vec_env.JueyingVecEnv).
        actor_spec: the actor whose CPG state this env carries.
        generator: random stream of the initial CPG states.
    """

    def __init__(self, env: VecEnv, actor_spec: ActorSpec,
                 generator: torch.Generator | None = None):
        self.env = env
        self.num_envs, self.num_actions = env.num_envs, env.num_actions
        self.max_episode_length, self.device, self.cfg = \
            env.max_episode_length, env.device, env.cfg
        # A template of the actor for its initial states (they use no trained parameter).
        self._template = build_actor(actor_spec)
        self.generator = generator or torch.Generator().manual_seed(0)
        self.state = self._template.initial_state(self.num_envs, self.generator)
        self.actor: nn.Module | None = None
        self._observation_mirror = observation_mirror(actor_spec.obs_dim)
        self._log: dict[str, list[torch.Tensor]] = defaultdict(list)

    @property
    def episode_length_buf(self) -> torch.Tensor:  # type: ignore[override]
        return self.env.episode_length_buf

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.env.episode_length_buf = value

    def bind(self, actor: nn.Module) -> None:
        """Advance the CPG state with `actor` (the trained one) from now on."""
        self.actor = actor

    def get_observations(self) -> TensorDict:
        obs = self.env.get_observations()
        return TensorDict({OBS_GROUP: obs[OBS_GROUP], STATE_GROUP: self.state.clone()},
                          batch_size=[self.num_envs])

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        if self.actor is None:
            raise RuntimeError("CPGStateEnv.bind(actor) must be called before the first step")
        with torch.no_grad():
            out = self.actor(self.env.get_observations()[OBS_GROUP], self.state)
        _, rewards, dones, extras = self.env.step(torch.tanh(actions))
        self.state = out.next_state.detach().clone()
        done = dones.bool()
        if done.any():
            self.state[done] = self._template.initial_state(int(done.sum()), self.generator)
        extras.setdefault("log", {})["train/frequency"] = out.frequency[:, 0]
        for key, value in extras["log"].items():
            self._log[key].append(torch.as_tensor(value, dtype=torch.float32).reshape(-1))
        return self.get_observations(), rewards, dones, extras

    def reset(self, rng_states: list[dict] | None = None) -> TensorDict:
        """Start a new episode everywhere (see JueyingVecEnv.reset), with fresh CPG states."""
        self.env.reset(rng_states)
        self.state = self._template.initial_state(self.num_envs, self.generator)
        return self.get_observations()

    def mirror_observations(self, obs: TensorDict) -> TensorDict:
        """The left-right mirror image of a batch of this env's observations (mlpcpg.symmetry):
        the env observation by `observation_mirror`, the CPG state by the actor's
        `mirror_state` (a map of the actor's kind and prior, not of its trained weights)."""
        return TensorDict({OBS_GROUP: self._observation_mirror(obs[OBS_GROUP]),
                           STATE_GROUP: self._template.mirror_state(obs[STATE_GROUP])},
                          batch_size=obs.batch_size)

    def drain_log(self) -> dict[str, list[float]]:
        """Every value logged through extras["log"] since the last call, by key (per env and
        step; episode return and length per finished episode)."""
        values = {key: torch.cat(parts).tolist() for key, parts in self._log.items()}
        self._log.clear()
        return values

    def close(self) -> None:
        self.env.close()
