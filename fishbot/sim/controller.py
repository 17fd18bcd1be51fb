"""The fish's motion controller (dynamic mode): velocity commands → velocity-servo targets.

Inner loop: MuJoCo velocity servos on each body axis (``fishbot.sim.scene``), run at every physics
substep with thrust/torque limits. Outer loop (here, once per control step): an integral term per
commanded axis that removes the servos' steady-state error against drag. Roll and pitch servos are
held at zero rate; the keel and the pitch/roll righting springs restore the attitude
(self-stabilisation, see ``fishbot.sim.scene``).

Measured step response (``tests/sim/test_controller.py`` checks it; ``dt`` = 0.1 s, surge 0 → 1 m/s):
rise time (10-90 %) ≈ 0.2 s, overshoot < 5 %, steady-state error < 1 % after 3 s.
"""

from __future__ import annotations

import numpy as np

COMMANDED_AXES = (0, 1, 2, 5)
"""Servo axes driven by the action [u, v, w, r]: surge, sway, heave, yaw."""


class MotionController:
    """PI outer loop on top of MuJoCo's per-substep velocity servos.

    Args:
        n_fish: number of fish.
        dt: control period (s).
        ki: integral gains for [u, v, w, r] (1/s).
        integral_limit: anti-windup bound of the integral terms ([m/s, m/s, m/s, rad/s]).
    """

    def __init__(
        self,
        n_fish: int,
        dt: float,
        ki: tuple[float, float, float, float] = (2.5, 2.5, 2.5, 2.5),
        integral_limit: tuple[float, float, float, float] = (1.0, 0.5, 0.5, 0.5),
    ):
        self.dt = dt
        self.ki = np.asarray(ki, dtype=np.float64)
        self.limit = np.asarray(integral_limit, dtype=np.float64)
        self.integral = np.zeros((n_fish, 4))
        self.previous = np.zeros((n_fish, 4))

    def reset(self) -> None:
        """Zero the integral terms."""
        self.integral[:] = 0.0
        self.previous[:] = 0.0

    def servo_targets(self, command: np.ndarray, body_velocity: np.ndarray) -> np.ndarray:
        """Servo targets (N, 6) for commands (N, 4) given the measured body velocities (N, 6)."""
        # Integrate the error against the command that produced the measured velocity (the previous
        # one): integrating against a fresh step command would wind up before the servo could react.
        measured = body_velocity[:, COMMANDED_AXES]
        self.integral += self.ki * (self.previous - measured) * self.dt
        self.previous[:] = command
        np.clip(self.integral, -self.limit, self.limit, out=self.integral)
        targets = np.zeros((command.shape[0], 6))
        targets[:, COMMANDED_AXES] = command + self.integral
        return targets
