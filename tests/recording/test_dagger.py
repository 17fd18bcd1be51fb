"""DAgger collection: fishbot-record with a checkpoint driving stores the expert's command for the states
the learner visits."""

import json

import numpy as np
import pandas as pd
import pytest

from fishbot import schema
from fishbot.cli.record import parse_args
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.expert.gate_expert import GateExpert
from fishbot.recording.plan import make_plan
from fishbot.recording.recorder import record
from fishbot.recording.scene import scene_config
from fishbot.rollout import ExpertActor, PolicyActor, rollout


@pytest.fixture(scope="module")
def toy_checkpoint(tmp_path_factory):
    from fishbot.policies.reference import save_toy_checkpoint

    return save_toy_checkpoint(tmp_path_factory.mktemp("ckpt") / "pretrained_model", "bc_full")


def dagger_args(root, ckpt, beta="1.0", track="short", n_fish=2, max_steps=40):
    return [
        "--recipe=fishbot_smoke",
        f"--tracks=[{track}]",
        "--scenes_per_track=1",
        "--unlabelled_fraction=0.0",
        "--random_tracks.scenes=0",
        f"--n_fish={n_fish}",
        f"--max_steps={max_steps}",
        "--workers=1",
        f"--policy_path={ckpt}",
        f"--dagger_beta={beta}",
        f"--root={root}",
    ]


def scene_env(config, scene):
    return FishSchoolVectorEnv(config=scene_config(config, scene))  # the env the recorder builds


def learner_and_expert(config, checkpoint):
    """The plan's first scene driven by the checkpoint alone (beta = 1), here by hand, and the expert's
    own clean command on every state it visits: the episode and the commands (steps, fish, 4)."""
    from fishbot.envs.configs import FishbotEnv

    scene = make_plan(config)[0]
    env = scene_env(config, scene)
    policy = PolicyActor.from_pretrained(checkpoint, FishbotEnv(), device="cpu")
    episode = rollout(env, policy, seed=scene.seed, keep=("infos",))
    expert = GateExpert.for_env(env)
    expert.reset()
    clean = np.stack([expert.act(i["fish_pose"], i["target_gate"]) for i in episode.infos[:-1]])
    env.close()
    return episode, clean


def test_a_dagger_round_stores_the_experts_command_on_the_learners_states(toy_checkpoint, tmp_path):
    config = parse_args(dagger_args(tmp_path / "ds", toy_checkpoint))
    record(config)
    root = tmp_path / "ds"
    data = pd.concat(pd.read_parquet(p) for p in sorted((root / "data").rglob("*.parquet")))
    meta = json.loads((root / "meta" / "fishbot.json").read_text())
    assert [e["policy_drove"] for e in meta["episodes"]] == [True, True]

    episode, clean = learner_and_expert(config, toy_checkpoint)
    for fish in range(config.n_fish):
        rows = data[data["episode_index"] == fish]
        stored = np.stack(rows[schema.KEY_ACTION].to_numpy())
        steps = len(stored)
        assert steps == episode.done_step[fish] and steps > 5
        np.testing.assert_allclose(stored, clean[:steps, fish], atol=1e-6)
        # The learner, not the expert, chose where the fish went.
        assert np.abs(episode.actions[:steps, fish] - clean[:steps, fish]).max() > 0.05
        assert (np.stack(rows[schema.KEY_GATE_POSE_VALID].to_numpy()) == 1.0).all()
        poses = np.stack(rows[schema.KEY_GATE_POSE].to_numpy())
        assert np.isfinite(poses).all() and (poses[:, 0] > 0).all()  # a distance to the next gate


def test_on_states_where_the_gate_is_out_of_view_the_round_stores_the_experts_turn(toy_checkpoint, tmp_path):
    """The circle from its centre, the toy learner driving: where its next gate lies beyond the camera's
    half field of view, the stored label is still the expert's command for that very state."""
    from fishbot.sim.scene import SceneConfig

    config = parse_args(dagger_args(tmp_path / "ds", toy_checkpoint, track="circle", n_fish=1, max_steps=120))
    record(config)
    data = pd.concat(pd.read_parquet(p) for p in sorted((tmp_path / "ds" / "data").rglob("*.parquet")))
    stored = np.stack(data[schema.KEY_ACTION].to_numpy())
    azimuth = np.stack(data[schema.KEY_GATE_POSE].to_numpy())[:, schema.GATE_POSE_NAMES.index("theta")]
    out_of_view = np.abs(azimuth) > np.radians(SceneConfig.fpv_fovy / 2)
    assert out_of_view.sum() >= 10, "the toy learner should lose the gate on the circle"

    episode, clean = learner_and_expert(config, toy_checkpoint)
    clean = clean[:, 0]
    assert len(stored) == episode.done_step[0]
    np.testing.assert_allclose(stored[out_of_view], clean[: len(stored)][out_of_view], atol=1e-6)
    # There the expert turns towards the gate it cannot see: the yaw rate has the azimuth's sign.
    yaw = stored[out_of_view, schema.ACTION_NAMES.index("r")]
    assert (np.sign(yaw) == np.sign(azimuth[out_of_view])).mean() > 0.9


def test_a_learner_with_memory_and_lanes_flies_whole_episodes_and_each_state_gets_the_experts_label(tmp_path):
    """A CM-VAE that remembers past frames and reads its motion and lane slot drives every fish of a
    school of three for whole episodes: every state it visits is stored with the expert's command for
    that state, and its lane input is the env's (so the three fish, with the same camera view at the
    start, fly apart)."""
    from fishbot.policies.reference import save_toy_checkpoint

    ckpt = save_toy_checkpoint(
        tmp_path / "ckpt", "cmvae", history_steps=(2,), state_inputs=("u", "v", "w", "r", "lane")
    )
    config = parse_args(dagger_args(tmp_path / "ds", ckpt, n_fish=3))
    record(config)
    data = pd.concat(pd.read_parquet(p) for p in sorted((tmp_path / "ds" / "data").rglob("*.parquet")))
    meta = json.loads((tmp_path / "ds" / "meta" / "fishbot.json").read_text())
    assert [e["policy_drove"] for e in meta["episodes"]] == [True] * 3

    episode, clean = learner_and_expert(config, ckpt)
    lanes = []
    for fish in range(3):
        rows = data[data["episode_index"] == fish]
        stored = np.stack(rows[schema.KEY_ACTION].to_numpy())
        steps = len(stored)
        assert steps == episode.done_step[fish] and steps > 5  # the whole episode, to its end
        np.testing.assert_allclose(stored, clean[:steps, fish], atol=1e-6)
        assert np.abs(episode.actions[:steps, fish] - clean[:steps, fish]).max() > 0.05
        lanes.append(np.stack(rows[schema.KEY_ENV_STATE].to_numpy())[:, schema.ENV_STATE_NAMES.index("lane")])
    assert [set(lane.tolist()) for lane in lanes] == [{-1.0}, {0.0}, {1.0}]
    # The lane moves the learner's first command (the toy's lane weights are random).
    first = episode.actions[0]
    assert np.abs(first[0] - first[2]).max() > 1e-3


def test_beta_zero_is_the_expert_recording(toy_checkpoint, tmp_path):
    config = parse_args(dagger_args(tmp_path / "ds", toy_checkpoint, beta="0.0"))
    record(config)
    data = pd.concat(pd.read_parquet(p) for p in sorted((tmp_path / "ds" / "data").rglob("*.parquet")))
    scene = make_plan(config)[0]
    env = scene_env(config, scene)
    actor = ExpertActor.for_env(
        env, noise_std=config.dart_noise, rng=np.random.default_rng(scene.expert_seed)
    )
    episode = rollout(env, actor, seed=scene.seed)
    env.close()
    stored = np.stack(data[data["episode_index"] == 0][schema.KEY_ACTION].to_numpy())
    np.testing.assert_array_equal(stored, episode.labels[: len(stored), 0])


def test_a_dagger_policy_path_that_is_no_checkpoint_fails_before_recording(tmp_path):
    config = parse_args(dagger_args(tmp_path / "ds", tmp_path))
    with pytest.raises(ValueError, match="is not a LeRobot checkpoint folder"):
        config.validate()
    with pytest.raises(ValueError, match="dagger_beta must be in"):
        parse_args(dagger_args(tmp_path / "ds2", tmp_path, beta="1.5")).validate()
