"""The motion models behind one interface: kinematic (Eq. 1-5) and dynamic (rigid body + controller)."""

import os

import numpy as np
import pytest

from fishbot.sim import kinematics
from fishbot.sim import scene as sc
from fishbot.sim.motion import ATTITUDE_GAIN_KINEMATIC, DynamicMotion, KinematicMotion, make_motion
from fishbot.sim.physics import FishPhysics
from fishbot.tracks import TRACKS, build_track


@pytest.fixture
def physics():
    track = build_track(TRACKS["short"])
    ph = FishPhysics(sc.build_mjcf(track, 2, sc.SceneConfig()), 2, (64, 64), (240, 320))
    start = sc.fish_start_poses(track, 2)
    start[:, 3:5] = [[0.1, -0.05], [0.0, 0.0]]  # fish 0 rolled and pitched
    ph.reset(start)
    yield ph
    ph.close()


def test_kinematic_is_eq5_with_self_stabilisation(physics):
    motion = KinematicMotion(physics.poses(), 0.1)
    motion.reset(physics)
    start = motion.poses
    cmd = np.array([[1.0, 0.1, -0.2, 0.3], [0.5, 0.0, 0.0, -0.4]])
    assert not motion.advance(physics, cmd, np.array([True, False]))
    nu = np.zeros((2, 6))
    nu[0, [0, 1, 2, 5]] = cmd[0]
    nu[0, 3:5] = -ATTITUDE_GAIN_KINEMATIC * start[0, 3:5]
    np.testing.assert_array_equal(motion.velocities, nu)  # the inactive fish has zero velocity
    np.testing.assert_array_equal(motion.poses, kinematics.integrate(start, nu, 0.1))
    np.testing.assert_array_equal(motion.poses[1], start[1])  # and holds still
    np.testing.assert_allclose(physics.poses(), motion.poses, atol=1e-12)  # bodies placed
    assert start is not motion.poses  # replaced, not mutated


def test_kinematic_gimbal_lock_is_a_divergence(physics):
    motion = KinematicMotion(physics.poses(), 0.1)
    motion.reset(physics)
    motion.poses = motion.poses.copy()
    motion.poses[0, 4] = np.pi / 2
    before = motion.poses
    assert motion.advance(physics, np.zeros((2, 4)), np.ones(2, bool))
    assert motion.poses is before


def test_dynamic_moves_and_flags_divergence(physics):
    motion = DynamicMotion(physics.poses(), 0.1, 10)
    motion.reset(physics)
    start = motion.poses
    for _ in range(5):
        assert not motion.advance(physics, np.array([[1.0, 0, 0, 0]] * 2), np.ones(2, bool))
    assert (motion.poses[:, :2] != start[:, :2]).any() and motion.velocities[:, 0].min() > 0.1
    before_pose, before_vel = motion.poses, motion.velocities
    physics.data.qvel[:] = np.nan
    assert motion.advance(physics, np.zeros((2, 4)), np.ones(2, bool))
    assert motion.poses is before_pose and motion.velocities is before_vel  # never a blown-up state
    motion.reset(physics)
    assert not motion.controller.integral.any()


def test_make_motion():
    start = np.zeros((1, 6))
    assert isinstance(make_motion("kinematic", start, 0.1, 10), KinematicMotion)
    assert isinstance(make_motion("dynamic", start, 0.1, 10), DynamicMotion)
    with pytest.raises(ValueError, match="motion_mode must be one of"):
        make_motion("warp", start, 0.1, 10)


def test_render_env_defaults_keep_user_values(monkeypatch):
    from fishbot.sim import RENDER_ENV_DEFAULTS, set_render_env_defaults

    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    monkeypatch.delenv("LP_NUM_THREADS", raising=False)
    set_render_env_defaults()
    assert os.environ["MUJOCO_GL"] == "osmesa"
    assert os.environ["LP_NUM_THREADS"] == RENDER_ENV_DEFAULTS["LP_NUM_THREADS"]
