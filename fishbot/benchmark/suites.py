"""Benchmark suites: named lists of conditions, read from the one suite file ``suites.yaml``.

A :class:`Condition` is one scene family (task, school size, water or a fixed look) run for a number of
seeded trials; :meth:`Condition.trial_config` gives the exact env options (``SchoolConfig``) of trial
``k``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

import yaml

from fishbot.envs.randomization import Randomization
from fishbot.envs.school import SchoolConfig
from fishbot.sim.scene import SceneConfig
from fishbot.tracks import TrackSpec, get_track_spec

SUITE_FILE = "suites.yaml"
"""The suite file, shipped inside ``fishbot.benchmark``."""
LOOK_FIELDS = ("water_rgb", "fog_end", "light", "gate_rgb", "distractors", "camera_noise", "camera_blur")
"""The :class:`~fishbot.sim.scene.SceneConfig` fields a condition's ``look`` may set (the scene's
appearance; image size and timestep stay the env's)."""


@dataclass(frozen=True)
class Condition:
    """One scene family of a suite, run for ``trials`` seeded episodes."""

    name: str
    """Short name (a table row, a folder)."""
    task: str
    """Track name, ``random:{seed},...`` or ``circle:{seed},...`` (``{seed}`` becomes the trial's seed) or
    a track file."""
    n_fish: int = 1
    """Fish swimming together in each trial."""
    trials: int = 1
    """Number of trials (episodes)."""
    seed: int = 0
    """Trial ``k`` resets the env with ``seed + k``."""
    water: dict[str, Any] | None = None
    """Ranges of :class:`~fishbot.envs.randomization.Randomization` drawn per trial; None: default look."""
    start_jitter: bool = False
    """Without ``water``: jitter each trial's start poses (the default ranges) in the default look, so
    the trials of a deterministic env differ. ``water`` always jitters the start."""
    episode_length: int | None = None
    """Time limit in steps; None: the track's default."""
    look: dict[str, Any] | None = None
    """A fixed look, the same in every trial: fields of :class:`~fishbot.sim.scene.SceneConfig` among
    :data:`LOOK_FIELDS` (water colour, fog, light, gate colour, distractors, camera noise and blur);
    None: the default look. It does not combine with ``water``, whose draws would replace it."""

    def __post_init__(self) -> None:
        if self.trials < 1 or self.n_fish < 1:
            raise ValueError(f"condition {self.name!r}: trials and n_fish must be >= 1")
        if self.look is not None:
            unknown = set(self.look) - set(LOOK_FIELDS)
            if unknown:
                raise ValueError(
                    f"condition {self.name!r}: unknown look keys {sorted(unknown)}; "
                    f"a look sets {list(LOOK_FIELDS)}"
                )
            if self.water is not None:
                raise ValueError(
                    f"condition {self.name!r}: give either water (drawn) or look (fixed), not both"
                )
            scene = self.scene()
            if scene is not None:  # always, with a look: a bad value fails when the suite is read
                scene.validate()
        if self.water is not None:
            unknown = set(self.water) - {f.name for f in dataclasses.fields(Randomization)}
            if unknown:
                raise ValueError(f"condition {self.name!r}: unknown water keys {sorted(unknown)}")
        self.track_spec(0)  # a bad task fails when the suite is read, not mid-run

    def trial_seed(self, trial: int) -> int:
        """The env reset seed of trial ``trial``."""
        return self.seed + trial

    def track_spec(self, trial: int) -> TrackSpec:
        """The track of trial ``trial`` (a new random track per trial where the task has ``{seed}``)."""
        return get_track_spec(self.task.format(seed=self.trial_seed(trial)))

    def randomization(self) -> Randomization | None:
        """The condition's randomisation (water ranges, or start jitter only), or None for none."""
        if self.water is None:
            return Randomization(appearance=False) if self.start_jitter else None
        ranges: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in self.water.items()}
        return Randomization(**ranges)

    def scene(self) -> SceneConfig | None:
        """The condition's fixed look as a scene config, or None for the default look."""
        if self.look is None:
            return None
        look: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in self.look.items()}
        return SceneConfig(**look)

    def trial_config(self, trial: int) -> SchoolConfig:
        """The env options of trial ``trial`` (motion mode, observations and image size at their defaults)."""
        return SchoolConfig(
            scene=self.scene(),
            n_fish=self.n_fish,
            task=self.track_spec(trial),
            randomize=self.water is not None or self.start_jitter,
            randomization=self.randomization(),
            max_episode_steps=self.episode_length,
        )


@dataclass(frozen=True)
class Suite:
    """A named list of conditions."""

    name: str
    """Suite name (``--suite``)."""
    description: str
    """What it measures."""
    conditions: tuple[Condition, ...] = field(default_factory=tuple)
    """Its conditions, in report order."""

    @property
    def n_trials(self) -> int:
        """Trials over all conditions."""
        return sum(c.trials for c in self.conditions)


@cache
def suites() -> dict[str, Suite]:
    """Every suite of the suite file, by name (read once)."""
    text = resources.files("fishbot.benchmark").joinpath(SUITE_FILE).read_text()
    out = {}
    for name, body in yaml.safe_load(text).items():
        conditions = tuple(Condition(**c) for c in body["conditions"])
        names = [c.name for c in conditions]
        if len(set(names)) != len(names):
            raise ValueError(f"suite {name!r}: condition names must be unique, got {names}")
        out[name] = Suite(name, " ".join(body.get("description", "").split()), conditions)
    return out


def get_suite(name: str) -> Suite:
    """The suite ``name``, with a clear error listing the valid names."""
    try:
        return suites()[name]
    except KeyError:
        raise ValueError(f"unknown suite {name!r}; choose one of {sorted(suites())}") from None
