"""The one rule by which the tests compare the outputs of two runs of one config and seed.

Two runs agree on what an output holds, not on the circumstances of its making:
* JSON files are compared as data without every key of `mlpcpg.provenance.PROVENANCE_KEYS`
  (times, commit, machine, arithmetic, wall time), at any depth, so the provenance records
  nested in others (an evaluation's `checkpoint_provenance`, an aggregate's `sources`) too;
* CSV files are compared row by row without the columns named in PROVENANCE_KEYS;
* any other file is compared byte by byte;
* in every file, an absolute path under the folder the run wrote into reads relative to it.
Not compared at all (`comparable` gives None): binaries whose bytes hold more than their
content (`BINARY_SUFFIXES`: zip archives with timestamps, matplotlib's PNG and PDF metadata)
and wall-clock records (`WALL_CLOCK_FILES`, TensorBoard's event files, and the logs and
benchmarks under `WALL_CLOCK_FOLDERS`).

Runs on one machine only: outputs of other arithmetic may differ in their last bits
(mlpcpg.provenance).
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence
from pathlib import Path

from mlpcpg.provenance import PROVENANCE_KEYS

BINARY_SUFFIXES = (".pt", ".npz", ".png", ".pdf")
WALL_CLOCK_FILES = ("timing.csv", "progress.json")  # a run's speed and where it is
#: TensorBoard's event files: their names and records hold the wall time of their writing.
EVENTS_PREFIX = "events.out.tfevents."
WALL_CLOCK_FOLDERS = ("results/logs", "results/benchmarks")  # job logs, Snakemake benchmarks
ROOT_MARK = "<root>"  # what an absolute path under the run's folder begins with


def _without_provenance(value: object) -> object:
    """A JSON value without the PROVENANCE_KEYS of any object in it."""
    if isinstance(value, dict):
        return {key: _without_provenance(item) for key, item in value.items()
                if key not in PROVENANCE_KEYS}
    if isinstance(value, list):
        return [_without_provenance(item) for item in value]
    return value


def _csv_rows(text: str) -> list[list[str]]:
    """The rows of a CSV text, header first, without the columns named in PROVENANCE_KEYS."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return rows
    kept = [i for i, name in enumerate(rows[0]) if name not in PROVENANCE_KEYS]
    return [[row[i] for i in kept] for row in rows]


def comparable(path: Path, root: Path | None = None) -> object:
    """What two runs' copies of the output at `path` must agree on (module docstring), or None
    for a file not compared. `root`: the folder the run wrote into."""
    path = Path(path)
    if path.suffix in BINARY_SUFFIXES or path.name in WALL_CLOCK_FILES or \
            path.name.startswith(EVENTS_PREFIX):
        return None
    data = path.read_bytes()
    if root is not None:
        for prefix in dict.fromkeys((str(Path(root).resolve()), str(root))):
            data = data.replace(prefix.encode(), ROOT_MARK.encode())
    if path.suffix == ".json":
        # NaN read as the text "NaN": two NaNs compare equal as outputs
        return _without_provenance(json.loads(data, parse_constant=str))
    if path.suffix == ".csv":
        return _csv_rows(data.decode())
    return data


def comparable_tree(root: Path, folders: Sequence[str] = ("results", "paper_figures")) -> dict:
    """Every output file under `folders` of `root`, by its path relative to `root`, with what
    of it is compared (`comparable`; None for a file only its presence is compared of), the
    wall-clock folders left out; a folder's TensorBoard event files as one, named by their
    prefix (their names hold the time, host and process of their writing)."""
    files = {}
    for folder in folders:
        for path in sorted((Path(root) / folder).rglob("*")):
            relative = path.relative_to(root).as_posix()
            if path.name.startswith(EVENTS_PREFIX):
                relative = path.parent.relative_to(root).as_posix() + f"/{EVENTS_PREFIX}*"
            if path.is_file() and not relative.startswith(
                    tuple(f"{wall_clock}/" for wall_clock in WALL_CLOCK_FOLDERS)):
                files[relative] = comparable(path, root)
    return files


def assert_same_outputs(first: dict, second: dict) -> None:
    """Two `comparable_tree`s agree: the same files, each with the same compared content; the
    message names the files that differ."""
    assert first.keys() == second.keys(), sorted(first.keys() ^ second.keys())
    differing = sorted(name for name in first if first[name] != second[name])
    assert not differing, f"outputs that differ: {differing}"
