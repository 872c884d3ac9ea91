"""What every output records about how it was made.

A provenance record holds what an output was made from (`config`, `seed`) and the
circumstances of its making (`PROVENANCE_KEYS`): the code (package version, git commit), the
machine and its arithmetic (`arithmetic()`: CPU, torch's kernel capability, library versions,
threads) and the times. Two outputs of one config and seed differ only in the circumstances; a
rollout is chaotic, so one made under other arithmetic may differ in its last bits and then in
its episodes (the rates over many episodes carry over, single episodes do not).
"""

from __future__ import annotations

import datetime as dt
import os
import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import mlpcpg

#: Environment variables that narrow or pin the instruction set torch, MKL and oneDNN use
#: (recorded in `arithmetic()` where set).
ISA_VARIABLES = ("ATEN_CPU_CAPABILITY", "MKL_ENABLE_INSTRUCTIONS", "MKL_CBWR",
                 "ONEDNN_MAX_CPU_ISA")
#: Run records: the wall time of a run [s] (mlpcpg.training.run_folder.run_record).
WALL_TIME_KEY = "wall_time_s"
#: Run records: every resumption of the run under other arithmetic than its checkpoint's
#: (mlpcpg.training.run_folder.RunFolder.start), a list of {"step", "changes",
#: "checkpoint_arithmetic"}.
RESUMED_KEY = "resumed_under_other_arithmetic"
#: The keys of a provenance or run record that tell the circumstances of an output's making
#: (when, from which commit, on which machine and arithmetic, how long), not what it was made
#: from or what it holds: the keys output comparisons leave out (tests/outputs.py).
PROVENANCE_KEYS = ("package_version", "git_commit", "python", "machine", "arithmetic",
                   "started", "finished", WALL_TIME_KEY, RESUMED_KEY)


def git_commit() -> str:
    """The commit of the source tree (with '-dirty' if it has uncommitted changes)."""
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                                text=True, check=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, capture_output=True, text=True, timeout=10).stdout
        return commit + ("-dirty" if dirty.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def now_iso() -> str:
    return dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")


def cpu_model(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The CPU's model name: the "model name" line of `cpuinfo` (Linux), else
    `platform.processor()`, else "unknown"."""
    try:
        for line in cpuinfo.read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                return value.strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _package_version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def arithmetic() -> dict:
    """What decides the rounding of this process's computations: the CPU model, the kernels
    torch dispatches to (`torch.backends.cpu.get_cpu_capability()`, e.g. AVX2, AVX512), the
    torch, numpy and PyBullet versions, torch's thread count and the instruction-set variables
    set (`ISA_VARIABLES`). Two records that differ (`arithmetic_changes`) mean the same
    computation may differ in its last bits."""
    import numpy as np
    import torch

    return {
        "cpu_model": cpu_model(), "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch": torch.__version__, "numpy": np.__version__,
        "pybullet": _package_version("pybullet"), "threads": torch.get_num_threads(),
        "isa_variables": {name: os.environ[name] for name in ISA_VARIABLES
                          if name in os.environ},
    }


def arithmetic_changes(recorded: dict, current: dict) -> list[str]:
    """How `current` (an `arithmetic()` record) differs from `recorded`, one
    "name: recorded -> current" per field, e.g. ["cpu_capability: AVX2 -> AVX512"]; empty
    when they agree. A field missing from one record reads as None."""
    return [f"{name}: {recorded.get(name)} -> {current.get(name)}"
            for name in sorted(recorded.keys() | current.keys())
            if recorded.get(name) != current.get(name)]


def provenance(config: dict, seed: int | None, started: str | None = None,
               commit: str | None = None) -> dict:
    """Config, seed, package version, git commit, machine, arithmetic and start/end times.

    `commit`: the commit the code was loaded from, taken when the work started (a long run
    must not report a commit checked out while it ran); default: the current one."""
    return {
        "config": config, "seed": seed, "package_version": mlpcpg.__version__,
        "git_commit": commit or git_commit(), "python": platform.python_version(),
        "machine": platform.machine(), "arithmetic": arithmetic(),
        "started": started or now_iso(), "finished": now_iso(),
    }
