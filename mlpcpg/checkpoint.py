"""Checkpoints: written atomically, validated on load (format version, configuration, actor)."""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path
from typing import Any

import torch

from mlpcpg.io import atomic_write
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.actor_spec import ActorSpec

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


def stored_actor_spec(payload: dict[str, Any], path: Path | str = "checkpoint") -> ActorSpec:
    """The actor a checkpoint payload was trained with. Checkpoints written before the spec
    was stored (they hold `actor_type`) get their configuration's actor with the MLP-CPG
    options their train_config recorded (the actor's defaults for options it predates)."""
    if "actor_spec" in payload:
        try:
            return ActorSpec.from_dict(payload["actor_spec"])
        except (TypeError, ValueError) as e:
            raise CheckpointError(f"checkpoint {path} holds an invalid actor spec: {e}") from e
    from mlpcpg.settings.configurations import CONFIGURATIONS, RETIRED_CONFIGURATIONS
    from mlpcpg.settings.train_config import ACTOR_OPTIONS

    train_config = payload.get("train_config", {})
    name = train_config.get("configuration")
    known = {**CONFIGURATIONS, **RETIRED_CONFIGURATIONS}
    if name not in known:
        raise CheckpointError(f"checkpoint {path} names an unknown configuration {name!r}")
    policy = known[name]
    if payload.get("actor_type") != policy.actor_type:
        raise CheckpointError(
            f"checkpoint {path} holds a {payload.get('actor_type')!r} actor, but configuration "
            f"{name!r} uses {policy.actor_type!r}"
        )
    return policy.spec(**{k: train_config[k] for k in ACTOR_OPTIONS if k in train_config})


def policy_payload(training: dict[str, Any]) -> dict[str, Any]:
    """The small `policy.pt` payload of a training checkpoint payload: actor spec and
    weights, config, provenance, step and wall time (no critics, optimisers or replay)."""
    progress = training["progress"]
    return {
        "kind": "policy", "train_config": training["train_config"],
        "actor_spec": stored_actor_spec(training).to_dict(), "actor": actor_state(training),
        "provenance": training["provenance"],
        "progress": {"step": progress["step"], "wall_time": progress["wall_time"]},
    }


def load_policy(path: Path, expected_configuration: str | None = None):
    """Rebuild the actor of a checkpoint (`checkpoint.pt` or `policy.pt`) in eval mode.

    Returns (actor, payload). Raises `CheckpointError` for a missing, corrupt or foreign file.
    """
    payload = load_checkpoint(path, expected_configuration)
    spec = stored_actor_spec(payload, path)
    actor = build_actor(spec)
    try:
        actor.load_state_dict(actor_state(payload))
    except RuntimeError as e:
        raise CheckpointError(f"checkpoint {path} does not fit its {spec.actor_type!r} actor "
                              f"spec: {e}") from e
    return actor.eval(), payload
