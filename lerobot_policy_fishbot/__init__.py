"""Discovery shim: LeRobot imports this distribution-named module, which registers fishbot's plugins."""

import fishbot.lerobot_plugin  # noqa: F401
