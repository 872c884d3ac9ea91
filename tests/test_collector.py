"""Experience collection in a child process: lockstep weights and the run's random streams.

(Kill-and-resume of a whole run with a process collector: tests/test_train.py.)
"""

import copy
from functools import partial

import numpy as np
import torch

from mlpcpg.envs.jueying import make_env
from mlpcpg.policies.build import build_actor
from mlpcpg.rl.collector import ProcessCollector, for_run
from mlpcpg.settings.configurations import CONFIGURATIONS

SEED = 3
make_actor = partial(build_actor, CONFIGURATIONS["adaptive-curve"].spec())


def _inline_twin(actor):
    """An inline collector of the same run (the same streams) with a copy of `actor`'s weights."""
    twin = copy.deepcopy(actor)
    return for_run(make_env("forward"), twin, SEED), twin


def _same(a, b) -> bool:
    return (np.array_equal(a.action, b.action) and np.array_equal(a.next_obs, b.next_obs)
            and np.array_equal(a.next_state, b.next_state) and a.reward == b.reward)


def _step(collector):
    collector.begin_step()
    return collector.end_step()


def _nudge(actor) -> None:
    with torch.no_grad():
        actor.feedback[-1].bias.add_(0.3)


def test_the_child_acts_with_the_weights_published_after_the_previous_step():
    torch.manual_seed(0)
    learner = make_actor()
    child = ProcessCollector(partial(make_env, "forward"), make_actor, learner, SEED)
    twin, twin_actor = _inline_twin(learner)
    try:
        child.begin_step()
        _nudge(learner)  # an update while transition 1 is collected: not seen by it
        first = child.end_step()  # publishes the nudged weights
        assert _same(first, twin.step())
        _nudge(twin_actor)
        child.begin_step()
        second = child.end_step()
        assert _same(second, twin.step())  # collected with the nudged weights
        # At an episode boundary the child's random state can be saved and restored.
        while _step(child).episode is None:
            pass
        state = child.rng_state()
        assert set(state) == {"env", "env_lifetime_steps", "cpg_start", "action_noise"}
        collect = [_step(child) for _ in range(3)]
        child.set_rng_state(state)
        replay = [_step(child) for _ in range(3)]
        assert all(_same(a, b) for a, b in zip(collect, replay, strict=True))
    finally:
        child.close()
    assert not child._process.is_alive()

