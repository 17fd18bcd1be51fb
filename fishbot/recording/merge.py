"""Merging parts into a root, and recording across machines (``--shard=i/N``, ``--merge=true``).

:func:`merge` joins finished parts in plan order with LeRobot's ``aggregate_datasets``, staged in a
folder of the recorder's own and renamed into place. Each of N shards records the plan's scenes with
``index % N == i`` (:func:`shard_plan`) into ``<root>.shard-<i>-of-<N>/``, laid out as ``<root>.parts``;
:func:`merge_shards` checks that the N shards are this recipe's and complete, every scene exactly once
(:func:`check_shards`), and merges them into the ``<root>`` one machine records, byte for byte.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import re
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np

from fishbot import schema
from fishbot.checks import parse_shard
from fishbot.recording import FISHBOT_META
from fishbot.recording.configuration import RecordConfig
from fishbot.recording.plan import Scene, make_plan
from fishbot.recording.resume import (
    MERGING,
    RECORDING_META,
    REPLACED,
    check_resume,
    check_root,
    differences,
    finished_scenes,
    parts_dir,
    plan_hashes,
    read_json,
    recipe_identity,
    refuse_older_part,
    remove_parts,
    root_lock,
    shard_dir,
    stored_recipe,
)
from fishbot.recording.scene import SCENE_META, canonical_stats, jsonable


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
    ``root``), ``meta/fishbot.json`` and the card included, and renamed into place, so ``root`` is never
    half-written; an earlier ``root`` (checked to be this recipe's recording) is moved aside first and
    deleted only once the new one is in place. A merge that fails or is interrupted before the rename
    removes its staging folder.
    """
    parts = parts_dir(root) if staging is None else staging
    tmp = parts / MERGING  # staged in our own folder: a sibling of root might be the user's
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        episodes = _stage(config, scenes, metas, complete, tmp, sources)
        check_root(config, make_plan(config), root)  # still ours (hours may have passed since the start)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)  # a merge that stops leaves no half-merged dataset
        raise
    replaced = parts / REPLACED
    shutil.rmtree(replaced, ignore_errors=True)
    if root.exists():  # moved aside, not deleted, until the new merge is in its place
        root.rename(replaced)
    tmp.rename(root)  # complete, card and metadata included: a kill leaves no half-written root
    shutil.rmtree(replaced, ignore_errors=True)
    return sum(e["frames"] for e in episodes)


def _stage(
    config: RecordConfig,
    scenes: list[Scene],
    metas: list[dict],
    complete: bool,
    tmp: Path,
    sources: list[Path] | None,
) -> list[dict[str, Any]]:
    """Write the whole merged dataset into ``tmp``, card included; returns its episodes' metadata."""
    from lerobot.datasets.aggregate import aggregate_datasets

    from fishbot.recording.card import write_card

    parts = tmp.parent
    roots = [parts / s.name for s in scenes] if sources is None else sources
    for root in roots:  # LeRobot's own refusal of unequal features names neither part nor fix
        refuse_older_part(
            root, f"the part {root} was", "move it away and record its scene again (--resume=true)"
        )
    aggregate_datasets(
        repo_ids=[config.repo_id] * len(scenes),
        aggr_repo_id=config.repo_id,
        roots=roots,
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
                    "neighbour_sensor": meta["neighbour_sensor"],
                    **{k: meta[k] for k in ("expert_version", "fishbot_version")},
                    **fish,
                }
            )
    fishbot_meta = {"complete": complete, "recipe": stored_recipe(config), "episodes": episodes}
    (tmp / FISHBOT_META).write_text(json.dumps(fishbot_meta, indent=1))
    write_card(tmp)  # the card reads only the dataset's files: the same bytes as in root
    return episodes


def _labelled_gate_pose_stats(root: Path) -> None:
    """Recompute each gate label's stats over the frames its flag marks real (``schema.LABEL_FLAGS``).

    Unlabelled frames hold zeros, and where no gate follows the target the next label copies the
    target's own; neither may widen the min/max range a policy normalises the label with.
    """
    import pandas as pd
    from lerobot.datasets.compute_stats import get_feature_stats

    data = pd.concat(pd.read_parquet(p) for p in sorted((root / "data").rglob("*.parquet")))
    stats_path = root / "meta" / "stats.json"
    stats = json.loads(stats_path.read_text())
    changed = False
    for label, flag in schema.LABEL_FLAGS.items():
        if label not in data or flag not in data:
            continue
        valid = np.asarray(data[flag], dtype=np.float32).reshape(-1) > 0.5
        if valid.all() or not valid.any():
            continue
        labels = np.stack(data[label].to_numpy())[valid]
        fresh = get_feature_stats(labels, axis=0, keepdims=False)
        stats[label] = {k: np.asarray(v).tolist() for k, v in fresh.items()}
        changed = True
    if changed:
        stats_path.write_text(json.dumps(stats, indent=4))


def shard_plan(plan: list[Scene], index: int, count: int) -> list[Scene]:
    """The scenes shard ``index`` of ``count`` records: every ``count``-th of the plan from ``index``."""
    return [s for s in plan if s.index % count == index]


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
    marker = read_json(marker_path, "shard marker")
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
    wanted, hashes = recipe_identity(jsonable(config)), plan_hashes(plan)
    shards: dict[tuple[int, int], Path] = {}
    for folder in folders:
        index, count, marker = _shard_marker(folder)
        if count > len(plan):  # never list that many shard numbers (a huge N ran the merge out of memory)
            raise ValueError(
                f"{folder} holds shard {index}/{count} by its {RECORDING_META}, but the plan has {len(plan)} "
                f"scenes, so it has at most {len(plan)} shards; record the shards again with --shard=i/N, "
                f"N at most {len(plan)}, or move the folder away"
            )
        if not config.merge_from and folder != shard_dir(root, index, count):
            raise ValueError(
                f"{folder} holds shard {index}/{count} by its {RECORDING_META}, not the shard its name "
                f"says; rename it to {shard_dir(root, index, count).name} or move it away"
            )
        fields = differences(marker.get("recipe"), wanted)
        fields += [f"the plan's {n}" for n, h in marker["scenes"].items() if hashes.get(n, h) != h]
        if fields:
            raise ValueError(
                f"{folder} (shard {index}/{count}) was recorded with another recipe "
                f"({', '.join(fields[:4])} {'differs' if len(fields) == 1 else 'differ'}); "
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
    missing = [i for i in range(count) if (i, count) not in shards]  # count <= len(plan): checked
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
        rerun = f"rerun the shard with the same flags and --shard={index}/{count} --resume=true, then merge"
        metas = finished_scenes(folder, scenes, f"shard {index}/{count} ({folder})", rerun + " again")
        sources += [(scene, metas[scene.index], folder) for scene in scenes]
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


def merge_shards(config: RecordConfig, plan: list[Scene], root: Path) -> tuple[int, int, float, int]:
    """``--merge=true``: join the N shards of this recipe into ``root``, as one machine records it.

    Everything is checked before anything is written (:func:`check_shards`, :func:`check_root`); the
    merge is staged in shard 0's folder. With ``keep_parts=false`` the shard folders are removed after.

    Returns:
        The episodes, the frames, the seconds the merge took and how many shards it joined.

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
        return episodes, frames, time.perf_counter() - t0, len(folders)
