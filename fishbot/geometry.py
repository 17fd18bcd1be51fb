"""Track geometry, stated once: gate frames, the gate-pose label and its inverse, the path polyline.

Pure numpy over a :class:`~fishbot.tracks.Track`: the env's gate rules, the expert, the policies'
tools and the plots all read it, so none of them needs to import :mod:`fishbot.envs` for geometry.
"""

from __future__ import annotations

import math

import numpy as np

from fishbot.sim.kinematics import wrap_angle
from fishbot.tracks import Track


def gate_frames(track: Track) -> tuple[np.ndarray, np.ndarray]:
    """Unit passage normals and left vectors (n_gates, 3) of the gates (horizontal)."""
    c, s = np.cos(track.gate_yaw), np.sin(track.gate_yaw)
    z = np.zeros_like(c)
    return np.stack([c, s, z], axis=1), np.stack([-s, c, z], axis=1)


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
    middle of Bonatti's range [−π, 0] (``docs/policies.md``).

    Args:
        fish_pos: (N, 3) fish positions (world frame, m).
        fish_rot: (N, 3, 3) body-to-world rotation matrices.
        fish_yaw: (N,) fish yaw (rad).
        gate_pos: (N, 3) centre of each fish's next gate.
        gate_yaw: (N,) passage heading of each fish's next gate (rad).
    """
    d = np.einsum("nji,nj->ni", fish_rot, gate_pos - fish_pos)  # R^T (g - p): body frame
    r = np.linalg.norm(d, axis=1)
    theta = np.arctan2(d[:, 1], d[:, 0])
    psi = np.arccos(np.clip(d[:, 2] / np.maximum(r, 1e-9), -1.0, 1.0))
    phi_rel = wrap_angle(gate_yaw - fish_yaw) - np.pi / 2
    return np.stack([r, theta, psi, phi_rel], axis=1).astype(np.float32)


def gate_point_from_label(label: np.ndarray) -> np.ndarray:
    """Inverse of the label's position part: the gate centre (…, 3) in the body frame.

    Args:
        label: (…, ≥3) labels ``[r, θ, ψ, …]``.
    """
    r, theta, psi = label[..., 0], label[..., 1], label[..., 2]
    return np.stack(
        [r * np.sin(psi) * np.cos(theta), r * np.sin(psi) * np.sin(theta), r * np.cos(psi)], axis=-1
    )


def track_polyline(track: Track) -> tuple[np.ndarray, np.ndarray]:
    """The start and the gate passages in sequence order, and their cumulative xy arc length.

    Returns:
        ``(points (K+1, 3), arc (K+1,))`` with ``arc[0] = 0`` at the start.
    """
    pts = np.vstack([track.start_pos[None], track.gate_pos[track.sequence]])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts[:, :2], axis=0), axis=1))])
    return pts, arc


def path_length(track: Track) -> float:
    """Length (m) of the 3-D polyline start → gates in sequence order (the env's time limit uses it)."""
    pts, _ = track_polyline(track)
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def track_progress(track: Track, xy: np.ndarray, window: int = 2) -> np.ndarray:
    """Progress (m along the start → gate polyline, in xy) of each point of a trajectory.

    The projection is tracked monotonically through the segments (at most ``window`` segments
    ahead of the current one), so laps of the circle are told apart.

    Args:
        track: the track.
        xy: (T, 2) or (T, 3) positions in time order.
        window: how many segments ahead of the current one each point may project onto.

    Returns:
        (T,) progress in metres.
    """
    pts, arc = track_polyline(track)
    a, b = pts[:-1, :2], pts[1:, :2]
    seg = b - a
    seglen2 = np.maximum((seg**2).sum(axis=1), 1e-12)
    n_seg = len(seg)
    out = np.zeros(len(xy))
    cur = 0
    for t, p in enumerate(np.asarray(xy, dtype=np.float64)[:, :2]):
        best, best_d, best_s = cur, math.inf, 0.0
        for k in range(cur, min(cur + window + 1, n_seg)):
            s = float(np.clip(np.dot(p - a[k], seg[k]) / seglen2[k], 0.0, 1.0))
            d = float(np.linalg.norm(a[k] + s * seg[k] - p))
            if d < best_d - 1e-9:
                best, best_d, best_s = k, d, s
        cur = best
        out[t] = arc[best] + best_s * math.sqrt(seglen2[best])
    return out
