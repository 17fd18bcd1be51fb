"""``RecordConfig``: what ``fishbot-record`` records (a recipe in ``fishbot/recipes/`` is one of these)."""

from __future__ import annotations

import inspect
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from fishbot.checks import parse_shard
from fishbot.envs.school import MOTION_MODES, Randomization
from fishbot.tracks import TRACK_DIRECTIONS, TRACKS, random_track_spec

PLAN_DIRECTIONS = (*TRACK_DIRECTIONS, "both")
"""A recipe's direction of its random tracks or circles: one of the tracks' own, or alternating."""
# The generator's signature is the one home of the random-track defaults.
_RANDOM_TRACK_DEFAULTS = {k: p.default for k, p in inspect.signature(random_track_spec).parameters.items()}


@dataclass
class RandomTracksConfig:
    """Seeded random tracks (``fishbot.tracks.random_track_spec``); one new track per scene."""

    scenes: int = 0
    """How many scenes (one random track each) to record."""
    n_gates: int = _RANDOM_TRACK_DEFAULTS["n_gates"]
    """Gates per random track."""
    spacing: float = _RANDOM_TRACK_DEFAULTS["spacing"]
    """Gate spacing along the path (m)."""
    curvature: float = _RANDOM_TRACK_DEFAULTS["curvature"]
    """Std of the heading change per metre (rad/m)."""
    height_noise: float = _RANDOM_TRACK_DEFAULTS["height_noise"]
    """Half-range of the gates' z noise (m)."""
    yaw_noise: float = _RANDOM_TRACK_DEFAULTS["yaw_noise"]
    """Half-range of the gates' yaw noise (rad)."""
    direction: str = "ccw"
    """``ccw`` (the tracks as drawn), ``cw`` (their mirror images) or ``both`` (the scenes alternate,
    the first as drawn)."""


@dataclass
class RandomCirclesConfig:
    """Seeded circles started from their centre (``fishbot.tracks.circle_track_spec``).

    Each scene's seed draws its radius (10-24 m) and gate count (10-18).
    """

    scenes: int = 0
    """How many scenes (one circle each) to record."""
    laps: int = 1
    """Laps of each circle."""
    direction: str = "both"
    """``ccw``, ``cw`` or ``both`` (the scenes alternate, the first counter-clockwise)."""


@dataclass
class DomainRandomizationConfig:
    """Appearance and start randomisation, drawn per scene (the values are stored per episode)."""

    enable: bool = True
    """Randomise at all (off: the scene's default look and start)."""
    ranges: Randomization = field(default_factory=Randomization)
    """The env's ranges: water colour, fog, light, gate colour jitter, start pose."""
    gate_width: tuple[float, float] | None = None
    """Range of the gate opening width (m), drawn per scene; None keeps each track's own."""
    gate_height: tuple[float, float] | None = None
    """Range of the gate opening height (m), drawn per scene; None keeps each track's own."""


@dataclass
class RecordConfig:
    """Record the privileged expert as a LeRobot v3 dataset.

    A *scene* is one reset of a track with ``n_fish`` fish; every fish's trajectory is its own
    episode. The scene list is a pure function of this config (``fishbot.recording.plan``), so the
    same config always records the same dataset.
    """

    repo_id: str = "fishbot/expert_demo"
    """Dataset id (``<user>/<name>``); also the Hub repo for ``push_to_hub``."""
    root: str | None = None
    """Local dataset folder; default ``outputs/datasets/<repo_id>``. Must not exist unless ``resume``."""
    recipe: str | None = None
    """A shipped recipe's name (``fishbot/recipes/<name>.yaml``) or a config file's path; its fields are
    the defaults and any other flag given here overrides them."""
    tracks: list[str] = field(default_factory=lambda: ["noisy_s_curve"])
    """Named tracks (fishbot.tracks.TRACKS) to record."""
    scenes_per_track: int = 1
    """Scenes recorded on each named track."""
    random_tracks: RandomTracksConfig = field(default_factory=RandomTracksConfig)
    """Scenes on seeded random tracks."""
    random_circles: RandomCirclesConfig = field(default_factory=RandomCirclesConfig)
    """Scenes on seeded circles started from their centre."""
    n_fish: int = 1
    """Fish per scene (each one an episode)."""
    motion_mode: str = "kinematic"
    """``kinematic`` (paper's Eq. 1-5) or ``dynamic`` (MuJoCo rigid body)."""
    fpv_width: int = 64
    """FPV image width (pixels)."""
    fpv_height: int = 64
    """FPV image height (pixels)."""
    image_dtype: str = "video"
    """``video`` (h264 mp4, decoded with pyav) or ``image`` (lossless PNG in the parquet files)."""
    vcodec: str = "h264"
    """Video codec: ``h264`` or ``libsvtav1`` work on CPU-only machines (``auto`` does not)."""
    randomization: DomainRandomizationConfig = field(default_factory=DomainRandomizationConfig)
    """Domain randomisation."""
    dart_noise: tuple[float, float, float, float] = (0.15, 0.05, 0.05, 0.15)
    """Std of the Gaussian noise on the *executed* [u, v, w, r]; the dataset stores the expert's clean
    command (DART), so the data covers recovery from small mistakes."""
    unlabelled_fraction: float = 0.0
    """Fraction of scenes recorded without gate labels (``observation.gate_pose_valid`` = 0)."""
    max_steps: int | None = None
    """Cap on the steps of a scene (default: the env's time limit)."""
    policy_path: str | None = None
    """DAgger: a checkpoint (``pretrained_model`` folder) drives the fish it is drawn for (see
    ``dagger_beta``), stepped as ``lerobot-eval`` steps it; every frame still stores the expert's clean
    command for the state the fish is in, so the data covers the states the learner visits."""
    dagger_beta: float = 1.0
    """With ``policy_path``: probability that the policy (not the expert) drives a fish, drawn once per
    fish and scene; the expert drives the others (with DART noise)."""
    seed: int = 0
    """Seed of the whole plan (track seeds, scene seeds, labels, gate sizes)."""
    workers: int = 2
    """Parallel worker processes, each writing finished scenes as small datasets that are merged with
    LeRobot's ``aggregate_datasets``."""
    resume: bool = False
    """Continue an interrupted (or shorter) recording in ``root``: finished scenes are kept. ``root`` and
    ``<root>.parts`` must hold this recipe's own recording (same recipe and seed, scenes of this plan);
    anything else is refused and left as it is."""
    keep_parts: bool = True
    """Keep the per-scene datasets next to ``root`` (``<root>.parts``, or the shard folders after
    ``merge``) so the recording can be resumed or extended later."""
    shard: str = "0/1"
    """``i/N``: record only every N-th scene of the plan, from scene i on (index mod N equal to i), into
    ``<root>.shard-<i>-of-<N>/`` (one machine of N, e.g. a cluster array job) and merge nothing;
    ``merge`` joins the N shards. ``0/1`` records the whole plan into ``root``; N is at most the plan's
    scene count."""
    merge: bool = False
    """Merge the finished shards (``<root>.shard-*-of-<N>/``, or ``merge_from``) into ``root``, byte for
    byte the dataset one machine records with the same flags; records nothing. Every shard must be
    this recipe's and complete, or nothing is written."""
    merge_from: list[str] = field(default_factory=list)
    """With ``merge``: the shard folders to merge, where they are not next to ``root`` (all N of them,
    each once, on the filesystem of ``root``)."""
    push_to_hub: bool = False
    """Upload with ``LeRobotDataset.push_to_hub`` (with a dataset card) after recording."""
    private: bool = False
    """Create the Hub repo as private."""

    def resolved_root(self) -> Path:
        """The dataset root (default under ``outputs/datasets``)."""
        return Path(self.root) if self.root else Path("outputs/datasets") / self.repo_id

    def validate(self) -> None:
        """Raise ValueError, naming the field and its allowed values, before any work starts."""
        unknown = [t for t in self.tracks if t not in TRACKS]
        if unknown:
            raise ValueError(f"unknown track(s) {unknown} in --tracks; choose from {sorted(TRACKS)}")
        counts = {
            "scenes_per_track": self.scenes_per_track,
            "random_tracks.scenes": self.random_tracks.scenes,
            "random_circles.scenes": self.random_circles.scenes,
        }
        for name, value in counts.items():
            if not isinstance(value, int) or value < 0:
                raise ValueError(f"--{name} must be an integer >= 0, got {value!r}")
        for name, direction in (
            ("random_tracks.direction", self.random_tracks.direction),
            ("random_circles.direction", self.random_circles.direction),
        ):
            if direction not in PLAN_DIRECTIONS:
                raise ValueError(f"--{name} must be one of {', '.join(PLAN_DIRECTIONS)}, got {direction!r}")
        if not isinstance(self.random_circles.laps, int) or self.random_circles.laps < 1:
            raise ValueError(
                f"--random_circles.laps must be an integer >= 1, got {self.random_circles.laps!r}"
            )
        if self.n_scenes() == 0:
            raise ValueError(
                "nothing to record: give --tracks with --scenes_per_track >= 1, --random_tracks.scenes >= 1 "
                "or --random_circles.scenes >= 1"
            )
        if not isinstance(self.n_fish, int) or self.n_fish < 1:
            raise ValueError(f"--n_fish must be an integer >= 1, got {self.n_fish!r}")
        if self.motion_mode not in MOTION_MODES:
            raise ValueError(f"--motion_mode must be one of {MOTION_MODES}, got {self.motion_mode!r}")
        if self.image_dtype not in ("video", "image"):
            raise ValueError(f"--image_dtype must be 'video' or 'image', got {self.image_dtype!r}")
        if self.vcodec not in ("h264", "libsvtav1", "hevc"):
            raise ValueError(
                f"--vcodec must be h264, libsvtav1 or hevc (the CPU encoders PyAV ships), got {self.vcodec!r}"
            )
        if not 0.0 <= self.unlabelled_fraction <= 1.0:
            raise ValueError(f"--unlabelled_fraction must be in [0, 1], got {self.unlabelled_fraction!r}")
        if any(not (math.isfinite(s) and s >= 0) for s in self.dart_noise):
            raise ValueError(f"--dart_noise must be 4 finite numbers >= 0, got {self.dart_noise!r}")
        if not isinstance(self.workers, int) or self.workers < 1:
            raise ValueError(f"--workers must be an integer >= 1, got {self.workers!r}")
        if not 0.0 <= self.dagger_beta <= 1.0:
            raise ValueError(f"--dagger_beta must be in [0, 1], got {self.dagger_beta!r}")
        if self.policy_path is not None:
            from fishbot.policies.checkpoint import checkpoint_kind

            checkpoint_kind(Path(self.policy_path))  # a clear error now, not in a worker
        if self.max_steps is not None and self.max_steps < 1:
            raise ValueError(f"--max_steps must be >= 1, got {self.max_steps!r}")
        _, n_shards = parse_shard(self.shard)
        if self.merge and n_shards > 1:
            raise ValueError(
                f"--merge=true merges every shard of the recording; leave out --shard={self.shard}"
            )
        if n_shards > self.n_scenes():  # an empty shard is no work, and the merge counts N shards
            raise ValueError(
                f"--shard={self.shard} splits the plan for {n_shards} machines, but the plan has "
                f"{self.n_scenes()} scenes; give N at most {self.n_scenes()} (one scene per shard)"
            )
        if self.merge_from and not self.merge:
            raise ValueError("--merge_from names shard folders to merge; pass it with --merge=true")
        named: dict[Path, str] = {}
        for folder in self.merge_from:  # one folder twice would be locked against itself
            resolved = Path(folder).resolve()
            if resolved in named:
                spelled = f" (as {named[resolved]} and {folder})" if named[resolved] != folder else ""
                raise ValueError(
                    f"--merge_from names the shard folder {resolved} twice{spelled}; name each shard once"
                )
            named[resolved] = folder
        if n_shards > 1 and self.push_to_hub:
            raise ValueError(
                "--push_to_hub uploads the merged dataset: pass it with --merge=true, not with --shard"
            )
        if "/" not in self.repo_id:
            raise ValueError(f"--repo_id must look like '<user>/<name>', got {self.repo_id!r}")
        root = self.resolved_root()
        if root.exists() and not self.resume and self.merge:
            raise ValueError(
                f"--root {root} already exists (merged before, or by a merge that was stopped); pass "
                "--resume=true to merge the shards into it again, or choose another --root"
            )
        if root.exists() and not self.resume and n_shards == 1:  # a shard does not write root
            raise ValueError(
                f"--root {root} already exists; pass --resume=true to continue that recording, "
                "or choose another --root"
            )
        parent = root.parent
        while not parent.exists():
            parent = parent.parent
        try:  # a real write probe: permission bits say nothing for root or on special filesystems
            if not parent.is_dir():
                raise NotADirectoryError(f"{parent} is a file")
            fd, probe = tempfile.mkstemp(dir=parent)
            os.close(fd)
            os.unlink(probe)
        except OSError as e:
            raise ValueError(f"--root {root} is not writable ({e}); choose a writable folder") from None

    def n_scenes(self) -> int:
        """Total scenes in the plan."""
        return (
            len(self.tracks) * self.scenes_per_track + self.random_tracks.scenes + self.random_circles.scenes
        )
