"""LeRobot's plugin discovery finds fishbot from a plain install: LeRobot imports every installed
distribution whose name starts with ``lerobot_policy_``, and fishbot's is ``lerobot_policy_fishbot``."""

import importlib.metadata
import subprocess
import sys

import pytest

from fishbot.policies import POLICY_TYPES


def test_distribution_name_is_discoverable():
    name = importlib.metadata.distribution("lerobot_policy_fishbot").metadata["Name"]
    assert name == "lerobot_policy_fishbot"  # underscores: LeRobot imports the literal name


@pytest.mark.slow  # a fresh interpreter importing LeRobot: ~12 s on 2 busy cores
def test_register_third_party_plugins_registers_env_and_policy():
    code = (
        "from lerobot.envs.configs import EnvConfig\n"
        "from lerobot.configs import PreTrainedConfig\n"
        "assert 'fishbot' not in EnvConfig._choice_registry\n"
        "from lerobot.utils.import_utils import register_third_party_plugins\n"
        "register_third_party_plugins()\n"
        "assert 'fishbot' in EnvConfig._choice_registry, EnvConfig._choice_registry.keys()\n"
        "assert 'gate_expert' in PreTrainedConfig._choice_registry\n"
        f"for name in {POLICY_TYPES!r}:\n"
        "    assert name in PreTrainedConfig._choice_registry, name\n"
        "import gymnasium as gym\n"
        "assert 'fishbot/FishGates-v0' in gym.registry\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_lerobot_factory_finds_every_type():
    """Each type's policy class and processor factory, by LeRobot's file-name contract alone."""
    from lerobot.policies.factory import get_policy_class, make_pre_post_processors

    from fishbot.policies.reference import build_policy

    for name in POLICY_TYPES:
        cls = get_policy_class(name)
        assert (
            cls.name == name and cls.__name__ == cls.config_class.__name__.removesuffix("Config") + "Policy"
        )
        policy = build_policy(name)
        assert type(policy) is cls
        pre, post = make_pre_post_processors(policy.config, dataset_stats=None)
        assert pre is not None and post is not None
