"""The dynamic mode's motion controller: step responses (documented in fishbot.sim.controller)."""

import numpy as np
import pytest

from fishbot.sim import scene as sc
from fishbot.sim.controller import MotionController
from fishbot.sim.physics import FishPhysics
from fishbot.tracks import TRACKS, build_track


def step_response(command, axis, seconds=6.0):
    track = build_track(TRACKS["short"])
    ph = FishPhysics(sc.build_mjcf(track, 1, sc.SceneConfig()), 1, (64, 64), (240, 320))
    ph.reset(sc.fish_start_poses(track, 1))
    ctrl = MotionController(1, 0.1)
    cmd = np.array([command], dtype=float)
    trace = []
    for _ in range(int(seconds / 0.1)):
        ph.set_servo_targets(ctrl.servo_targets(cmd, ph.body_velocities()))
        for _ in range(10):
            ph.step(1)
            trace.append(ph.body_velocities()[0, axis])
    target = cmd[0, [0, 1, 2, 0, 0, 3][axis]]
    y = np.array(trace) / target
    t = np.arange(1, len(y) + 1) * 0.01
    return t[np.argmax(y >= 0.1)], t[np.argmax(y >= 0.9)], y.max() - 1.0, abs(y[-1] - 1.0)


@pytest.mark.parametrize(
    ("command", "axis", "max_rise"),
    [
        ([1.0, 0, 0, 0], 0, 0.4),  # surge
        ([1.5, 0, 0, 0], 0, 0.5),  # surge at the bound (thrust-limited)
        ([0, 0.5, 0, 0], 1, 0.4),  # sway
        ([0, 0, 0.5, 0], 2, 0.4),  # heave
        ([0, 0, 0, 0.8], 5, 0.2),  # yaw rate
    ],
)
def test_step_response(command, axis, max_rise):
    t10, t90, overshoot, final_err = step_response(command, axis)
    assert t90 - t10 <= max_rise
    assert overshoot < 0.05
    assert final_err < 0.01


def test_integral_is_bounded():
    ctrl = MotionController(2, 0.1)
    for _ in range(1000):
        ctrl.servo_targets(np.ones((2, 4)) * 5, np.zeros((2, 6)))
    assert np.all(np.abs(ctrl.integral) <= ctrl.limit + 1e-12)
