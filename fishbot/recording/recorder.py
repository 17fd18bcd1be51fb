"""Record the privileged expert as a LeRobot v3 dataset, in parallel, resumably.

Layout on disk, for ``root = outputs/datasets/fishbot/x``:

* ``<root>.parts/scene-00000/`` … one small, finalised LeRobot dataset per finished scene (its fish are
  its episodes) with a ``scene.json`` describing how to reproduce it. A scene is written under
  ``scene-XXXXX.tmp`` and renamed only once complete, so a killed recording (SIGINT or SIGKILL) never
  leaves a half-written scene behind, and every finished scene stays readable on its own.
* ``<root>/`` … the merged dataset (LeRobot's ``aggregate_datasets`` over the parts, in plan order),
  with ``meta/fishbot.json`` (the recipe and, per episode, its track spec, seeds, fish index,
  randomisation values, label flag and expert version) and a dataset card ``README.md``.

Workers (``--workers``, default 2: both cores) each record whole scenes; the merged result does not
depend on the number of workers, and every file of it is byte-identical between two runs of a recipe.

Across machines (``--shard=i/N``): each of N recorders records the plan's scenes with ``index % N == i``
into ``<root>.shard-<i>-of-<N>/`` (laid out as ``<root>.parts``, its marker naming the shard, its own
lock, resumable) and merges nothing; ``--merge=true`` then checks that the N shards are this recipe's
and complete, every scene exactly once, and merges them in plan order into the ``<root>`` one machine
records, byte for byte (the stored recipe leaves out the sharding fields).

Nothing lost: the recorder only deletes or replaces what it wrote itself. ``<root>.parts/recording.json``
names the recipe and plan the parts belong to; ``--resume`` first proves that ``<root>`` and
``<root>.parts`` hold this recipe's own recording (or nothing) and otherwise refuses with one sentence,
touching nothing. A lock (``<root>.lock``, ``flock``) keeps a second recorder out of a root in use, and
the workers die with the recorder, so a killed recording stops writing at once.
"""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import fcntl
import hashlib
import json
import logging
import multiprocessing as mp
import os
import re
import shutil
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from fishbot import __version__, schema
from fishbot.checks import parse_shard
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.envs.school import SchoolConfig
from fishbot.expert.gate_expert import EXPERT_VERSION
from fishbot.logs import quiet_third_party_logs
from fishbot.policies.checkpoint import checkpoint_fingerprint
from fishbot.recording import FISHBOT_META
from fishbot.recording.configuration import RecordConfig
from fishbot.recording.lerobot_speedups import fast_episode_writes
from fishbot.recording.plan import Scene, make_plan
from fishbot.rollout import Actor, ExpertActor, MixedActor, Step, load_policy_actor, rollout

logger = logging.getLogger(__name__)
SCENE_META = "scene.json"
RECORDING_META = "recording.json"
"""In ``<root>.parts``: the recipe identity and the plan's scene hashes the parts were recorded for."""
MERGING = "merging.tmp"
"""In ``<root>.parts``: where the merge stages the dataset before it replaces ``<root>``."""
REPLACED = "replaced.tmp"
"""In ``<root>.parts``: the previous ``<root>`` while the merged one takes its place."""
_PART_ENTRY = re.compile(rf"scene-\d{{5}}(\.tmp)?|{re.escape(RECORDING_META)}(\.tmp)?|{MERGING}|{REPLACED}")
"""Every name the recorder writes in ``<root>.parts``; any other entry is not ours."""
_ROOT_ENTRIES = frozenset({"README.md", "meta", "data", "videos", "images", ".cache"})
"""Every top-level name of a merged recording (LeRobot's folders, the card, the Hub client's cache)."""
SHARD_FIELDS = ("shard", "merge", "merge_from")
"""RecordConfig fields that say how the work was split across machines; left out of the stored recipe,
so the merge of N shards stores the recipe one machine stores (and writes the same bytes)."""
RUN_ONLY_FIELDS = (
    *("root", "recipe", "resume", "workers", "keep_parts", "push_to_hub", "private"),
    *SHARD_FIELDS,
)
"""RecordConfig fields that say how or where to record, not what: a resume may change them."""
LOCK_TEXT = b"fishbot-record: a recording of this root is in progress (safe to delete when none runs)\n"
"""Content of a lock file the recorder made; it removes only lock files that hold exactly this."""


def parts_dir(root: Path) -> Path:
    """Folder of the per-scene part datasets of ``root``."""
    return root.with_name(root.name + ".parts")


def shard_dir(root: Path, index: int, count: int) -> Path:
    """Folder of the part datasets shard ``index`` of ``count`` records (laid out as ``<root>.parts``)."""
    return root.with_name(f"{root.name}.shard-{index}-of-{count}")


def lock_path(root: Path) -> Path:
    """The lock file of ``root`` (a sibling, so it exists before ``root`` and its parts do)."""
    return root.with_name(root.name + ".lock")


@contextlib.contextmanager
def root_lock(root: Path, what: str | None = None) -> Iterator[None]:
    """Hold ``<root>.lock`` (``flock``) for the block; refuse if another recorder holds it.

    The file is removed on exit only while still held and only if it is the recorder's own (it holds
    ``LOCK_TEXT``); a user's file of that name is locked but never changed. A recorder that opened the
    file just before its holder removed it checks, once locked, that it holds the file now at that path.

    ``what`` names the locked folder in the refusal (default: ``--root <root>``).

    Raises:
        ValueError: another process holds the lock.
    """
    path = lock_path(root)
    what = what or f"--root {root}"
    while True:
        try:
            fd, created = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644), True
        except FileExistsError:
            try:
                fd, created = os.open(path, os.O_RDONLY), False
            except FileNotFoundError:  # its holder just removed it: make it anew
                continue
            except OSError as e:
                raise ValueError(
                    f"cannot open the lock file {path} of {what} ({e.strerror}); "
                    "make it readable or choose another --root"
                ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ValueError(
                f"{what} is being recorded by another fishbot-record right now (it holds {path}); "
                "wait for it to finish or choose another --root"
            ) from None
        if _same_file(fd, path):
            break
        os.close(fd)  # we locked a file its holder had removed: try again with the one at the path
    try:
        if created:
            os.write(fd, LOCK_TEXT)
        yield
    finally:
        try:
            with open(path, "rb") as f:
                ours = f.read(len(LOCK_TEXT) + 1) == LOCK_TEXT
            if ours and _same_file(fd, path):
                path.unlink()  # while still held: whoever locks it next sees it gone and retries
        except OSError:
            pass
        os.close(fd)


def _same_file(fd: int, path: Path) -> bool:
    try:
        a, b = os.fstat(fd), os.stat(path)
    except FileNotFoundError:
        return False
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def _jsonable(x: Any) -> Any:
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return _jsonable(asdict(x))
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


def scene_identity(scene: Scene, config: RecordConfig | None = None) -> dict:
    """What must match for a finished part to count as this plan's scene (resume safety)."""
    identity = {
        "track": _jsonable(scene.track),
        "seed": scene.seed,
        "expert_seed": scene.expert_seed,
        "labelled": scene.labelled,
    }
    if config is not None and config.policy_path is not None:
        identity["dagger"] = {
            "policy": checkpoint_fingerprint(config.policy_path),
            "beta": config.dagger_beta,
        }
    return identity


def make_actor(config: RecordConfig, scene: Scene, env: FishSchoolVectorEnv) -> Actor:
    """The expert with DART noise, or, with ``policy_path``, the DAgger mix of a checkpoint and it."""
    expert = ExpertActor.for_env(
        env, noise_std=config.dart_noise, rng=np.random.default_rng(scene.expert_seed)
    )
    if config.policy_path is None:
        return expert
    import torch

    torch.set_num_threads(1)  # one worker per core
    policy = load_policy_actor(
        config.policy_path, fpv_width=config.fpv_width, fpv_height=config.fpv_height, device="cpu"
    )
    return MixedActor(
        expert,
        policy,
        beta=config.dagger_beta,
        per="episode",
        rng=np.random.default_rng([scene.expert_seed, 1]),
    )


def scene_config(config: RecordConfig, scene: Scene) -> SchoolConfig:
    """The env options of one scene of a recording (the expert's label is always observed)."""
    return SchoolConfig(
        n_fish=config.n_fish,
        task=scene.track,
        motion_mode=config.motion_mode,
        fpv_width=config.fpv_width,
        fpv_height=config.fpv_height,
        observe_gate_pose=True,
        randomize=config.randomization.enable,
        randomization=config.randomization.ranges,
        max_episode_steps=config.max_steps,
    )


def rollout_scene(config: RecordConfig, scene: Scene) -> tuple[list[list[dict]], dict]:
    """Run the expert (or the DAgger mix) on one scene; returns per-fish frame lists and scene metadata.

    The executed action is the expert's command plus DART noise, or the policy's where it drives; the
    frame always stores the expert's clean command.
    """
    env = FishSchoolVectorEnv(config=scene_config(config, scene))
    actor = make_actor(config, scene, env)
    n = config.n_fish
    frames: list[list[dict]] = [[] for _ in range(n)]
    valid = np.array([1.0 if scene.labelled else 0.0], dtype=np.float32)
    no_label = np.zeros(len(schema.GATE_POSE_NAMES), dtype=np.float32)

    def keep_frames(step: Step) -> None:
        # A frame pairs the observation the expert acted on with its clean command (the label).
        obs = step.obs
        images, state = obs[schema.ENV_KEY_PIXELS][schema.ENV_CAMERA], obs[schema.ENV_KEY_STATE]
        gate_pose = obs[schema.ENV_KEY_GATE_POSE]
        ended = step.terminated | step.truncated
        label = step.command.label
        assert label is not None  # an ExpertActor always labels
        for i in np.flatnonzero(step.active):
            frames[i].append(
                {
                    schema.KEY_IMAGE: images[i],
                    schema.KEY_STATE: state[i],
                    schema.KEY_GATE_POSE: gate_pose[i] if scene.labelled else no_label,
                    schema.KEY_GATE_POSE_VALID: valid,
                    schema.KEY_ACTION: label[i],
                    schema.KEY_REWARD: np.array([step.reward[i]], dtype=np.float32),
                    schema.KEY_DONE: np.array([ended[i]]),
                }
            )

    episode = rollout(env, actor, seed=scene.seed, on_step=keep_frames)
    randomization = episode.reset_info.get("randomization", {})
    info = episode.final_info
    fish = [
        {
            "fish": i,
            "frames": len(frames[i]),
            "gates_passed": int(info["gates_passed"][i]),
            "n_gates": int(info["n_gates"][i]),
            "collisions": int(info["collisions"][i]),
            "success": bool(info["is_success"][i]),
            "termination": str(info["termination"][i]),
            **(
                {"policy_drove": bool(actor.policy_acts[i])}
                if isinstance(actor, MixedActor) and actor.policy_acts is not None
                else {}
            ),
        }
        for i in range(n)
    ]
    meta = {
        "scene": scene.index,
        **scene_identity(scene, config),
        "task": env.task_description,
        "n_fish": n,
        "motion_mode": config.motion_mode,
        "fpv": [config.fpv_height, config.fpv_width],
        "fps": env.metadata["render_fps"],
        "randomization": _jsonable(randomization),
        "dart_noise": list(config.dart_noise),
        "expert_version": EXPERT_VERSION,
        "fishbot_version": __version__,
        "fish": fish,
    }
    env.close()
    return frames, meta


def record_scene(config: RecordConfig, scene: Scene, parts: Path, fast_writer: bool = True) -> dict:
    """Record ``scene`` into ``parts/<scene.name>`` (atomically) unless it is already there.

    ``fast_writer=False`` writes it with LeRobot's plain writer instead (PNG frames written and read
    back, no speed-ups): the same bytes, slower; for comparisons.
    """
    from lerobot.configs.video import RGBEncoderConfig
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    final = parts / scene.name
    if (final / SCENE_META).exists():
        return json.loads((final / SCENE_META).read_text())
    tmp = parts / f"{scene.name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    frames, meta = rollout_scene(config, scene)
    video = config.image_dtype == "video"
    ds = LeRobotDataset.create(
        config.repo_id,
        fps=meta["fps"],
        features=schema.dataset_features(config.fpv_height, config.fpv_width, config.image_dtype),
        root=tmp,
        use_videos=video,
        rgb_encoder=RGBEncoderConfig(vcodec=config.vcodec) if video else None,
        # Frames go straight to the encoder (no PNG written and read back). The queue holds a whole
        # episode, so no frame is ever dropped when the encoder falls behind (LeRobot drops on a full
        # queue); the frames are in memory already.
        streaming_encoding=video and fast_writer,
        encoder_queue_maxsize=max(map(len, frames), default=0) + 1,
        encoder_threads=1,
    )
    with fast_episode_writes(ds) if fast_writer else contextlib.nullcontext():
        for fish_frames in frames:
            for frame in fish_frames:
                ds.add_frame({**frame, "task": meta["task"]})
            ds.save_episode()
    ds.finalize()
    expected = sum(len(f) for f in frames)
    written = {"table": ds.meta.total_frames} | ({"video": _video_frames(tmp)} if video else {})
    if any(n != expected for n in written.values()):
        raise RuntimeError(f"{scene.name}: wrote {written} frames, expected {expected}")
    canonical_stats(tmp)
    (tmp / SCENE_META).write_text(json.dumps(meta, indent=1))
    if _PARENT_PID is not None and os.getppid() != _PARENT_PID:
        os._exit(1)  # the recorder died: an orphan must not add scenes (the .tmp is cleared on resume)
    tmp.rename(final)
    return meta


def _video_frames(root: Path) -> int:
    """Frames in the videos of the dataset at ``root`` (from the mp4 headers)."""
    import av

    total = 0
    for path in sorted((root / "videos").rglob("*.mp4")):
        with av.open(str(path)) as container:
            total += container.streams.video[0].frames
    return total


def _import_lerobot_writers() -> None:
    import lerobot.datasets.aggregate
    import lerobot.datasets.lerobot_dataset  # noqa: F401


_PARENT_PID: int | None = None
"""In a pool worker: the recorder's pid (None in the recorder itself)."""

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _die_with_parent(parent_pid: int) -> None:
    """Have the kernel SIGKILL this worker when the recorder dies (Linux), so no orphan writes on."""
    global _PARENT_PID
    _PARENT_PID = parent_pid
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            logger.warning("prctl(PR_SET_PDEATHSIG) failed: errno %d", ctypes.get_errno())
    if os.getppid() != parent_pid:  # the recorder died before the signal was armed
        os._exit(1)


def _init_worker(parent_pid: int) -> None:
    _die_with_parent(parent_pid)
    quiet_third_party_logs()
    _import_lerobot_writers()


def _worker(args: tuple[RecordConfig, Scene, Path]) -> dict:
    return record_scene(*args)


@dataclasses.dataclass
class RecordResult:
    """What a recording produced."""

    root: Path
    episodes: int
    frames: int
    seconds: float
    complete: bool
    shard: tuple[int, int] | None = None
    """``(i, N)`` for a shard's recording, which is not merged: its scenes are in ``parts``."""
    parts: Path | None = None
    """The shard's folder (a shard's recording only)."""
    merged: int = 0
    """How many shards a ``merge`` joined into ``root`` (0: recorded on this machine)."""


def recipe_identity(recipe: dict[str, Any]) -> dict[str, Any]:
    """What a recording's scenes depend on, from its recipe (a RecordConfig as JSON).

    Leaves out the run-only fields and the plan's extent (``tracks``, ``scenes_per_track``,
    ``random_tracks.scenes``): a resume may extend a recording, and the plan check compares the scenes.
    """
    identity = {k: v for k, v in recipe.items() if k not in RUN_ONLY_FIELDS}
    identity.pop("tracks", None)
    identity.pop("scenes_per_track", None)
    if isinstance(identity.get("random_tracks"), dict):
        identity["random_tracks"] = {k: v for k, v in identity["random_tracks"].items() if k != "scenes"}
    return identity


def _hash(x: Any) -> str:
    return hashlib.sha256(json.dumps(x, sort_keys=True).encode()).hexdigest()[:16]


def plan_hashes(plan: list[Scene]) -> dict[str, str]:
    """Per scene folder name, a hash of what the scene is (track, seeds, labels)."""
    return {s.name: _hash(scene_identity(s)) for s in plan}


def _differences(stored: Any, wanted: Any, prefix: str = "") -> list[str]:
    """The dotted names of the fields where ``stored`` and ``wanted`` differ."""
    if isinstance(stored, dict) and isinstance(wanted, dict):
        keys = sorted(set(stored) | set(wanted))
        return [d for k in keys for d in _differences(stored.get(k), wanted.get(k), f"{prefix}{k}.")]
    return [] if stored == wanted else [prefix.rstrip(".") or "recipe"]


def _refuse_other_recipe(where: Path, differences: list[str]) -> None:
    if differences:
        raise ValueError(
            f"{where} was recorded with another recipe ({', '.join(differences[:4])} "
            f"{'differs' if len(differences) == 1 else 'differ'}); "
            "resume with the recipe and flags of the original recording, or choose another --root"
        )


def _read_json(path: Path, what: str) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ValueError(
            f"{path} is not a readable {what} ({type(e).__name__}); the recorder only resumes its own "
            "recordings: move the folder away or choose another --root"
        ) from None


def check_root(config: RecordConfig, plan: list[Scene], root: Path) -> None:
    """Refuse a ``root`` that holds anything but an (empty folder or a) recording of this recipe and plan.

    A resume replaces ``root`` with the new merge, so it must be the recorder's own: a fishbot recording
    (``meta/fishbot.json``) with only a recording's top-level entries, made with this recipe, whose
    scenes are all scenes of this plan.

    Raises:
        ValueError: ``root`` is not this recipe's recording.
    """
    if not root.exists() and not root.is_symlink():
        return
    if root.is_symlink() or not root.is_dir():
        raise ValueError(f"--root {root} is not a folder (a file or a link); choose another --root")
    entries = sorted(p.name for p in root.iterdir())
    if not entries:
        return  # an empty folder: nothing to lose
    if not (root / FISHBOT_META).is_file():
        raise ValueError(
            f"--root {root} is not a fishbot recording (it holds {', '.join(entries[:3])} and no "
            f"{FISHBOT_META}) and --resume would replace it; choose another --root"
        )
    foreign = [e for e in entries if e not in _ROOT_ENTRIES]
    if foreign:
        raise ValueError(
            f"--root {root} holds files a recording does not write ({', '.join(foreign[:3])}) that "
            "--resume would delete; move them out of it or choose another --root"
        )
    stored = _read_json(root / FISHBOT_META, "recording's metadata")
    recipe = stored.get("recipe") if isinstance(stored, dict) else None
    if not isinstance(recipe, dict) or not isinstance(stored.get("episodes"), list):
        raise ValueError(f"{root / FISHBOT_META} holds no recipe and episodes; choose another --root")
    _refuse_other_recipe(root, _differences(recipe_identity(recipe), recipe_identity(_jsonable(config))))
    for episode in stored["episodes"]:
        index = episode.get("scene") if isinstance(episode, dict) else None
        if not isinstance(index, int) or not 0 <= index < len(plan):
            raise ValueError(
                f"--root {root} holds scene {index!r}, which this plan of {len(plan)} scenes does not "
                "have; resume with the original recipe's scene counts, or choose another --root"
            )
        identity = scene_identity(plan[index])
        _refuse_other_recipe(root, _differences({k: episode.get(k) for k in identity}, identity))


def check_resume(config: RecordConfig, plan: list[Scene], parts: Path) -> None:
    """Refuse parts that are not this recipe's: unknown entries, another recipe, scenes of another plan.

    Raises:
        ValueError: ``parts`` exists without ``resume``, or is not this recipe's recording's parts.
    """
    if not parts.exists() and not parts.is_symlink():
        return
    if not config.resume:
        raise ValueError(f"{parts} holds an earlier recording's scenes; pass --resume=true to continue it")
    if parts.is_symlink() or not parts.is_dir():
        raise ValueError(f"{parts} is not a folder (a file or a link); move it away or choose another --root")
    names = sorted(p.name for p in parts.iterdir())
    foreign = [n for n in names if not _PART_ENTRY.fullmatch(n)]
    scenes = [n for n in names if re.fullmatch(r"scene-\d{5}", n)]
    foreign += [n for n in scenes if not (parts / n / SCENE_META).is_file()]  # a finished scene has one
    if foreign:
        raise ValueError(
            f"{parts} holds files a recording does not write ({', '.join(foreign[:3])}); move them out of "
            "it or choose another --root"
        )
    marker = parts / RECORDING_META
    if marker.exists():  # parts written before the marker existed have only the per-scene checks
        stored = _read_json(marker, "recording marker")
        if not isinstance(stored, dict) or not isinstance(stored.get("scenes"), dict):
            raise ValueError(
                f"{marker} is not a recording marker; move {parts} away or choose another --root"
            )
        _refuse_other_recipe(parts, _differences(stored.get("recipe"), recipe_identity(_jsonable(config))))
        wanted = plan_hashes(plan)
        other = [n for n, h in stored["scenes"].items() if n in wanted and wanted[n] != h]
        _refuse_other_recipe(parts, [f"the plan's {n}" for n in other])
    same = {"n_fish": config.n_fish, "motion_mode": config.motion_mode}
    same |= {"fpv": [config.fpv_height, config.fpv_width], "dart_noise": list(config.dart_noise)}
    dagger = scene_identity(plan[0], config).get("dagger") if plan else None  # hashes the checkpoint once
    for scene in plan:
        meta_path = parts / scene.name / SCENE_META
        if meta_path.exists():
            stored = _read_json(meta_path, "scene description")
            identity = scene_identity(scene) | ({"dagger": dagger} if dagger is not None else {})
            if {k: stored.get(k) for k in identity} != identity or ("dagger" in stored) != (
                "dagger" in identity
            ):
                raise ValueError(
                    f"{parts / scene.name} was recorded with another recipe (track, seed, labels or DAgger "
                    "policy differ); "
                    "resume with the recipe and flags of the original recording, or choose another --root"
                )
            _refuse_other_recipe(parts / scene.name, _differences({k: stored.get(k) for k in same}, same))
    extra = set(scenes) - {s.name for s in plan}
    if extra:
        raise ValueError(f"{parts} holds scenes {sorted(extra)[:3]}... that this plan does not have")


def write_marker(
    config: RecordConfig, plan: list[Scene], parts: Path, shard: tuple[int, int] | None = None
) -> None:
    """Write ``<parts>/recording.json`` (atomically): whose parts these are, for a later ``--resume``.

    A shard's marker also names the shard (``"shard": "i/N"``), for the merge.
    """
    marker: dict[str, Any] = {
        "recorder": "fishbot-record",
        "recipe": recipe_identity(_jsonable(config)),
        "recipe_hash": _hash(recipe_identity(_jsonable(config))),
        "scenes": plan_hashes(plan),
    }
    if shard is not None:
        marker["shard"] = f"{shard[0]}/{shard[1]}"
    tmp = parts / (RECORDING_META + ".tmp")
    tmp.write_text(json.dumps(marker, indent=1, sort_keys=True))
    tmp.replace(parts / RECORDING_META)


def record(config: RecordConfig) -> RecordResult:
    """Record ``config`` (validated first, before any work) into its root; see the module docstring."""
    config.validate()
    root = config.resolved_root()
    plan = make_plan(config)
    if config.merge:
        return merge_shards(config, plan, root)
    root.parent.mkdir(parents=True, exist_ok=True)  # for the lock file
    index, count = parse_shard(config.shard)
    if count > 1:
        folder = shard_dir(root, index, count)
        with root_lock(folder, f"shard {index}/{count} of --root {root}"):
            return _record_locked(config, shard_plan(plan, index, count), root, (index, count))
    # Held until the merge is in place: the checks below stay true while this recorder works.
    with root_lock(root):
        return _record_locked(config, plan, root)


def shard_plan(plan: list[Scene], index: int, count: int) -> list[Scene]:
    """The scenes shard ``index`` of ``count`` records: every ``count``-th of the plan from ``index``."""
    return [s for s in plan if s.index % count == index]


def _record_locked(
    config: RecordConfig, plan: list[Scene], root: Path, shard: tuple[int, int] | None = None
) -> RecordResult:
    parts = parts_dir(root) if shard is None else shard_dir(root, *shard)
    # Before anything is written: both folders must be this recipe's recording (or absent).
    check_resume(config, plan, parts)
    if shard is None:  # a shard never writes root: the merge checks it
        check_root(config, plan, root)
    parts.mkdir(exist_ok=True)
    for stale in list(parts.iterdir()):  # what a killed run left half-written (our names: checked above)
        if stale.name.endswith(".tmp"):
            _remove(stale)
    write_marker(config, plan, parts, shard)
    t0 = time.perf_counter()
    metas: dict[int, dict] = {}
    todo = [s for s in plan if not (parts / s.name / SCENE_META).exists()]
    for s in plan:
        if s not in todo:
            metas[s.index] = json.loads((parts / s.name / SCENE_META).read_text())
    desc = f"recording {config.repo_id}" + (f" shard {shard[0]}/{shard[1]}" if shard else "")
    bar = tqdm(total=len(plan), initial=len(plan) - len(todo), desc=desc, unit="scene")
    interrupted = False
    try:
        if config.workers == 1 or len(todo) <= 1:
            for scene in todo:
                metas[scene.index] = record_scene(config, scene, parts)
                bar.update()
        else:
            # While the workers record, this process imports the merge's LeRobot modules (seconds).
            warm = threading.Thread(target=_import_lerobot_writers, daemon=True)
            warm.start()
            ctx = mp.get_context("spawn")  # fresh interpreters: no inherited GL context
            args = [(config, s, parts) for s in todo]
            n = min(config.workers, len(todo))
            with ctx.Pool(n, initializer=_init_worker, initargs=(os.getpid(),)) as pool:
                for meta in pool.imap_unordered(_worker, args):
                    metas[meta["scene"]] = meta
                    bar.update()
            warm.join()
    except KeyboardInterrupt:
        interrupted = True
        logger.warning("interrupted: merging the %d finished scenes", len(metas))
    finally:
        bar.close()
    done = [s for s in plan if s.index in metas]
    if interrupted and not done:
        raise KeyboardInterrupt("interrupted before the first scene finished; nothing was written")
    if shard is not None:  # the scenes stay in the shard's folder until --merge=true joins all shards
        episodes = sum(m["n_fish"] for m in metas.values())
        frames = sum(f["frames"] for m in metas.values() for f in m["fish"])
        seconds = time.perf_counter() - t0
        result = RecordResult(root, episodes, frames, seconds, not interrupted, shard=shard, parts=parts)
        if interrupted:
            raise RecordingInterrupted(result)
        return result
    frames = merge(config, done, [metas[s.index] for s in done], root, complete=not interrupted)
    if not config.keep_parts and not interrupted:
        remove_parts(parts)
    episodes = sum(m["n_fish"] for m in metas.values())
    result = RecordResult(root, episodes, frames, time.perf_counter() - t0, complete=not interrupted)
    if interrupted:
        raise RecordingInterrupted(result)
    return result


def remove_parts(parts: Path) -> None:
    """Delete the recorder's own entries of ``parts``, then the folder if nothing else is in it."""
    for entry in list(parts.iterdir()):
        if _PART_ENTRY.fullmatch(entry.name):
            _remove(entry)
    try:
        parts.rmdir()
    except OSError:  # something appeared in it while recording: not ours to delete
        logger.warning("kept %s: it holds files the recorder did not write", parts)


def _remove(path: Path) -> None:
    """Delete a file, a link (not what it points to) or a folder tree."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


class RecordingInterrupted(KeyboardInterrupt):
    """Raised after an interrupted recording has merged its finished scenes."""

    def __init__(self, result: RecordResult):
        super().__init__(f"interrupted after {result.episodes} episodes")
        self.result = result


def stored_recipe(config: RecordConfig) -> dict[str, Any]:
    """The recipe a recording stores in ``meta/fishbot.json`` and its card.

    ``config`` as JSON, without the fields that say how the work was split across machines.
    """
    return {k: v for k, v in _jsonable(config).items() if k not in SHARD_FIELDS}


def merge(
    config: RecordConfig,
    scenes: list[Scene],
    metas: list[dict],
    root: Path,
    complete: bool,
    sources: list[Path] | None = None,
    staging: Path | None = None,
) -> int:
    """Aggregate the scene parts into ``root``; returns the frame count.

    The parts are ``<root>.parts/<scene>`` unless ``sources`` names each scene's folder. The merge is
    staged in ``staging`` (default ``<root>.parts``, a folder of the recorder's own on the filesystem of
    ``root``) and renamed into place; an earlier ``root`` (checked to be this recipe's recording) is
    moved aside first and deleted only once the new one is in place.
    """
    from lerobot.datasets.aggregate import aggregate_datasets

    parts = parts_dir(root) if staging is None else staging
    tmp = parts / MERGING  # staged in our own folder: a sibling of root might be the user's
    shutil.rmtree(tmp, ignore_errors=True)
    aggregate_datasets(
        repo_ids=[config.repo_id] * len(scenes),
        aggr_repo_id=config.repo_id,
        roots=[parts / s.name for s in scenes] if sources is None else sources,
        aggr_root=tmp,
        # LeRobot appends each part to one growing parquet file by reading it back and rewriting it;
        # with PNG frames in the table that re-encodes every earlier frame per part (quadratic).
        # One file per scene keeps the merge linear; video tables are small, so they stay packed.
        concatenate_data=config.image_dtype != "image",
    )
    _labelled_gate_pose_stats(tmp)
    canonical_stats(tmp)
    episodes: list[dict[str, Any]] = []
    for meta in metas:
        for fish in meta["fish"]:
            episodes.append(
                {
                    "episode_index": len(episodes),
                    **{k: meta[k] for k in ("scene", "track", "seed", "expert_seed", "labelled", "task")},
                    **{k: meta[k] for k in ("motion_mode", "n_fish", "randomization", "dart_noise")},
                    **{k: meta[k] for k in ("expert_version", "fishbot_version")},
                    **fish,
                }
            )
    fishbot_meta = {"complete": complete, "recipe": stored_recipe(config), "episodes": episodes}
    (tmp / FISHBOT_META).write_text(json.dumps(fishbot_meta, indent=1))
    check_root(config, make_plan(config), root)  # still ours (hours may have passed since the start)
    replaced = parts / REPLACED
    shutil.rmtree(replaced, ignore_errors=True)
    if root.exists():  # moved aside, not deleted, until the new merge is in its place
        root.rename(replaced)
    tmp.rename(root)
    shutil.rmtree(replaced, ignore_errors=True)
    from fishbot.recording.card import write_card

    write_card(root)
    return sum(e["frames"] for e in episodes)


def find_shards(config: RecordConfig, root: Path) -> list[Path]:
    """The shard folders a ``merge`` joins: ``merge_from``, or every ``<root>.shard-<i>-of-<N>`` folder.

    Raises:
        ValueError: there are none.
    """
    if config.merge_from:
        return [Path(f) for f in config.merge_from]
    pattern = re.compile(rf"{re.escape(root.name)}\.shard-\d+-of-\d+")
    parent = root.parent
    entries = parent.iterdir() if parent.is_dir() else iter(())
    found = sorted(p for p in entries if pattern.fullmatch(p.name) and p.is_dir())
    if not found:
        raise ValueError(
            f"--merge=true found no shard folders {root.name}.shard-<i>-of-<N> in {parent}; record the "
            "shards first (the same flags with --shard=i/N), or name their folders with --merge_from"
        )
    return found


def _shard_marker(folder: Path) -> tuple[int, int, dict[str, Any]]:
    """``(i, N, marker)`` of a shard folder, from its ``recording.json``."""
    marker_path = folder / RECORDING_META
    if folder.is_symlink() or not folder.is_dir() or not marker_path.is_file():
        raise ValueError(
            f"{folder} is not a shard of fishbot-record (no folder with a {RECORDING_META}); record it "
            "with --shard=i/N, or leave it out of --merge_from"
        )
    marker = _read_json(marker_path, "shard marker")
    shard = marker.get("shard") if isinstance(marker, dict) else None
    if not isinstance(shard, str) or not isinstance(marker.get("scenes"), dict):
        raise ValueError(
            f"{folder} is not a shard folder (its {RECORDING_META} names no shard); merge only folders "
            "recorded with --shard=i/N"
        )
    index, count = parse_shard(shard)
    return index, count, marker


def check_shards(
    config: RecordConfig, plan: list[Scene], root: Path, folders: list[Path]
) -> list[tuple[Scene, dict, Path]]:
    """Prove that ``folders`` are the N complete shards of this recipe's plan, each scene exactly once.

    Each shard must be this recipe's (its marker's recipe identity and scene hashes, and the checks of a
    resume: no foreign files, every scene this plan's), all shards ``0..N-1`` of one N must be there
    once, and each must hold all its scenes finished.

    Returns:
        Per plan scene, in plan order: the scene, its ``scene.json`` and its part folder.

    Raises:
        ValueError: a shard is missing, unfinished, duplicated or not this recipe's (one sentence).
    """
    wanted, hashes = recipe_identity(_jsonable(config)), plan_hashes(plan)
    shards: dict[tuple[int, int], Path] = {}
    for folder in folders:
        index, count, marker = _shard_marker(folder)
        if not config.merge_from and folder != shard_dir(root, index, count):
            raise ValueError(
                f"{folder} holds shard {index}/{count} by its {RECORDING_META}, not the shard its name "
                f"says; rename it to {shard_dir(root, index, count).name} or move it away"
            )
        differences = _differences(marker.get("recipe"), wanted)
        differences += [f"the plan's {n}" for n, h in marker["scenes"].items() if hashes.get(n, h) != h]
        if differences:
            raise ValueError(
                f"{folder} (shard {index}/{count}) was recorded with another recipe "
                f"({', '.join(differences[:4])} {'differs' if len(differences) == 1 else 'differ'}); "
                "merge with the recipe and flags the shards were recorded with, or record that shard again"
            )
        if (index, count) in shards:
            raise ValueError(
                f"shard {index}/{count} is given twice ({shards[index, count]} and {folder}); "
                "merge each shard once"
            )
        shards[index, count] = folder
    counts = {n for _, n in shards}
    if len(counts) > 1:
        raise ValueError(
            f"the shard folders split the plan for {' and '.join(map(str, sorted(counts)))} machines; "
            "merge one set: move the others away or name the folders to merge with --merge_from"
        )
    (count,) = counts
    missing = [i for i in range(count) if (i, count) not in shards]
    if missing:
        raise ValueError(
            f"shard {missing[0]}/{count} is missing ({len(missing)} of {count} shards are), so scenes of "
            f"the plan would be lost; record it with the same flags and --shard={missing[0]}/{count} "
            f"(into {shard_dir(root, missing[0], count)}), then merge again"
        )
    resume = dataclasses.replace(config, resume=True)
    sources: list[tuple[Scene, dict, Path]] = []
    for index in range(count):
        folder, scenes = shards[index, count], shard_plan(plan, index, count)
        check_resume(resume, scenes, folder)  # foreign files, scenes of another plan or recipe
        unfinished = [s.name for s in scenes if not (folder / s.name / SCENE_META).is_file()]
        if unfinished:
            raise ValueError(
                f"shard {index}/{count} ({folder}) has {len(unfinished)} of its {len(scenes)} scenes "
                f"unfinished ({', '.join(unfinished[:3])}); rerun it with the same flags and "
                f"--shard={index}/{count} --resume=true, then merge again"
            )
        for scene in scenes:
            sources.append((scene, json.loads((folder / scene.name / SCENE_META).read_text()), folder))
    sources.sort(key=lambda x: x[0].index)
    if [s.index for s, _, _ in sources] != [s.index for s in plan]:  # each scene in exactly one shard
        raise ValueError(f"the shards of {root} do not cover this plan's scenes once each; record them again")
    staging, parent = shards[0, count], root.parent
    while not parent.exists():
        parent = parent.parent
    if os.stat(staging).st_dev != os.stat(parent).st_dev:
        raise ValueError(
            f"shard 0/{count} ({staging}), where the merge is staged, is on another filesystem than "
            f"--root {root}; move it next to the root"
        )
    return [(s, meta, folder / s.name) for s, meta, folder in sources]


def merge_shards(config: RecordConfig, plan: list[Scene], root: Path) -> RecordResult:
    """``--merge=true``: join the N shards of this recipe into ``root``, as one machine records it.

    Everything is checked before anything is written (:func:`check_shards`, :func:`check_root`); the
    merge is staged in shard 0's folder. With ``keep_parts=false`` the shard folders are removed after.

    Raises:
        ValueError: the shards or ``root`` are not this recipe's complete recording (one sentence).
    """
    folders = find_shards(config, root)
    if not root.parent.exists():  # shards named with --merge_from: refuse before making a folder
        check_shards(config, plan, root, folders)
        root.parent.mkdir(parents=True)
    with contextlib.ExitStack() as stack:
        stack.enter_context(root_lock(root))
        for folder in folders:  # no shard may still be recording while it is merged
            stack.enter_context(root_lock(folder, f"the shard {folder}"))
        sources = check_shards(config, plan, root, folders)
        check_root(config, plan, root)
        t0 = time.perf_counter()
        staging = sources[0][2].parent
        frames = merge(
            config,
            [s for s, _, _ in sources],
            [m for _, m, _ in sources],
            root,
            complete=True,
            sources=[p for _, _, p in sources],
            staging=staging,
        )
        if not config.keep_parts:
            for folder in folders:
                remove_parts(folder)
        episodes = sum(m["n_fish"] for _, m, _ in sources)
        seconds = time.perf_counter() - t0
        return RecordResult(root, episodes, frames, seconds, complete=True, merged=len(folders))


def _labelled_gate_pose_stats(root: Path) -> None:
    """Recompute ``observation.gate_pose`` stats over labelled frames only (unlabelled ones hold zeros)."""
    import pandas as pd
    from lerobot.datasets.compute_stats import get_feature_stats

    data = pd.concat(pd.read_parquet(p) for p in sorted((root / "data").rglob("*.parquet")))
    valid = np.asarray(data[schema.KEY_GATE_POSE_VALID], dtype=np.float32).reshape(-1) > 0.5
    if valid.all() or not valid.any():
        return
    labels = np.stack(data[schema.KEY_GATE_POSE].to_numpy())[valid]
    stats_path = root / "meta" / "stats.json"
    stats = json.loads(stats_path.read_text())
    fresh = get_feature_stats(labels, axis=0, keepdims=False)
    stats[schema.KEY_GATE_POSE] = {k: np.asarray(v).tolist() for k, v in fresh.items()}
    stats_path.write_text(json.dumps(stats, indent=4))


def canonical_stats(root: Path) -> None:
    """Rewrite ``meta/stats.json`` with sorted keys, so two runs of a recipe write the same bytes.

    LeRobot writes the features in set order, which changes with the interpreter's hash seed.
    """
    stats_path = root / "meta" / "stats.json"
    stats_path.write_text(json.dumps(json.loads(stats_path.read_text()), indent=4, sort_keys=True))
