"""Motion models: how a velocity command ``[u, v, w, r]`` moves the fish, one class per motion mode.

Both sit behind :class:`MotionModel`: ``reset`` after the physics is placed, ``advance`` one control
step, and the true state after it as ``poses`` (η, (N, 6)) and ``velocities`` (ν, (N, 6)). The
env composes one of them with the gate task; neither knows about gates or rewards.

* :class:`KinematicMotion`: the paper's kinematic model (Eq. 1-5, :mod:`fishbot.sim.kinematics`)
  integrated in numpy; MuJoCo only places the bodies for cameras and contacts.
* :class:`DynamicMotion`: a MuJoCo rigid body (ellipsoid fluid model, neutral buoyancy) driven by
  velocity servos under the PI outer loop of :class:`~fishbot.sim.controller.MotionController`.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from fishbot.sim import kinematics
from fishbot.sim.controller import MotionController
from fishbot.sim.physics import FishPhysics

MOTION_MODES = ("kinematic", "dynamic")
"""The motion modes, in the order the env documents them."""
ATTITUDE_GAIN_KINEMATIC = 2.0
"""Kinematic mode's roll/pitch self-stabilisation: p = -k φ, q = -k θ (1/s)."""


class MotionModel(Protocol):
    """One motion mode: turns validated commands into the fish's next poses and velocities."""

    poses: np.ndarray
    """(N, 6) pose η ``[x, y, z, roll, pitch, yaw]`` after the last step; replaced, never mutated."""
    velocities: np.ndarray
    """(N, 6) body velocity ν ``[u, v, w, p, q, r]`` after the last step; replaced, never mutated."""

    def reset(self, physics: FishPhysics) -> None:
        """Start an episode from the poses just written to ``physics``, at rest."""
        ...

    def advance(self, physics: FishPhysics, command: np.ndarray, active: np.ndarray) -> bool:
        """Advance one control step.

        Args:
            physics: the scene to move (its cameras and contacts follow the fish).
            command: (N, 4) ``[u, v, w, r]`` within the action bounds, zero for inactive fish.
            active: (N,) bool, the fish still in their episode (the others hold still).

        Returns:
            True when the simulation diverged this step; ``poses`` and ``velocities`` then keep
            their previous values (a blown-up state never moves a fish).
        """
        ...


class KinematicMotion:
    """The paper's kinematic model (Eq. 1-5): the command is the body velocity, held for one step.

    Roll and pitch rates self-stabilise (``-ATTITUDE_GAIN_KINEMATIC`` × angle); RK4 integrates
    Eq. 5 over the control period. The gimbal-lock singularity or a non-finite pose counts as a
    divergence.

    Args:
        start: (N, 6) poses before the first reset.
        control_dt: control period (s).
    """

    def __init__(self, start: np.ndarray, control_dt: float):
        self.control_dt = control_dt
        self.poses: np.ndarray = start.copy()
        self.velocities: np.ndarray = np.zeros((len(start), 6))

    def reset(self, physics: FishPhysics) -> None:
        """Start from the poses in ``physics``, at rest."""
        self.poses = physics.poses()
        self.velocities = np.zeros((len(self.poses), 6))

    def advance(self, physics: FishPhysics, command: np.ndarray, active: np.ndarray) -> bool:
        """Integrate Eq. 5 for one control step and place the bodies (see :class:`MotionModel`)."""
        pose = self.poses
        k = ATTITUDE_GAIN_KINEMATIC
        rows = pose.tolist()
        # ν = [u, v, w, -k φ, -k θ, r] (zero for a finished fish), built as Python rows: the
        # integrator works on scalars, and the same products as numpy's give the same numbers.
        nu_rows = [
            [c[0], c[1], c[2], -k * y[3], -k * y[4], c[3]] if a else [0.0] * 6
            for c, y, a in zip(command.tolist(), rows, active.tolist(), strict=True)
        ]
        nu = np.array(nu_rows, dtype=np.float64)
        diverged = False
        try:
            new_pose = np.array(kinematics.integrate_rows(rows, nu_rows, self.control_dt), dtype=np.float64)
        except kinematics.KinematicSingularityError:
            new_pose, diverged = pose, True
        if not np.isfinite(new_pose).all():
            new_pose, diverged = pose, True
        # qvel only informs MuJoCo-side readers (mj_fwdPosition ignores it): zero keeps it cheap.
        physics.set_poses(new_pose)
        physics.forward_kinematics()
        self.poses, self.velocities = new_pose, nu
        return diverged


class DynamicMotion:
    """A MuJoCo rigid body under the motion controller, ``substeps`` physics steps per control step.

    Divergence is a NaN/inf state or a new MuJoCo bad-acceleration/velocity/position warning.

    Args:
        start: (N, 6) poses before the first reset.
        control_dt: control period (s).
        substeps: physics steps per control step.
    """

    def __init__(self, start: np.ndarray, control_dt: float, substeps: int):
        self.substeps = substeps
        self.controller = MotionController(len(start), control_dt)
        self.poses = start.copy()
        self.velocities = np.zeros((len(start), 6))
        self._warnings = 0

    def reset(self, physics: FishPhysics) -> None:
        """Start from the poses in ``physics``, at rest, with the controller's integrators zeroed."""
        self.poses = physics.poses()
        self.velocities = np.zeros((len(self.poses), 6))
        self._warnings = 0
        self.controller.reset()

    def advance(self, physics: FishPhysics, command: np.ndarray, active: np.ndarray) -> bool:
        """Run the controller and the physics for one control step (see :class:`MotionModel`)."""
        physics.set_servo_targets(self.controller.servo_targets(command, self.velocities))
        physics.step(self.substeps)
        warnings = physics.divergence_warnings()
        diverged = warnings > self._warnings or not physics.is_finite()
        self._warnings = warnings
        if not diverged:
            self.poses, self.velocities = physics.poses(), physics.body_velocities()
        return diverged


def make_motion(
    mode: str, start: np.ndarray, control_dt: float, substeps: int
) -> KinematicMotion | DynamicMotion:
    """The motion model of ``mode`` (one of :data:`MOTION_MODES`).

    Args:
        mode: ``"kinematic"`` or ``"dynamic"``.
        start: (N, 6) poses before the first reset.
        control_dt: control period (s).
        substeps: physics steps per control step (the dynamic mode's).

    Returns:
        A fresh :class:`KinematicMotion` or :class:`DynamicMotion`.
    """
    if mode == "kinematic":
        return KinematicMotion(start, control_dt)
    if mode == "dynamic":
        return DynamicMotion(start, control_dt, substeps)
    raise ValueError(f"motion_mode must be one of {MOTION_MODES}, got {mode!r}")
