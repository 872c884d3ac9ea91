"""Uniform replay buffer of transitions with the policy's recurrent (CPG) state.

Each transition stores (s, z, a, r, s', z', done): z is the CPG state the actor received at s
and z' the state it returned, so the stateless actor can be trained without BPTT.
"""

from __future__ import annotations

import math

import torch

FIELDS = ("obs", "state", "action", "reward", "next_obs", "next_state", "done")


class ReplayBuffer:
    """Fixed-capacity ring buffer of float32 transitions.

    All fields of a transition sit side by side in one row of a single (capacity, width)
    tensor, so sampling a batch gathers each transition from one contiguous stretch of memory:
    with separate per-field tensors a batch from a large buffer costs one cache miss per field
    and row (about 0.3 ms per batch of 128 at 40k transitions, 0.6 ms at 1M). `data[field]` is
    a (capacity, *shape) view of that field.
    """

    def __init__(self, capacity: int, obs_dim: int, state_dim: int, action_dim: int):
        if capacity < 1:
            raise ValueError(f"replay capacity must be >= 1, got {capacity}")
        shapes = {"obs": (obs_dim,), "state": (state_dim,), "action": (action_dim,),
                  "reward": (), "next_obs": (obs_dim,), "next_state": (state_dim,), "done": ()}
        self.capacity = capacity
        self._shapes = [shapes[key] for key in FIELDS]
        self._widths = [math.prod(shape) for shape in self._shapes]
        self.storage = torch.zeros(capacity, sum(self._widths))
        self.data = self._fields(self.storage)
        self.size = 0
        self.cursor = 0

    def _fields(self, rows: torch.Tensor) -> dict[str, torch.Tensor]:
        """Per-field views of `rows` (n, width): (n, *shape) each."""
        columns = rows.split(self._widths, dim=1)
        return {key: column if len(shape) == 1 else column.view(len(rows), *shape)
                for key, column, shape in zip(FIELDS, columns, self._shapes, strict=True)}

    def add(self, **transition) -> None:
        row = self.data
        for key in FIELDS:
            row[key][self.cursor] = torch.as_tensor(transition[key])
        self.cursor = (self.cursor + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, generator: torch.Generator) -> dict[str, torch.Tensor]:
        index = torch.randint(0, self.size, (batch_size,), generator=generator)
        return self._fields(self.storage[index])

    def state_dict(self) -> dict:
        """The filled part only, in insertion-slot order (what a checkpoint needs)."""
        return {"size": self.size, "cursor": self.cursor,
                "data": {k: v[: self.size].clone() for k, v in self.data.items()}}

    def load_state_dict(self, state: dict) -> None:
        self.size, self.cursor = state["size"], state["cursor"]
        for k, v in state["data"].items():
            self.data[k][: self.size] = v
