"""The scene plan: a recording config expanded, deterministically, into concrete scenes."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from fishbot.recording.configuration import RecordConfig
from fishbot.tracks import (
    TRACK_DIRECTIONS,
    TRACKS,
    GateSize,
    TrackSpec,
    circle_track_spec,
    random_track_spec,
    with_gate_size,
)


@dataclass(frozen=True)
class Scene:
    """One reset of one track with ``n_fish`` fish: everything needed to reproduce it."""

    index: int
    """Position in the plan (scenes are merged in this order)."""
    track: TrackSpec
    """The track, gate size included."""
    seed: int
    """Env reset seed (start pose and appearance draws)."""
    expert_seed: int
    """Seed of the executed-action noise."""
    labelled: bool
    """Whether this scene's frames carry gate labels."""

    @property
    def name(self) -> str:
        """Folder name of the scene's part dataset."""
        return f"scene-{self.index:05d}"


def scene_direction(direction: str, i: int) -> str:
    """The direction of the ``i``-th random scene under a recipe's ``direction`` (``both`` alternates)."""
    if direction == "both":
        return TRACK_DIRECTIONS[i % 2]
    return direction


def make_plan(config: RecordConfig) -> list[Scene]:
    """All scenes of ``config``, in order; the same config always gives the same plan."""
    rng = np.random.default_rng(config.seed)
    dr = config.randomization
    specs: list[TrackSpec] = [TRACKS[name] for name in config.tracks for _ in range(config.scenes_per_track)]
    rt = config.random_tracks
    for i in range(rt.scenes):
        kwargs = {k: v for k, v in asdict(rt).items() if k not in ("scenes", "direction")}
        specs.append(
            random_track_spec(
                seed=int(rng.integers(2**31)), direction=scene_direction(rt.direction, i), **kwargs
            )
        )
    rc = config.random_circles
    for i in range(rc.scenes):  # no draw without circles: older plans stay as they were
        seed, direction = int(rng.integers(2**31)), scene_direction(rc.direction, i)
        specs.append(
            circle_track_spec(seed, laps=rc.laps, direction=direction, name=f"circle_{seed}_{direction}")
        )
    scenes = []
    for index, spec in enumerate(specs):
        seed, expert_seed = (int(s) for s in rng.integers(2**31, size=2))
        labelled = bool(rng.random() >= config.unlabelled_fraction)
        width, height = spec.gate.width, spec.gate.height
        if dr.enable and dr.gate_width is not None:
            # A small circle's chord caps the drawn width (gates stay two widths apart); no valid plan moves.
            width = min(float(rng.uniform(*dr.gate_width)), spec.widest_gate())
        if dr.enable and dr.gate_height is not None:
            height = float(rng.uniform(*dr.gate_height))
        if (width, height) != (spec.gate.width, spec.gate.height):
            spec = with_gate_size(spec, GateSize(width=width, height=height, bar=spec.gate.bar))
        scenes.append(Scene(index, spec, seed, expert_seed, labelled))
    return scenes
