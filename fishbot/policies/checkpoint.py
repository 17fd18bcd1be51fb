"""Checkpoint folders (``pretrained_model``): what kind of policy one holds, and which one it is."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any


def checkpoint_kind(path: Path) -> tuple[str, dict[str, Any]]:
    """The policy kind of a checkpoint folder and its parsed ``config.json``.

    Args:
        path: a LeRobot ``pretrained_model`` folder.

    Returns:
        ``(kind, config)``; kind is the policy type, ``bc_con`` for a constrained ``cmvae``.
    """
    config_file = path / "config.json"
    if not path.is_dir() or not config_file.is_file():
        raise ValueError(
            f"{path} is not a LeRobot checkpoint folder (no config.json); pass a pretrained_model folder, "
            "e.g. outputs/train/cmvae/checkpoints/last/pretrained_model"
        )
    if not (path / "model.safetensors").is_file():
        raise ValueError(f"{path} has no model.safetensors; pass a complete pretrained_model folder")
    try:
        config = json.loads(config_file.read_text())
        kind = str(config["type"])
    except (json.JSONDecodeError, KeyError) as e:
        raise ValueError(f"{config_file} is not a LeRobot policy config ({e})") from None
    if kind == "cmvae" and config.get("constrained"):
        kind = "bc_con"
    return kind, config


def checkpoint_fingerprint(path: str | Path) -> str:
    """sha256 over a checkpoint folder's ``config.json`` and ``model.safetensors`` (which weights ran)."""
    path = Path(path)
    h = hashlib.sha256()
    for name in ("config.json", "model.safetensors"):
        h.update((path / name).read_bytes())
    return h.hexdigest()
