"""Command line of the figures: `mlpcpg figures`, `mlpcpg snapshots`, `mlpcpg video`,
`mlpcpg video-grid` and `mlpcpg trainer-comparison`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mlpcpg.settings.options import add_arguments, from_arguments
from mlpcpg.settings.video_settings import VideoSettings, check_grid

GRID_PANEL = (320, 180)  # [px] a panel of `video-grid`: the robot about 70 px tall


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Register `figures`, `snapshots`, `video`, `video-grid` and `trainer-comparison`; each
    sets `handler` to the function that runs it."""
    from mlpcpg.figures.catalog import FIGURE_CATALOG as FIGURES
    from mlpcpg.figures.catalog import SCENARIOS

    p = sub.add_parser(
        "figures", help="draw the paper's figures (PNG and PDF) from the pipeline's tables",
        description="Figures whose inputs were not given are skipped with a note, unless "
                    "named with --only; an input given but incomplete is an error.",
    )
    p.add_argument("--evals", type=Path, nargs="+", default=[], metavar="DIR",
                   help="evaluation folders (results/eval/<configuration>/seed<seed>), "
                        "all configurations and seeds: Fig. 6-9")
    p.add_argument("--runs", type=Path, nargs="+", default=[], metavar="DIR",
                   help="training run folders (runs/<configuration>/seed<seed>, with "
                        "metrics.csv): Fig. 6A")
    p.add_argument("--snapshots", type=Path, default=None, metavar="DIR",
                   help="folder written by `mlpcpg snapshots`: Fig. 1 and 10")
    p.add_argument("--out", type=Path, default=Path("paper_figures"), help="output folder")
    p.add_argument("--only", nargs="+", choices=list(FIGURES), default=None, metavar="FIG",
                   help=f"make only these figures ({', '.join(FIGURES)})")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the one-run panels (Fig. 6D, 8, 9); default: lowest present")
    p.set_defaults(handler=_run_figures)

    p = sub.add_parser("snapshots", help="render frames of a policy for Fig. 1 and 10")
    p.add_argument("--checkpoint", type=Path, required=True, help="policy.pt or checkpoint.pt")
    p.add_argument("--out", type=Path, required=True, help="folder for <scenario>.npz")
    p.add_argument("--scenario", nargs="+", choices=list(SCENARIOS), default=list(SCENARIOS),
                   help="scenes to render (default: all)")
    p.add_argument("--frames", type=int, default=6, help="frames per scene")
    p.add_argument("--width", type=int, default=320, help="[px]")
    p.add_argument("--height", type=int, default=240, help="[px]")
    p.add_argument("--speed", type=float, default=1.0, help="forward command [m/s]")
    p.add_argument("--seed", type=int, default=0, help="initial-state seed")
    p.add_argument("--seconds", type=float, default=None,
                   help="episode length [s] (default: per scenario)")
    p.set_defaults(handler=_run_snapshots)

    p = sub.add_parser("video", help="render one episode of a policy per scene as an animated "
                       "GIF, with a JSON sidecar (provenance, whether and when it fell)",
                       description="Every VideoSettings field is an option "
                                   "(mlpcpg/settings/video_settings.py).")
    p.add_argument("--checkpoint", type=Path, required=True, help="policy.pt or checkpoint.pt")
    p.add_argument("--out", type=Path, required=True,
                   help="folder for <scenario>.gif and <scenario>.json")
    p.add_argument("--scenario", nargs="+", choices=list(SCENARIOS), default=list(SCENARIOS),
                   help="scenes to render (default: all)")
    add_arguments(p, VideoSettings)
    p.set_defaults(handler=_run_video)

    p = sub.add_parser("video-grid", help="render one episode of each of several policies in "
                       "one scene, side by side in labelled panels of one animated GIF",
                       description="The episode, command and frame rate are those of `mlpcpg "
                                   "video` (mlpcpg/settings/video_settings.py); --width and "
                                   "--height size each panel.")
    p.add_argument("--checkpoints", type=Path, nargs="+", required=True, metavar="PT",
                   help="policy.pt or checkpoint.pt of each panel")
    p.add_argument("--labels", nargs="+", default=None, metavar="LABEL",
                   help="one label per checkpoint (default: its configuration)")
    p.add_argument("--out", type=Path, required=True,
                   help="the GIF (<name>.gif; <name>.json beside it)")
    p.add_argument("--scenario", choices=list(SCENARIOS), default="flat",
                   help="the scene of every panel (default: flat)")
    p.add_argument("--columns", type=int, default=3, help="panels per row (default: 3)")
    add_arguments(p, VideoSettings, skip=("width", "height"))
    p.add_argument("--width", type=int, default=GRID_PANEL[0],
                   help=f"panel width [px] (default: {GRID_PANEL[0]})")
    p.add_argument("--height", type=int, default=GRID_PANEL[1],
                   help=f"panel height [px] (default: {GRID_PANEL[1]})")
    p.set_defaults(handler=_run_video_grid)

    p = sub.add_parser("trainer-comparison", help="learning curves of training runs against "
                       "environment steps and against wall time (e.g. SAC against PPO)")
    p.add_argument("--runs", type=Path, nargs="+", required=True, metavar="DIR",
                   help="run folders (metrics.csv, timing.csv, run.json)")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--name", default="trainer_comparison", help="file stem (PNG and PDF)")
    p.set_defaults(handler=_run_trainer_comparison)


def _run_figures(args: argparse.Namespace) -> None:
    from mlpcpg.figures.make import FigureInputs, make_all_figures

    inputs = FigureInputs(evals=args.evals, runs=args.runs, snapshots=args.snapshots,
                          seed=args.seed)
    report = make_all_figures(args.out, inputs, args.only)
    for figure, why in report.skipped.items():
        print(f"mlpcpg figures: skipped Fig. {figure}: {why}", file=sys.stderr)
    for path in report.written:
        print(path)


def _run_trainer_comparison(args: argparse.Namespace) -> None:
    from mlpcpg.figures.trainers import trainer_comparison

    for path in trainer_comparison(args.runs, args.out, args.name):
        print(path)


def _run_snapshots(args: argparse.Namespace) -> None:
    from mlpcpg.figures.snapshots import record_snapshots

    for scenario in args.scenario:
        print(record_snapshots(args.checkpoint, scenario, args.out, frames=args.frames,
                               width=args.width, height=args.height, speed=args.speed,
                               seed=args.seed, duration_s=args.seconds))


def _run_video_grid(args: argparse.Namespace) -> None:
    settings = VideoSettings(**from_arguments(args, VideoSettings))  # bad values fail first
    check_grid(len(args.checkpoints), None if args.labels is None else len(args.labels),
               args.columns, args.out)
    args.out.parent.mkdir(parents=True, exist_ok=True)  # as does an unwritable --out
    import torch

    from mlpcpg.figures.video_grid import record_video_grid

    torch.set_num_threads(1)  # one small network per step: threads only add overhead
    print(record_video_grid(args.checkpoints, args.out, args.labels, args.scenario, settings,
                            args.columns))


def _run_video(args: argparse.Namespace) -> None:
    settings = VideoSettings(**from_arguments(args, VideoSettings))  # bad values fail first
    args.out.mkdir(parents=True, exist_ok=True)  # as does an unwritable --out
    import torch

    from mlpcpg.figures.video import record_video

    torch.set_num_threads(1)  # one small network per step: threads only add overhead
    for scenario in args.scenario:
        print(record_video(args.checkpoint, scenario, args.out, settings))
