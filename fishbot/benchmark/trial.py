"""One benchmark or demo episode's outcome: per-fish results from the env's ``info``, trajectories, video.

:func:`fish_results` reads what the env counted (gates, misses, collisions, termination) into
:class:`FishResult` rows; :class:`EpisodeRecorder` keeps every fish's path (and streams video frames)
through :func:`fishbot.rollout.rollout`'s ``on_reset`` / ``on_step`` hooks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fishbot import schema, viz
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.rollout import Episode, Step


@dataclass
class FishResult:
    """Outcome of one fish's episode (a ``summary.json`` entry)."""

    gates_passed: int
    """Gate passages counted."""
    n_gates: int
    """Passages of a complete run (laps x gates)."""
    gates_missed: int
    """Gates skipped by crossing their plane outside the opening."""
    collisions: int
    """Contact onsets with frames and other fish."""
    gate_collisions: int
    """Contact onsets with gate frames."""
    fish_collisions: int
    """Contact onsets with other fish."""
    success: bool
    """Every gate passed."""
    termination: str
    """Why the episode ended (success, track_end, out_of_arena, stuck, diverged, time_limit, max_steps)."""
    steps: int
    """Control steps until the fish was done."""
    time_s: float
    """Simulated time until the fish was done (s)."""


class EpisodeRecorder:
    """Collects the fish trajectories and streams the video frames of one episode.

    Args:
        env: the school env.
        max_steps: capacity of the trajectory buffer (steps after the reset).
        view: the video's main panel: ``map``, ``overview`` or ``chase`` (see :class:`DemoConfig`).
        writer: where frames go; None records trajectories only.
    """

    def __init__(self, env: FishSchoolVectorEnv, max_steps: int, view: str, writer: viz.VideoWriter | None):
        self.env = env
        self.view = view
        self.writer = writer
        n = env.num_envs
        self.positions = np.zeros((max_steps + 1, n, 3))
        self.length = np.zeros(n, dtype=int)
        rows = min(n, 3)
        self.map = viz.TrackMap(env.school.track, height=max(480, rows * 160)) if view == "map" else None

    def trajectory(self, i: int) -> np.ndarray:
        """Positions (T, 3) of fish ``i`` recorded so far (frozen once it is done)."""
        return self.positions[: self.length[i], i]

    def record(self, obs: dict[str, Any], info: dict[str, Any], moved: np.ndarray, done: np.ndarray) -> None:
        """Append the poses of the fish that ``moved`` this step; write a frame when recording video."""
        idx = np.flatnonzero(moved)
        self.positions[self.length[idx], idx] = info["fish_pose"][idx, :3]
        self.length[idx] += 1
        if self.writer is not None:
            self.writer.write(self.frame(obs, info, done))

    def on_reset(self, obs: dict[str, Any], info: dict[str, Any]) -> None:
        """Record the start poses of every fish (and the first video frame).

        Args:
            obs: the reset's observation.
            info: the reset's info.
        """
        done = np.zeros(self.env.num_envs, dtype=bool)
        self.record(obs, info, ~done, done)

    def on_step(self, step: Step) -> None:
        """Record the poses after ``step`` of the fish it moved (and a video frame).

        Args:
            step: the rollout's step (a fish finishing now records its last pose).
        """
        self.record(step.next_obs, step.next_info, step.active, step.done)

    def main_panel(self, info: dict[str, Any], done: np.ndarray) -> np.ndarray:
        """The left panel of a video frame (see ``DemoConfig.view``)."""
        s = self.env.school
        if self.map is not None:
            trails = [self.trajectory(i) for i in range(self.env.num_envs)]
            return self.map.render(info["fish_pose"], trails, targets=info["target_gate"], follow=~done)
        if self.view == "chase":
            return s.render_chase(0)
        return s.render_overview()

    def frame(self, obs: dict[str, Any], info: dict[str, Any], done: np.ndarray) -> np.ndarray:
        """One video frame: main panel, FPV tiles, time and gates passed per fish."""
        s = self.env.school
        passed, n_gates = info["gates_passed"], info["n_gates"]
        header = f"{s.track.spec.name}  t = {s.steps * s.control_dt:5.1f} s  gates " + " ".join(
            f"{int(p)}/{int(g)}" for p, g in zip(passed, n_gates, strict=True)
        )
        labels = []
        for i in range(self.env.num_envs):
            label = f"fish {i}  {int(passed[i])}/{int(n_gates[i])}"
            if done[i]:
                label = f"{info['termination'][i] or 'done'}\n{label}"
            labels.append(label)
        return viz.compose_frame(
            self.main_panel(info, done),
            obs[schema.ENV_KEY_PIXELS][schema.ENV_CAMERA],
            header,
            labels,
            dimmed=done,
        )


def fish_results(episode: Episode, control_dt: float) -> list[FishResult]:
    """Per-fish outcome of a demo episode.

    Args:
        episode: the school's episode.
        control_dt: the env's control period (s).

    Returns:
        One :class:`FishResult` per fish.
    """
    info = episode.final_info
    fish = []
    for i, done_step in enumerate(episode.done_step):
        reason = str(info["termination"][i]) or ("max_steps" if not episode.done[i] else "")
        fish.append(
            FishResult(
                gates_passed=int(info["gates_passed"][i]),
                n_gates=int(info["n_gates"][i]),
                gates_missed=int(info["gates_missed"][i]),
                collisions=int(info["collisions"][i]),
                gate_collisions=int(info["gate_collisions"][i]),
                fish_collisions=int(info["fish_collisions"][i]),
                success=bool(info["is_success"][i]),
                termination=reason,
                steps=int(done_step),
                time_s=round(float(done_step * control_dt), 3),
            )
        )
    return fish
