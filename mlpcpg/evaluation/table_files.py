"""Writing and reading the evaluation tables of columns.py (atomic CSV files)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from mlpcpg.evaluation.columns import ADDED_COLUMNS, ID_COLUMNS, PROVENANCE, TABLES
from mlpcpg.io import atomic_write_text


def expanded_columns(name: str) -> tuple[str, ...]:
    """The schema columns of table `name`, ID columns first."""
    if name not in TABLES:
        raise ValueError(f"unknown table {name!r}; known: {', '.join(TABLES)}")
    return ID_COLUMNS + TABLES[name]


def write_table(folder: Path, name: str, frame: pd.DataFrame, configuration: str,
                seed: int) -> Path:
    """Write `frame` as `folder/name` with the ID columns prepended, the schema columns in
    schema order and any extra columns after them. Raises if a schema column is missing."""
    columns = expanded_columns(name)
    frame = frame.assign(configuration=configuration, seed=seed)
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"table {name} lacks the schema columns {missing}")
    extra = [c for c in frame.columns if c not in columns]
    return atomic_write_text(Path(folder) / name,
                             frame[list(columns) + extra].to_csv(index=False))


def read_table(folder: Path, name: str) -> pd.DataFrame | None:
    """Table `name` of an evaluation folder, or None if it was not written; raises if its
    columns do not follow the schema (a table written before schema.ADDED_COLUMNS may lack
    those)."""
    path = Path(folder) / name
    if not path.is_file():
        return None
    frame = pd.read_csv(path)
    optional = ADDED_COLUMNS.get(name, ())
    missing = [c for c in expanded_columns(name) if c not in frame.columns and c not in optional]
    if missing:
        raise ValueError(f"{path} lacks the schema columns {missing}")
    return frame


def read_provenance(folder: Path) -> dict | None:
    """The provenance record of an evaluation folder, or None if it has none."""
    path = Path(folder) / PROVENANCE
    return json.loads(path.read_text()) if path.is_file() else None
