"""Command line: `mlpcpg train ...` (and the evaluation subcommands)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mlpcpg.evaluation import evaluation_cli
from mlpcpg.figures.figures_cli import add_subcommands as add_figure_subcommands
from mlpcpg.seeds import ACCEPTANCE_SEED
from mlpcpg.settings.options import add_arguments, from_arguments
from mlpcpg.settings.ppo_config import PPOConfig
from mlpcpg.settings.sac_config import SACConfig


def _add_train(sub: argparse._SubParsersAction) -> None:
    from mlpcpg.settings.train_config import TrainConfig

    p = sub.add_parser("train", help="train one configuration and seed with SAC (or PPO)",
                       description="Every TrainConfig, SACConfig and PPOConfig field is an "
                                   "option (mlpcpg/settings/train_config.py, "
                                   "mlpcpg/settings/sac_config.py, "
                                   "mlpcpg/settings/ppo_config.py).")
    p.add_argument("--out", type=Path, required=True, help="run directory")
    add_arguments(p, TrainConfig, required=("configuration", "steps"))
    add_arguments(p.add_argument_group("SAC (Table III and the paper's open points)"),
                  SACConfig)
    add_arguments(p.add_argument_group("PPO (with --algo ppo; mlpcpg/settings/ppo_config.py)"),
                  PPOConfig, prefix="ppo_")
    p.add_argument("--seeds", type=int, nargs="+", metavar="SEED",
                   help="train the configuration once per seed, as one group in one learner "
                        "(mlpcpg/training/group_sac_algorithm.py), instead of --seed; OUT "
                        "names the runs' folders with {seed}, e.g. "
                        "results/runs/adaptive-curve/seed{seed}")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    p.add_argument("--overwrite", action="store_true",
                   help="start afresh in an OUT that already holds a run")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar: a progress line every 30 s or 1,000 steps instead")
    p.add_argument("--no-tensorboard", action="store_true",
                   help="no TensorBoard event files beside metrics.csv")


def _run_train(args: argparse.Namespace) -> None:
    from mlpcpg.settings.train_config import TrainConfig

    # the settings are checked before torch and the physics load: a bad flag fails at once
    if args.seeds is not None and args.seed != TrainConfig.seed:
        raise ValueError("pass --seed or --seeds, not both")
    config = TrainConfig(**from_arguments(args, TrainConfig),
                         sac=SACConfig(**from_arguments(args, SACConfig)),
                         ppo=PPOConfig(**from_arguments(args, PPOConfig, prefix="ppo_")))
    options = {"resume": args.resume, "progress": not args.no_progress,
               "overwrite": args.overwrite, "tensorboard": not args.no_tensorboard}
    from mlpcpg.training.dispatch import run_folders, train, train_group  # torch, physics

    if args.seeds is None:
        paths = [train(config, args.out, **options)]
    else:
        paths = train_group(config, args.seeds, run_folders(args.out, args.seeds), **options)
    for path in paths:
        print(f"checkpoint: {path}")


def _add_export(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export-policy", help="the actor of a training checkpoint as policy.pt "
                       "(with its metrics.csv and timing.csv when written to another folder)")
    p.add_argument("--checkpoint", type=Path, required=True, help="a run's checkpoint.pt")
    p.add_argument("--out", type=Path, required=True, help="policy file to write")


def _add_walk_check(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("walk-check", help="does a trained policy walk? (the acceptance check)")
    p.add_argument("--checkpoint", type=Path, required=True, help="policy.pt or checkpoint.pt")
    p.add_argument("--episodes", type=int, default=20,
                   help="episodes of 10 s (default: 20; 20 of 20 walked reads as a rate "
                        "of 0.84-1 at 95 %%, Wilson)")
    p.add_argument("--speed", type=float, default=1.0, help="[m/s] forward command")
    p.add_argument("--yaw-rate", type=float, default=0.0,
                   help="[rad/s] constant yaw-rate command; the check then also reports "
                        "whether the mean measured yaw rate is within 0.2 rad/s of it")
    p.add_argument("--heading-hold", action="store_true",
                   help="command the yaw rate from the heading error by a bounded P law "
                        "(gain 1/s, +-1 rad/s), holding the initial heading")
    p.add_argument("--seed", type=int, default=ACCEPTANCE_SEED,
                   help="seed of the first episode (default: disjoint from the seeds training "
                        "runs evaluate and select best_policy.pt on)")
    p.add_argument("--out", type=Path, help="write the per-episode table and summary (JSON)")


def _run_walk_check(args: argparse.Namespace) -> None:
    from mlpcpg.checkpoint import load_policy
    from mlpcpg.envs.jueying import make_env
    from mlpcpg.evaluation.columns import MOTION_SOURCES, READING_PREFIX, WALK_FREQUENCIES
    from mlpcpg.evaluation.statistics import format_rate
    from mlpcpg.evaluation.walk_checks import EPISODES_NOTE, GAIT_COLUMNS
    from mlpcpg.evaluation.walking import walking_episodes
    from mlpcpg.io import atomic_write_json
    from mlpcpg.provenance import provenance
    from mlpcpg.settings.train_config import TrainConfig

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    if args.heading_hold and args.yaw_rate != 0.0:
        raise ValueError("--heading-hold sets the yaw rate itself; drop --yaw-rate")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)  # an unwritable --out fails first
    actor, payload = load_policy(args.checkpoint)
    trained = TrainConfig.from_checkpoint(payload["train_config"])  # the env it trained in
    with make_env("forward", **trained.env_overrides()) as env:
        table = walking_episodes(actor, env, args.episodes, args.seed, args.speed,
                                 args.yaw_rate, heading_hold_on=args.heading_hold, gait=True)
    print(table.to_string(index=False))
    summary = {"episodes": args.episodes, "walked": int(table["walked"].sum()),
               "fell": int(table["fell"].sum()),
               "mean_distance_m": float(table["distance_m"].mean()),
               "mean_yaw_rate": float(table["yaw_rate"].mean()),
               "heading_hold": args.heading_hold, "commanded_yaw_rate": args.yaw_rate,
               **{name: float(table[name].mean())
                  for name in (*GAIT_COLUMNS, *MOTION_SOURCES, *WALK_FREQUENCIES)},
               **{name: float(table[name].mean()) for name in table
                  if name.startswith(READING_PREFIX)},  # NaN where no episode had one
               "checkpoint_step": payload.get("progress", {}).get("step"),
               "configuration": trained.configuration, "run_seed": trained.seed}
    mode = "with heading hold" if args.heading_hold else f"yaw rate {args.yaw_rate:g} rad/s"
    print(f"walked in {format_rate(summary['walked'], args.episodes)} episodes ({mode}; "
          f">= {7.0 * args.speed:.1f} m along the initial heading without falling; [Wilson "
          "95 % interval])")
    if not args.heading_hold:
        summary["tracked_yaw_rate"] = int(table["tracked_yaw_rate"].sum())
        print(f"tracked the yaw rate in {format_rate(summary['tracked_yaw_rate'], args.episodes)}"
              f" episodes (no fall, mean within 0.2 rad/s of {args.yaw_rate:g}); mean measured "
              f"{summary['mean_yaw_rate']:.3f} rad/s")
    if args.out:
        atomic_write_json(args.out, {
            **provenance({"checkpoint": str(args.checkpoint), "speed": args.speed,
                          "yaw_rate": args.yaw_rate, "heading_hold": args.heading_hold},
                         args.seed),
            "summary": summary, "episodes_note": EPISODES_NOTE,
            "episodes": table.to_dict(orient="records"),
        })


def _add_walk_check_table(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("walk-check-table", help="the walk checks of many policies as one table "
                       "(Markdown and CSV)")
    p.add_argument("--checks", type=Path, nargs="+", required=True,
                   help="walk-check JSON files, each named after its mode: "
                        "plain, heading_hold, yaw+0.5 or yaw-0.5 .json")
    p.add_argument("--out", type=Path, required=True, help="Markdown file (CSV beside it)")


def _run_walk_check_table(args: argparse.Namespace) -> None:
    from mlpcpg.evaluation.walk_checks import write_walk_check_table

    for path in write_walk_check_table(args.checks, args.out):
        print(f"wrote {path}")


def _add_learning_table(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("learning-table", help="steps to walk, stability after it and speed of "
                       "training runs, as a Markdown table (mlpcpg/evaluation/learning.py)")
    p.add_argument("runs", type=Path, nargs="+", help="run folders (metrics.csv, timing.csv)")


def _run_learning_table(args: argparse.Namespace) -> None:
    from mlpcpg.evaluation.learning import learning_table

    print(learning_table(args.runs), end="")


def _add_status(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("status", help="where every training run under a folder is: running, "
                       "stopped or done, step, speed, ETA, last evaluation, the config file "
                       "and settings it came from (mlpcpg/status.py)")
    p.add_argument("folder", type=Path, nargs="?", default=Path("results/runs"),
                   help="folder searched for runs (default: results/runs)")


def _run_status(args: argparse.Namespace) -> None:
    from mlpcpg.status import status_table  # reads the run folders' small files only

    print(status_table(args.folder))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mlpcpg", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    _add_train(sub)
    _add_walk_check(sub)
    _add_walk_check_table(sub)
    _add_learning_table(sub)
    _add_export(sub)
    _add_status(sub)
    evaluation_cli.add_subcommands(sub)
    add_figure_subcommands(sub)
    args = parser.parse_args(argv)
    try:
        if args.command == "train":
            _run_train(args)
        elif args.command == "walk-check":
            _run_walk_check(args)
        elif args.command == "walk-check-table":
            _run_walk_check_table(args)
        elif args.command == "status":
            _run_status(args)
        elif args.command == "learning-table":
            _run_learning_table(args)
        elif args.command == "export-policy":
            from mlpcpg.training.run_folder import export_policy

            print(f"policy: {export_policy(args.checkpoint, args.out)}")
        elif args.command in evaluation_cli.COMMANDS:
            evaluation_cli.run(args)
        elif hasattr(args, "handler"):  # subcommands that register their own handler
            args.handler(args)
    except (ValueError, OSError) as e:  # bad input, or a path that cannot be read or written
        print(f"mlpcpg {args.command}: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
