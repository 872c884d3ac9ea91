"""Probe (issue 33, the filters): a policy trained without the Fig. 4 filters, run with each
filter put back, untrained for it. Does the filter itself break the gait (a policy that walks
falls once its targets are delayed), or does it only make the gait harder to learn?

    .venv/bin/python results/reference/ladder/filter_probe.py POLICY OUT.csv [EPISODES]

One row per filter setting: walked and fell (of EPISODES heading-hold episodes at 1 m/s, the
walk check's episode seeds), mean distance [m], the worst joint type's torque saturation
(fraction of 1 kHz samples at >= 95 % of the limit), and the action roughness readings."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pandas as pd

from mlpcpg.checkpoint import load_policy
from mlpcpg.envs.jueying import make_env
from mlpcpg.evaluation.walking import walking_episodes
from mlpcpg.provenance import provenance
from mlpcpg.seeds import ACCEPTANCE_SEED
from mlpcpg.settings.train_config import TrainConfig

SETTINGS = {  # name: (observation filter, action filter), on or off
    "none": (False, False), "observation only": (True, False),
    "action only": (False, True), "both (the paper)": (True, True)}
READINGS = ("gait/torque_saturation_max_joint_type", "gait/action_change_per_step",
            "gait/action_power_above_5hz", "gait/trot_coordination")


def probe(policy: Path, episodes: int) -> pd.DataFrame:
    actor, payload = load_policy(policy)
    trained = TrainConfig.from_checkpoint(payload["train_config"])
    rows = []
    for name, (observation, action) in SETTINGS.items():
        overrides = {**({} if observation else {"observation_filter_hz": None}),
                     **({} if action else {"action_filter_hz": None})}
        with make_env("forward", **overrides) as env:
            table = walking_episodes(actor, env, episodes, ACCEPTANCE_SEED, 1.0,
                                     heading_hold_on=True, gait=True)
        rows.append({"filters": name, "trained_with_filters": trained.filters,
                     "episodes": episodes, "walked": int(table["walked"].sum()),
                     "fell": int(table["fell"].sum()),
                     "distance_m": float(table["distance_m"].mean()),
                     **{r.removeprefix("gait/"): float(table[r].mean()) for r in READINGS}})
        print(rows[-1], flush=True)
    return pd.DataFrame(rows)


if __name__ == "__main__":
    policy, out = Path(sys.argv[1]), Path(sys.argv[2])
    episodes = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    table = probe(policy, episodes)
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(out, index=False)
    record = provenance({"policy": str(policy), "episodes": episodes}, ACCEPTANCE_SEED)
    out.with_suffix(".json").write_text(json.dumps(record, indent=1, default=str))
