"""Soft Actor-Critic (section III-E, Table III) with the MLP-CPG losses of eq. 4-6.

One update (`SAC.update`) reads top to bottom:
1. the policy sample at s, and (without gradient, one batched pass) the next-state sample for
   the target and the setpoint chi at s' and at a perturbed s_hat for eq. 4;
2. critic regression to r + gamma (1 - done) (min_k Q'_k(s', a') - alpha log pi(a'|s'));
3. actor loss alpha log pi - min_k Q_k plus lambda_T L_T + lambda_S L_S + lambda_f L_f;
4. temperature step toward the target entropy; 5. Polyak averaging of the target critics.
"""

from __future__ import annotations

import copy
import math

import torch
from torch import nn

from mlpcpg.contract import OBS_ROBOT_DIM, PLANAR_COMMAND
from mlpcpg.policies.base import ActorOutput, sample_squashed
from mlpcpg.rl.critic import TwinQ
from mlpcpg.rl.frequency import reference_frequency
from mlpcpg.rl.optim import FusedAdamW
from mlpcpg.rl.sac_settings import SACConfig

#: A bounded output within this fraction of its range from a bound counts as saturated.
SATURATION_MARGIN = 0.05


class SAC(nn.Module):
    """Actor, twin critics, target critics and temperature, with their optimisers."""

    def __init__(self, actor: nn.Module, obs_dim: int, action_dim: int, config: SACConfig,
                 frequency_loss: bool = False, perturbed_dims: int = OBS_ROBOT_DIM,
                 command_slice: slice | None = None):
        """`frequency_loss`: add lambda_f L_f of eq. 5 (the configuration decides).
        `perturbed_dims`: leading observation entries perturbed by the spatial regulariser
        (the robot observation, not the goal). `command_slice`: where the goal's (v_x, v_y)
        sit in the observation, for f_ref of eq. 6 (default: right after the robot part)."""
        super().__init__()
        self.config, self.actor, self.frequency_loss = config, actor, frequency_loss
        self.perturbed_dims = min(perturbed_dims, obs_dim)
        self.command_slice = command_slice or PLANAR_COMMAND
        self.scores_next_state = config.next_cpg_state == "action"
        state_feature_dim = self.actor.state_features(self.actor.initial_state(1)).shape[-1]
        self.critic = TwinQ(obs_dim + state_feature_dim * (1 + self.scores_next_state)
                            + action_dim, config.critic_hidden)
        self.target_critic = copy.deepcopy(self.critic).requires_grad_(False)
        self.log_alpha = nn.Parameter(torch.tensor(math.log(config.initial_temperature)))
        self.target_entropy = (
            -float(action_dim) if config.target_entropy is None else config.target_entropy
        )
        cpg_ids = {id(p) for p in actor.cpg_parameters()}
        groups = [{"params": [p for p in actor.parameters() if id(p) not in cpg_ids]}]
        if cpg_ids:
            groups.append({"params": actor.cpg_parameters(), "lr": config.cpg_learning_rate})
        kw = {"lr": config.learning_rate, "weight_decay": config.weight_decay}
        self.actor_opt = FusedAdamW(groups, **kw)
        self.critic_opt = FusedAdamW(self.critic.parameters(), **kw)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=config.learning_rate)
        self._online = list(self.critic.parameters())
        self._target = list(self.target_critic.parameters())

    def critic_features(self, obs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """The critics' view of (s, CPG state); the action is appended to it."""
        return torch.cat([obs * self.actor.obs_scale, self.actor.state_features(state)], dim=-1)

    def update(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """One gradient step on every loss; returns detached scalar metrics."""
        cfg = self.config
        obs, state, action, next_obs = batch["obs"], batch["state"], batch["action"], \
            batch["next_obs"]
        n = obs.shape[0]
        alpha = self.log_alpha.exp().detach()

        # 1. Policy at s (with gradient); without gradient, in one batched pass, the policy at
        #    s' (next action for the target, chi for L_T) and at the perturbed s_hat (chi for
        #    L_S): eq. 4 is applied with a stop-gradient on the neighbour, which halves the
        #    actor's backward cost.
        out = self.actor(obs, state)
        action_pi, log_prob_pi = sample_squashed(out.mean, out.log_std)
        next_state = (out.next_state.detach() if cfg.next_cpg_state == "recomputed"
                      else batch["next_state"])
        with torch.no_grad():
            noise = torch.zeros_like(obs)
            k = self.perturbed_dims
            noise[:, :k] = cfg.spatial_noise_std * torch.randn(n, k)
            neighbours = self.actor(torch.cat([next_obs, obs + noise]),
                                    torch.cat([next_state, state]))
            action_next, log_prob_next = sample_squashed(neighbours.mean[:n],
                                                         neighbours.log_std[:n])
            setpoint_next, setpoint_perturbed = neighbours.setpoint.split(n)

        # 2. Critics.
        features = self.critic_features(obs, state)
        with torch.no_grad():
            next_input = [self.critic_features(next_obs, next_state), action_next]
            if self.scores_next_state:  # where the current actor moves the CPG from s'
                next_input.append(self.actor.state_features(neighbours.next_state[:n]))
            soft_next = self.target_critic(torch.cat(next_input, -1)).min(0).values \
                - alpha * log_prob_next
            target = batch["reward"] + cfg.discount * (1.0 - batch["done"]) * soft_next
        scored, scored_pi = [features, action], [features, action_pi]
        if self.scores_next_state:
            scored.append(self.actor.state_features(next_state))
            scored_pi.append(self.actor.state_features(out.next_state))  # with gradient
        q = self.critic(torch.cat(scored, dim=-1))
        critic_loss = ((q - target) ** 2).mean(-1).sum()
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()

        # 3. Actor with the smoothness regularisers (eq. 4) and the frequency loss (eq. 5).
        q_pi = self.critic(torch.cat(scored_pi, dim=-1), detach_params=True)
        sac_loss = (alpha * log_prob_pi - q_pi.min(0).values).mean()
        temporal = (out.setpoint - setpoint_next).pow(2).sum(-1).mean()
        spatial = (out.setpoint - setpoint_perturbed).pow(2).sum(-1).mean()
        frequency = out.frequency[:, 0]
        f_ref = reference_frequency(obs[:, self.command_slice].norm(dim=-1))
        frequency_loss = (frequency - f_ref).pow(2).mean()
        actor_loss = sac_loss + cfg.temporal_weight * temporal + cfg.spatial_weight * spatial
        if self.frequency_loss:
            actor_loss = actor_loss + cfg.frequency_weight * frequency_loss
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()

        # 4. Temperature: the loss -log alpha (log pi + H_target), averaged, has the gradient
        #    -(log pi + H_target) averaged; it is set directly (no graph for one scalar).
        entropy_gap = (log_prob_pi.detach() + self.target_entropy).mean()
        alpha_loss = -self.log_alpha.detach() * entropy_gap
        self.log_alpha.grad = -entropy_gap
        self.alpha_opt.step()

        # 5. Target critics.
        with torch.no_grad():
            torch._foreach_lerp_(self._target, self._online, 1.0 - cfg.target_smoothing)

        return {
            **self._saturation(out),
            "loss/critic": critic_loss.detach(), "loss/actor": sac_loss.detach(),
            "loss/temporal": temporal.detach(), "loss/spatial": spatial.detach(),
            "loss/frequency": frequency_loss.detach(), "loss/temperature": alpha_loss.detach(),
            "temperature": alpha, "q_mean": q.detach().mean(),
            "entropy": -log_prob_pi.detach().mean(), "frequency_mean": frequency.detach().mean(),
        }

    def _saturation(self, out: ActorOutput) -> dict[str, torch.Tensor]:
        """Per output group (the actor's OUTPUT_GROUPS), the fraction of the batch's outputs
        within SATURATION_MARGIN of their range from a bound, and the mean and largest CPG
        amplitude r after the step; empty for an actor without bounded outputs (a fixed frequency
        is not an output)."""
        if out.squashed is None:
            return {}
        with torch.no_grad():
            saturated = (out.squashed.abs() > 1.0 - 2.0 * SATURATION_MARGIN).float()
            groups = self.actor.OUTPUT_GROUPS
            parts = saturated.split([size for _, size in groups], dim=-1)
            r = out.next_state[:, : self.actor.state_dim // 2]
            learned = [(name, part) for (name, _), part in zip(groups, parts, strict=True)
                       if name != "frequency" or self.actor.fixed_frequency is None]
            return {**{f"saturation/{name}": part.mean() for name, part in learned},
                    "cpg/amplitude_mean": r.mean(), "cpg/amplitude_max": r.max()}
