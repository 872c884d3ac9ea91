"""The `mlpcpg evaluate` and `mlpcpg aggregate` subcommands.

    mlpcpg evaluate --checkpoint runs/x/policy.pt --out results/eval/x/seed0 \\
        [--suite all|sweep|ramp|gait|trajectory|robustness|interpret ...] [--trials N] \\
        [--seed N] [--trajectory NAME ...] [--config NAME] [--sweep-seconds S ...]
    mlpcpg aggregate --evals DIR [DIR ...] --out TABLEDIR

Every EvalSettings field is an option (`--speed-step`, `--ramp-seconds`, ...), so a CI smoke
run can shrink every duration and trial count.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from mlpcpg.evaluation.curves import CURVES
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.evaluation_settings import SUITES, EvalSettings
from mlpcpg.settings.options import add_arguments, from_arguments

COMMANDS = ("evaluate", "aggregate")


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Register `evaluate` and `aggregate` on the `mlpcpg` subparsers."""
    ev = sub.add_parser("evaluate", help="run the section IV evaluations on one checkpoint")
    ev.add_argument("--checkpoint", type=Path, required=True,
                    help="policy.pt or checkpoint.pt of a training run")
    ev.add_argument("--out", type=Path, required=True, help="evaluation folder to write")
    ev.add_argument("--suite", nargs="+", default=["all"], choices=["all", *SUITES],
                    help="suites to run (default: all)")
    ev.add_argument("--trajectory", nargs="+", default=list(CURVES), metavar="NAME",
                    help=f"curves to follow, of: {', '.join(CURVES)} (default: all)")
    ev.add_argument("--config", choices=list(CONFIGURATIONS), default=None,
                    help="fail unless the checkpoint holds this configuration")
    add_arguments(ev, EvalSettings)
    ag = sub.add_parser("aggregate", help="across-seed tables and claim verdicts")
    ag.add_argument("--evals", type=Path, nargs="+", required=True,
                    help="evaluation folders written by `mlpcpg evaluate`")
    ag.add_argument("--out", type=Path, required=True, help="tables folder to write")


def run(args: argparse.Namespace) -> None:
    """Run a parsed `evaluate` or `aggregate` command; errors raise ValueError."""
    import torch

    torch.set_num_threads(1)  # one small network per step: threads only add overhead
    if args.command == "evaluate":
        from mlpcpg.evaluation.evaluate import evaluate

        settings = EvalSettings(**from_arguments(args, EvalSettings))
        written = evaluate(args.checkpoint, args.out, args.suite, settings, args.trajectory,
                           expected_configuration=args.config)
    else:
        from mlpcpg.evaluation.aggregate import aggregate

        written = aggregate(args.evals, args.out)
    for path in written:
        print(path)
