"""The dynamic mode's motion controller: step responses (documented in fishbot.sim.controller)."""

import numpy as np
import pytest

from fishbot.sim.controller import MotionController, step_response


@pytest.mark.parametrize(
    ("command", "max_rise"),
    [
        ((1.0, 0, 0, 0), 0.4),  # surge
        ((1.5, 0, 0, 0), 0.5),  # surge at the bound (thrust-limited)
        ((0, 0.5, 0, 0), 0.4),  # sway
        ((0, 0, 0.5, 0), 0.4),  # heave
        ((0, 0, 0, 0.8), 0.2),  # yaw rate
    ],
)
def test_step_response(command, max_rise):
    r = step_response(command)
    assert 0 < r.rise_time <= max_rise
    assert r.overshoot < 0.05
    assert r.final_error < 0.01


def test_step_response_needs_one_axis():
    with pytest.raises(ValueError, match="exactly one non-zero"):
        step_response((1.0, 0.5, 0, 0))


def test_integral_is_bounded():
    ctrl = MotionController(2, 0.1)
    for _ in range(1000):
        ctrl.servo_targets(np.ones((2, 4)) * 5, np.zeros((2, 6)))
    assert np.all(np.abs(ctrl.integral) <= ctrl.limit + 1e-12)
