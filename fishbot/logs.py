"""Process-wide log settings for fishbot's command-line tools and their worker processes."""

from __future__ import annotations

import logging


def quiet_third_party_logs() -> None:
    """Silence known-harmless noise: LeRobot's torchcodec fallback traceback (this machine has no
    system FFmpeg; PyAV decodes) and FFmpeg's per-file encoder statistics."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)
    import av

    av.logging.set_level(av.logging.ERROR)
