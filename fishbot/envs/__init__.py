"""Gymnasium envs (``fishbot/FishGates-v0``) and their LeRobot ``EnvConfig`` (``--env.type=fishbot``)."""

import gymnasium as gym

from fishbot.envs.fish_gates_v0 import ENV_ID

if ENV_ID not in gym.registry:
    # Lazy string entry points; gym.make gives one fish, gym.make_vec(..., vectorization_mode=
    # "vector_entry_point") the shared-simulation school with num_envs fish.
    gym.register(
        id=ENV_ID,
        entry_point="fishbot.envs.fish_gates_v0:FishGatesEnv",
        vector_entry_point="fishbot.envs.fish_gates_v0:FishSchoolVectorEnv",
        disable_env_checker=True,
    )
