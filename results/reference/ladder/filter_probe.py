"""Probe (issue 33, the filters): a policy trained without the Fig. 4 filters, run with each
filter put back, untrained for it. Does the filter itself break the gait (a policy that walks
falls once its targets are delayed), or does it only make the gait harder to learn?

    .venv/bin/python results/reference/ladder/filter_probe.py POLICY OUT.csv [EPISODES [NAME...]]

One row per filter setting (NAME...: only those of SETTINGS): walked and fell (of EPISODES
heading-hold episodes at 1 m/s, the walk check's episode seeds), mean distance [m], the worst
joint type's torque saturation (fraction of 1 kHz samples at >= 95 % of the limit), and the
action roughness readings. Readings of episodes that fall mix in the fall's torques."""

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

#: name: (observation filter cut-off, action filter cut-off) [Hz], None: no filter; the paper's
#: are 10 and 5 Hz (EnvConfig's defaults); the faster action filters are not from the paper.
SETTINGS = {
    "none": (None, None), "observation only": (10.0, None), "action only": (None, 5.0),
    "both (the paper)": (10.0, 5.0), "action only, 10 Hz": (None, 10.0),
    "action only, 15 Hz": (None, 15.0), "action only, 20 Hz": (None, 20.0)}
READINGS = ("gait/torque_saturation_max_joint_type", "gait/action_change_per_step",
            "gait/action_power_above_5hz", "gait/trot_coordination")


def probe(policy: Path, episodes: int, only: tuple[str, ...] = ()) -> pd.DataFrame:
    actor, payload = load_policy(policy)
    trained = TrainConfig.from_checkpoint(payload["train_config"])
    rows = []
    for name, (observation_hz, action_hz) in SETTINGS.items():
        if only and name not in only:
            continue
        overrides = {"observation_filter_hz": observation_hz, "action_filter_hz": action_hz}
        with make_env("forward", **overrides) as env:
            table = walking_episodes(actor, env, episodes, ACCEPTANCE_SEED, 1.0,
                                     heading_hold_on=True, gait=True)
        rows.append({"filters": name, "observation_filter_hz": observation_hz,
                     "action_filter_hz": action_hz, "trained_with_filters": trained.filters,
                     "episodes": episodes, "walked": int(table["walked"].sum()),
                     "fell": int(table["fell"].sum()),
                     "distance_m": float(table["distance_m"].mean()),
                     **{r.removeprefix("gait/"): float(table[r].mean()) for r in READINGS}})
        print(rows[-1], flush=True)
    return pd.DataFrame(rows)


if __name__ == "__main__":
    policy, out = Path(sys.argv[1]), Path(sys.argv[2])
    episodes = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    table = probe(policy, episodes, tuple(sys.argv[4:]))
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(out, index=False)
    record = provenance({"policy": str(policy), "episodes": episodes}, ACCEPTANCE_SEED)
    out.with_suffix(".json").write_text(json.dumps(record, indent=1, default=str))
