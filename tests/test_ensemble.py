"""Stacked SAC (mlpcpg/rl/ensemble.py): one update of K stacked runs is K single updates.

A stacked update runs other kernels than K single ones (a `vmap`-ed batched matmul against one
`mm` per run), and torch does not promise that they round alike: on one CPU they agree to the
last bit, on another (or under another ATEN_CPU_CAPABILITY) they differ in the last bits. So
these tests compare within tolerances that rounding alone stays far inside (see
`_assert_same_update`), never bit for bit; bit-identity is asserted only between computations
of one kernel sequence (a stack restored from its run states against the stack it came from).
"""

from functools import partial

import pytest
import torch

from mlpcpg.contract import OBS_DIM
from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.policies.phase_mlp import PhaseMLPActor
from mlpcpg.rl.ensemble import Ensemble, StackedSAC
from mlpcpg.rl.sac import SAC, SACConfig

pytestmark = pytest.mark.numerics
SEEDS = (4, 11, 7)
ACTORS = {
    "mlp-cpg": partial(MLPCPGActor, OBS_DIM),
    "fixed-frequency-fixed-coupling": partial(MLPCPGActor, OBS_DIM, fixed_frequency=1.5,
                                              learn_coupling=False, cpg_init="trot"),
    "phase-mlp": partial(PhaseMLPActor, OBS_DIM),
}


def _agent(make_actor, seed: int, config: SACConfig) -> SAC:
    torch.manual_seed(seed)
    return SAC(make_actor(), OBS_DIM, 12, config, frequency_loss=True)


def _batch(actor, seed: int, n: int = 64) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    obs = torch.randn(n, OBS_DIM, generator=g)
    state = actor.initial_state(n, g)
    return {"obs": obs, "state": state, "action": torch.rand(n, 12, generator=g) * 2 - 1,
            "reward": torch.rand(n, generator=g), "next_obs": obs + 0.1 * torch.randn_like(obs),
            "next_state": actor.initial_state(n, g),
            "done": (torch.rand(n, generator=g) < 0.1).float()}


def _close(a: torch.Tensor, b: torch.Tensor) -> bool:
    """Metrics of one update (losses, means over a batch): float32 sums of up to a few thousand
    terms, which rounding moves by about 1e-6 of their size (measured: at most 2e-6 relative
    between the AVX2 and AVX-512 kernels); a wrong loss or a mixed-up run is off by far more."""
    return torch.allclose(a, b, rtol=1e-4, atol=1e-6)


#: Tolerance on a parameter or optimiser moment after a few updates, relative to how far the
#: updates moved it (L2 norms). Adam divides by sqrt(v), so a rounding difference in a
#: near-zero gradient can grow into a step difference of up to the learning rate in one
#: element (measured: 5e-6 in one weight of 36k after 3 updates, 3e-5 of the displacement);
#: a wrong gradient, a run's update applied to another run, or a skipped step moves the whole
#: tensor and is off by the displacement itself.
RELATIVE_TO_DISPLACEMENT = 1e-3


def _assert_same_update(got: torch.Tensor, want: torch.Tensor, start: torch.Tensor | float,
                        name: str) -> None:
    """`got` and `want` came from `start` by the same updates, computed by other kernels."""
    displacement = (want - start).norm()
    difference = (got - want).norm()
    assert difference <= RELATIVE_TO_DISPLACEMENT * displacement + 1e-9, \
        f"{name}: |got - want| = {difference:.3g}, the updates moved it by {displacement:.3g}"


@pytest.mark.parametrize("next_cpg_state", ["stored", "recomputed"])
@pytest.mark.parametrize("actor", list(ACTORS))
def test_one_stacked_update_is_k_single_updates(actor, next_cpg_state):
    config = SACConfig(next_cpg_state=next_cpg_state)
    singles = [_agent(ACTORS[actor], seed, config) for seed in SEEDS]
    starts = [{name: value.clone() for name, value in agent.state_dict().items()}
              for agent in singles]
    stacked = StackedSAC([_agent(ACTORS[actor], seed, config) for seed in SEEDS])
    for update in range(3):
        batches = [_batch(agent.actor, 100 * update + k) for k, agent in enumerate(singles)]
        noise = stacked.draw_noise(64, [torch.Generator().manual_seed(seed + update)
                                        for seed in SEEDS])
        metrics = stacked.update({key: torch.stack([b[key] for b in batches])
                                  for key in batches[0]}, noise)
        for k, (agent, batch) in enumerate(zip(singles, batches, strict=True)):
            # the same draws from the global generator, as a single run's update makes them
            torch.manual_seed(SEEDS[k] + update)
            alone = agent.update(batch)
            assert metrics.keys() == alone.keys()
            for name, value in alone.items():
                assert _close(metrics[name][k], value), (name, k)
    for k, agent in enumerate(singles):
        _assert_same_run_state(stacked.run_state(k), agent, starts[k])


def _assert_same_run_state(run: dict, agent: SAC, start: dict[str, torch.Tensor]) -> None:
    """A stacked run's state (`StackedSAC.run_state`) is `agent`'s, both updated from the
    parameters `start` (optimiser moments from 0), up to rounding."""
    assert run["agent"].keys() == agent.state_dict().keys()
    for name, value in agent.state_dict().items():
        _assert_same_update(run["agent"][name], value, start[name], name)
    for name in ("actor_opt", "critic_opt", "alpha_opt"):
        single_state = getattr(agent, name).state_dict()
        assert run["optimizers"][name]["param_groups"] == single_state["param_groups"]
        for index, moments in single_state["state"].items():
            for key, value in moments.items():
                _assert_same_update(run["optimizers"][name]["state"][index][key], value, 0.0,
                                    f"{name} {index} {key}")


def test_a_runs_place_in_the_stack_changes_it_only_by_rounding():
    """A run second in a stack of two, over 8 updates, is the run updated alone, optimiser
    moments included, up to rounding. (StackedAdamW steps each run's slice as a tensor of its
    own, so that on the CPUs measured a run's place did not change a bit; the place does change
    the memory alignment of its slice, so this is not promised on every CPU.)"""
    config = SACConfig()
    single = _agent(ACTORS["mlp-cpg"], 0, config)
    start = {name: value.clone() for name, value in single.state_dict().items()}
    stacked = StackedSAC([_agent(ACTORS["mlp-cpg"], seed, config) for seed in (3, 0)])

    def batch(seed: int) -> dict[str, torch.Tensor]:
        g = torch.Generator().manual_seed(seed)
        obs, state = torch.randn(128, OBS_DIM, generator=g), single.actor.initial_state(128, g)
        return {"obs": obs, "state": state, "action": torch.rand(128, 12, generator=g) * 2 - 1,
                "reward": torch.rand(128, generator=g), "next_obs": obs + 0.1,
                "next_state": state, "done": (torch.rand(128, generator=g) > 0.9).float()}

    for update in range(8):
        batches = [batch(2000 + update), batch(1000 + update)]  # the other run's first
        draws = [single.draw_noise(128, torch.Generator().manual_seed(seed))
                 for seed in (500 + update, update)]
        single.update(batches[1], draws[1])
        stacked.update({key: torch.stack([b[key] for b in batches]) for key in batches[0]},
                       {key: torch.stack([d[key] for d in draws]) for key in draws[0]})
    _assert_same_run_state(stacked.run_state(1), single, start)


def test_run_states_load_into_single_agents_and_back():
    config = SACConfig()
    stacked = StackedSAC([_agent(ACTORS["mlp-cpg"], seed, config) for seed in SEEDS])
    batches = [_batch(agent.actor, k) for k, agent in enumerate(stacked.agents)]
    batch = {key: torch.stack([b[key] for b in batches]) for key in batches[0]}
    stacked.update(batch, stacked.draw_noise(64, [torch.Generator().manual_seed(s)
                                                   for s in SEEDS]))
    states = [stacked.run_state(k) for k in range(len(SEEDS))]
    # a run's state is a single run's: it loads into a plain SAC
    single = _agent(ACTORS["mlp-cpg"], 0, config)
    single.load_state_dict(states[1]["agent"])
    for name in ("actor_opt", "critic_opt", "alpha_opt"):
        getattr(single, name).load_state_dict(states[1]["optimizers"][name])
    obs, state = batches[1]["obs"], batches[1]["state"]
    assert torch.equal(single.actor(obs, state).mean, stacked.agents[1].actor(obs, state).mean)
    # and a fresh stack of other initial weights continues exactly where this one is
    restored = StackedSAC([_agent(ACTORS["mlp-cpg"], seed + 50, config) for seed in SEEDS])
    restored.load_run_states(states)
    noise = stacked.draw_noise(64, [torch.Generator().manual_seed(s + 1) for s in SEEDS])
    ahead, again = stacked.update(batch, noise), restored.update(batch, noise)
    for name, value in ahead.items():
        assert torch.equal(value, again[name]), name
    for k in range(len(SEEDS)):
        for name, value in stacked.run_state(k)["agent"].items():
            assert torch.equal(restored.run_state(k)["agent"][name], value), name


def test_an_ensemble_refuses_modules_with_different_buffers():
    with pytest.raises(ValueError, match="differ in buffer 'coupling'"):
        Ensemble([MLPCPGActor(OBS_DIM, learn_coupling=False),
                  MLPCPGActor(OBS_DIM, learn_coupling=False, cpg_init="trot")])
    with pytest.raises(ValueError, match="differ in config"):
        StackedSAC([_agent(ACTORS["mlp-cpg"], 0, SACConfig()),
                    _agent(ACTORS["mlp-cpg"], 1, SACConfig(discount=0.9))])


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a GPU")
def test_a_stack_on_the_gpu_updates_as_single_runs_on_the_cpu():
    config = SACConfig()
    singles = [_agent(ACTORS["mlp-cpg"], seed, config) for seed in SEEDS]
    stacked = StackedSAC([_agent(ACTORS["mlp-cpg"], seed, config).cuda() for seed in SEEDS])
    for update in range(3):
        batches = [_batch(agent.actor, 10 * update + k) for k, agent in enumerate(singles)]
        noise = stacked.draw_noise(64, [torch.Generator().manual_seed(s + update)
                                        for s in SEEDS])
        stacked.update({key: torch.stack([b[key] for b in batches]).cuda()
                        for key in batches[0]}, noise)
        for k, (agent, batch) in enumerate(zip(singles, batches, strict=True)):
            agent.update(batch, {key: value[k].cpu() for key, value in noise.items()})
    for k, agent in enumerate(singles):
        state = stacked.run_state(k)["agent"]
        for name, value in agent.state_dict().items():
            assert state[name].device.type == "cpu"
            assert torch.allclose(state[name], value, rtol=1e-4, atol=1e-5), name
