"""What LeRobot's plugin discovery imports (through the ``lerobot_policy_fishbot`` shim).

Importing registers the gymnasium env ids, ``--env.type=fishbot`` and every policy type in
``fishbot.policies.POLICY_TYPES``, and routes PyAV video reads of ``LeRobotDataset`` through
:mod:`fishbot.recording.video_cache` (exact; ``FISHBOT_VIDEO_CACHE_MB=0`` turns it off).
"""

import fishbot.envs
import fishbot.envs.configs
import fishbot.policies  # noqa: F401  (registers POLICY_TYPES)
from fishbot.recording import video_cache

video_cache.install()
