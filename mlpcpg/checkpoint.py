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
    except (RuntimeError, ValueError, EOFError, pickle.UnpicklingError, zipfile.BadZipFile,
            OSError) as e:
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


def actor_state(payload: dict[str, Any]) -> dict[str, Any]:
    """The actor's state dict of a policy (`actor`) or training (`agent`) checkpoint payload."""
    if "actor" in payload:
        return payload["actor"]
    return {k[len("actor."):]: v for k, v in payload["agent"].items() if k.startswith("actor.")}


def policy_payload(training: dict[str, Any]) -> dict[str, Any]:
    """The small `policy.pt` payload of a training checkpoint payload: actor, config,
    provenance, step and wall time (no critics, optimisers or replay buffer)."""
    progress = training["progress"]
    return {
        "kind": "policy", "train_config": training["train_config"],
        "actor_type": training["actor_type"], "actor": actor_state(training),
        "provenance": training["provenance"],
        "progress": {"step": progress["step"], "wall_time": progress["wall_time"]},
    }


def load_policy(path: Path, expected_configuration: str | None = None):
    """Rebuild the actor of a checkpoint (`checkpoint.pt` or `policy.pt`) in eval mode.

    Returns (actor, payload). Raises `CheckpointError` for a missing, corrupt or foreign file.
    """
    from mlpcpg.configurations import CONFIGURATIONS
    from mlpcpg.contract import OBS_DIM

    payload = load_checkpoint(path, expected_configuration)
    name = payload.get("train_config", {}).get("configuration")
    if name not in CONFIGURATIONS:
        raise CheckpointError(f"checkpoint {path} names an unknown configuration {name!r}")
    policy = CONFIGURATIONS[name]
    if payload.get("actor_type") != policy.actor_type:
        raise CheckpointError(
            f"checkpoint {path} holds a {payload.get('actor_type')!r} actor, but configuration "
            f"{name!r} uses {policy.actor_type!r}"
        )
    from mlpcpg.train_config import ACTOR_OPTIONS

    # actor options (newer checkpoints; an older one lacks some and gets their defaults)
    options = {k: payload["train_config"][k] for k in ACTOR_OPTIONS
               if k in payload["train_config"]}
    actor = policy.make_actor(OBS_DIM, **options)
    try:
        actor.load_state_dict(actor_state(payload))
    except RuntimeError as e:
        raise CheckpointError(f"checkpoint {path} does not fit the {name!r} actor: {e}") from e
    return actor.eval(), payload
