"""Uniform replay buffer of transitions with the policy's recurrent (CPG) state.

Each transition stores (s, z, a, r, s', z', done): z is the CPG state the actor received at s
and z' the state it returned, so the stateless actor can be trained without BPTT.
"""

from __future__ import annotations

import torch

FIELDS = ("obs", "state", "action", "reward", "next_obs", "next_state", "done")


class ReplayBuffer:
    """Fixed-capacity ring buffer of float32 tensors."""

    def __init__(self, capacity: int, obs_dim: int, state_dim: int, action_dim: int):
        if capacity < 1:
            raise ValueError(f"replay capacity must be >= 1, got {capacity}")
        shapes = {"obs": (obs_dim,), "state": (state_dim,), "action": (action_dim,),
                  "reward": (), "next_obs": (obs_dim,), "next_state": (state_dim,), "done": ()}
        self.capacity = capacity
        self.data = {k: torch.zeros((capacity, *shape)) for k, shape in shapes.items()}
        self.size = 0
        self.cursor = 0

    def add(self, **transition) -> None:
        for key in FIELDS:
            self.data[key][self.cursor] = torch.as_tensor(transition[key])
        self.cursor = (self.cursor + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, generator: torch.Generator) -> dict[str, torch.Tensor]:
        index = torch.randint(0, self.size, (batch_size,), generator=generator)
        return {k: v[index] for k, v in self.data.items()}

    def state_dict(self) -> dict:
        """The filled part only, in insertion-slot order (what a checkpoint needs)."""
        return {"size": self.size, "cursor": self.cursor,
                "data": {k: v[: self.size].clone() for k, v in self.data.items()}}

    def load_state_dict(self, state: dict) -> None:
        self.size, self.cursor = state["size"], state["cursor"]
        for k, v in state["data"].items():
            self.data[k][: self.size] = v
