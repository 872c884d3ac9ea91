"""Command line: `mlpcpg train ...` (and the evaluation subcommands)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mlpcpg.configurations import CONFIGURATIONS
from mlpcpg.envs.config import TASKS
from mlpcpg.evaluation import cli as evaluation_cli
from mlpcpg.evaluation.rollout import ACCEPTANCE_SEED
from mlpcpg.figures.cli import add_subcommands as add_figure_subcommands
from mlpcpg.policies.mlp_cpg import (
    CPG_INITS,
    CPG_STARTS,
    INITIAL_AMPLITUDE,
    PHASE_FEATURES,
    XI_BOUND,
)
from mlpcpg.rl.collector import COLLECTORS
from mlpcpg.rl.sac import NEXT_CPG_STATES, SACConfig


def _add_train(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train one configuration and seed with SAC")
    p.add_argument("--config", required=True, choices=list(CONFIGURATIONS),
                   help="policy configuration")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, required=True, help="environment steps (25 Hz)")
    p.add_argument("--out", type=Path, required=True, help="run directory")
    p.add_argument("--task", choices=TASKS, default="forward",
                   help="initial-state/goal distribution: paper (section III-H) or forward")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--learning-starts", type=int, default=5_000)
    p.add_argument("--eval-interval", type=int, default=10_000)
    p.add_argument("--eval-episodes", type=int, default=5)
    p.add_argument("--log-interval", type=int, default=1_000)
    p.add_argument("--checkpoint-interval", type=int, default=10_000)
    p.add_argument("--replay-capacity", type=int, default=1_000_000)
    p.add_argument("--cpg-lr", type=float, default=None, help="learning rate of eps and phi")
    p.add_argument("--cpg-init", choices=CPG_INITS, default="zero",
                   help="initial coupling and phase bias of the MLP-CPG: zero or a trot prior")
    p.add_argument("--phase-features", choices=PHASE_FEATURES, default="wrapped",
                   help="how the MLP-CPG networks see the phases: wrapped (theta mod 2 pi, the "
                        "paper) or sincos")
    p.add_argument("--xi-bound", type=float, default=XI_BOUND,
                   help="[rad/s] bound of the MLP-CPG phase feedback xi (default 2 pi)")
    p.add_argument("--cpg-start", choices=CPG_STARTS, default="paper",
                   help="initial CPG state of an episode: paper (random phase per oscillator, "
                        "section III-H) or locked (trot pattern, one random common phase)")
    p.add_argument("--initial-amplitude", type=float, default=INITIAL_AMPLITUDE,
                   help="hip pitch and knee CPG amplitude of the untrained actor")
    p.add_argument("--fixed-coupling", action="store_true",
                   help="hold the MLP-CPG coupling and phase bias at --cpg-init (not learned)")
    p.add_argument("--no-filters", action="store_true",
                   help="train without the Butterworth observation and action filters")
    p.add_argument("--next-cpg-state", choices=NEXT_CPG_STATES, default="stored",
                   help="next CPG state in the critic target: stored (made by the acting "
                        "policy) or recomputed (by the current actor)")
    p.add_argument("--updates-per-step", type=int, default=SACConfig.updates_per_step,
                   help="SAC gradient updates per environment step")
    p.add_argument("--collector", choices=COLLECTORS, default="inline",
                   help="inline: collect and learn in turn; process: collect in a child "
                        "process while the learner updates (uses a second core)")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _run_train(args: argparse.Namespace) -> None:
    from mlpcpg.train import TrainConfig, train

    sac = SACConfig(next_cpg_state=args.next_cpg_state, updates_per_step=args.updates_per_step,
                    **({} if args.cpg_lr is None else {"cpg_learning_rate": args.cpg_lr}))
    config = TrainConfig(
        configuration=args.config, seed=args.seed, steps=args.steps, task=args.task,
        learning_starts=args.learning_starts, replay_capacity=args.replay_capacity,
        log_interval=args.log_interval, eval_interval=args.eval_interval,
        eval_episodes=args.eval_episodes, checkpoint_interval=args.checkpoint_interval,
        threads=args.threads, cpg_init=args.cpg_init, phase_features=args.phase_features,
        xi_bound=args.xi_bound, cpg_start=args.cpg_start,
        initial_amplitude=args.initial_amplitude, learn_coupling=not args.fixed_coupling,
        filters=not args.no_filters, collector=args.collector, sac=sac,
    )
    path = train(config, args.out, resume=args.resume, progress=not args.no_progress)
    print(f"checkpoint: {path}")


def _add_export(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export-policy", help="the actor of a training checkpoint as policy.pt "
                       "(with its metrics.csv and timing.csv when written to another folder)")
    p.add_argument("--checkpoint", type=Path, required=True, help="a run's checkpoint.pt")
    p.add_argument("--out", type=Path, required=True, help="policy file to write")


def _add_walk_check(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("walk-check", help="does a trained policy walk? (the acceptance check)")
    p.add_argument("--checkpoint", type=Path, required=True, help="policy.pt or checkpoint.pt")
    p.add_argument("--episodes", type=int, default=10)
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
    from mlpcpg.evaluation.rollout import walking_episodes
    from mlpcpg.io import atomic_write_json
    from mlpcpg.provenance import provenance
    from mlpcpg.train import TrainConfig, make_env

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    if args.heading_hold and args.yaw_rate != 0.0:
        raise ValueError("--heading-hold sets the yaw rate itself; drop --yaw-rate")
    actor, payload = load_policy(args.checkpoint)
    trained = TrainConfig.from_dict(payload["train_config"])  # the env it trained in
    table = walking_episodes(actor, make_env("forward", **trained.env_overrides()),
                             args.episodes, args.seed, args.speed, args.yaw_rate,
                             heading_hold_on=args.heading_hold)
    print(table.to_string(index=False))
    summary = {"episodes": args.episodes, "walked": int(table["walked"].sum()),
               "fell": int(table["fell"].sum()),
               "mean_distance_m": float(table["distance_m"].mean()),
               "mean_yaw_rate": float(table["yaw_rate"].mean()),
               "heading_hold": args.heading_hold, "commanded_yaw_rate": args.yaw_rate,
               "checkpoint_step": payload.get("progress", {}).get("step")}
    mode = "with heading hold" if args.heading_hold else f"yaw rate {args.yaw_rate:g} rad/s"
    print(f"walked {summary['walked']} of {args.episodes} episodes ({mode}; "
          f">= {7.0 * args.speed:.1f} m along the initial heading without falling)")
    if not args.heading_hold:
        summary["tracked_yaw_rate"] = int(table["tracked_yaw_rate"].sum())
        print(f"tracked the yaw rate in {summary['tracked_yaw_rate']} of {args.episodes} "
              f"episodes (no fall, mean within 0.2 rad/s of {args.yaw_rate:g}); mean measured "
              f"{summary['mean_yaw_rate']:.3f} rad/s")
    if args.out:
        atomic_write_json(args.out, {
            **provenance({"checkpoint": str(args.checkpoint), "speed": args.speed,
                          "yaw_rate": args.yaw_rate, "heading_hold": args.heading_hold},
                         args.seed),
            "summary": summary, "episodes": table.to_dict(orient="records"),
        })


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mlpcpg", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    _add_train(sub)
    _add_walk_check(sub)
    _add_export(sub)
    evaluation_cli.add_subcommands(sub)
    add_figure_subcommands(sub)
    args = parser.parse_args(argv)
    try:
        if args.command == "train":
            _run_train(args)
        elif args.command == "walk-check":
            _run_walk_check(args)
        elif args.command == "export-policy":
            from mlpcpg.train import export_policy

            print(f"policy: {export_policy(args.checkpoint, args.out)}")
        elif args.command in evaluation_cli.COMMANDS:
            evaluation_cli.run(args)
        elif hasattr(args, "handler"):  # subcommands that register their own handler
            args.handler(args)
    except (ValueError, PermissionError, FileNotFoundError) as e:
        print(f"mlpcpg {args.command}: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
