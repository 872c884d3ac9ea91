"""The robustness results of many policies as one table, under both success rules.

    python -m mlpcpg.evaluation.robustness_table --evals DIR [DIR ...] --out TABLE.md

Reads the `robustness.csv` and `provenance.json` of each evaluation folder (`mlpcpg evaluate
--suite robustness`), and writes TABLE.md (one row per scene, the paper's scenes first, their
reading the headline; one column per policy) and TABLE.json beside it (every count and
interval, and how each evaluation was made: its command's settings, commit and CPU). Each rate
reads successes/trials [Wilson 95 % interval] (statistics.format_rate): `success` by the rule
of robustness_scenes.robustness_success (no fall and 70 % of the commanded distance),
`no fall` by the rule before it. A table from before the new rule is read under both
(metrics.robustness_trials).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from mlpcpg.evaluation.metrics import robustness_trials
from mlpcpg.evaluation.statistics import format_rate, wilson_interval
from mlpcpg.evaluation.table_files import read_provenance, read_table
from mlpcpg.io import atomic_write_json, atomic_write_text
from mlpcpg.provenance import provenance
from mlpcpg.settings.robustness_scenes import PAPER_SCENES, SCENES

#: Column of robustness.csv -> how the table names its rule.
RULES = {"success": "success (no fall and >= 70 % of the commanded distance)",
         "no_fall": "no fall (the rule before issue 33)"}


def _made(record: dict | None) -> dict:
    """How an evaluation was made: its settings, commit, CPU and checkpoint."""
    record = record or {}
    config = record.get("config", {})
    return {"checkpoint": config.get("checkpoint"), "settings": config.get("settings"),
            "git_commit": record.get("git_commit"),
            "cpu_model": record.get("arithmetic", {}).get("cpu_model", "not recorded"),
            "arithmetic": record.get("arithmetic"), "finished": record.get("finished")}


def _scene_counts(trials: pd.DataFrame) -> dict[str, dict]:
    """Per scene: trials, and for each rule its count and Wilson 95 % interval; the mean
    distance [m] and the commanded distance [m]."""
    out = {}
    for scene, group in trials.groupby("scenario", sort=False):
        n = len(group)
        entry: dict = {"trials": n, "mean_distance": float(group["distance"].mean()),
                       "commanded_distance": float(group["commanded_distance"].iloc[0])}
        for rule in RULES:
            values = pd.to_numeric(group[rule], errors="coerce").astype(float)
            if values.isna().any():  # an old table without its settings: no verdict
                entry[rule] = None
                continue
            k = int(values.sum())
            entry[rule] = {"count": k, "ci": list(wilson_interval(k, n))}
        out[str(scene)] = entry
    return out


def robustness_results(folders: Sequence[Path]) -> list[dict]:
    """One entry per evaluation folder: configuration, seed, how it was made and its
    per-scene counts (`_scene_counts`). ValueError for a folder without robustness.csv."""
    results = []
    for folder in folders:
        table = read_table(Path(folder), "robustness.csv")
        if table is None:
            raise ValueError(f"{folder} holds no robustness.csv")
        record = read_provenance(Path(folder))
        results.append({"configuration": str(table["configuration"].iloc[0]),
                        "seed": int(table["seed"].iloc[0]), "folder": str(folder),
                        "made": _made(record),
                        "scenes": _scene_counts(robustness_trials(table, record))})
    return sorted(results, key=lambda r: (r["configuration"], r["seed"]))


def _cell(entry: dict | None, rule: str) -> str:
    if entry is None:
        return "-"
    if entry[rule] is None:
        return "n/a"
    return format_rate(entry[rule]["count"], entry["trials"])


def robustness_markdown(results: list[dict], title: str) -> str:
    """The table: one block per rule and one of mean distances, a row per scene."""
    present = {scene for r in results for scene in r["scenes"]}
    scenes = [s for s in SCENES if s in present] + sorted(present - set(SCENES))
    header = "| scene | " + " | ".join(f"{r['configuration']} seed {r['seed']}"
                                        for r in results) + " |"
    rule_line = "|---" * (len(results) + 1) + "|"
    made = sorted({(r["made"]["git_commit"], r["made"]["cpu_model"]) for r in results},
                  key=str)
    lines = [f"# {title}", "",
             "Rates: successes / trials [Wilson 95 % interval] "
             "(mlpcpg/evaluation/robustness_table.py). Rows in bold are the paper's tests, "
             "in the project's reading (the headline); the others are the graded terrains "
             "(not from the paper). Geometry and which of it the paper supports: "
             "mlpcpg/settings/terrain_specs.py.", "",
             "Made at commit / on CPU: " + "; ".join(f"`{c}` / {cpu}" for c, cpu in made)
             + ".", ""]
    for rule, name in RULES.items():
        lines += [f"## {name.capitalize()}", "", header, rule_line]
        for scene in scenes:
            label = SCENES[scene].title if scene in SCENES else scene
            label = f"**{label}**" if scene in PAPER_SCENES else label
            lines.append(f"| {label} | " + " | ".join(
                _cell(r["scenes"].get(scene), rule) for r in results) + " |")
        lines.append("")
    lines += ["## Mean distance along the initial heading [m] (commanded in brackets)", "",
              header, rule_line]
    for scene in scenes:
        cells = [f"{e['mean_distance']:.1f} ({e['commanded_distance']:g})"
                 if (e := r["scenes"].get(scene)) else "-" for r in results]
        lines.append(f"| {SCENES[scene].title if scene in SCENES else scene} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_robustness_table(folders: Sequence[Path], out: Path, title: str,
                           command: str) -> list[Path]:
    """`out` (Markdown) and `out` with suffix .json (the results and this table's
    provenance, `command` included); returns both paths."""
    results = robustness_results(folders)
    out = Path(out)
    record = provenance({"command": command, "evals": [str(f) for f in folders]}, None)
    return [atomic_write_text(out, robustness_markdown(results, title)),
            atomic_write_json(out.with_suffix(".json"), {
                **record, "rules": RULES, "results": results})]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--evals", type=Path, nargs="+", required=True,
                        help="evaluation folders holding robustness.csv")
    parser.add_argument("--out", type=Path, required=True, help="Markdown table to write")
    parser.add_argument("--title", default="Robustness", help="the table's heading")
    args = parser.parse_args(argv)
    command = shlex.join(["python", "-m", "mlpcpg.evaluation.robustness_table",
                          *(sys.argv[1:] if argv is None else argv)])
    for path in write_robustness_table(args.evals, args.out, args.title, command):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
