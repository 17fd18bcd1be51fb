"""The fish's motion controller (dynamic mode): velocity commands → velocity-servo targets.

Inner loop: MuJoCo velocity servos on each body axis (``fishbot.sim.scene``), run at every physics
substep with thrust/torque limits. Outer loop (here, once per control step): an integral term per
commanded axis that removes the servos' steady-state error against drag. Roll and pitch servos are
held at zero rate; the keel and the pitch/roll righting springs restore the attitude
(self-stabilisation, see ``fishbot.sim.scene``).

The step responses are measured by :func:`step_response` (``python experiments/step_response/run.py`` prints
them, ``tests/sim/test_controller.py`` bounds them): rise times (10-90 %) of 0.2-0.3 s for the linear
axes and under 0.1 s for yaw, overshoot under 1 %, no steady-state error.
"""

from __future__ import annotations

from dataclasses import dataclass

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
        self._neg_limit = -self.limit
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
        # np.clip as two in-place ufuncs (same numbers, a fraction of its Python-side cost per step).
        np.maximum(self.integral, self._neg_limit, out=self.integral)
        np.minimum(self.integral, self.limit, out=self.integral)
        targets = np.zeros((command.shape[0], 6))
        targets[:, COMMANDED_AXES] = command + self.integral
        return targets


@dataclass(frozen=True)
class StepResponse:
    """A measured step response of one axis (times in s, ratios of the commanded value)."""

    rise_start: float
    """Time to 10 % of the command."""
    rise_time: float
    """10 % → 90 % time."""
    overshoot: float
    """Peak above the command, as a fraction of it."""
    final_error: float
    """|final / command - 1| at the end of the run."""


def step_response(command: tuple[float, float, float, float], seconds: float = 6.0) -> StepResponse:
    """Step the dynamic fish from rest to ``command`` [u, v, w, r] and measure its only non-zero axis.

    Runs the real scene (``short`` track, one fish) at 10 Hz control / 100 Hz physics, sampling the
    body velocity at every physics step.
    """
    from fishbot.sim import scene as sc
    from fishbot.sim.physics import FishPhysics
    from fishbot.tracks import TRACKS, build_track

    nonzero = [i for i, c in enumerate(command) if c != 0]
    if len(nonzero) != 1:
        raise ValueError(f"command must have exactly one non-zero component, got {command}")
    axis = COMMANDED_AXES[nonzero[0]]
    target = command[nonzero[0]]
    track = build_track(TRACKS["short"])
    cfg = sc.SceneConfig()
    physics = FishPhysics(
        sc.build_mjcf(track, 1, cfg),
        1,
        (cfg.fpv_height, cfg.fpv_width),
        (cfg.overview_height, cfg.overview_width),
    )
    physics.reset(sc.fish_start_poses(track, 1))
    ctrl = MotionController(1, 0.1)
    cmd = np.array([command], dtype=np.float64)
    trace = []
    for _ in range(round(seconds / 0.1)):
        physics.set_servo_targets(ctrl.servo_targets(cmd, physics.body_velocities()))
        for _ in range(10):
            physics.step(1)
            trace.append(physics.body_velocities()[0, axis])
    physics.close()
    y = np.array(trace) / target
    t = np.arange(1, len(y) + 1) * physics.model.opt.timestep
    t10, t90 = t[np.argmax(y >= 0.1)], t[np.argmax(y >= 0.9)]
    return StepResponse(float(t10), float(t90 - t10), float(max(y.max() - 1.0, 0.0)), float(abs(y[-1] - 1.0)))
