"""Which algorithm trains a configuration (`algorithm_for`), and the entry points `train` (one
run) and `train_group` (a group of runs of one configuration in one learner)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

from mlpcpg.provenance import git_commit, now_iso
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.training.group_sac_algorithm import GroupSAC
from mlpcpg.training.loop import Algorithm, TrainingLoop
from mlpcpg.training.run_folder import RunFolder
from mlpcpg.training.sac_algorithm import SingleSAC


def algorithm_for(config: TrainConfig, seeds: Sequence[int] | None = None) -> Algorithm:
    """`config.algo` for one run of `config.seed` or, with `seeds`, a group of SAC runs."""
    if seeds is not None:
        return GroupSAC(config, seeds)
    if config.algo == "ppo":
        from mlpcpg.training.ppo_algorithm import PPO  # rsl-rl loads here, for PPO runs only

        return PPO(config)
    return SingleSAC(config)


def trainer(config: TrainConfig, outs: Sequence[Path], seeds: Sequence[int] | None = None, *,
            resume: bool = False, progress: bool = True, overwrite: bool = False,
            tensorboard: bool = True,
            clock: Callable[[], float] = time.perf_counter) -> TrainingLoop:
    """The training loop of `config` into the run folder `outs[0]` or, with `seeds`, of a
    group of runs, one per seed and folder in `outs` (the options are `train`'s; `clock` gives
    seconds of wall time)."""
    if seeds is not None:
        if not seeds or len(seeds) != len(outs):
            raise ValueError(f"a group needs one run folder per seed, got {len(seeds)} seeds "
                             f"and {len(outs)} folders")
        if len(set(seeds)) < len(seeds) or len({Path(o).resolve() for o in outs}) < len(outs):
            raise ValueError(f"the seeds and run folders of a group must differ: seeds "
                             f"{list(seeds)}, folders {[str(o) for o in outs]}")
    configs = [config] if seeds is None else [replace(config, seed=seed) for seed in seeds]
    started, commit = now_iso(), git_commit()  # the commit of this code
    folders = [RunFolder(out, run_config, started, commit, group_seeds=seeds,
                         tensorboard=tensorboard)
               for out, run_config in zip(outs, configs, strict=True)]
    return TrainingLoop(algorithm_for(config, seeds), folders, resume=resume,
                        overwrite=overwrite, progress=progress, clock=clock)


def train(config: TrainConfig, out: Path, resume: bool = False, progress: bool = True,
          overwrite: bool = False, tensorboard: bool = True) -> Path:
    """Train one configuration and seed with `config.algo` (SAC, or rsl-rl's PPO) into `out`
    (continuing its checkpoint with `resume`; replacing a run there only with `overwrite`;
    without a progress bar, log lines; TensorBoard events beside metrics.csv unless not
    `tensorboard`); returns the final checkpoint path."""
    return trainer(config, [out], resume=resume, progress=progress, overwrite=overwrite,
                   tensorboard=tensorboard).run()[0]


def train_group(config: TrainConfig, seeds: Sequence[int], outs: Sequence[Path],
                resume: bool = False, progress: bool = True, overwrite: bool = False,
                tensorboard: bool = True) -> list[Path]:
    """Train `config` once per seed as one group in one learner
    (mlpcpg.training.group_sac_algorithm), each run into its folder of `outs` (the options
    are `train`'s); returns the runs' final checkpoint paths."""
    return trainer(config, outs, seeds, resume=resume, progress=progress, overwrite=overwrite,
                   tensorboard=tensorboard).run()


def run_folders(out: Path, seeds: Sequence[int]) -> list[Path]:
    """Each seed's run folder: `out` with "{seed}" replaced by the seed (a group of more than
    one run must name its folders so)."""
    if len(seeds) > 1 and "{seed}" not in str(out):
        raise ValueError(f"--out {out} must name each run's folder with {{seed}} for a group "
                         "of seeds, e.g. results/runs/adaptive-curve/seed{seed}")
    return [Path(str(out).replace("{seed}", str(seed))) for seed in seeds]
