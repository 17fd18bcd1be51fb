"""What LeRobot's plugin discovery imports (through the ``lerobot_policy_fishbot`` shim).

Importing registers the gymnasium env ids, ``--env.type=fishbot`` and every policy type in
``fishbot.policies.POLICY_TYPES``.
"""

import fishbot.envs
import fishbot.envs.configs
import fishbot.policies  # noqa: F401  (registers POLICY_TYPES)
