"""Recording the privileged expert as LeRobot v3 datasets (``fishbot-record``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

FISHBOT_META = "meta/fishbot.json"
"""A recording's own metadata next to LeRobot's: the recipe, and per episode its scene."""


def read_fishbot_meta(root: str | Path) -> dict[str, Any]:
    """``meta/fishbot.json`` of the recording at ``root``."""
    return json.loads((Path(root) / FISHBOT_META).read_text())


def recorded_repo_id(root: str | Path) -> str:
    """The repo id the recording at ``root`` was made with (its recipe's ``repo_id``)."""
    return str(read_fishbot_meta(root)["recipe"]["repo_id"])
