"""The one episode loop: the expert as the old hand-written loop ran it, a LeRobot checkpoint as
``lerobot-eval`` runs it, and the DAgger mix."""

import numpy as np
import pytest

from fishbot import schema
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.expert.gate_expert import GateExpert
from fishbot.rollout import Command, ExpertActor, MixedActor, PolicyActor, rollout


def hand_loop(env, expert, seed):
    """The expert episode loop written out by hand: what :func:`rollout` must reproduce."""
    _, info = env.reset(seed=seed)
    expert.reset()
    done = np.zeros(env.num_envs, dtype=bool)
    commands = []
    while not done.all():
        action = expert.act(info["fish_pose"], info["target_gate"])
        commands.append(action)
        _, _, terminated, truncated, info = env.step(action)
        done |= terminated | truncated
    return info, np.array(commands)


class ConstantActor:
    """A stand-in policy: the same command for every fish; counts its calls."""

    name = "constant"
    reset_options = None

    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)
        self.calls = 0

    def reset(self, env):
        self.n = env.num_envs

    def act(self, obs, info):
        self.calls += 1
        return Command(np.tile(self.action, (self.n, 1)), None)


@pytest.fixture(scope="module")
def school():
    env = FishSchoolVectorEnv(n_fish=3, task="short", observe_fpv=False, randomize=True)
    yield env
    env.close()


@pytest.mark.parametrize("seed", [0, 5])
def test_expert_rollout_equals_the_hand_loop(school, seed):
    info, commands = hand_loop(school, GateExpert.for_env(school), seed)
    episode = rollout(school, ExpertActor.for_env(school), seed=seed)
    np.testing.assert_array_equal(episode.actions, commands)
    np.testing.assert_array_equal(episode.labels, commands)  # no noise: applied = clean
    assert episode.actions.dtype == np.float32 and episode.actions.shape == (len(commands), 3, 4)
    for key in ("gates_passed", "n_gates", "collisions", "fish_pose", "termination", "is_success"):
        np.testing.assert_array_equal(episode.final_info[key], info[key])
    assert episode.done.all() and episode.done_step.max() == len(episode)


def test_dart_noise_applied_clean_command_labelled(school):
    actor = ExpertActor.for_env(school, noise_std=0.2, rng=np.random.default_rng(3))
    episode = rollout(school, actor, seed=1, max_steps=30)
    assert len(episode) == 30 and not episode.done.all()
    assert not np.array_equal(episode.actions, episode.labels)
    assert (episode.actions >= schema.ACTION_LOW).all() and (episode.actions <= schema.ACTION_HIGH).all()
    np.testing.assert_array_equal(episode.done_step, 30)


@pytest.mark.parametrize("per", ["episode", "step"])
def test_mixed_actor_beta_zero_equals_the_expert(school, per):
    expert = rollout(school, ExpertActor.for_env(school, noise_std=0.1, rng=np.random.default_rng(2)), seed=4)
    policy = ConstantActor([0.0, 0.0, 0.0, 0.0])
    mixed_actor = MixedActor(
        ExpertActor.for_env(school, noise_std=0.1, rng=np.random.default_rng(2)), policy, beta=0.0, per=per
    )
    mixed = rollout(school, mixed_actor, seed=4)
    np.testing.assert_array_equal(mixed.actions, expert.actions)
    np.testing.assert_array_equal(mixed.labels, expert.labels)
    assert policy.calls == 0


def test_mixed_actor_policy_acts_expert_labels(school):
    policy = ConstantActor([0.5, 0.0, 0.0, 0.3])
    actor = MixedActor(ExpertActor.for_env(school), policy, beta=1.0, per="step")
    episode = rollout(school, actor, seed=0, max_steps=20)
    np.testing.assert_array_equal(episode.actions, np.broadcast_to(policy.action, (20, 3, 4)))
    assert episode.labels is not None and not np.array_equal(episode.labels, episode.actions)
    # Half the fish on average: per-episode draws are fixed for the episode.
    actor = MixedActor(ExpertActor.for_env(school), policy, beta=0.5, rng=np.random.default_rng(0))
    episode = rollout(school, actor, seed=0, max_steps=10)
    mine = actor.policy_acts
    np.testing.assert_array_equal(
        episode.actions[:, mine], np.broadcast_to(policy.action, (10, mine.sum(), 4))
    )
    np.testing.assert_array_equal(episode.actions[:, ~mine], episode.labels[:, ~mine])
    with pytest.raises(ValueError, match="beta"):
        MixedActor(ExpertActor.for_env(school), policy, beta=1.5)


def test_keep_and_callbacks(school):
    seen = []
    episode = rollout(
        school,
        ExpertActor.for_env(school),
        seed=0,
        max_steps=5,
        keep=("observations", "infos"),
        on_reset=lambda obs, info: seen.append("reset"),
        on_step=lambda step: seen.append(step.t),
    )
    assert seen == ["reset", 0, 1, 2, 3, 4]
    assert len(episode.observations) == len(episode.infos) == 6
    np.testing.assert_array_equal(episode.infos[-1]["fish_pose"], episode.final_info["fish_pose"])
    with pytest.raises(ValueError, match="keep"):
        rollout(school, ExpertActor.for_env(school), seed=0, keep=("frames",))


@pytest.fixture(scope="module")
def toy_checkpoint(tmp_path_factory):
    """An untrained ``bc_img`` checkpoint folder with its processors, as lerobot-train saves one."""
    from fishbot.policies.reference import save_toy_checkpoint

    return save_toy_checkpoint(tmp_path_factory.mktemp("ckpt") / "pretrained_model", "bc_img")


@pytest.mark.parametrize("n_fish", [1, 2])
def test_policy_actor_equals_lerobot_eval_rollout(toy_checkpoint, n_fish):
    """Same checkpoint, env config and seed: the actions of ``lerobot-eval``'s own ``rollout()``."""
    from lerobot.envs.factory import make_env
    from lerobot.scripts.lerobot_eval import rollout as lerobot_rollout

    from fishbot.envs.configs import FishbotEnv

    env_cfg = FishbotEnv(task="short", n_fish=n_fish, episode_length=25)
    actor = PolicyActor.from_pretrained(toy_checkpoint, env_cfg, device="cpu")
    envs = make_env(env_cfg, n_envs=1)
    env = envs[env_cfg.type][0]
    try:
        ours = rollout(env, actor, seed=7, max_steps=env.call("_max_episode_steps")[0])
        theirs = lerobot_rollout(
            env,
            actor.policy,
            actor.env_preprocessor,
            actor.env_postprocessor,
            actor.preprocessor,
            actor.postprocessor,
            seeds=[7] * env.num_envs,
        )
    finally:
        env.close()
    assert ours.labels is None and len(ours) == 25
    np.testing.assert_array_equal(ours.actions.transpose(1, 0, 2), theirs[schema.KEY_ACTION].numpy())
    assert np.abs(ours.actions).max() > 0  # the toy policy really drove the fish
