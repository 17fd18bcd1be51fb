"""Process-wide log settings for fishbot's command-line tools and their worker processes."""

from __future__ import annotations

import logging


def quiet_third_party_logs() -> None:
    """Silence known-harmless noise from the libraries fishbot drives.

    LeRobot logs a traceback when torchcodec cannot load (without system FFmpeg libraries it falls
    back to PyAV, which decodes fine); FFmpeg prints encoder statistics for every file it writes.
    """
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)
    import av

    av.logging.set_level(av.logging.ERROR)
