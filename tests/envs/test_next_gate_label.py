"""The label of the gate after the target (``gate_pose_next``) and its flag: the env's numbers against
``gate_pose_label`` of that gate, found from the track and the fish's poses alone; LeRobot's names."""

import numpy as np
import pytest
from lerobot.configs import FeatureType
from lerobot.envs.utils import env_to_policy_features, preprocess_observation

from fishbot import schema
from fishbot.envs.configs import FishbotEnv
from fishbot.envs.fish_gates_v0 import FishGatesEnv, FishSchoolVectorEnv
from fishbot.geometry import gate_pose_label
from fishbot.rollout import ExpertActor, rollout
from fishbot.sim import kinematics

N_GATES, LAPS = 4, 2
CIRCLE = f"circle:0,radius=10,n_gates={N_GATES},laps={LAPS}"


def label_of(pose: np.ndarray, gate_pos: np.ndarray, gate_yaw: float) -> np.ndarray:
    """``gate_pose_label`` of one gate seen from one fish pose [x, y, z, roll, pitch, yaw]."""
    return gate_pose_label(
        pose[None, :3],
        kinematics.rotation_S(pose[None, 3:]),
        pose[None, 5],
        gate_pos[None],
        np.array([gate_yaw]),
    )[0]


@pytest.mark.parametrize("mode", ["kinematic", "dynamic"])
def test_the_next_label_is_the_gate_after_the_target_laps_wrapping(mode):
    env = FishSchoolVectorEnv(
        n_fish=2, task=CIRCLE, motion_mode=mode, observe_gate_pose=True, observe_fpv=False
    )
    track = env.school.track
    episode = rollout(env, ExpertActor.for_env(env), seed=3, keep=("observations", "infos"))
    env.close()
    assert episode.final_info["is_success"].all()  # every passage was made, the last gate included
    seen = {"wrap": 0, "last": 0, "finished": 0, "valid": 0}
    for obs, info in zip(episode.observations, episode.infos, strict=True):
        for i in range(2):
            passage = int(info["gates_passed"][i] + info["gates_missed"][i])  # index into the sequence
            has_next = passage + 1 < N_GATES * LAPS
            label, flag = obs[schema.ENV_KEY_GATE_POSE_NEXT][i], obs[schema.ENV_KEY_GATE_POSE_NEXT_VALID][i]
            assert flag.shape == (1,) and flag.dtype == np.float32
            if has_next:
                gate = (passage + 1) % N_GATES  # the gates in order, lap after lap
                expected = label_of(info["fish_pose"][i], track.gate_pos[gate], track.gate_yaw[gate])
                np.testing.assert_allclose(label, expected, rtol=0, atol=1e-5)
                assert flag[0] == 1.0
                seen["valid"] += 1
                seen["wrap"] += passage == N_GATES - 1  # the last gate of lap 1 is followed by gate 0
            else:
                assert flag[0] == 0.0  # the run's last gate, or the fish has finished
                np.testing.assert_array_equal(label, obs[schema.ENV_KEY_GATE_POSE][i])
                seen["finished" if passage == N_GATES * LAPS else "last"] += 1
    assert all(n > 0 for n in seen.values()), seen


def test_the_single_fish_env_gives_the_same_numbers():
    single = FishGatesEnv(task="short", observe_gate_pose=True, observe_fpv=False)
    school = FishSchoolVectorEnv(n_fish=1, task="short", observe_gate_pose=True, observe_fpv=False)
    obs, _ = single.reset(seed=4)
    batch, _ = school.reset(seed=4)
    assert single.observation_space.contains(obs)
    for key in (schema.ENV_KEY_GATE_POSE_NEXT, schema.ENV_KEY_GATE_POSE_NEXT_VALID):
        np.testing.assert_array_equal(obs[key], batch[key][0])
    # The short track's second gate, 6 m behind the first: further away than the target, and valid.
    assert obs[schema.ENV_KEY_GATE_POSE_NEXT][0] > obs[schema.ENV_KEY_GATE_POSE][0] + 5.0
    assert obs[schema.ENV_KEY_GATE_POSE_NEXT_VALID][0] == 1.0
    single.close()
    school.close()
    without = FishGatesEnv(task="short", observe_fpv=False)
    assert schema.ENV_KEY_GATE_POSE_NEXT not in without.reset(seed=0)[0]  # privileged: only on request
    without.close()


def test_lerobot_names_them_as_the_dataset_does():
    cfg = FishbotEnv(task="short", observe_gate_pose=True)
    feats = env_to_policy_features(cfg)
    assert (
        feats[schema.KEY_GATE_POSE_NEXT].shape == (4,)
        and feats[schema.KEY_GATE_POSE_NEXT].type is FeatureType.STATE
    )
    assert feats[schema.KEY_GATE_POSE_NEXT_VALID].shape == (1,)
    assert schema.KEY_GATE_POSE_NEXT not in env_to_policy_features(FishbotEnv(task="short"))
    env = FishSchoolVectorEnv(n_fish=2, task="short", observe_gate_pose=True, observe_fpv=False)
    obs, _ = env.reset(seed=0)
    env.close()
    batch = preprocess_observation(obs)  # what lerobot-eval hands the policy's processors
    for env_key, key in cfg.features_map.items():
        if env_key in obs:
            np.testing.assert_array_equal(batch[key].numpy(), obs[env_key])
    assert {schema.KEY_GATE_POSE_NEXT, schema.KEY_GATE_POSE_NEXT_VALID} <= set(batch)
    assert set(schema.dataset_features()) >= {schema.KEY_GATE_POSE_NEXT, schema.KEY_GATE_POSE_NEXT_VALID}
