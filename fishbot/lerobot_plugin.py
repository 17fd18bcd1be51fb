"""What LeRobot's plugin discovery imports (through the ``lerobot_policy_fishbot`` shim).

Importing registers the gymnasium env ids, ``--env.type=fishbot`` and fishbot's policy types.
"""

import fishbot.envs
import fishbot.envs.configs
import fishbot.policies  # noqa: F401  (policy configs)
