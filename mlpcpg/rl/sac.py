"""Soft Actor-Critic (section III-E, Table III) with the MLP-CPG losses of eq. 4-6.

One update (`SAC.update`) reads top to bottom:
1. the policy sample at s, and (without gradient, one batched pass) the next-state sample for
   the target and the setpoint chi at s' and at a perturbed s_hat for eq. 4;
2. critic regression to r + gamma (1 - done) (min_k Q'_k(s', a') - alpha log pi(a'|s'));
3. actor loss alpha log pi - min_k Q_k plus lambda_T L_T + lambda_S L_S + lambda_f L_f (and,
   with `mirror_loss_weight`, the mirror symmetry loss; not from the paper);
4. temperature step toward the target entropy; 5. Polyak averaging of the target critics.

The learner (`SACConfig.learner`, not from the paper but "sac") changes steps 2 and 5 only:
* "sac": Q' are target critics, Polyak-averaged in step 5;
* "droq" (Hiraoka et al. 2022): as "sac", with dropout and layer normalisation in the critics'
  hidden layers, for many updates per step (`updates_per_step`, `policy_delay`);
* "crossq" (Bhatt et al. 2024): no target critics and no step 5; the critics are batch
  renormalised (mlpcpg.rl.batch_renorm) and score (s, c, a) and (s', c', a') in one pass, so
  both halves share the batch statistics, and Q'(s', a') is that pass's second half, held
  constant; the actor's Q (step 3) is evaluated with the running statistics.
Actor and temperature (steps 3-4) are skipped where `update(update_actor=False)` (the
policy delay of CrossQ and DroQ).

The same update serves K runs whose networks are stacked on a leading run axis
(mlpcpg.rl.ensemble): every batch field, noise draw and output then carries that axis first,
losses are reduced over the batch axis only and summed over the runs before the backward pass,
so each run's parameters get the gradient of their own loss alone.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable

import torch
from torch import nn

from mlpcpg.contract import OBS_ROBOT_DIM, PLANAR_COMMAND
from mlpcpg.policies.base import ActorOutput, sample_squashed
from mlpcpg.rl.critic import TwinQ
from mlpcpg.rl.frequency import reference_frequency
from mlpcpg.rl.optim import FusedAdamW
from mlpcpg.settings.sac_config import SACConfig
from mlpcpg.symmetry import action_mirror, observation_mirror

#: A bounded output within this fraction of its range from a bound counts as saturated.
SATURATION_MARGIN = 0.05
#: The critics' normalisation (mlpcpg.rl.critic.CRITIC_NORMS) of each learner.
CRITIC_NORM = {"sac": "none", "droq": "layer", "crossq": "batch-renorm"}


class SAC(nn.Module):
    """Actor, twin critics, target critics and temperature, with their optimisers."""

    ADAMW: type[FusedAdamW] = FusedAdamW  # of actor and critics

    def __init__(self, actor: nn.Module, obs_dim: int, action_dim: int, config: SACConfig,
                 frequency_loss: bool = False, perturbed_dims: int = OBS_ROBOT_DIM,
                 command_slice: slice | None = None):
        """`frequency_loss`: add lambda_f L_f of eq. 5 (the configuration decides).
        `perturbed_dims`: leading observation entries perturbed by the spatial regulariser
        (the robot observation, not the goal). `command_slice`: where the goal's (v_x, v_y)
        sit in the observation, for f_ref of eq. 6 (default: right after the robot part)."""
        super().__init__()
        self.config, self.actor, self.frequency_loss = config, actor, frequency_loss
        self.obs_dim, self.action_dim = obs_dim, action_dim
        self.perturbed_dims = min(perturbed_dims, obs_dim)
        self.command_slice = command_slice or PLANAR_COMMAND
        self.mirrors = (self._transition_mirrors(actor, obs_dim) if config.uses_mirror
                        else None)
        if config.pre_squash_weight > 0 and not hasattr(actor, "OUTPUT_GROUPS"):
            raise ValueError(f"sac.pre_squash_weight > 0 needs an actor with bounded feedback "
                             f"terms (MLP-CPG); {type(actor).__name__} has none")
        state_feature_dim = self.actor.state_features(self.actor.initial_state(1)).shape[-1]
        self.critic = TwinQ(obs_dim + state_feature_dim + action_dim, config.critic_hidden,
                            norm=CRITIC_NORM[config.learner],
                            dropout=config.critic_dropout if config.learner == "droq" else 0.0,
                            renorm_warmup=config.renorm_warmup)
        self.target_critic = (copy.deepcopy(self.critic).requires_grad_(False)
                              if config.target_critics else None)
        self.log_alpha = nn.Parameter(torch.tensor(math.log(config.initial_temperature)))
        self.target_entropy = (
            -float(action_dim) if config.target_entropy is None else config.target_entropy
        )
        self._make_optimisers()

    def _make_optimisers(self) -> None:
        """AdamW for actor (the coupling and phase bias in a group of their own) and critics,
        Adam for the temperature, and the parameter lists of the Polyak step."""
        config, actor = self.config, self.actor
        cpg_ids = {id(p) for p in actor.cpg_parameters()}
        groups = [{"params": [p for p in actor.parameters() if id(p) not in cpg_ids]}]
        if cpg_ids:
            groups.append({"params": actor.cpg_parameters(), "lr": config.cpg_learning_rate})
        betas = (config.adam_beta1, 0.999)
        kw = {"lr": config.learning_rate, "weight_decay": config.weight_decay, "betas": betas}
        self.actor_opt = self.ADAMW(groups, **kw)
        critic_lr = config.critic_learning_rate or config.learning_rate
        self.critic_opt = self.ADAMW(self.critic.parameters(), **{**kw, "lr": critic_lr})
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=config.learning_rate,
                                          betas=betas)
        self._configured_lrs = [[group["lr"] for group in opt.param_groups]
                                for opt in self.optimisers]
        if self.target_critic is not None:
            self._online = list(self.critic.parameters())
            self._target = list(self.target_critic.parameters())

    @property
    def optimisers(self) -> tuple[torch.optim.Optimizer, ...]:
        """Actor, critic and temperature optimisers, in that order."""
        return self.actor_opt, self.critic_opt, self.alpha_opt

    def scale_learning_rates(self, scale: float) -> None:
        """Set every optimiser group's learning rate to `scale` times its configured one
        (SACConfig.learning_rate_scale); the configured rates are the config's, so a resumed
        run's rates do not depend on what its checkpoint stored."""
        for opt, configured in zip(self.optimisers, self._configured_lrs, strict=True):
            for group, lr in zip(opt.param_groups, configured, strict=True):
                group["lr"] = lr * scale

    @staticmethod
    def _transition_mirrors(actor: nn.Module, obs_dim: int) -> dict[str, Callable]:
        """The left-right mirror of each batch field that has one (mlpcpg.symmetry)."""
        state_mirror = getattr(actor, "mirror_state", None)
        if state_mirror is None:
            raise ValueError("a left-right mirror (sac.mirror_probability or "
                             "sac.mirror_loss_weight > 0) needs an actor whose recurrent state "
                             f"has a mirror image (MLP-CPG, the phase-MLP baseline); "
                             f"{type(actor).__name__} has none")
        obs = observation_mirror(obs_dim)
        return {"obs": obs, "next_obs": obs, "state": state_mirror, "next_state": state_mirror,
                "action": action_mirror()}

    def _mirrored(self, batch: dict[str, torch.Tensor], mask: torch.Tensor
                  ) -> dict[str, torch.Tensor]:
        """`batch` with the transitions where `mask` (the batch's leading shape) is true
        replaced by their mirror images; the reward and done flag are mirror-invariant."""
        where = mask.unsqueeze(-1)
        return {key: torch.where(where, self.mirrors[key](value), value)
                if key in self.mirrors else value for key, value in batch.items()}

    def _mirror_loss(self, obs: torch.Tensor, state: torch.Tensor, mean: torch.Tensor
                     ) -> torch.Tensor:
        """The mirror symmetry loss (Yu et al. 2018): |mu(M s, M c) - M mu(s, c)|^2 of the action
        means (pre-squash joint targets) over the joints, averaged over the batch; the gradient
        reaches both terms, so the actor is pulled toward its own mirror image from both sides."""
        mirrored = self.actor(self.mirrors["obs"](obs), self.mirrors["state"](state))
        return (mirrored.mean - self.mirrors["action"](mean)).pow(2).sum(-1).mean(-1)

    def critic_features(self, obs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """The critics' view of (s, CPG state); the action is appended to it."""
        return torch.cat([obs * self.actor.obs_scale, self.actor.state_features(state)], dim=-1)

    def draw_noise(self, batch_size: int, generator: torch.Generator | None = None
                   ) -> dict[str, torch.Tensor]:
        """The standard normal draws of one update: `action` for the policy sample at s and
        `next_action` at s', (B, action_dim) each, and `perturbation`, delta times a draw on the
        perturbed entries of the observation and zero elsewhere, (B, obs_dim). Drawn in the order
        the update used them when it drew them itself (from torch's global generator unless
        `generator` is given). With `mirror_probability` > 0, then `mirror`, (B,) booleans:
        which transitions the update mirrors."""
        action = torch.randn(batch_size, self.action_dim, generator=generator)
        perturbation = torch.zeros(batch_size, self.obs_dim)
        perturbation[:, : self.perturbed_dims] = self.config.spatial_noise_std * torch.randn(
            batch_size, self.perturbed_dims, generator=generator)
        next_action = torch.randn(batch_size, self.action_dim, generator=generator)
        noise = {"action": action, "perturbation": perturbation, "next_action": next_action}
        if self.config.mirror_probability > 0:
            noise["mirror"] = torch.rand(batch_size, generator=generator) \
                < self.config.mirror_probability
        return noise

    def update(self, batch: dict[str, torch.Tensor],
               noise: dict[str, torch.Tensor] | None = None, update_actor: bool = True
               ) -> dict[str, torch.Tensor]:
        """One gradient step on every loss (on the critics' alone unless `update_actor`);
        returns detached metrics, scalars for one run and (K,) for K stacked runs (the actor's,
        mirror and temperature losses only where they were stepped). Batch fields
        are (B, ...) or (K, B, ...); `noise` is `draw_noise`'s (stacked likewise), drawn from
        torch's global generator if not given."""
        cfg = self.config
        if noise is None:
            noise = self.draw_noise(batch["obs"].shape[-2])
        if "mirror" in noise:
            batch = self._mirrored(batch, noise["mirror"])
        obs, state, action, next_obs = batch["obs"], batch["state"], batch["action"], \
            batch["next_obs"]
        n = obs.shape[-2]
        alpha = self.log_alpha.exp().detach()
        alpha_ = alpha.unsqueeze(-1)  # broadcasts over the batch axis

        # 1. Policy at s (with gradient); without gradient, in one batched pass, the policy at
        #    s' (next action for the target, chi for L_T) and at the perturbed s_hat (chi for
        #    L_S): eq. 4 is applied with a stop-gradient on the neighbour, which halves the
        #    actor's backward cost.
        with torch.set_grad_enabled(update_actor):  # a critics-only update builds no graph
            out = self.actor(obs, state)
            action_pi, log_prob_pi = sample_squashed(out.mean, out.log_std, noise["action"])
        next_state = (out.next_state.detach() if cfg.next_cpg_state == "recomputed"
                      else batch["next_state"])
        with torch.no_grad():
            neighbours = self.actor(torch.cat([next_obs, obs + noise["perturbation"]], -2),
                                    torch.cat([next_state, state], -2))
            action_next, log_prob_next = sample_squashed(
                neighbours.mean[..., :n, :], neighbours.log_std[..., :n, :], noise["next_action"])
            setpoint_next, setpoint_perturbed = neighbours.setpoint.split(n, dim=-2)

        # 2. Critics (Q-values (..., 2, B): the critic axis before the batch axis).
        features = self.critic_features(obs, state)
        next_input = torch.cat([self.critic_features(next_obs, next_state), action_next], -1)
        scored, scored_pi = torch.cat([features, action], -1), torch.cat([features, action_pi], -1)
        if self.target_critic is None:  # CrossQ: (s, a) and (s', a') in one pass
            q, q_next = self.critic(torch.cat([scored, next_input], -2)).split(n, -1)
            q_next = q_next.detach()
        else:
            q = self.critic(scored)
            with torch.no_grad():
                q_next = self.target_critic(next_input)
        soft_next = q_next.min(-2).values - alpha_ * log_prob_next
        target = batch["reward"] + cfg.discount * (1.0 - batch["done"]) * soft_next
        critic_loss = ((q - target.unsqueeze(-2)) ** 2).mean(-1).sum(-1)
        _descend(self.critic_opt, critic_loss)

        # 3. Actor with the smoothness regularisers (eq. 4), the frequency loss (eq. 5) and
        #    the mirror symmetry loss where asked for; a batch-renormalised critic scores the
        #    policy with its running statistics (no update of them). A critics-only update
        #    (`update_actor=False`) logs the regularisers and skips the rest of steps 3-4.
        temporal = (out.setpoint - setpoint_next).pow(2).sum(-1).mean(-1)
        spatial = (out.setpoint - setpoint_perturbed).pow(2).sum(-1).mean(-1)
        frequency = out.frequency[..., 0]
        f_ref = reference_frequency(obs[..., self.command_slice].norm(dim=-1))
        frequency_loss = (frequency - f_ref).pow(2).mean(-1)
        stepped: dict[str, torch.Tensor] = {}  # the losses of the actor and temperature steps
        if update_actor:
            self.critic.train(self.target_critic is not None)
            q_pi = self.critic(scored_pi, detach_params=True)
            self.critic.train()
            sac_loss = (alpha_ * log_prob_pi - q_pi.min(-2).values).mean(-1)
            actor_loss = sac_loss + cfg.temporal_weight * temporal + cfg.spatial_weight * spatial
            if self.frequency_loss:
                actor_loss = actor_loss + cfg.frequency_weight * frequency_loss
            if cfg.pre_squash_weight > 0:
                pre_squash_loss = self._pre_squash_loss(out)
                actor_loss = actor_loss + cfg.pre_squash_weight * pre_squash_loss
                stepped["loss/pre_squash"] = pre_squash_loss.detach()
            if cfg.mirror_loss_weight > 0:
                mirror_loss = self._mirror_loss(obs, state, out.mean)
                actor_loss = actor_loss + cfg.mirror_loss_weight * mirror_loss
                stepped["loss/mirror"] = mirror_loss.detach()
            _descend(self.actor_opt, actor_loss)
            stepped["loss/actor"] = sac_loss.detach()

            # 4. Temperature: the loss -log alpha (log pi + H_target), averaged, has the
            #    gradient -(log pi + H_target) averaged; set directly (no graph for one scalar).
            entropy_gap = (log_prob_pi.detach() + self.target_entropy).mean(-1)
            stepped["loss/temperature"] = -self.log_alpha.detach() * entropy_gap
            self.log_alpha.grad = -entropy_gap
            self.alpha_opt.step()

        # 5. Target critics.
        if self.target_critic is not None:
            with torch.no_grad():
                torch._foreach_lerp_(self._target, self._online, 1.0 - cfg.target_smoothing)

        metrics = {
            **self._saturation(out), "loss/mirror": stepped.get("loss/mirror"),
            "loss/pre_squash": stepped.get("loss/pre_squash"),
            "loss/critic": critic_loss.detach(), "loss/actor": stepped.get("loss/actor"),
            "loss/temporal": temporal.detach(), "loss/spatial": spatial.detach(),
            "loss/frequency": frequency_loss.detach(),
            "loss/temperature": stepped.get("loss/temperature"),
            "temperature": alpha, "q_mean": q.detach().mean((-2, -1)),
            "entropy": -log_prob_pi.detach().mean(-1),
            "frequency_mean": frequency.detach().mean(-1),
        }
        return {key: value for key, value in metrics.items() if value is not None}

    def _learned_output_groups(self, per_output: torch.Tensor) -> list[tuple[str, torch.Tensor]]:
        """(name, slice) of `per_output` (..., outputs) for each of the actor's OUTPUT_GROUPS
        that the actor learns (a fixed frequency is not learned)."""
        groups = self.actor.OUTPUT_GROUPS
        parts = per_output.split([size for _, size in groups], dim=-1)
        return [(name, part) for (name, _), part in zip(groups, parts, strict=True)
                if name != "frequency" or self.actor.fixed_frequency is None]

    def _pre_squash_loss(self, out: ActorOutput) -> torch.Tensor:
        """The sum over the learned outputs of their squared raw value before the tanh,
        averaged over the batch (softlearning's policy regularisation of the pre-tanh mean and
        log std)."""
        squares = self._learned_output_groups(out.pre_squash.pow(2))
        return torch.cat([part for _, part in squares], dim=-1).sum(-1).mean(-1)

    def _saturation(self, out: ActorOutput) -> dict[str, torch.Tensor]:
        """Per output group (the actor's OUTPUT_GROUPS), the fraction of the batch's outputs
        within SATURATION_MARGIN of their range from a bound, and the mean and largest CPG
        amplitude r after the step; empty for an actor without bounded outputs (a fixed frequency
        is not an output)."""
        if out.pre_squash is None:
            return {}
        with torch.no_grad():
            saturated = (torch.tanh(out.pre_squash).abs() > 1.0 - 2.0 * SATURATION_MARGIN).float()
            r = out.next_state[..., : self.actor.state_dim // 2]
            learned = self._learned_output_groups(saturated)
            over_batch = (-2, -1)  # each run's mean over its batch and outputs
            return {**{f"saturation/{name}": part.mean(over_batch) for name, part in learned},
                    "cpg/amplitude_mean": r.mean(over_batch),
                    "cpg/amplitude_max": r.amax(over_batch)}


def _descend(optimizer: torch.optim.Optimizer, loss: torch.Tensor) -> None:
    """One optimiser step on `loss`, a scalar or one loss per stacked run (summed: runs share
    no parameters, so each gets the gradient of its own loss)."""
    optimizer.zero_grad(set_to_none=True)
    loss.sum().backward()
    optimizer.step()
