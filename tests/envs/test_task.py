"""Gate rules (pass, miss, backwards) and the gate-pose label, on hand-made positions."""

import math

import numpy as np
import pytest

from fishbot.envs.task import MISS, NONE, PASS, plane_crossing
from fishbot.geometry import gate_pose_label
from fishbot.sim.kinematics import rotation_S

# One gate at the origin, passage along +x, opening 1.6 × 1.2 m.
C = np.zeros((1, 3))
N = np.array([[1.0, 0, 0]])
L = np.array([[0, 1.0, 0]])


def cross(prev, new):
    return plane_crossing(np.array([prev], float), np.array([new], float), C, N, L, 0.8, 0.6, 3.0)[0]


@pytest.mark.parametrize(
    ("prev", "new", "expected"),
    [
        ((-0.1, 0.0, 0.0), (0.1, 0.0, 0.0), PASS),  # through the centre
        ((-0.1, 0.7, 0.5), (0.1, 0.7, 0.5), PASS),  # near the corner, still inside
        ((-0.1, 0.0, 0.0), (0.0, 0.0, 0.0), PASS),  # lands exactly on the plane
        ((-0.3, -0.5, 0.0), (0.3, 0.5, 0.0), PASS),  # diagonal, crossing at the centre
        ((-0.1, 1.5, 0.0), (0.1, 1.5, 0.0), MISS),  # beside the gate
        ((-0.1, 0.85, 0.0), (0.1, 0.85, 0.0), MISS),  # through the frame bar (a collision, too)
        ((-0.1, 0.0, 0.7), (0.1, 0.0, 0.7), MISS),  # over the top bar
        ((0.1, 0.0, 0.0), (-0.1, 0.0, 0.0), NONE),  # backwards
        ((-0.2, 0.0, 0.0), (-0.1, 0.0, 0.0), NONE),  # not there yet
        ((-0.1, 10.0, 0.0), (0.1, 10.0, 0.0), NONE),  # the plane's far extension
    ],
)
def test_gate_crossing_cases(prev, new, expected):
    assert cross(prev, new) == expected


def test_crossing_point_not_endpoint_decides():
    # Both endpoints are beside the opening, but the segment crosses the plane inside it.
    assert cross((-1.0, -1.0, 0.0), (1.0, 1.0, 0.0)) == PASS


def test_gate_pose_label_conventions():
    fish = np.array([[0.0, 0.0, 3.0]])
    R = rotation_S(np.zeros((1, 3)))
    # Straight ahead, level, squarely faced: θ = 0, ψ = π/2, φ_rel = -π/2.
    y = gate_pose_label(fish, R, np.zeros(1), np.array([[5.0, 0, 3.0]]), np.zeros(1))[0]
    np.testing.assert_allclose(y, [5.0, 0.0, math.pi / 2, -math.pi / 2], atol=1e-6)
    # To the left and above: θ > 0, ψ < π/2; a gate turned left by 0.3 rad: φ_rel = -π/2 + 0.3.
    y = gate_pose_label(fish, R, np.zeros(1), np.array([[4.0, 3.0, 4.0]]), np.array([0.3]))[0]
    assert math.isclose(y[0], math.sqrt(26), rel_tol=1e-6)
    assert math.isclose(y[1], math.atan2(3, 4), rel_tol=1e-6)
    assert math.isclose(y[2], math.acos(1 / math.sqrt(26)), rel_tol=1e-6)
    assert math.isclose(y[3], -math.pi / 2 + 0.3, rel_tol=1e-6)
    # A fish heading +y sees a gate at +y straight ahead.
    yaw = np.array([math.pi / 2])
    R = rotation_S(np.array([[0, 0, math.pi / 2]]))
    y = gate_pose_label(fish, R, yaw, np.array([[0.0, 6.0, 3.0]]), yaw)[0]
    np.testing.assert_allclose(y, [6.0, 0.0, math.pi / 2, -math.pi / 2], atol=1e-6)


def test_gate_point_from_label_inverts_the_label():
    from fishbot.geometry import gate_point_from_label

    rng = np.random.default_rng(4)
    fish = rng.uniform(-5, 5, size=(20, 3))
    att = rng.uniform([-0.2, -0.2, -3], [0.2, 0.2, 3], size=(20, 3))
    gates = fish + rng.uniform(-8, 8, size=(20, 3))
    R = rotation_S(att)
    label = gate_pose_label(fish, R, att[:, 2], gates, rng.uniform(-3, 3, 20)).astype(np.float64)
    body = np.einsum("nji,nj->ni", R, gates - fish)
    np.testing.assert_allclose(gate_point_from_label(label), body, atol=1e-4)


def test_gate_task_rewards_and_ends_on_hand_made_moves():
    from fishbot.envs.task import GateTask, TaskParams
    from fishbot.tracks import TRACKS, build_track

    track = build_track(TRACKS["short"])
    task = GateTask(track, 2, np.zeros(2), TaskParams(collision_penalty=0.5), 0.1, max_episode_steps=3)
    g = track.gate_pos[track.sequence[0]]
    normal = np.array([math.cos(track.gate_yaw[0]), math.sin(track.gate_yaw[0]), 0.0])
    prev = np.stack([g - 0.1 * normal] * 2)
    new = np.stack([g + 0.1 * normal, g - 0.05 * normal])  # fish 0 through gate 0, fish 1 short of it
    contacts = np.zeros((2, 3), bool)
    contacts[1, 1] = True  # fish 1 touches a fish
    out = task.step(prev, new, contacts, np.ones(2, bool), diverged=False)
    np.testing.assert_allclose(out["reward_gate"], [1 / 3, 0.0])
    np.testing.assert_allclose(out["reward_collision"], [0.0, -0.5])
    np.testing.assert_allclose(out["reward"], out["reward_gate"] + out["reward_collision"])
    assert not out["terminated"].any() and not out["newly_done"].any()
    info = task.info(np.zeros((2, 6)))
    assert info["gates_passed"].tolist() == [1, 0] and info["fish_collisions"].tolist() == [0, 1]
    assert task.info(np.zeros((2, 6)), fish=0)["target_gate"] == 1
    task.step(new, new, contacts, np.ones(2, bool), diverged=False)
    out = task.step(new, new, contacts, np.ones(2, bool), diverged=False)  # step 3 = the limit
    assert out["truncated"].all() and task.done.all()
    assert task.reason.tolist() == ["time_limit", "time_limit"]
    task.reset()
    out = task.step(prev, prev, np.zeros((2, 3), bool), np.array([True, False]), diverged=True)
    assert out["terminated"].tolist() == [True, False]
    assert task.reason.tolist() == ["diverged", ""] and task.diverged.tolist() == [True, False]
