"""K independent SAC runs as one learner: networks stacked on a leading run axis.

`Ensemble` is PyTorch's model-ensembling recipe: the parameters of K modules of one
architecture are stacked on a leading run axis (`torch.func.stack_module_state`), and the K
modules are evaluated as one with `torch.func.vmap` over `torch.func.functional_call` of a
template module, so every layer costs one batched matmul for all runs.

`StackedSAC` stacks the actors, critics, target critics and temperatures of K `SAC` agents and
runs `SAC.update` on them: inputs and outputs carry the run axis first, losses are reduced per
run and summed, so each run gets the gradient of its own loss. AdamW and Adam are elementwise,
so one fused optimiser step on the stacked parameters is K independent steps, and the Polyak
step is one `_foreach_lerp_`; both are given each run's slice as a tensor of its own
(`StackedAdamW`), so that a kernel splits a run's elements into vectorised body and scalar
remainder as it splits a single run's: over the whole stack, a parameter whose size is no
multiple of the vector width (a bias of 49) would be rounded by its run's place in the stack.
The update's random draws come from the caller, one generator per run (`draw_noise`).

The K agents stay usable one by one: their parameters are rebound to views of the stacked ones,
so `agents[k].actor` acts and is evaluated as a plain module, and `agents[k].state_dict()` has
the single-run layout (checkpoints of stacked runs read like those of single runs).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import fields, is_dataclass

import torch
from torch import nn

from mlpcpg.rl.optim import FusedAdamW
from mlpcpg.rl.sac import SAC

#: The SAC attributes that are settings, not parameters (equal in every stacked agent).
SETTINGS = ("config", "frequency_loss", "obs_dim", "action_dim", "perturbed_dims",
            "command_slice", "target_entropy")
OPTIMISERS = ("actor_opt", "critic_opt", "alpha_opt")


class Ensemble(nn.Module):
    """K modules alike but for their parameter values, evaluated as one (module docstring).

    Inputs and outputs have the run axis first: (K, ...). A dataclass output (an actor's
    `ActorOutput`) keeps its type. Buffers and other attributes are the template's (the first
    module's), so the K modules must have equal buffers; attributes the ensemble does not have
    are looked up on the template (an actor's `state_features`, `obs_scale`, ...). Build the
    modules on their device before stacking them.
    """

    def __init__(self, modules: Sequence[nn.Module]):
        super().__init__()
        template = copy.deepcopy(modules[0])
        for module in modules[1:]:
            for (name, a), b in zip(template.named_buffers(), module.buffers(), strict=True):
                if not torch.equal(a, b):
                    raise ValueError(f"stacked modules differ in buffer {name!r}")
        params, _ = torch.func.stack_module_state(list(modules))
        self.names = list(params)
        self.stacked = nn.ParameterList(nn.Parameter(params[name].detach()) for name in self.names)
        self.__dict__["_template"] = template  # not a submodule: its parameters are not used

    def __getattr__(self, name: str):
        try:
            return super().__getattr__(name)
        except AttributeError:
            if "_template" not in self.__dict__:
                raise
            return getattr(self.__dict__["_template"], name)

    @property
    def runs(self) -> int:
        return self.stacked[0].shape[0]

    def like(self, params: Sequence[nn.Parameter]) -> list[nn.Parameter]:
        """The stacked parameters of the template's `params`."""
        index = {id(p): i for i, (_, p) in
                 enumerate(self.__dict__["_template"].named_parameters())}
        return [self.stacked[index[id(p)]] for p in params]

    def cpg_parameters(self) -> list[nn.Parameter]:
        """The actor contract's trained coupling and phase bias, stacked."""
        return self.like(self.__dict__["_template"].cpg_parameters())

    def bind(self, modules: Sequence[nn.Module],
             stacked: Sequence[torch.Tensor] | None = None) -> None:
        """Make each module's parameters views of its run's slice of the stacked ones (or of
        `stacked`, tensors of their shapes), without gradient: the module then acts with, and
        reads and loads, its run's values."""
        stacked = self.stacked if stacked is None else stacked
        for k, module in enumerate(modules):
            for name, values in zip(self.names, stacked, strict=True):
                owner, _, leaf = name.rpartition(".")
                setattr(module.get_submodule(owner), leaf,
                        nn.Parameter(values.detach()[k], requires_grad=False))

    def forward(self, *args: torch.Tensor, **kwargs):
        template = self.__dict__["_template"]
        dataclass_output = []  # (type, names of its None fields), when the output is one

        def one(params: dict[str, torch.Tensor], *inputs: torch.Tensor):
            out = torch.func.functional_call(template, params, inputs, kwargs)
            if not is_dataclass(out):
                return out
            # vmap returns tensors and containers of tensors only
            values = {f.name: getattr(out, f.name) for f in fields(out)}
            dataclass_output.append((type(out), [k for k, v in values.items() if v is None]))
            return {k: v for k, v in values.items() if v is not None}

        out = torch.func.vmap(one)(dict(zip(self.names, self.stacked, strict=True)), *args)
        if not dataclass_output:
            return out
        output_type, absent = dataclass_output[0]
        return output_type(**out, **dict.fromkeys(absent))


class StackedAdamW(FusedAdamW):
    """`FusedAdamW` on parameters stacked on a leading run axis, with every run's slice given
    to the fused kernel as a tensor of its own (module docstring). Bit-identical, run by run,
    to `FusedAdamW` on the runs' own parameters; the same state layout, its moments stacked."""

    @torch.no_grad()
    def step(self, closure: None = None) -> None:
        if closure is not None:
            raise ValueError("StackedAdamW.step takes no closure")
        for group in self.param_groups:
            params = [p for p in group["params"] if p.grad is not None]
            if not params:
                continue
            for p in params:  # torch.optim.AdamW(fused=True)'s initial state
                if not self.state[p]:
                    self.state[p].update(
                        step=torch.zeros((), dtype=torch.float32, device=p.device),
                        exp_avg=torch.zeros_like(p), exp_avg_sq=torch.zeros_like(p))
            states = [self.state[p] for p in params]
            steps = [s["step"] for s in states]
            torch._foreach_add_(steps, 1)
            runs = params[0].shape[0]
            beta1, beta2 = group["betas"]
            torch._fused_adamw_(
                _runs(params), _runs([p.grad for p in params]),
                _runs([s["exp_avg"] for s in states]), _runs([s["exp_avg_sq"] for s in states]),
                [], [step for step in steps for _ in range(runs)],
                amsgrad=False, lr=group["lr"], beta1=beta1, beta2=beta2,
                weight_decay=group["weight_decay"], eps=group["eps"], maximize=False,
                grad_scale=None, found_inf=None,
            )


def _runs(tensors: Sequence[torch.Tensor]) -> list[torch.Tensor]:
    """Every run's slice of every tensor, as views."""
    return [run for tensor in tensors for run in tensor.unbind()]


class StackedSAC(SAC):
    """K `SAC` agents of one architecture and config, updated as one (module docstring).

    `update(batch, noise)` takes (K, B, ...) batch fields and `draw_noise`'s (K, ...) draws and
    returns (K,) metrics. `agents` are the K agents, whose parameters are now views of the
    stacked ones; `run_state(k)` and `load_run_state(k, ...)` read and write one run's agent
    and optimiser states in the single-run layout.
    """

    ADAMW = StackedAdamW

    def __init__(self, agents: Sequence[SAC]):
        nn.Module.__init__(self)
        first = agents[0]
        if first.config.learner != "sac":
            raise ValueError(f"a group of runs (--seeds) stacks sac.learner sac only, got "
                             f"{first.config.learner!r}: train each seed of it alone (--seed)")
        for name in SETTINGS:
            if any(getattr(agent, name) != getattr(first, name) for agent in agents):
                raise ValueError(f"stacked SAC agents differ in {name}")
            setattr(self, name, getattr(first, name))
        self.actor = Ensemble([agent.actor for agent in agents])
        # the mirror maps of the stacked actor (its template's), as a single run has them
        self.mirrors = (self._transition_mirrors(self.actor, self.obs_dim)
                        if self.config.uses_mirror else None)
        self.critic = Ensemble([agent.critic for agent in agents])
        self.target_critic = Ensemble([agent.target_critic for agent in agents])
        self.target_critic.requires_grad_(False)
        self.log_alpha = nn.Parameter(torch.stack([agent.log_alpha.detach() for agent in agents]))
        self._make_optimisers()
        self._online = [run for p in self._online for run in p.detach().unbind()]
        self._target = [run for p in self._target for run in p.detach().unbind()]
        self.agents = list(agents)  # a list, not submodules: their parameters are views
        for name in ("actor", "critic", "target_critic"):
            getattr(self, name).bind([getattr(agent, name) for agent in agents])
        for k, agent in enumerate(agents):
            agent.log_alpha = nn.Parameter(self.log_alpha.detach()[k], requires_grad=False)
            for name in (*OPTIMISERS, "_online", "_target"):  # the stacked ones serve them
                delattr(agent, name)

    def draw_noise(self, batch_size: int, generators: Sequence[torch.Generator]
                   ) -> dict[str, torch.Tensor]:
        """`SAC.draw_noise` of each run from its own (CPU) generator, stacked: (K, B, ...) on
        the learner's device."""
        draws = [SAC.draw_noise(self, batch_size, generator) for generator in generators]
        return {key: torch.stack([draw[key] for draw in draws]).to(self.log_alpha.device)
                for key in draws[0]}

    def run_state(self, k: int) -> dict:
        """Run k's agent state dict and optimiser state dicts (`optimizers`), as a single
        run's `SAC` has them (copies, on the CPU)."""
        return {"agent": {name: _cpu_copy(value)
                          for name, value in self.agents[k].state_dict().items()},
                "optimizers": {name: _optimiser_slice(getattr(self, name).state_dict(), k)
                               for name in OPTIMISERS}}

    def load_run_states(self, states: Sequence[dict]) -> None:
        """Load every run's `run_state` (all runs at once: the optimisers' step counts are
        shared by the runs and must agree)."""
        for agent, state in zip(self.agents, states, strict=True):
            agent.load_state_dict(state["agent"])
        for name in OPTIMISERS:
            getattr(self, name).load_state_dict(
                _stacked_optimiser_state([state["optimizers"][name] for state in states]))


def _optimiser_slice(state: dict, k: int) -> dict:
    """Run k's part of a stacked optimiser's state dict: the moments' slice k; the step count
    and the parameter groups are every run's."""
    return {"state": {index: {key: _cpu_copy(value if key == "step" else value[k])
                              for key, value in moments.items()}
                      for index, moments in state["state"].items()},
            "param_groups": copy.deepcopy(state["param_groups"])}


def _cpu_copy(tensor: torch.Tensor) -> torch.Tensor:
    return tensor.detach().to("cpu", copy=True)


def _stacked_optimiser_state(states: Sequence[dict]) -> dict:
    """The inverse of `_optimiser_slice` over all runs."""
    first = states[0]
    stacked = {}
    for index, moments in first["state"].items():
        steps = [state["state"][index]["step"] for state in states]
        if any(not torch.equal(step, moments["step"]) for step in steps):
            raise ValueError("stacked runs have taken different numbers of optimiser steps")
        stacked[index] = {key: value.clone() if key == "step" else
                          torch.stack([state["state"][index][key] for state in states])
                          for key, value in moments.items()}
    return {"state": stacked, "param_groups": copy.deepcopy(first["param_groups"])}
