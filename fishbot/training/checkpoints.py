"""A checkpoint to start from, named as ``NAME@VERSION`` of the model zoo or as a folder, checked."""

from __future__ import annotations

import json
from pathlib import Path

from fishbot.checks import UsageError


def resolve_checkpoint(ref: str, flag: str = "--policy.path") -> Path:
    """The checked ``pretrained_model`` folder that ``ref`` names.

    ``NAME@VERSION`` (no such folder here) is a model-zoo entry: resolved through the registry
    (:meth:`fishbot.zoo.registry.Registry.resolve`) and its files hash-checked
    (:meth:`~fishbot.zoo.registry.Registry.require_local`). Anything else is a folder, checked by
    :func:`fishbot.policies.checkpoint.check_checkpoint` (a zoo entry's folder by path is hash-checked
    too).

    Args:
        ref: ``NAME@VERSION`` or a checkpoint folder.
        flag: the flag it came from, for the error message.

    Returns:
        The folder.

    Raises:
        ValueError: one sentence: an unknown entry, a missing or changed file, not a checkpoint folder.
    """
    from fishbot.policies.checkpoint import check_checkpoint

    if "@" in ref and not Path(ref).exists():
        from fishbot.zoo.registry import Registry, ZooError

        try:
            registry = Registry.load()
            folder = registry.require_local(registry.resolve(ref))
        except ZooError as e:
            raise UsageError(f"{flag} {ref}: {e}") from None
    else:
        folder = Path(ref)
    try:
        check_checkpoint(folder)
    except ValueError as e:
        raise UsageError(f"{flag} {ref}: {e}") from None
    return folder


def checkpoint_type(folder: Path) -> str:
    """The ``--policy.type`` of a checked checkpoint folder (its ``config.json``'s ``type``).

    Raises:
        UsageError: ``config.json`` is not a policy config.
    """
    try:
        return str(json.loads((folder / "config.json").read_text())["type"])
    except (OSError, json.JSONDecodeError, KeyError, TypeError) as e:
        raise UsageError(f"{folder / 'config.json'} is not a LeRobot policy config ({e})") from None
