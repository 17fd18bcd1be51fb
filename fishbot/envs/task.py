"""Task logic over the physics: gate passing, collisions, progress, rewards and episode ends.

:class:`GateTask` is the task of ``FishGates-v0`` (dm_control's task half): per step it takes the
fish's moves and contacts, and gives rewards, terminations and the task's ``info`` entries; its
:class:`GateTracker` keeps the per-fish progress. None of it touches MuJoCo, so the gate rules are
unit-tested with hand-made positions (``tests/envs/test_task.py``). The per-step tracker works fish
by fish in scalar Python: a school has a handful of fish, and small-array numpy costs more than the
arithmetic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fishbot.geometry import gate_frames, path_length
from fishbot.tracks import Track

PASS, MISS, NONE = 1, -1, 0
MIN_MEAN_SPEED = 0.4
"""Default time limit: the path length at this speed (m/s), plus 20 s."""
TERMINATION_REASONS = ("success", "track_end", "out_of_arena", "stuck", "diverged", "time_limit")
"""Values of ``info["termination"]`` once a fish is done (``""`` before)."""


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
    # Unpacked scalars rather than list comprehensions: the same sums in the same order.
    cx, cy, cz = centre
    nx, ny, nz = normal
    a0, a1, a2 = prev[0] - cx, prev[1] - cy, prev[2] - cz
    b0, b1, b2 = new[0] - cx, new[1] - cy, new[2] - cz
    s0 = a0 * nx + a1 * ny + a2 * nz
    s1 = b0 * nx + b1 * ny + b2 * nz
    if not (s0 < 0.0 <= s1):
        return NONE
    frac = -s0 / (s1 - s0)
    h0, h1, h2 = a0 + frac * (b0 - a0), a1 + frac * (b1 - a1), a2 + frac * (b2 - a2)
    lat = abs(h0 * left[0] + h1 * left[1] + h2 * left[2])
    vert = abs(h2)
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
        self._any_prev_contact = False  # _prev_contacts.any(), kept with it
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

    def next_gates(self) -> tuple[np.ndarray, np.ndarray]:
        """The gate after each fish's target in the sequence (laps wrap: the sequence repeats the gates).

        Returns:
            (N,) gate indices (the target gate itself where there is none) and (N,) bool: whether the
            sequence has a gate after the target (False at the run's last gate and once finished).
        """
        after = self.target + 1
        has_next = after < self.n_targets
        passage = np.where(has_next, after, np.minimum(self.target, self.n_targets - 1))
        return self.track.sequence[passage], has_next

    def aim_points(self) -> np.ndarray:
        """(N, 3) each fish's aim point: its target gate's centre shifted to the fish's lane."""
        return self._aim.copy()

    def update(
        self, prev_pos: np.ndarray, new_pos: np.ndarray, contacts: np.ndarray, active: np.ndarray
    ) -> dict[str, Any]:
        """Advance the trackers by one control step for the ``active`` fish.

        Returns per-fish arrays: ``passed_now``, ``missed_now``, ``new_collisions``, ``out_of_arena``,
        ``stuck``; and ``eventful``, False when none of them is set for any fish (the common step).
        """
        n = self.n_fish
        p = self.params
        n_targets = self.n_targets
        passed_now = np.zeros(n, dtype=bool)
        missed_now = np.zeros(n, dtype=bool)
        new_collisions = np.zeros(n, dtype=np.int64)
        # Per-fish state read into Python lists once and written back once: scalar numpy element
        # access costs more than the arithmetic (the values, float64 and int64, are unchanged).
        out = [False] * n
        stuck = [False] * n
        is_active = active.tolist()
        target = self.target.tolist()
        best_dist = self.best_dist.tolist()
        since = self.since_progress.tolist()
        prev, new = prev_pos.tolist(), new_pos.tolist()
        lo, hi = self._arena
        any_contact = self._any_prev_contact or bool(contacts.any())
        half_w, half_h = self._half
        dt, eps, stuck_time = self.dt, p.progress_eps, p.stuck_time
        changed = eventful = False
        for i in range(n):
            if not is_active[i]:
                continue
            advanced = False
            if target[i] < n_targets:
                res = crossing(prev[i], new[i], *self._geometry[i], half_w, half_h, p.miss_window)
                if res != NONE:
                    advanced = changed = True
                    target[i] += 1
                    self.target[i] = target[i]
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
            out_i = not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1] and lo[2] <= z <= hi[2])
            out[i] = out_i
            if advanced:
                self._refresh_target(i)
            ax, ay, az = self._aim_list[i]
            dist = ((ax - x) ** 2 + (ay - y) ** 2 + (az - z) ** 2) ** 0.5
            if advanced or dist < best_dist[i] - eps:
                best_dist[i] = dist
                since[i] = 0.0
            else:
                since[i] += dt
                stuck[i] = since[i] > stuck_time
            eventful = eventful or advanced or out_i or stuck[i]
        self.best_dist[:] = best_dist
        self.since_progress[:] = since
        if any_contact:
            self._prev_contacts = contacts & active[:, None] | self._prev_contacts & ~active[:, None]
            self._any_prev_contact = bool(self._prev_contacts.any())
        if changed:
            self._aim = np.array(self._aim_list)
        return {
            "passed_now": passed_now,
            "missed_now": missed_now,
            "new_collisions": new_collisions,
            "out_of_arena": np.array(out, dtype=bool),
            "stuck": np.array(stuck, dtype=bool),
            "eventful": eventful,
        }


def default_episode_steps(track: Track, control_dt: float) -> int:
    """The default time limit in steps: the path length at ``MIN_MEAN_SPEED``, plus 20 s.

    Args:
        track: the track.
        control_dt: control period (s).

    Returns:
        The number of control steps.
    """
    return math.ceil((path_length(track) / MIN_MEAN_SPEED + 20.0) / control_dt)


class GateTask:
    """The gate-course task for N fish: rewards, episode ends and the task's part of ``info``.

    ``reward = reward_gate + reward_collision``: ``1 / n_gates`` per gate passed and
    ``-collision_penalty`` per new frame or fish contact. A fish terminates when it has no gate left
    (``success`` if it passed them all, else ``track_end``), leaves the arena (``out_of_arena``),
    makes no progress for ``stuck_time`` (``stuck``) or the simulation diverges (``diverged``, every
    active fish); it is truncated at ``max_episode_steps`` (``time_limit``). Done fish stay done
    until :meth:`reset`.

    Args:
        track: the track.
        n_fish: number of fish.
        lanes: (N,) lateral offset of each fish's aim point in the gate opening (m).
        params: the episode rules.
        control_dt: control period (s).
        max_episode_steps: time limit in steps.
    """

    def __init__(
        self,
        track: Track,
        n_fish: int,
        lanes: np.ndarray,
        params: TaskParams,
        control_dt: float,
        max_episode_steps: int,
    ):
        self.track = track
        self.n_fish = n_fish
        self.lanes = lanes
        self.params = params
        self.control_dt = control_dt
        self.max_episode_steps = max_episode_steps
        self.tracker: GateTracker
        self.reset()

    def reset(self) -> None:
        """Start a new episode: no gate passed, no fish done, step 0."""
        n = self.n_fish
        self.steps = 0
        self.done = np.zeros(n, dtype=bool)
        self.success = np.zeros(n, dtype=bool)
        self.reason = np.array([""] * n, dtype=object)
        self.diverged = np.zeros(n, dtype=bool)
        self.tracker = GateTracker(self.track, n, self.params, self.control_dt, self.lanes)

    def step(
        self,
        prev_pos: np.ndarray,
        new_pos: np.ndarray,
        contacts: np.ndarray,
        active: np.ndarray,
        diverged: bool,
    ) -> dict[str, np.ndarray]:
        """Score one control step.

        Args:
            prev_pos: (N, 3) fish positions before the step.
            new_pos: (N, 3) positions after it.
            contacts: (N, 3) bool contact flags (gate frame, fish, seabed), as ``FishPhysics`` gives.
            active: (N,) bool, the fish that were in their episode during the step.
            diverged: the simulation diverged this step.

        Returns:
            Per-fish arrays ``reward``, ``reward_gate``, ``reward_collision``, ``terminated``,
            ``truncated``, ``active``, and ``newly_done`` (the fish that ended now).
        """
        self.steps += 1
        events = self.tracker.update(prev_pos, new_pos, contacts, active)
        if not (events["eventful"] or diverged or self.steps >= self.max_episode_steps):
            # The common step: nothing passed, hit or ended (skips a dozen small-array operations).
            zeros, no = np.zeros(self.n_fish), np.zeros(self.n_fish, dtype=bool)
            return {
                "reward": zeros,
                "reward_gate": zeros,
                "reward_collision": zeros.copy(),
                "terminated": no,
                "truncated": no.copy(),
                "active": active,
                "newly_done": no,
            }
        n_targets = self.tracker.n_targets
        r_gate = events["passed_now"] / n_targets
        r_coll = -self.params.collision_penalty * events["new_collisions"]
        finished = self.tracker.finished() & active
        all_passed = self.tracker.passed >= n_targets
        terminated = active & (finished | events["out_of_arena"] | events["stuck"] | diverged)
        truncated = active & ~terminated & (self.steps >= self.max_episode_steps)
        self.success |= all_passed & active
        for i in np.flatnonzero(terminated | truncated):
            if diverged:
                self.reason[i] = "diverged"
            elif finished[i]:
                self.reason[i] = "success" if all_passed[i] else "track_end"
            elif events["out_of_arena"][i]:
                self.reason[i] = "out_of_arena"
            elif events["stuck"][i]:
                self.reason[i] = "stuck"
            else:
                self.reason[i] = "time_limit"
        if diverged:
            self.diverged |= active
        newly_done = terminated | truncated
        self.done |= newly_done
        return {
            "reward": r_gate + r_coll,
            "reward_gate": r_gate,
            "reward_collision": r_coll,
            "terminated": terminated,
            "truncated": truncated,
            "active": active,
            "newly_done": newly_done,
        }

    def target_gates(self) -> np.ndarray:
        """(N,) index of each fish's target gate (the last gate once finished)."""
        return self.tracker.target_gates()

    def next_gates(self) -> tuple[np.ndarray, np.ndarray]:
        """The gate after each fish's target, and whether there is one (:meth:`GateTracker.next_gates`)."""
        return self.tracker.next_gates()

    def info(self, fish_pose: np.ndarray, fish: int | None = None) -> dict:
        """The env's ``info``: per-fish arrays, or Python scalars of one ``fish``.

        Args:
            fish_pose: (N, 6) true fish poses to report (copied).
            fish: one fish's index, or None for every fish.

        Returns:
            ``is_success``, ``gates_passed``, ``gates_missed``, ``n_gates``, ``collisions``,
            ``gate_collisions``, ``fish_collisions``, ``seabed_contacts``, ``fish_pose``,
            ``target_gate``, ``diverged``, ``termination``.
        """
        t = self.tracker
        if fish is not None:
            i = fish
            return {
                "is_success": bool(self.success[i]),
                "gates_passed": int(t.passed[i]),
                "gates_missed": int(t.missed[i]),
                "n_gates": t.n_targets,
                "collisions": int(t.gate_collisions[i] + t.fish_collisions[i]),
                "gate_collisions": int(t.gate_collisions[i]),
                "fish_collisions": int(t.fish_collisions[i]),
                "seabed_contacts": int(t.seabed_contacts[i]),
                "fish_pose": fish_pose[i].copy(),
                "target_gate": int(t.target[i]),
                "diverged": bool(self.diverged[i]),
                "termination": str(self.reason[i]),
            }
        return {
            "is_success": self.success.copy(),
            "gates_passed": t.passed.copy(),
            "gates_missed": t.missed.copy(),
            "n_gates": np.full(self.n_fish, t.n_targets),
            "collisions": t.gate_collisions + t.fish_collisions,
            "gate_collisions": t.gate_collisions.copy(),
            "fish_collisions": t.fish_collisions.copy(),
            "seabed_contacts": t.seabed_contacts.copy(),
            "fish_pose": fish_pose.copy(),
            "target_gate": t.target.copy(),
            "diverged": self.diverged.copy(),
            "termination": self.reason.copy(),
        }
