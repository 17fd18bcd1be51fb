"""``environment_state``: what a fish knows of its school (lane slot, nearest neighbour's range and bearing).

The env's values are checked against the geometry computed here from the fish poses ``info`` reports,
in real schools swum by the expert; the noise against its seed; and everything else the env gives
against the same env with the input switched off, bit for bit.
"""

import math

import gymnasium as gym
import numpy as np
import pytest
import torch
from lerobot.envs.utils import preprocess_observation

from fishbot import schema
from fishbot.envs.fish_gates_v0 import FishGatesEnv, FishSchoolVectorEnv
from fishbot.envs.neighbours import NeighbourSensor
from fishbot.envs.school import SchoolConfig
from fishbot.rollout import ExpertActor, rollout

MODES = ["kinematic", "dynamic"]
EXACT = NeighbourSensor(range=0.6, range_noise=0.0, bearing_noise=0.0)
"""No noise, and a range a little over the lane gap (0.45 m): neighbours drift in and out of it."""
LANES = {1: [0.0], 2: [-0.5, 0.5], 3: [-1.0, 0.0, 1.0], 5: [-1.0, 0.0, 1.0, -1.0, 0.0]}
"""Lane slots by school size: + left, the rows behind (fish 3 and 4) in the lanes of fish 0 and 1."""


def env_state(obs: dict) -> np.ndarray:
    return obs[schema.ENV_KEY_ENV_STATE]


def expected_reading(poses: np.ndarray, present: np.ndarray, reach: float) -> np.ndarray:
    """(N, 2) [nb_range, nb_bearing] without noise, from the poses, by brute force over the pairs."""
    out = np.tile([1.0, 0.0], (len(poses), 1))
    for i, me in enumerate(poses):
        others = [j for j in range(len(poses)) if j != i and present[j]]
        if not others:
            continue
        dist = [float(np.linalg.norm(poses[j, :3] - me[:3])) for j in others]
        k = int(np.argmin(dist))
        if dist[k] > reach:
            continue
        dx, dy = poses[others[k], :2] - me[:2]
        # heading frame: rotate the world offset by -yaw (x ahead, y to the left)
        c, s = math.cos(me[5]), math.sin(me[5])
        ahead, left = c * dx + s * dy, -s * dx + c * dy
        out[i] = dist[k] / reach, np.angle(complex(ahead, left)) / np.pi  # np.angle: (-π, π]
    return out


def swim(n_fish: int, mode: str, seed: int, **options) -> tuple[list[dict], list[dict], np.ndarray]:
    """The expert (with DART noise, so fish drift) swims a school; every obs and info, and done steps."""
    env = FishSchoolVectorEnv(task="short", n_fish=n_fish, motion_mode=mode, observe_fpv=False, **options)
    actor = ExpertActor.for_env(env, noise_std=(0.3, 0.3, 0.1, 0.3), rng=np.random.default_rng(seed))
    episode = rollout(env, actor, seed=seed, max_steps=150, keep=("observations", "infos"))
    env.close()
    done_step = np.where(episode.done, episode.done_step, np.iinfo(int).max)
    return episode.observations, episode.infos, done_step


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("n_fish", [3, 5])
def test_without_noise_the_input_is_the_schools_geometry(mode, n_fish):
    observations, infos, done_step = swim(n_fish, mode, seed=4, randomize=True, neighbour_sensor=EXACT)
    heard = unheard = ghosts = 0
    for t, (obs, info) in enumerate(zip(observations, infos, strict=True)):
        got = env_state(obs)
        assert got.dtype == np.float32 and got.shape == (n_fish, 3)
        present = t < done_step  # a fish whose episode has ended has left the school
        ghosts += int((~present).sum())
        np.testing.assert_array_equal(got[:, 0], LANES[n_fish])
        want = expected_reading(np.asarray(info["fish_pose"]), present, EXACT.range)
        np.testing.assert_allclose(got[:, 1:], want, rtol=0, atol=2e-6)
        heard += int((want[:, 0] < 1).sum())
        unheard += int((want[:, 0] == 1).sum())
    # The run covered both cases and finished fish: the assertions above were not vacuous.
    assert heard > 50 and unheard > 5 and ghosts > 0, (heard, unheard, ghosts)


def test_lane_slots_are_the_expert_lanes_over_the_spacing():
    for n_fish, slots in LANES.items():
        for width in (0.9, 2.0):  # a narrow opening narrows the lanes, the slots stay
            env = FishSchoolVectorEnv(task="short", n_fish=n_fish, gate_width=width, observe_fpv=False)
            got = env_state(env.reset(seed=0)[0])[:, 0]
            np.testing.assert_array_equal(got, slots)
            spacing = min(0.45, 0.28 * width) if n_fish > 1 else 0.0
            np.testing.assert_allclose(env.school.lanes, np.asarray(slots) * spacing, atol=1e-12)
            # + left: the fish with the higher slot starts further to the left of the start heading
            start, yaw = env.school.default_start, env.school.track.start_yaw
            left = -math.sin(yaw) * start[:, 0] + math.cos(yaw) * start[:, 1]
            if n_fish > 1:
                assert left[np.argmax(slots)] > left[np.argmin(slots)]
            env.close()


@pytest.mark.parametrize("mode", MODES)
def test_a_fish_alone_reads_lane_0_no_neighbour(mode):
    env = FishGatesEnv(task="short", motion_mode=mode, randomize=True)
    obs, _ = env.reset(seed=3)
    readings = [env_state(obs)]
    for _ in range(20):
        obs, *_ = env.step(np.array([1.0, 0.2, 0.0, 0.3], np.float32))
        readings.append(env_state(obs))
    for r in readings:
        assert r.dtype == np.float32 and r.shape == (3,)
        assert r.tolist() == [0.0, 1.0, 0.0]
        assert env.observation_space[schema.ENV_KEY_ENV_STATE].contains(r)
    env.close()


@pytest.mark.parametrize("mode", MODES)
def test_a_neighbour_beyond_the_range_is_not_heard(mode):
    # Lanes 0.45 m apart, a 0.3 m range: noise on, still exactly (lane, 1, 0) (decided on the true range).
    for n_fish in (2, 3):
        env = FishSchoolVectorEnv(
            task="short", n_fish=n_fish, motion_mode=mode, neighbour_sensor=NeighbourSensor(range=0.3)
        )
        obs, _ = env.reset(seed=1)
        want = np.array([[lane, 1.0, 0.0] for lane in LANES[n_fish]], np.float32)
        np.testing.assert_array_equal(env_state(obs), want)
        obs, *_ = env.step(np.tile([1.0, 0.0, 0.0, 0.0], (n_fish, 1)).astype(np.float32))
        np.testing.assert_array_equal(env_state(obs), want)
        env.close()
    # ... and with the default 3 m range the same school hears its neighbours.
    env = FishSchoolVectorEnv(task="short", n_fish=2, motion_mode=mode)
    got = env_state(env.reset(seed=1)[0])
    assert (got[:, 1] < 0.3).all() and (np.abs(got[:, 2]) > 0.3).all()
    env.close()


def test_the_noise_is_seeded_has_its_scale_and_moves_nothing_else():
    sensor = NeighbourSensor(range=2.0, range_noise=0.05, bearing_noise=0.05)
    exact = NeighbourSensor(range=2.0, range_noise=0.0, bearing_noise=0.0)
    noisy_a, infos_a, _ = swim(3, "kinematic", seed=7, neighbour_sensor=sensor)
    noisy_b, _, _ = swim(3, "kinematic", seed=7, neighbour_sensor=sensor)
    clean, infos_c, _ = swim(3, "kinematic", seed=7, neighbour_sensor=exact)
    other, _, _ = swim(3, "kinematic", seed=8, neighbour_sensor=sensor)
    a, b, c = (np.stack([env_state(o) for o in run]) for run in (noisy_a, noisy_b, clean))
    np.testing.assert_array_equal(a, b)  # same seed: the same noise
    for run in (noisy_b, clean):  # nothing else the env gives moves with the noise
        for x, y in zip(noisy_a, run, strict=True):
            np.testing.assert_array_equal(x[schema.ENV_KEY_STATE], y[schema.ENV_KEY_STATE])
    for x, y in zip(infos_a, infos_c, strict=True):
        assert repr(sorted(x.items(), key=str)) == repr(sorted(y.items(), key=str))
    np.testing.assert_array_equal(a[..., 0], c[..., 0])  # lanes are exact
    heard = c[..., 1] < 0.9
    d_range = (a[..., 1] - c[..., 1])[heard] * sensor.range
    d_bearing = np.angle(np.exp(1j * np.pi * (a[..., 2] - c[..., 2])))[heard]
    assert heard.sum() > 200
    assert 0.04 < d_range.std() < 0.06 and abs(d_range.mean()) < 0.01
    assert 0.04 < d_bearing.std() < 0.06 and abs(d_bearing.mean()) < 0.01
    # another seed: other noise (the same start, as randomisation is off)
    first = np.stack([env_state(o) for o in other])[0]
    assert not np.array_equal(first[:, 1:], a[0, :, 1:])
    np.testing.assert_array_equal(first[:, 0], a[0, :, 0])


@pytest.mark.parametrize("cls", [FishGatesEnv, FishSchoolVectorEnv])
def test_reset_without_a_seed_continues_the_noise_as_np_random_does(cls):
    options = {"task": "short", "observe_fpv": False} | ({"n_fish": 3} if cls is FishSchoolVectorEnv else {})
    env = cls(**options)
    first = env_state(env.reset(seed=5)[0])
    again = env_state(env.reset(seed=5)[0])
    np.testing.assert_array_equal(first, again)
    if cls is FishSchoolVectorEnv:
        np.testing.assert_array_equal(env_state(env.reset(seed=[5, 6])[0]), first)  # its first seed
        following = env_state(env.reset()[0])
        assert not np.array_equal(following[:, 1:], first[:, 1:])  # the stream went on, not re-seeded
    env.close()


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("n_fish", [1, 3])
def test_every_other_observation_is_bit_identical_with_the_input_on_or_off(mode, n_fish):
    def run(observe_school: bool) -> tuple[list, list, list, object]:
        options = {"task": "short", "motion_mode": mode, "randomize": True, "observe_gate_pose": True}
        options["observe_school"] = observe_school
        env = FishGatesEnv(**options) if n_fish == 1 else FishSchoolVectorEnv(n_fish=n_fish, **options)
        rng = np.random.default_rng(0)
        obs, info = env.reset(seed=21)
        out, infos, rewards = [obs], [info], []
        for _ in range(40):
            shape = (4,) if n_fish == 1 else (n_fish, 4)
            action = rng.uniform(schema.ACTION_LOW, schema.ACTION_HIGH, size=shape).astype(np.float32)
            obs, reward, term, trunc, info = env.step(action)
            out.append(obs)
            infos.append(info)
            rewards.append(reward)
            if np.all(term | trunc):
                break
        state = (env.np_random if n_fish == 1 else env._np_random).bit_generator.state
        env.close()
        return out, infos, rewards, state

    on, infos_on, rewards_on, rng_on = run(True)
    off, infos_off, rewards_off, rng_off = run(False)
    assert schema.ENV_KEY_ENV_STATE in on[0] and schema.ENV_KEY_ENV_STATE not in off[0]
    assert len(on) == len(off) > 10
    for x, y in zip(on, off, strict=True):
        assert sorted(set(x) - {schema.ENV_KEY_ENV_STATE}) == sorted(y)
        pixels = schema.ENV_KEY_PIXELS
        np.testing.assert_array_equal(x[pixels][schema.ENV_CAMERA], y[pixels][schema.ENV_CAMERA])
        np.testing.assert_array_equal(x[schema.ENV_KEY_STATE], y[schema.ENV_KEY_STATE])
        np.testing.assert_array_equal(x[schema.ENV_KEY_GATE_POSE], y[schema.ENV_KEY_GATE_POSE])
    assert repr(rewards_on) == repr(rewards_off)
    assert [repr(sorted(i.items(), key=str)) for i in infos_on] == [
        repr(sorted(i.items(), key=str)) for i in infos_off
    ]
    assert rng_on == rng_off  # the env's randomisation stream drew exactly the same


def test_the_space_is_a_float32_box_of_minus_one_to_one():
    env = FishSchoolVectorEnv(task="short", n_fish=3, observe_fpv=False)
    space = env.single_observation_space[schema.ENV_KEY_ENV_STATE]
    assert isinstance(space, gym.spaces.Box) and space.dtype == np.float32 and space.shape == (3,)
    assert (space.low == -1).all() and (space.high == 1).all()
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    env.close()
    assert schema.ENV_KEY_ENV_STATE not in FishGatesEnv(task="short", observe_school=False).observation_space


def test_lerobot_maps_it_to_observation_environment_state():
    env = FishSchoolVectorEnv(task="short", n_fish=3)
    obs, _ = env.reset(seed=0)
    batch = preprocess_observation(obs)
    assert batch[schema.KEY_ENV_STATE].dtype == torch.float32 and batch[schema.KEY_ENV_STATE].shape == (3, 3)
    np.testing.assert_array_equal(batch[schema.KEY_ENV_STATE].numpy(), env_state(obs))
    env.close()


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"range": 0.0}, "NeighbourSensor.range (the sensing range) must be a finite number > 0 m, got 0.0"),
        ({"range": -1.0}, "NeighbourSensor.range (the sensing range) must be a finite number > 0 m"),
        ({"range": float("nan")}, "NeighbourSensor.range (the sensing range) must be a finite number > 0 m"),
        ({"range": "3"}, "NeighbourSensor.range (the sensing range) must be a finite number > 0 m, got '3'"),
        (
            {"range": True},
            "NeighbourSensor.range (the sensing range) must be a finite number > 0 m, got True",
        ),
        ({"range_noise": -0.01}, "NeighbourSensor.range_noise (a noise standard deviation) must be a finite"),
        ({"range_noise": float("inf")}, "NeighbourSensor.range_noise (a noise standard deviation) must be"),
        (
            {"bearing_noise": -1},
            "NeighbourSensor.bearing_noise (a noise standard deviation) must be a finite ",
        ),
        ({"bearing_noise": None}, "number >= 0 rad, got None"),
    ],
)
def test_bad_sensor_parameters_are_refused_by_name(fields, message):
    with pytest.raises(ValueError) as raised:
        NeighbourSensor(**fields)
    assert message in str(raised.value)


def test_a_sensor_that_is_not_a_neighbour_sensor_is_refused():
    with pytest.raises(TypeError, match="neighbour_sensor must be a NeighbourSensor or None, got dict"):
        FishSchoolVectorEnv(task="short", neighbour_sensor={"range": 3.0})
    assert SchoolConfig().observe_school and SchoolConfig().neighbour_sensor is None  # on by default
    assert NeighbourSensor() == NeighbourSensor(range=3.0, range_noise=0.05, bearing_noise=0.05)
