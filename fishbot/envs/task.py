"""Task logic over the physics: gate passing, collisions, progress, the gate-pose label. Pure numpy.

All functions are vectorised over fish; none touches MuJoCo, so the gate rules are unit-tested with
hand-made positions (``tests/envs/test_task.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fishbot.sim.kinematics import wrap_angle
from fishbot.tracks import Track

PASS, MISS, NONE = 1, -1, 0


def gate_frames(track: Track) -> tuple[np.ndarray, np.ndarray]:
    """Unit passage normals and left vectors (n_gates, 3) of the gates (horizontal)."""
    c, s = np.cos(track.gate_yaw), np.sin(track.gate_yaw)
    z = np.zeros_like(c)
    return np.stack([c, s, z], axis=1), np.stack([-s, c, z], axis=1)


def plane_crossing(
    prev: np.ndarray,
    new: np.ndarray,
    centre: np.ndarray,
    normal: np.ndarray,
    left: np.ndarray,
    half_width: float,
    half_height: float,
    miss_window: float,
) -> np.ndarray:
    """Classify each fish's move ``prev → new`` (N, 3) against its target gate (N, 3 each).

    Returns (N,) int: ``PASS`` when the centre crosses the gate plane forwards inside the opening,
    ``MISS`` when it crosses forwards outside the opening but within ``miss_window`` metres of the
    gate centre (the gate is skipped), ``NONE`` otherwise (no crossing, a backwards crossing, or a
    crossing of the plane's far extension).
    """
    s0 = np.einsum("ij,ij->i", prev - centre, normal)
    s1 = np.einsum("ij,ij->i", new - centre, normal)
    forward = (s0 < 0.0) & (s1 >= 0.0)
    out = np.zeros(len(prev), dtype=np.int64)
    if not forward.any():
        return out
    frac = np.where(forward, -s0 / np.where(forward, s1 - s0, 1.0), 0.0)
    hit = prev + frac[:, None] * (new - prev) - centre
    lat = np.abs(np.einsum("ij,ij->i", hit, left))
    vert = np.abs(hit[:, 2])
    inside = (lat <= half_width) & (vert <= half_height)
    near = (lat <= miss_window) & (vert <= miss_window)
    out[forward & inside] = PASS
    out[forward & ~inside & near] = MISS
    return out


def gate_pose_label(
    fish_pos: np.ndarray,
    fish_rot: np.ndarray,
    fish_yaw: np.ndarray,
    gate_pos: np.ndarray,
    gate_yaw: np.ndarray,
) -> np.ndarray:
    """Gate-pose label [r, θ, ψ, φ_rel] (N, 4) of each fish's next gate, in its body frame.

    Bonatti et al. 2020's spherical convention, in fishbot's body frame (x forward, y left, z up):
    ``r`` distance (m); ``θ = atan2(y, x)`` azimuth (positive: gate to the left); ``ψ = acos(z / r)``
    polar angle from the body z axis (π/2: level, < π/2: gate above); ``φ_rel`` the gate's yaw minus
    the fish's yaw with the gate yaw taken in AirSim's gate-frame convention (the frame's x axis along
    the crossbar, i.e. passage heading − π/2), so a squarely faced gate has ``φ_rel = −π/2``, the
    middle of Bonatti's range [−π, 0].
    """
    d = np.einsum("nji,nj->ni", fish_rot, gate_pos - fish_pos)  # R^T (g - p): body frame
    r = np.linalg.norm(d, axis=1)
    theta = np.arctan2(d[:, 1], d[:, 0])
    psi = np.arccos(np.clip(d[:, 2] / np.maximum(r, 1e-9), -1.0, 1.0))
    phi_rel = wrap_angle(gate_yaw - fish_yaw) - np.pi / 2
    return np.stack([r, theta, psi, phi_rel], axis=1).astype(np.float32)


@dataclass
class TaskParams:
    """Episode rules (documented in the env's docstring)."""

    stuck_time: float = 20.0
    """End the episode when the distance to the target gate has not improved by ``progress_eps``
    for this long (s)."""
    progress_eps: float = 0.25
    """Improvement of the distance to the target gate that counts as progress (m)."""
    miss_window: float = 3.0
    """Forward crossings of a gate's plane within this distance of its centre but outside the
    opening skip the gate (m)."""
    collision_penalty: float = 0.0
    """Reward per new collision (frame or fish); 0 keeps ``sum_reward`` the gate fraction."""
    arena_margin: float = 15.0
    """The arena is the track's bounding box grown by this much (m)."""


class GateTracker:
    """Per-fish progress along a track: which gate is next, what was passed, missed or hit."""

    def __init__(self, track: Track, n_fish: int, params: TaskParams, dt: float, lanes: np.ndarray):
        self.track = track
        self.n_fish = n_fish
        self.params = params
        self.dt = dt
        self.normals, self.lefts = gate_frames(track)
        self.lanes = lanes  # (N,) lateral offset of each fish's aim point in the opening (m)
        self.arena_lo, self.arena_hi = track.bounds(params.arena_margin)
        self.arena_lo[2] = -1.0  # the seabed is a contact, not an arena wall
        n = n_fish
        self.target = np.zeros(n, dtype=np.int64)
        self.passed = np.zeros(n, dtype=np.int64)
        self.missed = np.zeros(n, dtype=np.int64)
        self.gate_collisions = np.zeros(n, dtype=np.int64)
        self.fish_collisions = np.zeros(n, dtype=np.int64)
        self.seabed_contacts = np.zeros(n, dtype=np.int64)
        self._prev_contacts = np.zeros((n, 3), dtype=bool)
        self.best_dist = np.full(n, np.inf)
        self.since_progress = np.zeros(n)

    @property
    def n_targets(self) -> int:
        """Gate passages needed for success."""
        return self.track.n_targets

    def finished(self) -> np.ndarray:
        """(N,) bool: no gate left to aim at."""
        return self.target >= self.n_targets

    def target_gates(self) -> np.ndarray:
        """(N,) index of each fish's target gate (the last gate once finished)."""
        return self.track.sequence[np.minimum(self.target, self.n_targets - 1)]

    def aim_points(self) -> np.ndarray:
        """(N, 3) each fish's aim point: its target gate's centre shifted to the fish's lane."""
        g = self.target_gates()
        return self.track.gate_pos[g] + self.lanes[:, None] * self.lefts[g]

    def update(
        self, prev_pos: np.ndarray, new_pos: np.ndarray, contacts: np.ndarray, active: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Advance the trackers by one control step for the ``active`` fish.

        Returns per-fish arrays: ``passed_now``, ``missed_now``, ``new_collisions``, ``out_of_arena``,
        ``stuck``.
        """
        g = self.target_gates()
        size = self.track.spec.gate
        result = plane_crossing(
            prev_pos,
            new_pos,
            self.track.gate_pos[g],
            self.normals[g],
            self.lefts[g],
            size.width / 2,
            size.height / 2,
            self.params.miss_window,
        )
        result[~active | self.finished()] = NONE
        passed_now = result == PASS
        missed_now = result == MISS
        self.passed += passed_now
        self.missed += missed_now
        advanced = passed_now | missed_now
        self.target += advanced

        onset = contacts & ~self._prev_contacts & active[:, None]
        self._prev_contacts = contacts.copy()
        self.gate_collisions += onset[:, 0]
        self.fish_collisions += onset[:, 1]
        self.seabed_contacts += onset[:, 2]
        new_collisions = onset[:, 0].astype(np.int64) + onset[:, 1]

        dist = np.linalg.norm(self.aim_points() - new_pos, axis=1)
        improved = advanced | (dist < self.best_dist - self.params.progress_eps)
        self.best_dist = np.where(improved, dist, self.best_dist)
        self.since_progress = np.where(improved, 0.0, self.since_progress + self.dt)
        stuck = active & (self.since_progress > self.params.stuck_time)
        out = active & ((new_pos < self.arena_lo).any(axis=1) | (new_pos > self.arena_hi).any(axis=1))
        return {
            "passed_now": passed_now,
            "missed_now": missed_now,
            "new_collisions": new_collisions,
            "out_of_arena": out,
            "stuck": stuck,
        }
