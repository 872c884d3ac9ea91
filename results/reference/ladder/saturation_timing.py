"""Probe (issue 33, rough actuation): when within the 40 ms policy step do the joints saturate?

    .venv/bin/python results/reference/ladder/saturation_timing.py POLICY [EPISODE_SEED]

One 10 s episode at 1 m/s in the env the policy trained in, every 1 kHz PD sample recorded. For
each joint: the fraction of samples at >= 95 % of its peak torque, in stance and in swing (the
foot's contact at the end of the policy step), the number of saturation bursts, where in the
step they start (histogram of the onset's millisecond within the step, 5 ms bins), and the share
of saturated samples in the first 10 ms after the target joint angles change. Bursts that start
when the target jumps say the saturation is the PD answering a target step (what the paper's
5 Hz action filter smooths); bursts spread over the step say it is load."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from mlpcpg.checkpoint import load_policy
from mlpcpg.contract import LEGS
from mlpcpg.envs.jueying import make_env
from mlpcpg.evaluation.gait_readings import record_gait, saturated_samples
from mlpcpg.robot import JOINT_KINDS
from mlpcpg.seeds import ACCEPTANCE_SEED
from mlpcpg.settings.train_config import TrainConfig


def main(policy: Path, seed: int) -> None:
    actor, payload = load_policy(policy)
    trained = TrainConfig.from_checkpoint(payload["train_config"])
    with make_env("forward", **trained.env_overrides()) as env:
        repeat = env.config.action_repeat
        _, signals = record_gait(actor, env, seed, np.array([1.0, 0.0, 0.0]))
    saturated = saturated_samples(signals.torque, signals.torque_limit)
    stance = np.repeat(signals.contact, repeat, axis=0)[: len(saturated)]
    in_step = np.arange(len(saturated)) % repeat  # [ms] since the target last changed
    print(f"{policy}: {len(saturated)} PD samples, episode seed {seed}")
    for joint in range(saturated.shape[1]):
        s, st = saturated[:, joint], stance[:, joint // 3]
        if not s.any():
            continue
        onsets = np.flatnonzero(np.diff(np.r_[0, s.astype(int)]) == 1)
        histogram = np.histogram(onsets % repeat, bins=repeat // 5, range=(0, repeat))[0]
        print(f"{LEGS[joint // 3]} {JOINT_KINDS[joint % 3]:9s}: saturated {s.mean():.3f} "
              f"(stance {s[st].mean():.3f}, swing {s[~st].mean():.3f}); {len(onsets)} bursts, "
              f"onsets per 5 ms of the step {histogram.tolist()}; "
              f"{s[in_step < 10].sum() / s.sum():.0%} of saturated samples in the first 10 ms")


if __name__ == "__main__":
    main(Path(sys.argv[1]), int(sys.argv[2]) if len(sys.argv) > 2 else ACCEPTANCE_SEED)
