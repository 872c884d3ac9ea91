"""Checkpoints: written atomically, validated on load (format version, policy type)."""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path
from typing import Any

import torch

from mlpcpg.io import atomic_write

FORMAT_VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint is missing, unreadable or of the wrong kind."""


def save_checkpoint(path: Path, payload: dict[str, Any]) -> Path:
    payload = {"format_version": FORMAT_VERSION, **payload}
    return atomic_write(Path(path), lambda tmp: torch.save(payload, tmp))


def load_checkpoint(path: Path, expected_configuration: str | None = None) -> dict[str, Any]:
    """Load and check a checkpoint; raises `CheckpointError` naming the problem."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint not found: {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except (RuntimeError, EOFError, pickle.UnpicklingError, zipfile.BadZipFile, OSError) as e:
        raise CheckpointError(f"checkpoint {path} is corrupt or truncated: {e}") from e
    if not isinstance(payload, dict) or "format_version" not in payload:
        raise CheckpointError(f"{path} is not an mlpcpg checkpoint")
    if payload["format_version"] != FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint {path} has format version {payload['format_version']}, "
            f"this mlpcpg reads version {FORMAT_VERSION}"
        )
    got = payload.get("train_config", {}).get("configuration")
    if expected_configuration is not None and got != expected_configuration:
        raise CheckpointError(
            f"checkpoint {path} holds configuration {got!r}, expected {expected_configuration!r}"
        )
    return payload
