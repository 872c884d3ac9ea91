"""Walk-check rates of the committed reference set carry over to the machine running the tests.

Single episodes do not (a rollout is chaotic: a last-bit difference in one matrix product, from
another CPU's kernels, changes an episode; mlpcpg.evaluation.walk_checks.EPISODES_NOTE), so
the test recomputes a rate, never an episode. Slow (20 episodes of 10 s, 20-60 s on 2 busy
cores): `pytest -m slow tests/test_reference_rates.py`.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mlpcpg.cli import main
from mlpcpg.evaluation.statistics import wilson_interval

SET = Path(__file__).resolve().parents[1] / "results" / "reference" / "set"
POLICY = SET / "runs" / "adaptive-curve" / "seed0" / "policy.pt"
COMMITTED = SET / "walk_checks" / "adaptive-curve" / "seed0" / "heading_hold.json"
EPISODES = 20


@pytest.mark.slow
def test_a_reference_heading_hold_rate_lies_in_its_committed_interval(tmp_path):
    """Adaptive Curve seed 0 of the reference set, heading hold at 1 m/s: 20 episodes on the
    seeds after the committed check's (disjoint from them) walk at a rate inside the Wilson
    95 % interval of the committed count (10/10 -> [0.72, 1]).

    Why inside the committed interval rather than an overlap of the two intervals: the overlap
    would pass with as few as 11 of 20 walked (a rate of 0.55, a policy that often falls). Inside
    needs 15 of 20: a policy whose true rate is 0.95 falls short with probability 0.0003, one of
    0.9 with 0.011 (binomial, 20 episodes); an independent check on another CPU found 9-10 of
    10 for every reference policy (issue 31), so a failure means the policy's rate changed, not
    bad luck."""
    committed = json.loads(COMMITTED.read_text())
    before = committed["summary"]
    out = tmp_path / "heading_hold.json"
    assert main(["walk-check", "--checkpoint", str(POLICY), "--heading-hold", "--episodes",
                 str(EPISODES), "--seed", str(committed["seed"] + before["episodes"]),
                 "--out", str(out)]) == 0
    now = json.loads(out.read_text())["summary"]
    same_policy = ("configuration", "run_seed", "checkpoint_step")
    assert {k: now[k] for k in same_policy} == {k: before[k] for k in same_policy}
    low, high = wilson_interval(before["walked"], before["episodes"])
    rate = now["walked"] / now["episodes"]
    assert low <= rate <= high, (
        f"walked {now['walked']}/{now['episodes']} here, outside the committed "
        f"{before['walked']}/{before['episodes']} [{low:.2f}, {high:.2f}]")
