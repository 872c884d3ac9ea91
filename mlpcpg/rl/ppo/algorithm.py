"""rsl-rl's PPO with the MLP-CPG losses of eq. 4-6 joined to its loss.

    loss = PPO's loss (clipped surrogate + value + entropy)
         + lambda_T L_T + lambda_S L_S + lambda_f L_f

* L_T = ||chi(s, c) - chi(s', c')||^2 between consecutive steps of one episode (eq. 4, temporal);
* L_S = ||chi(s, c) - chi(s_hat, c)||^2 with s_hat = s + N(0, delta^2) on the robot observation
  (not the goal, nor the CPG state) (eq. 4, spatial);
* L_f = (f(s, c) - f_ref(|v_hat|))^2 with f_ref of eq. 6 at the commanded speed (eq. 5), for the
  configurations whose frequency tracks the curve (adaptive-curve).

As in SAC (mlpcpg/rl/sac.py), chi of the neighbour (s', c') or (s_hat, c) enters without
gradient. PPO's mini-batches are flat samples without their successors, so for each of PPO's
gradient steps these terms are averaged over a sample of the same size drawn from the rollout
(positions whose next step belongs to the same episode; torch's global generator, so a run
stays deterministic). Their gradient joins PPO's through a step pre-hook on PPO's optimizer
(torch.optim.Optimizer.register_step_pre_hook): rsl-rl's `PPO.update` runs, per mini-batch,
zero_grad -> backward -> clip_grad_norm_ -> step, so the step follows the gradient of PPO's
loss, clipped to max_grad_norm, plus that of these terms (not clipped; their weights are small).
"""

from __future__ import annotations

from collections import defaultdict

import torch
from rsl_rl.algorithms import PPO

from mlpcpg.contract import OBS_ROBOT_DIM, PLANAR_COMMAND
from mlpcpg.envs.vec_env import OBS_GROUP, STATE_GROUP
from mlpcpg.rl.frequency import reference_frequency

#: Where the goal's (v_x, v_y) [m/s] sit in the env observation (right after the robot part).
COMMAND_SLICE = PLANAR_COMMAND


def successor_positions(dones: torch.Tensor) -> torch.Tensor:
    """Flat positions t * N + i of a (T, N, 1) rollout whose next step t + 1 continues the
    same episode (not done at t, t < T - 1); the successor of position p is p + N."""
    return (dones[:-1, :, 0] == 0).reshape(-1).nonzero()[:, 0]


class CPGPPO(PPO):
    """PPO plus eq. 4-6 (module docstring). The actor must be a CPGActorModel.

    Args (beyond rsl_rl.algorithms.PPO's):
        temporal_weight: lambda_T.
        spatial_weight: lambda_S.
        spatial_noise_std: delta, std of the perturbation of the robot observation.
        frequency_weight: lambda_f (0: no frequency loss).
    """

    def __init__(self, actor, critic, storage, *, temporal_weight: float = 0.0,
                 spatial_weight: float = 0.0, spatial_noise_std: float = 0.05,
                 frequency_weight: float = 0.0, **ppo_options):
        super().__init__(actor, critic, storage, **ppo_options)
        self.temporal_weight, self.spatial_weight = temporal_weight, spatial_weight
        self.spatial_noise_std, self.frequency_weight = spatial_noise_std, frequency_weight
        self._auxiliary: dict[str, list[float]] = defaultdict(list)  # values of this update
        #: the loss dict of the last update (rsl-rl's runner hands it only to its own logger)
        self.last_losses: dict[str, float] = {}
        if temporal_weight or spatial_weight or frequency_weight:
            self.optimizer.register_step_pre_hook(self._add_auxiliary_gradient)

    def auxiliary_losses(self, batch_size: int) -> dict[str, torch.Tensor]:
        """L_T, L_S and L_f on `batch_size` positions of the stored rollout (with gradient)."""
        st = self.storage
        steps, envs = st.num_transitions_per_env, st.num_envs
        valid = successor_positions(st.dones)
        if valid.numel() == 0:  # every step of the rollout ended an episode
            valid = torch.arange((steps - 1) * envs, device=st.dones.device)
        pick = valid[torch.randint(valid.numel(), (batch_size,), device=valid.device)]
        flat = st.observations.flatten(0, 1)
        obs, state = flat[OBS_GROUP][pick], flat[STATE_GROUP][pick]
        next_obs, next_state = flat[OBS_GROUP][pick + envs], flat[STATE_GROUP][pick + envs]
        actor = self.actor.actor
        out = actor(obs, state)
        with torch.no_grad():
            noise = torch.zeros_like(obs)
            noise[:, :OBS_ROBOT_DIM] = self.spatial_noise_std * torch.randn(
                batch_size, OBS_ROBOT_DIM, device=obs.device)
            neighbours = actor(torch.cat([next_obs, obs + noise]),
                               torch.cat([next_state, state]))
            setpoint_next, setpoint_perturbed = neighbours.setpoint.split(batch_size)
        f_ref = reference_frequency(obs[:, COMMAND_SLICE].norm(dim=-1))
        return {
            "temporal": (out.setpoint - setpoint_next).pow(2).sum(-1).mean(),
            "spatial": (out.setpoint - setpoint_perturbed).pow(2).sum(-1).mean(),
            "frequency": (out.frequency[:, 0] - f_ref).pow(2).mean(),
        }

    def _add_auxiliary_gradient(self, optimizer, args, kwargs) -> None:
        """Step pre-hook: add the gradient of the weighted terms to PPO's (module docstring)."""
        size = self.storage.num_envs * self.storage.num_transitions_per_env \
            // self.num_mini_batches
        losses = self.auxiliary_losses(size)
        total = (self.temporal_weight * losses["temporal"]
                 + self.spatial_weight * losses["spatial"]
                 + self.frequency_weight * losses["frequency"])
        total.backward()
        for name, value in losses.items():
            self._auxiliary[name].append(value.item())

    def update(self) -> dict[str, float]:
        """PPO's update; the loss dict gains the mean of each term over its gradient steps."""
        self._auxiliary.clear()
        losses = super().update()
        self.last_losses = {**losses, **{name: sum(v) / len(v)
                                         for name, v in self._auxiliary.items()}}
        return self.last_losses
