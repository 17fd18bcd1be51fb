"""Record the privileged expert as a LeRobot v3 dataset, in parallel, resumably: :func:`record`.

Layout on disk, for ``root = outputs/datasets/fishbot/x``:

* ``<root>.parts/scene-00000/`` … one small, finalised LeRobot dataset per finished scene (its fish are
  its episodes) with a ``scene.json`` describing how to reproduce it. A scene is written under
  ``scene-XXXXX.tmp`` and renamed only once complete, so a killed recording (SIGINT or SIGKILL) never
  leaves a half-written scene behind, and every finished scene stays readable on its own
  (:mod:`~fishbot.recording.scene`).
* ``<root>/`` … the merged dataset (LeRobot's ``aggregate_datasets`` over the parts, in plan order),
  with ``meta/fishbot.json`` (the recipe and, per episode, its track spec, seeds, fish index,
  randomisation values, label flag, neighbour sensor and expert version) and a dataset card ``README.md``
  (:mod:`~fishbot.recording.merge`).

Workers (``--workers``, default 2: both cores) each record whole scenes and die with the recorder
(:mod:`~fishbot.recording.workers`); the merged result does not depend on the number of workers, and
every file of it is byte-identical between two runs of a recipe.

Across machines (``--shard=i/N``): each of N recorders records the plan's scenes with ``index % N == i``
into ``<root>.shard-<i>-of-<N>/`` (laid out as ``<root>.parts``, its marker naming the shard, its own
lock, resumable) and merges nothing; ``--merge=true`` then checks that the N shards are this recipe's
and complete, every scene exactly once, and merges them in plan order into the ``<root>`` one machine
records, byte for byte (:mod:`~fishbot.recording.merge`).

Nothing lost: the recorder only deletes or replaces what it wrote itself; the lock and the checks a
resume and a merge make first are in :mod:`~fishbot.recording.resume`.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from pathlib import Path

from tqdm import tqdm

from fishbot.checks import parse_shard
from fishbot.recording.configuration import RecordConfig
from fishbot.recording.merge import merge, merge_shards, shard_plan
from fishbot.recording.plan import Scene, make_plan
from fishbot.recording.resume import (
    check_resume,
    check_root,
    clear_half_written,
    finished_scenes,
    parts_dir,
    remove_parts,
    root_lock,
    shard_dir,
    write_marker,
)
from fishbot.recording.workers import record_scenes

logger = logging.getLogger(__name__)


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


class RecordingInterrupted(KeyboardInterrupt):
    """Raised after an interrupted recording has merged its finished scenes."""

    def __init__(self, result: RecordResult):
        super().__init__(f"interrupted after {result.episodes} episodes")
        self.result = result


def record(config: RecordConfig) -> RecordResult:
    """Record ``config`` (validated first, before any work) into its root; see the module docstring."""
    config.validate()
    root = config.resolved_root()
    plan = make_plan(config)
    if config.merge:
        episodes, frames, seconds, merged = merge_shards(config, plan, root)
        return RecordResult(root, episodes, frames, seconds, complete=True, merged=merged)
    root.parent.mkdir(parents=True, exist_ok=True)  # for the lock file
    index, count = parse_shard(config.shard)
    if count > 1:
        folder = shard_dir(root, index, count)
        with root_lock(folder, f"shard {index}/{count} of --root {root}"):
            return _record_locked(config, shard_plan(plan, index, count), root, (index, count))
    # Held until the merge is in place: the checks below stay true while this recorder works.
    with root_lock(root):
        return _record_locked(config, plan, root)


def _record_locked(
    config: RecordConfig, plan: list[Scene], root: Path, shard: tuple[int, int] | None = None
) -> RecordResult:
    parts = parts_dir(root) if shard is None else shard_dir(root, *shard)
    # Before anything is written: both folders must be this recipe's recording (or absent).
    check_resume(config, plan, parts)
    if shard is None:  # a shard never writes root: the merge checks it
        check_root(config, plan, root)
    where = str(parts) if shard is None else f"shard {shard[0]}/{shard[1]} ({parts})"
    metas = finished_scenes(parts, plan, where, "run this command again, which records it anew")
    parts.mkdir(exist_ok=True)
    clear_half_written(parts)  # our names only: checked above
    write_marker(config, plan, parts, shard)
    t0 = time.perf_counter()
    todo = [s for s in plan if s.index not in metas]
    desc = f"recording {config.repo_id}" + (f" shard {shard[0]}/{shard[1]}" if shard else "")
    bar = tqdm(total=len(plan), initial=len(plan) - len(todo), desc=desc, unit="scene")

    def done(meta: dict) -> None:
        metas[meta["scene"]] = meta
        bar.update()

    interrupted = False
    try:
        record_scenes(config, todo, parts, done)
    except KeyboardInterrupt:
        interrupted = True
        logger.warning("interrupted: merging the %d finished scenes", len(metas))
    finally:
        bar.close()
    done_scenes = [s for s in plan if s.index in metas]
    if interrupted and not done_scenes:
        raise KeyboardInterrupt("interrupted before the first scene finished; nothing was written")
    if shard is not None:  # the scenes stay in the shard's folder until --merge=true joins all shards
        episodes = sum(m["n_fish"] for m in metas.values())
        frames = sum(f["frames"] for m in metas.values() for f in m["fish"])
        seconds = time.perf_counter() - t0
        result = RecordResult(root, episodes, frames, seconds, not interrupted, shard=shard, parts=parts)
        if interrupted:
            raise RecordingInterrupted(result)
        return result
    frames = merge(config, done_scenes, [metas[s.index] for s in done_scenes], root, complete=not interrupted)
    if not config.keep_parts and not interrupted:
        remove_parts(parts)
    episodes = sum(m["n_fish"] for m in metas.values())
    result = RecordResult(root, episodes, frames, time.perf_counter() - t0, complete=not interrupted)
    if interrupted:
        raise RecordingInterrupted(result)
    return result
