"""`mlpcpg status`: where every training run under a folder stands.

Read from each run folder's small files only, so that it loads neither torch nor the physics
and answers within a second: `progress.json` (written by the training loop), `run.json` (at the
end of a run) and the settings record inside `checkpoint.pt`, read without torch
(`checkpoint_settings`).

A run is
* done: its step reached its budget;
* stopped: its process is gone: `progress.json` names a process (`pid` on `host`) of this
  host that is not alive, or, where the process cannot be asked (another host, or a run written
  before the pid was recorded), its heartbeat (`updated`, else the file's modification time)
  is older than `stale_after_s`: 3 times the longest the training loop waits between reports;
* running otherwise.

Its settings are named by the pipeline config file that makes them (`workflows/config/*.yaml`
merged over `default.yaml`, as Snakemake merges a `--configfile`), or the nearest such file
and what differs, and by a short digest of the settings (`settings_digest`), equal for two runs
of the same settings whatever their configuration and seed.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
import pickle
import socket
import time
import zipfile
from pathlib import Path
from typing import Any

#: [s] the training loop writes progress.json at least this often (with `pid` and `host`)
PROGRESS_PERIOD_S = 30.0
#: a run whose heartbeat is older than this many progress periods is taken as stopped
STALE_PERIODS = 3
#: settings of a run that do not change what it computes, or that name it: left out of the
#: digest and the comparison with the pipeline config files (the pipeline's wildcards and
#: machine facts)
NOT_SETTINGS = ("configuration", "seed", "threads", "env_workers")
#: the pipeline config files (in a checkout; absent from an installed package)
PIPELINE_CONFIGS = Path(__file__).resolve().parent.parent / "workflows" / "config"
PIPELINE_SCHEMA = PIPELINE_CONFIGS.parent / "schemas" / "config.schema.yaml"
#: What every training loop's progress.json holds (mlpcpg.training.progress).
PROGRESS_KEYS = frozenset({"configuration", "seed", "step", "steps"})

def format_age(seconds: float | None) -> str:
    """"40 s", "12 min", "3.5 h", "2.0 d" (a heartbeat's age, an ETA); "?" when unknown."""
    if seconds is None:
        return "?"
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 172800:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} d"


# ---------------------------------------------------------------- is the process still there


def heartbeat_age_s(record: dict, path: Path, now: float) -> float:
    """[s] since the run last reported: its `updated` time, else the file's mtime."""
    updated = record.get("updated")
    if updated:
        try:
            return now - dt.datetime.fromisoformat(updated).timestamp()
        except ValueError:
            pass
    return now - path.stat().st_mtime


def stale_after_s(record: dict, log_interval: int | None) -> float:
    """[s] of silence after which a run is taken as stopped: 3 progress periods, or, for a
    run that reports only per logged row (no `pid` in its record: written before the periodic
    heartbeat), 3 times the time between two rows at its speed."""
    period = PROGRESS_PERIOD_S
    if "pid" not in record and record.get("steps_per_s"):
        period = max(period, (log_interval or 1000) / record["steps_per_s"])
    return STALE_PERIODS * period


def process_alive(pid: int) -> bool:
    """Whether a process of that id exists on this host."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: it exists
        return True
    return True


def run_state(record: dict, age_s: float, stale_s: float,
              host: str | None = None) -> tuple[str, str]:
    """("done" | "running" | "stopped", why) of a progress record whose heartbeat is `age_s`
    old."""
    if record["step"] >= record["steps"]:
        return "done", ""
    if record.get("pid") is not None and record.get("host") == (host or socket.gethostname()):
        # its process can be asked: alive is running, even while an evaluation holds the
        # next report back
        if process_alive(int(record["pid"])):
            return "running", ""
        return "stopped", f"process {record['pid']} gone"
    if age_s > stale_s:
        return "stopped", f"silent {format_age(age_s)}"
    return "running", ""


# ---------------------------------------------------------------- which settings made it


class _Stub:
    """Whatever a checkpoint pickles besides plain data (tensors, arrays, storages)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def __setstate__(self, state: Any) -> None:
        pass

    def __call__(self, *args: Any, **kwargs: Any) -> _Stub:
        return _Stub()


_PLAIN = {("builtins", n) for n in ("dict", "list", "tuple", "set", "frozenset", "complex")} | \
    {("collections", "OrderedDict")}


class _SettingsUnpickler(pickle.Unpickler):
    """Unpickles a torch checkpoint's plain data without torch: every class outside the
    builtins and collections becomes a `_Stub`, every stored tensor None. Nothing from the
    file is executed."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in _PLAIN:
            return super().find_class(module, name)
        return _Stub

    def persistent_load(self, pid: Any) -> None:
        return None


def checkpoint_settings(path: Path) -> dict | None:
    """The `train_config` a torch checkpoint (a zip with `<name>/data.pkl`) holds, read without
    torch; None when it cannot be read (absent, being written, not a zip)."""
    try:
        with zipfile.ZipFile(path) as archive:
            member = next(n for n in archive.namelist() if n.endswith("/data.pkl"))
            payload = _SettingsUnpickler(archive.open(member)).load()
    except (OSError, StopIteration, zipfile.BadZipFile, pickle.UnpicklingError, EOFError,
            AttributeError, ValueError, TypeError):
        return None
    config = payload.get("train_config") if isinstance(payload, dict) else None
    return config if isinstance(config, dict) else None


def run_settings(folder: Path) -> dict | None:
    """A run's TrainConfig as a dict: from run.json (a finished run), else its checkpoint."""
    try:
        return json.loads((folder / "run.json").read_text())["config"]
    except (OSError, ValueError, KeyError):
        return checkpoint_settings(folder / "checkpoint.pt")


def settings(config: dict) -> dict:
    """A run's TrainConfig dict without NOT_SETTINGS: nested as the pipeline's train block is
    (the SAC settings under `sac`, PPO's under `ppo`)."""
    return {k: v for k, v in config.items() if k not in NOT_SETTINGS}


def settings_digest(config: dict) -> str:
    """8 hex digits of the run's settings (NOT_SETTINGS left out)."""
    text = json.dumps(settings(config), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for key, value in over.items():
        out[key] = _merge(out[key], value) if isinstance(value, dict) and \
            isinstance(out.get(key), dict) else value
    return out


def _defaults(node: dict) -> dict:
    """The defaults a schema object gives its properties, nested objects' (sac, ppo) nested."""
    return {key: _defaults(prop) if "properties" in prop else prop["default"]
            for key, prop in node["properties"].items()
            if "properties" in prop or "default" in prop}


def pipeline_settings(configs: Path = PIPELINE_CONFIGS,
                      schema: Path = PIPELINE_SCHEMA) -> dict[str, dict]:
    """What each pipeline config file trains: {file name: the train block (defaults from the
    schema, then default.yaml, then the file) with `task`}; empty outside a checkout."""
    import yaml

    try:
        properties = yaml.safe_load(schema.read_text())["properties"]
        defaults = _defaults(properties["train"])
        base = yaml.safe_load((configs / "default.yaml").read_text())
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return {}
    out = {}
    for path in sorted(configs.glob("*.yaml")):
        data = _merge(base, yaml.safe_load(path.read_text()) or {})
        out[path.name] = {**_merge(defaults, data.get("train", {})), "task": data.get("task")}
    return out


def differences(run: dict, expected: dict) -> list[str]:
    """The train-block keys (`sac.<name>` for a nested one) where a run's settings differ from
    a config file's; PPO's only for a PPO run (the pipeline passes them to PPO runs only). A
    setting the run predates is taken as the config's."""
    out = []
    for key, value in expected.items():
        if isinstance(value, dict):
            if key != "ppo" or "ppo" in (expected.get("algo"), run.get("algo")):
                out += [f"{key}.{k}" for k in differences(run.get(key, {}), value)]
        elif key not in NOT_SETTINGS and run.get(key, value) != value:
            out.append(key)
    return out


def config_name(config: dict | None, pipeline: dict[str, dict]) -> str:
    """The pipeline config file whose settings a run has, "<file> but <key>=<value>" for the
    nearest with one or two differences, "<file> + N changes" beyond; "?" when unknown."""
    if config is None:
        return "? (no checkpoint yet)"
    if not pipeline:
        return "-"
    run = settings(config)
    diffs = {name: differences(run, expected) for name, expected in pipeline.items()}
    name = min(diffs, key=lambda n: (len(diffs[n]), n != "default.yaml", n))
    changed = diffs[name]
    if not changed:
        return name
    if len(changed) <= 2:
        return f"{name} but " + ", ".join(f"{key}={_value(run, key)}" for key in changed)
    return f"{name} + {len(changed)} changes"


def _value(run: dict, key: str) -> Any:
    group, _, name = key.partition(".")
    return run.get(group, {}).get(name) if name else run.get(group)


# ---------------------------------------------------------------- the table


def _number(value: Any, digits: int) -> str:
    return "" if value is None or value == "" else f"{float(value):.{digits}f}"


def status_rows(folder: Path, now: float | None = None) -> list[dict[str, str]]:
    """One row of text per run (a folder with progress.json) under `folder`."""
    now = time.time() if now is None else now
    pipeline = pipeline_settings()
    rows = []
    for path in sorted(Path(folder).rglob("progress.json")):
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            continue  # being replaced: the next call reads it
        if not isinstance(record, dict) or not set(record) >= PROGRESS_KEYS:
            continue  # not a training loop's record (another tool's file of that name)
        config = run_settings(path.parent)
        age = heartbeat_age_s(record, path, now)
        state, why = run_state(record, age,
                               stale_after_s(record, (config or {}).get("log_interval")))
        rows.append({
            "run": str(path.parent.relative_to(folder)) if path.parent != Path(folder)
            else path.parent.name,
            "configuration": str(record["configuration"]), "seed": str(record["seed"]),
            "state": f"{state} ({why})" if why else state,
            "step": f"{record['step']:,} / {record['steps']:,}",
            "steps/s": _number(record.get("steps_per_s"), 1),
            "ETA": {"done": "done", "stopped": "-"}.get(state) or format_age(
                record.get("eta_s")),
            "eval at": f"{record['eval_step']:,}" if "eval_step" in record else "",
            "survival [s]": _number(record.get("eval_survival_s"), 1),
            "distance [m]": _number(record.get("eval_distance_m"), 2),
            "walks": _number(record.get("eval_walk_rate"), 1),
            "config": config_name(config, pipeline),
            "settings": settings_digest(config) if config else "",
            "updated": f"{format_age(age)} ago",
        })
    return rows


def format_table(rows: list[dict[str, str]]) -> str:
    """Columns padded to their widest entry; numbers right-aligned."""
    columns = list(rows[0])
    width = {c: max(len(c), *(len(r[c]) for r in rows)) for c in columns}
    left = ("run", "configuration", "state", "config", "settings")
    def line(cells: dict[str, str]) -> str:
        return "  ".join(cells[c].ljust(width[c]) if c in left else cells[c].rjust(width[c])
                         for c in columns).rstrip()
    return "\n".join([line({c: c for c in columns}), *map(line, rows)])


def status_table(folder: Path) -> str:
    """The table `mlpcpg status` prints; FileNotFoundError when no run is under `folder`."""
    rows = status_rows(folder)
    if not rows:
        raise FileNotFoundError(f"no training runs (progress.json) under {folder}")
    return format_table(rows)
