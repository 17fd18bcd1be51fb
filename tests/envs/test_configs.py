"""The LeRobot EnvConfig: features map to the dataset keys, options reach the env."""

import pytest
from lerobot.configs import FeatureType
from lerobot.envs.utils import env_to_policy_features

from fishbot import schema
from fishbot.envs.configs import FishbotEnv
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv


def test_features_match_dataset_keys():
    cfg = FishbotEnv(task="short", fpv_width=32, fpv_height=48)
    feats = env_to_policy_features(cfg)
    assert feats[schema.KEY_IMAGE].shape == (3, 48, 32) and feats[schema.KEY_IMAGE].type is FeatureType.VISUAL
    assert feats[schema.KEY_STATE].shape == (len(schema.STATE_NAMES),)
    assert feats[schema.KEY_ACTION].shape == (4,)
    env_state = feats[schema.KEY_ENV_STATE]  # what the fish knows of its school
    assert env_state.type is FeatureType.ENV and env_state.shape == (len(schema.ENV_STATE_NAMES),)
    assert schema.KEY_GATE_POSE not in feats  # privileged: only on request
    feats = env_to_policy_features(FishbotEnv(task="short", observe_gate_pose=True))
    assert feats[schema.KEY_GATE_POSE].shape == (4,)


def test_create_envs_single_and_school():
    envs = FishbotEnv(task="short", motion_mode="dynamic").create_envs(n_envs=2)
    vec = envs["fishbot"][0]
    assert vec.num_envs == 2
    vec.close()
    envs = FishbotEnv(task="short", n_fish=3, fpv_width=32, fpv_height=32).create_envs(n_envs=1)
    school = envs["fishbot"][0]
    assert isinstance(school, FishSchoolVectorEnv) and school.num_envs == 3
    obs, _ = school.reset(seed=0)
    assert obs[schema.ENV_KEY_PIXELS][schema.ENV_CAMERA].shape == (3, 32, 32, 3)
    # every feature the config declares is in the env's observation, with its shape
    for key, feature in FishbotEnv(task="short", n_fish=3, fpv_width=32, fpv_height=32).features.items():
        if key != schema.KEY_ACTION:
            value = obs[schema.ENV_KEY_PIXELS][schema.ENV_CAMERA] if key == schema.ENV_KEY_IMAGE else obs[key]
            assert value.shape[1:] == feature.shape, key
    school.close()


def test_bad_n_fish():
    with pytest.raises(ValueError, match="n_fish must be >= 1"):
        FishbotEnv(n_fish=0)


def test_lerobot_task_accepts_a_random_track():
    """``--env.task=random:<seed>,...`` reaches the env: lerobot-eval can run held-out tracks."""
    envs = FishbotEnv(task="random:5,n_gates=4,curvature=0.08", n_fish=2).create_envs(n_envs=1)
    school = envs["fishbot"][0]
    spec = school.school.track.spec
    assert (spec.kind, spec.seed, spec.n_gates, spec.curvature) == ("random", 5, 4, 0.08)
    assert school.call("task")[0] == "random:5,n_gates=4,curvature=0.08"
    school.close()
