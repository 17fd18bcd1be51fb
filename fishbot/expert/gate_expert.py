"""The privileged expert: true gate poses in, smooth body-frame velocity commands out.

Guidance: each fish aims at a "carrot" on its target gate's axis (the line through its lane's aim
point along the gate normal). The carrot sits ``lookahead`` metres ahead of the fish's projection on
that axis, but never past the gate while the fish is still off the axis (``-κ·|lateral offset|``),
so a fish that starts beside a gate (the circle's centre start) first swings onto its axis. Yaw rate
steers towards the carrot, surge slows in sharp turns, heave and sway close the height and lane
errors; the commands are rate-limited so they are smooth (bounded jerk) and clipped to the action
bounds. Optional noise for data diversity is added *after* the clean command is returned, so a
recorder can execute the noisy one and store the clean one (DART).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fishbot import schema
from fishbot.geometry import gate_frames
from fishbot.sim.kinematics import wrap_angle
from fishbot.tracks import Track

EXPERT_VERSION = "gate-expert-1"
"""Bumped whenever a change can move the expert's commands (datasets record it)."""


@dataclass(frozen=True)
class ExpertParams:
    """Gains and limits of :class:`GateExpert`."""

    cruise_speed: float = 1.2
    """Surge speed on straight segments (m/s)."""
    min_speed: float = 0.3
    """Surge speed in the sharpest turns (m/s)."""
    lookahead: float = 2.5
    """Carrot distance ahead of the fish's projection on the gate axis (m)."""
    kappa: float = 0.3
    """How far before the gate the carrot waits per metre of lateral offset."""
    yaw_gain: float = 1.5
    """Yaw rate per radian of heading error (1/s)."""
    heave_gain: float = 0.8
    """Heave per metre of height error (1/s)."""
    sway_gain: float = 0.6
    """Sway per metre of lateral error near the gate (1/s)."""
    sway_range: float = 4.0
    """Sway corrections act within this distance before the gate (m)."""
    max_delta: tuple[float, float, float, float] = (0.15, 0.1, 0.1, 0.25)
    """Largest change of [u, v, w, r] per control step (smoothness)."""


def steering_law(d: np.ndarray, beta: np.ndarray, p: ExpertParams) -> np.ndarray:
    """Raw commands (N, 4) from the aim point and the gate's relative passage heading.

    ``d`` (N, 3) is the aim point in the fish's heading frame, ``beta`` (N,) the gate's passage
    heading relative to the fish's heading.

    Shared by the world-frame expert and the label-driven LeRobot policy (``gate_expert``).
    """
    normal = np.stack([np.cos(beta), np.sin(beta)], axis=1)
    left = np.stack([-np.sin(beta), np.cos(beta)], axis=1)
    rel = -d[:, :2]  # the fish relative to the aim point
    s = np.einsum("ij,ij->i", rel, normal)  # < 0 before the gate
    lat = np.einsum("ij,ij->i", rel, left)
    s_carrot = np.minimum(s + p.lookahead, -p.kappa * np.abs(lat))
    s_carrot = np.where(np.abs(lat) < 0.3, s + p.lookahead, s_carrot)  # on the axis: go through
    carrot = d[:, :2] + s_carrot[:, None] * normal
    heading_err = np.arctan2(carrot[:, 1], carrot[:, 0])
    turn = np.clip(np.abs(heading_err) / (np.pi / 2), 0.0, 1.0)
    u_cmd = p.cruise_speed - (p.cruise_speed - p.min_speed) * turn
    # Sway removes the last lateral error just before the gate.
    near = (s > -p.sway_range) & (s < 0.5) & (np.abs(lat) < 1.5) & (np.abs(heading_err) < 0.6)
    v_cmd = np.where(near, p.sway_gain * d[:, 1], 0.0)
    return np.stack([u_cmd, v_cmd, p.heave_gain * d[:, 2], p.yaw_gain * heading_err], axis=1)


def rate_limit(cmd: np.ndarray, previous: np.ndarray, max_delta: tuple[float, ...]) -> np.ndarray:
    """``cmd`` moved at most ``max_delta`` per component away from ``previous``, within the action bounds."""
    step = np.asarray(max_delta)
    return np.clip(previous + np.clip(cmd - previous, -step, step), schema.ACTION_LOW, schema.ACTION_HIGH)


class GateExpert:
    """Vectorised privileged expert for ``n_fish`` fish on ``track``.

    Args:
        track: the track (true gate poses).
        lanes: (N,) lateral lane offsets inside the openings (m), as used by the env.
        params: gains and limits.
        noise_std: std of Gaussian noise on [u, v, w, r] for :meth:`noisy` (0 = none).
        rng: generator for the noise.
    """

    def __init__(
        self,
        track: Track,
        lanes: np.ndarray,
        params: ExpertParams | None = None,
        noise_std: tuple[float, float, float, float] | float = 0.0,
        rng: np.random.Generator | None = None,
    ):
        self.track = track
        self.lanes = np.asarray(lanes, dtype=np.float64)
        self.params = params or ExpertParams()
        self.normals, self.lefts = gate_frames(track)
        self.noise_std = np.broadcast_to(np.asarray(noise_std, dtype=np.float64), (4,)).copy()
        if (self.noise_std < 0).any() or not np.isfinite(self.noise_std).all():
            raise ValueError(f"noise_std must be finite and >= 0, got {noise_std!r}")
        self.rng = rng or np.random.default_rng(0)
        self.previous = np.zeros((len(self.lanes), 4))

    @classmethod
    def for_env(
        cls,
        env: object,
        *,
        params: ExpertParams | None = None,
        noise_std: tuple[float, float, float, float] | float = 0.0,
        rng: np.random.Generator | None = None,
    ) -> GateExpert:
        """The expert matching a :class:`FishGatesEnv` / :class:`FishSchoolVectorEnv` (or its wrapper).

        Args:
            env: the env (its school's track and lanes are used).
            params: gains and limits.
            noise_std: std of the noise of :meth:`noisy`.
            rng: generator for the noise.
        """
        school = env.unwrapped.school if hasattr(env, "unwrapped") else env.school  # type: ignore[attr-defined]
        return cls(school.track, school.lanes, params=params, noise_std=noise_std, rng=rng)

    def reset(self) -> None:
        """Forget the previous command (call at every episode start)."""
        self.previous[:] = 0.0

    def act(self, poses: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Clean commands (N, 4) float32 for true poses (N, 6) and target indices into the sequence (N,)."""
        n_targets = len(self.track.sequence)
        finished = target >= n_targets
        g = self.track.sequence[np.minimum(target, n_targets - 1)]
        aim = self.track.gate_pos[g] + self.lanes[:, None] * self.lefts[g]
        yaw = poses[:, 5]
        c, s = np.cos(yaw), np.sin(yaw)
        dw = aim - poses[:, :3]
        # The aim point in the fish's heading frame (x forward, y left, z up).
        d = np.stack([c * dw[:, 0] + s * dw[:, 1], -s * dw[:, 0] + c * dw[:, 1], dw[:, 2]], axis=1)
        cmd = steering_law(d, wrap_angle(self.track.gate_yaw[g] - yaw), self.params)
        cmd[finished] = [self.params.cruise_speed * 0.5, 0.0, 0.0, 0.0]
        return self.smooth(cmd)

    def smooth(self, cmd: np.ndarray) -> np.ndarray:
        """Rate-limit ``cmd`` against the previous command and clip it to the action bounds."""
        self.previous = rate_limit(cmd, self.previous, self.params.max_delta)
        return self.previous.astype(np.float32)

    def noisy(self, clean: np.ndarray) -> np.ndarray:
        """``clean`` plus the configured Gaussian noise, clipped to the action bounds."""
        if not self.noise_std.any():
            return clean
        noisy = clean + self.rng.normal(0.0, self.noise_std, size=clean.shape)
        return np.clip(noisy, schema.ACTION_LOW, schema.ACTION_HIGH).astype(np.float32)
