"""How long a pipeline's training will take: the line Snakemake prints as a run starts
(`onstart` in workflows/rules/train.smk).

The rate is measured, not assumed: environment steps per second of wall time over whole
finished runs (`run.json`: steps over wall time, the warm-up, evaluations and checkpoints
included) doing the same learner work (`work`: algorithm, learner, SAC updates per step).
First this checkout's own runs (`results/runs`: measured on this machine), else the committed
reference runs (`results/reference`: measured on the 2-core machine that trained them, two
runs side by side, one core each). The jobs are packed onto the parallel lanes (cores over a
job's threads) longest first.
"""

from __future__ import annotations

import heapq
import json
import statistics
from dataclasses import dataclass
from pathlib import Path

#: where a pipeline keeps its own runs (in its working directory), and the committed reference
#: runs (in the checkout)
LOCAL_RUNS = Path("results/runs")
REFERENCE_RUNS = Path(__file__).resolve().parent.parent / "results" / "reference"


def work(config: dict) -> tuple:
    """What sets a run's speed: the algorithm, and for SAC the learner and updates per step."""
    algo = config.get("algo", "sac")
    if algo != "sac":
        return (algo,)
    sac = config.get("sac", {})  # a TrainConfig dict, or the pipeline's train block
    return (algo, sac.get("learner", "sac"), sac.get("updates_per_step", 4))


def describe(key: tuple) -> str:
    if key[0] != "sac":
        return key[0]
    learner = "" if key[1] == "sac" else f" ({key[1]})"
    return f"SAC{learner} with {key[2]} update{'s' if key[2] != 1 else ''} per step"


@dataclass(frozen=True)
class Rate:
    """[environment steps/s] per job, measured over `runs` finished runs, of this machine
    (`local`) or of the reference set."""

    steps_per_s: float
    runs: int
    local: bool


def measured_rate(key: tuple, local: Path = LOCAL_RUNS, reference: Path = REFERENCE_RUNS
                  ) -> Rate | None:
    """The median rate of the finished runs of work `key` under `local`, else under
    `reference`; None where neither has any."""
    for folder in (local, reference):
        rates = []
        for path in sorted(Path(folder).rglob("run.json")):
            try:
                record = json.loads(path.read_text())
                if work(record["config"]) == key and record["wall_time_s"] > 0:
                    rates.append(record["steps"] / record["wall_time_s"])
            except (OSError, ValueError, KeyError, TypeError):
                continue
        if rates:
            return Rate(statistics.median(rates), len(rates), folder == local)
    return None


def steps_done(run_folder: Path) -> int:
    """Steps a run folder already holds (its progress.json; a resumed run continues from its
    last checkpoint, at most one checkpoint interval behind)."""
    try:
        return int(json.loads((Path(run_folder) / "progress.json").read_text())["step"])
    except (OSError, ValueError, KeyError, TypeError):
        return 0


def makespan(durations: list[float], lanes: int) -> float:
    """[s] to run jobs of `durations` on `lanes` parallel lanes, longest first, each to the
    lane that frees first."""
    ends = [0.0] * max(1, lanes)
    for duration in sorted(durations, reverse=True):
        heapq.heappush(ends, heapq.heappop(ends) + duration)
    return max(ends)


def hours(seconds: float) -> str:
    return f"{seconds / 60:.0f} min" if seconds < 5400 else f"{seconds / 3600:.1f} h"


def start_line(steps_left: list[int], lanes: int, key: tuple, rate: Rate | None,
               cluster: bool = False) -> str:
    """The line for training jobs with `steps_left` environment steps each (a job of several
    runs: their sum), `lanes` of them at a time."""
    if not steps_left:
        return "training: no training job to run"
    total = sum(steps_left)
    head = f"training: {len(steps_left)} job{'s' if len(steps_left) != 1 else ''}, " \
           f"{total:,} environment steps in all ({describe(key)})"
    if rate is None:
        return (f"{head}; no finished run of that work to measure a rate from (results/runs, "
                "results/reference): each job's log gives its rate and ETA")
    durations = [steps / rate.steps_per_s for steps in steps_left]
    where = "finished runs here (results/runs)" if rate.local else \
        "committed reference runs (results/reference), measured on the 2-core machine that " \
        "trained them"
    at_once = "all at once on the cluster" if cluster else f"up to {lanes} at a time here"
    wall = makespan(durations, len(durations) if cluster else lanes)
    return (f"{head}: expect about {hours(wall)} of wall time ({at_once}; "
            f"{rate.steps_per_s:.0f} environment steps/s per job: the median of {rate.runs} "
            f"{where})")
