"""Task logic over the physics: gate passing, collisions, progress.

None of it touches MuJoCo, so the gate rules are unit-tested with hand-made positions
(``tests/envs/test_task.py``). The per-step tracker works fish by fish in scalar Python: a school has
a handful of fish, and small-array numpy costs more than the arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fishbot.geometry import gate_frames
from fishbot.tracks import Track

PASS, MISS, NONE = 1, -1, 0


def crossing(
    prev: list[float],
    new: list[float],
    centre: list[float],
    normal: list[float],
    left: list[float],
    half_width: float,
    half_height: float,
    miss_window: float,
) -> int:
    """Classify one fish's move ``prev → new`` against its target gate (3-vectors, scalar math).

    Returns ``PASS`` when the centre crosses the gate plane forwards inside the opening, ``MISS``
    when it crosses forwards outside the opening but within ``miss_window`` metres of the gate centre
    (the gate is skipped), ``NONE`` otherwise (no crossing, a backwards crossing, or a crossing of the
    plane's far extension). Scalar on purpose: it runs for every fish at every step.
    """
    d0 = [p - c for p, c in zip(prev, centre, strict=True)]
    d1 = [p - c for p, c in zip(new, centre, strict=True)]
    s0 = d0[0] * normal[0] + d0[1] * normal[1] + d0[2] * normal[2]
    s1 = d1[0] * normal[0] + d1[1] * normal[1] + d1[2] * normal[2]
    if not (s0 < 0.0 <= s1):
        return NONE
    frac = -s0 / (s1 - s0)
    hit = [a + frac * (b - a) for a, b in zip(d0, d1, strict=True)]
    lat = abs(hit[0] * left[0] + hit[1] * left[1] + hit[2] * left[2])
    vert = abs(hit[2])
    if lat <= half_width and vert <= half_height:
        return PASS
    if lat <= miss_window and vert <= miss_window:
        return MISS
    return NONE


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
    """:func:`crossing` for each row of (N, 3) arrays; returns (N,) int."""
    rows = zip(prev.tolist(), new.tolist(), centre.tolist(), normal.tolist(), left.tolist(), strict=True)
    return np.array([crossing(*r, half_width, half_height, miss_window) for r in rows], dtype=np.int64)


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
        self._half = (track.spec.gate.width / 2, track.spec.gate.height / 2)
        self._arena = (self.arena_lo.tolist(), self.arena_hi.tolist())
        # Target-gate geometry per fish as Python lists, refreshed only when a target changes.
        self._geometry: list[tuple[list[float], list[float], list[float]]] = [([], [], [])] * n
        self._aim_list: list[list[float]] = [[]] * n
        for i in range(n):
            self._refresh_target(i)
        self._aim = np.array(self._aim_list)

    def _refresh_target(self, i: int) -> None:
        g = self.track.sequence[min(self.target[i], self.n_targets - 1)]
        centre, left = self.track.gate_pos[g], self.lefts[g]
        self._geometry[i] = (centre.tolist(), self.normals[g].tolist(), left.tolist())
        self._aim_list[i] = (centre + self.lanes[i] * left).tolist()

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
        return self._aim.copy()

    def update(
        self, prev_pos: np.ndarray, new_pos: np.ndarray, contacts: np.ndarray, active: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Advance the trackers by one control step for the ``active`` fish.

        Returns per-fish arrays: ``passed_now``, ``missed_now``, ``new_collisions``, ``out_of_arena``,
        ``stuck``; and ``eventful``, False when none of them is set for any fish (the common step).
        """
        n = self.n_fish
        p = self.params
        passed_now = np.zeros(n, dtype=bool)
        missed_now = np.zeros(n, dtype=bool)
        new_collisions = np.zeros(n, dtype=np.int64)
        out = np.zeros(n, dtype=bool)
        stuck = np.zeros(n, dtype=bool)
        prev, new = prev_pos.tolist(), new_pos.tolist()
        lo, hi = self._arena
        any_contact = bool(contacts.any()) or bool(self._prev_contacts.any())
        changed = eventful = False
        for i in range(n):
            if not active[i]:
                continue
            advanced = False
            if self.target[i] < self.n_targets:
                res = crossing(prev[i], new[i], *self._geometry[i], *self._half, p.miss_window)
                if res != NONE:
                    advanced = changed = True
                    self.target[i] += 1
                    if res == PASS:
                        self.passed[i] += 1
                        passed_now[i] = True
                    else:
                        self.missed[i] += 1
                        missed_now[i] = True
            if any_contact:
                c, was = contacts[i], self._prev_contacts[i]
                gate_hit, fish_hit, seabed_hit = c[0] and not was[0], c[1] and not was[1], c[2] and not was[2]
                self.gate_collisions[i] += gate_hit
                self.fish_collisions[i] += fish_hit
                self.seabed_contacts[i] += seabed_hit
                new_collisions[i] = int(gate_hit) + int(fish_hit)
                eventful = eventful or bool(gate_hit or fish_hit)
            x, y, z = new[i]
            out[i] = not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1] and lo[2] <= z <= hi[2])
            if advanced:
                self._refresh_target(i)
            ax, ay, az = self._aim_list[i]
            dist = ((ax - x) ** 2 + (ay - y) ** 2 + (az - z) ** 2) ** 0.5
            if advanced or dist < self.best_dist[i] - p.progress_eps:
                self.best_dist[i] = dist
                self.since_progress[i] = 0.0
            else:
                self.since_progress[i] += self.dt
                stuck[i] = self.since_progress[i] > p.stuck_time
            eventful = eventful or advanced or bool(out[i] or stuck[i])
        if any_contact:
            self._prev_contacts = contacts & active[:, None] | self._prev_contacts & ~active[:, None]
        if changed:
            self._aim = np.array(self._aim_list)
        return {
            "passed_now": passed_now,
            "missed_now": missed_now,
            "new_collisions": new_collisions,
            "out_of_arena": out,
            "stuck": stuck,
            "eventful": eventful,
        }
