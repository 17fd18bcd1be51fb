"""FishGates-v0 and the school vector env: gymnasium contract, determinism, rules, bad input."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fishbot.envs  # noqa: F401  (registers the ids)
from fishbot import schema
from fishbot.envs.fish_gates_v0 import ENV_ID, FishGatesEnv, FishSchoolVectorEnv
from fishbot.envs.task import TaskParams

MODES = ["kinematic", "dynamic"]


def fpv(obs: dict) -> np.ndarray:
    """The FPV image(s) of an observation."""
    return obs[schema.ENV_KEY_PIXELS][schema.ENV_CAMERA]


def rollout(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append(obs)
        rewards.append(r)
        if np.all(term | trunc):
            break
    return out, rewards


@pytest.mark.parametrize("mode", MODES)
def test_check_env(mode):
    env = FishGatesEnv(task="short", motion_mode=mode, render_mode="rgb_array", observe_gate_pose=True)
    check_env(env, skip_render_check=False)
    env.close()


def test_registered_id_and_metadata():
    env = gym.make(ENV_ID, task="short", render_mode="rgb_array")
    assert env.metadata["render_fps"] == 10
    obs, info = env.reset(seed=0)
    assert fpv(obs).shape == (64, 64, 3) and fpv(obs).dtype == np.uint8
    assert obs[schema.ENV_KEY_STATE].shape == (len(schema.STATE_NAMES),)
    frame = env.render()
    assert frame.ndim == 3 and frame.dtype == np.uint8
    for key in ("is_success", "gates_passed", "collisions", "fish_pose", "n_gates"):
        assert key in info
    env.close()
    vec = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", task="short")
    assert isinstance(vec.unwrapped, FishSchoolVectorEnv) and vec.num_envs == 3
    vec.close()
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", task="short")
    assert vec.num_envs == 2 and vec.unwrapped.school.n_fish == 2  # num_envs is the school size
    vec.close()
    assert FishSchoolVectorEnv(task="short").num_envs == 3  # the paper's school by default


@pytest.mark.parametrize("mode", MODES)
def test_same_seed_same_rollout_bit_identical(mode):
    rng = np.random.default_rng(0)
    actions = rng.uniform(schema.ACTION_LOW, schema.ACTION_HIGH, size=(40, 4)).astype(np.float32)
    a = FishGatesEnv(task="straight", motion_mode=mode, randomize=True, observe_gate_pose=True)
    b = FishGatesEnv(task="straight", motion_mode=mode, randomize=True, observe_gate_pose=True)
    obs_a, rew_a = rollout(a, actions, seed=123)
    obs_b, rew_b = rollout(b, actions, seed=123)
    assert rew_a == rew_b
    for oa, ob in zip(obs_a, obs_b, strict=True):
        np.testing.assert_array_equal(fpv(oa), fpv(ob))
        np.testing.assert_array_equal(oa[schema.ENV_KEY_STATE], ob[schema.ENV_KEY_STATE])
        np.testing.assert_array_equal(oa[schema.ENV_KEY_GATE_POSE], ob[schema.ENV_KEY_GATE_POSE])
    # A different seed gives a different start (randomised pose and water).
    obs_c, _ = rollout(a, actions[:1], seed=124)
    assert not np.array_equal(fpv(obs_c[0]), fpv(obs_a[0]))
    # Re-seeding the same env reproduces the first run.
    obs_d, rew_d = rollout(a, actions, seed=123)
    np.testing.assert_array_equal(fpv(obs_d[-1]), fpv(obs_a[-1]))
    assert rew_d == rew_a


def test_pickle_round_trip():
    env = FishGatesEnv(task="s_curve", motion_mode="dynamic", randomize=True)
    clone = pickle.loads(pickle.dumps(env))
    o1, i1 = env.reset(seed=7)
    o2, i2 = clone.reset(seed=7)
    np.testing.assert_array_equal(fpv(o1), fpv(o2))
    assert i1["randomization"] == i2["randomization"]
    vec = FishSchoolVectorEnv(n_fish=2, task="short")
    vclone = pickle.loads(pickle.dumps(vec))
    assert vclone.num_envs == 2
    np.testing.assert_array_equal(
        vec.reset(seed=1)[0][schema.ENV_KEY_STATE], vclone.reset(seed=1)[0][schema.ENV_KEY_STATE]
    )


@pytest.mark.parametrize("mode", MODES)
def test_reward_is_sum_of_info_terms_and_gate_fraction(mode):
    env = FishGatesEnv(task="short", motion_mode=mode, task_params=TaskParams(collision_penalty=0.05))
    env.reset(seed=0)
    total, gate_total = 0.0, 0.0
    for _ in range(200):
        _, r, term, trunc, info = env.step(np.array([1.0, 0.0, 0.0, 0.0], np.float32))
        assert r == info["reward_gate"] + info["reward_collision"]
        total += r
        gate_total += info["reward_gate"]
        if term or trunc:
            break
    # Straight through the short track: every gate, once, and the episode ends in success.
    assert info["is_success"] and info["termination"] == "success"
    assert info["gates_passed"] == 3 and info["n_gates"] == 3
    assert gate_total == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("sway", "passed", "missed", "collided"),
    [(0.0, 1, 0, False), (0.2833, 0, 1, True), (0.5, 0, 1, False)],
)
def test_gate_rules_in_the_simulator(sway, passed, missed, collided):
    """Kinematic fish aimed through the opening, at the left bar, and beside the gate."""
    env = FishGatesEnv(task="short", motion_mode="kinematic")
    env.reset(seed=0)
    for _ in range(32):  # 3.2 m forward: just past the first gate (3 m ahead)
        _, _, _, _, info = env.step(np.array([1.0, sway, 0.0, 0.0], np.float32))
    assert info["gates_passed"] == passed
    assert info["gates_missed"] == missed
    assert (info["gate_collisions"] > 0) == collided


def test_backwards_crossing_does_not_count():
    env = FishGatesEnv(task="short", motion_mode="kinematic")
    env.reset(seed=0)
    for _ in range(32):
        env.step(np.array([1.0, 0.0, 0.0, 0.0], np.float32))
    for _ in range(10):  # back through gate 0
        _, _, _, _, info = env.step(np.array([-0.5, 0.0, 0.0, 0.0], np.float32))
    assert info["gates_passed"] == 1 and info["target_gate"] == 1


def test_dynamic_frame_contact_is_a_collision():
    """A rigid-body fish lined up with the left bar (opening half-width 0.8 m) swims into it."""
    env = FishGatesEnv(task="short", motion_mode="dynamic")
    _, info = env.reset(seed=0)
    while info["fish_pose"][1] < 0.85:  # sway left until in line with the bar
        _, _, _, _, info = env.step(np.array([0.0, 0.3, 0.0, 0.0], np.float32))
    for _ in range(60):
        _, _, term, trunc, info = env.step(np.array([1.0, 0.0, 0.0, 0.0], np.float32))
        if term or trunc:
            break
    assert info["gate_collisions"] >= 1 and info["gates_passed"] == 0


def test_multi_fish_contacts_counted():
    vec = FishSchoolVectorEnv(n_fish=3, task="short", motion_mode="kinematic")
    _, info = vec.reset(seed=0)
    assert info["fish_pose"].shape == (3, 6)
    # Fish 0 (right lane) sways left into fish 1.
    act = np.zeros((3, 4), np.float32)
    act[0, 1] = 0.5
    for _ in range(10):
        _, _, _, _, info = vec.step(act)
    assert info["fish_collisions"][0] >= 1 and info["fish_collisions"][1] >= 1
    assert info["fish_collisions"][2] == 0


def test_vector_env_batches_and_freezes_finished_fish():
    vec = FishSchoolVectorEnv(n_fish=3, task="short", motion_mode="kinematic", observe_gate_pose=True)
    obs, info = vec.reset(seed=[5, 6, 7])
    assert fpv(obs).shape == (3, 64, 64, 3)
    assert obs[schema.ENV_KEY_STATE].shape == (3, 8) and obs[schema.ENV_KEY_GATE_POSE].shape == (3, 4)
    assert vec.call("_max_episode_steps") == (vec._max_episode_steps,) * 3
    assert vec.call("task") == ("short",) * 3
    frames = FishSchoolVectorEnv(n_fish=3, task="short", render_mode="rgb_array").call("render")
    assert len(frames) == 3 and all(f.shape == (240, 320, 3) and f.dtype == np.uint8 for f in frames)
    act = np.zeros((3, 4), np.float32)
    act[:, 0] = 1.0
    act[2, 0] = 0.0  # fish 2 stays put
    done = np.zeros(3, bool)
    total = np.zeros(3)
    for _ in range(200):
        _, r, term, trunc, info = vec.step(act)
        total += r
        assert not (term & done).any()  # each fish reports its end once
        done |= term | trunc
        if done[:2].all():
            break
    assert info["is_success"][:2].all() and not info["is_success"][2]
    pose_before = info["fish_pose"][:2].copy()
    _, r, _, _, info = vec.step(act)
    np.testing.assert_array_equal(info["fish_pose"][:2], pose_before)  # frozen
    assert (r[:2] == 0).all()
    np.testing.assert_allclose(total[:2], 1.0)


def test_bad_input_errors():
    with pytest.raises(ValueError, match="unknown track 'nope'"):
        FishGatesEnv(task="nope")
    with pytest.raises(ValueError, match="n_fish must be an integer >= 1"):
        FishSchoolVectorEnv(n_fish=0)
    with pytest.raises(ValueError, match="motion_mode must be one of"):
        FishGatesEnv(motion_mode="warp")
    with pytest.raises(ValueError, match="gate width must be a positive"):
        FishGatesEnv(gate_width=-1.0)
    with pytest.raises(ValueError, match="max_episode_steps must be an integer >= 1"):
        FishGatesEnv(max_episode_steps=0)
    with pytest.raises(ValueError, match="control_dt must be in"):
        FishGatesEnv(control_dt=-0.1)
    env = FishGatesEnv(task="short")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.array([np.nan, 0, 0, 0]))
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.array([0, np.inf, 0, 0]))
    vec = FishSchoolVectorEnv(n_fish=2, task="short")
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 4\)"):
        vec.step(np.zeros((3, 4)))


def test_out_of_bound_actions_are_clipped():
    a, b = FishGatesEnv(task="short"), FishGatesEnv(task="short")
    a.reset(seed=0)
    b.reset(seed=0)
    oa = a.step(np.array([9.0, -9.0, 9.0, -9.0], np.float32))[0]
    ob = b.step(
        np.concatenate(
            [schema.ACTION_HIGH[:1], schema.ACTION_LOW[1:2], schema.ACTION_HIGH[2:3], schema.ACTION_LOW[3:]]
        )
    )[0]
    np.testing.assert_array_equal(oa[schema.ENV_KEY_STATE], ob[schema.ENV_KEY_STATE])
    np.testing.assert_allclose(oa[schema.ENV_KEY_STATE][[0, 1, 2, 5]], [1.5, -0.5, 0.5, -1.0])


def test_diverging_simulation_ends_episode_with_flag():
    env = FishGatesEnv(task="short", motion_mode="dynamic")
    env.reset(seed=0)
    env.school.physics.data.qvel[:] = np.nan  # a blown-up state
    _, reward, term, trunc, info = env.step(np.zeros(4, np.float32))
    assert term and not trunc and info["diverged"] and info["termination"] == "diverged"
    assert reward == 0.0
    env.reset(seed=0)  # and the env is usable again
    _, _, term, _, info = env.step(np.zeros(4, np.float32))
    assert not term and not info["diverged"]


def test_stuck_and_time_limit():
    env = FishGatesEnv(task="short", task_params=TaskParams(stuck_time=2.0))
    env.reset(seed=0)
    for _ in range(30):
        _, _, term, trunc, info = env.step(np.zeros(4, np.float32))
        if term:
            break
    assert term and info["termination"] == "stuck"
    env = FishGatesEnv(task="short", max_episode_steps=5)
    env.reset(seed=0)
    for _ in range(5):
        _, _, term, trunc, info = env.step(np.array([0.3, 0, 0, 0], np.float32))
    assert trunc and not term and info["termination"] == "time_limit"


def test_leaving_the_arena_ends_the_episode():
    env = FishGatesEnv(task="short")
    env.reset(seed=0)
    for _ in range(500):
        _, _, term, trunc, info = env.step(np.array([1.5, 0.5, 0.5, 0.0], np.float32))
        if term or trunc:
            break
    assert term and info["termination"] in ("out_of_arena", "track_end")


def test_single_fish_info_matches_school_arrays():
    env = FishGatesEnv(task="short")
    env.reset(seed=0)
    for _ in range(35):
        _, _, _, _, info = env.step(np.array([1.0, 0.0, 0.0, 0.0], np.float32))
    arrays = env.school.info()
    assert set(info) >= set(arrays)
    for key, value in arrays.items():
        np.testing.assert_array_equal(np.asarray(info[key]), value[0])


def test_randomised_gates_stay_red():
    """Appearance randomisation jitters the gate colour but keeps the frames red in the FPV."""
    for seed in range(5):
        env = FishGatesEnv(task="short", randomize=True)
        obs, info = env.reset(seed=seed)
        img = fpv(obs).astype(int)
        red = (img[..., 0] - np.maximum(img[..., 1], img[..., 2])) > 50
        assert red.sum() > 20, (seed, info["randomization"])
        env.close()
