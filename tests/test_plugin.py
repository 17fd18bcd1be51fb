"""LeRobot's plugin discovery finds fishbot from a plain install (LEROBOT_NOTES §1, option A)."""

import importlib.metadata
import subprocess
import sys


def test_distribution_name_is_discoverable():
    name = importlib.metadata.distribution("lerobot_policy_fishbot").metadata["Name"]
    assert name == "lerobot_policy_fishbot"  # underscores: LeRobot imports the literal name


def test_register_third_party_plugins_registers_env_and_policy():
    code = (
        "from lerobot.envs.configs import EnvConfig\n"
        "from lerobot.configs import PreTrainedConfig\n"
        "assert 'fishbot' not in EnvConfig._choice_registry\n"
        "from lerobot.utils.import_utils import register_third_party_plugins\n"
        "register_third_party_plugins()\n"
        "assert 'fishbot' in EnvConfig._choice_registry, EnvConfig._choice_registry.keys()\n"
        "assert 'gate_expert' in PreTrainedConfig._choice_registry\n"
        "import gymnasium as gym\n"
        "assert 'fishbot/FishGates-v0' in gym.registry\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
