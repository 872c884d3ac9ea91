"""Left-right symmetry for rsl-rl's PPO (not from the paper), through rsl-rl's own symmetry
extension (`rsl_rl.extensions.Symmetry`, Mittal et al. ICRA 2024) with the mirror maps of
mlpcpg.symmetry, so that PPO can train the walking recipe's symmetric actor as SAC does.

rsl-rl calls `data_augmentation_func(env=, obs=, actions=)` and expects the batch with its
mirror image appended: [original; mirrored] along the batch axis, for the observations (a
TensorDict), the actions, or both. With `ppo.mirror_augmentation` every minibatch is doubled
this way (the PPO and value losses see both halves); with `ppo.mirror_loss_weight` W, rsl-rl
adds c * mean((mu(M s, M c) - M mu(s, c))^2) over the samples and the 12 joints. SAC's mirror
loss (mlpcpg.rl.sac) sums over the joints instead, so c = 12 W gives both trainers the same
loss for the same W. rsl-rl detaches the mirrored mean M mu(s, c) (SAC does not): the
gradient pulls mu(M s, M c) toward it only.

The actions PPO stores are pre-tanh joint targets; tanh is odd and acts entrywise, so they
mirror as the joint targets do (`action_mirror`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from tensordict import TensorDict

from mlpcpg.contract import N_JOINTS
from mlpcpg.settings.ppo_config import PPOConfig
from mlpcpg.symmetry import action_mirror

if TYPE_CHECKING:
    from mlpcpg.rl.ppo.cpg_env import CPGStateEnv

_ACTION_MIRROR = action_mirror()


def mirror_batch(env: CPGStateEnv, obs: TensorDict | None = None,
                 actions: torch.Tensor | None = None
                 ) -> tuple[TensorDict | None, torch.Tensor | None]:
    """rsl-rl's data augmentation function: `obs` and `actions` with their mirror images
    appended along the batch axis (None stays None)."""
    if obs is not None:
        obs = torch.cat([obs, env.mirror_observations(obs)])
    if actions is not None:
        actions = torch.cat([actions, _ACTION_MIRROR(actions)])
    return obs, actions


def symmetry_config(ppo: PPOConfig) -> dict | None:
    """The `symmetry_cfg` of rsl-rl's PPO for these settings (None: no symmetry)."""
    if not ppo.uses_mirror:
        return None
    return {"data_augmentation_func": mirror_batch,
            "use_data_augmentation": ppo.mirror_augmentation,
            "use_mirror_loss": ppo.mirror_loss_weight > 0,
            "mirror_loss_coeff": ppo.mirror_loss_weight * N_JOINTS}
