"""What every output records about how it was made."""

from __future__ import annotations

import datetime as dt
import platform
import subprocess
from pathlib import Path

import mlpcpg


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


def provenance(config: dict, seed: int | None, started: str | None = None,
               commit: str | None = None) -> dict:
    """Config, seed, package version, git commit, machine and start/end times.

    `commit`: the commit the code was loaded from, taken when the work started (a long run
    must not report a commit checked out while it ran); default: the current one."""
    return {
        "config": config, "seed": seed, "package_version": mlpcpg.__version__,
        "git_commit": commit or git_commit(), "python": platform.python_version(),
        "machine": platform.machine(), "started": started or now_iso(), "finished": now_iso(),
    }
