"""What a recorder may touch: a root's lock, and the checks that a root and its parts are this recipe's.

Nothing lost: the recorder only deletes or replaces what it wrote itself. ``<root>.parts/recording.json``
(or a shard folder's) names the recipe and plan the parts belong to; before a resume writes anything,
:func:`check_resume` and :func:`check_root` prove that ``<root>.parts`` and ``<root>`` hold this
recipe's own recording (or nothing), and :func:`finished_scenes` that every finished part is whole;
otherwise they refuse with one sentence, touching nothing. A lock (``<root>.lock``, ``flock``) keeps
a second recorder out of a root in use.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import logging
import os
import re
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from fishbot import schema
from fishbot.recording import FISHBOT_META
from fishbot.recording.configuration import RecordConfig
from fishbot.recording.plan import Scene
from fishbot.recording.scene import SCENE_META, jsonable, scene_identity

logger = logging.getLogger(__name__)
RECORDING_META = "recording.json"
"""In ``<root>.parts``: the recipe identity and the plan's scene hashes the parts were recorded for."""
MERGING = "merging.tmp"
"""In ``<root>.parts``: where the merge stages the dataset before it replaces ``<root>``."""
REPLACED = "replaced.tmp"
"""In ``<root>.parts``: the previous ``<root>`` while the merged one takes its place."""
_PART_ENTRY = re.compile(rf"scene-\d{{5}}(\.tmp)?|{re.escape(RECORDING_META)}(\.tmp)?|{MERGING}|{REPLACED}")
"""Every name the recorder writes in ``<root>.parts``; any other entry is not ours."""
_SCENE = re.compile(r"scene-\d{5}")
"""A finished part's name in ``<root>.parts``."""
_PART_FILE = re.compile(
    rf"{re.escape(SCENE_META)}|meta/(info|stats)\.json|meta/tasks\.parquet|"
    rf"(meta/episodes|data)/chunk-\d+/file-\d+\.parquet|videos/[^/]+/chunk-\d+/file-\d+\.mp4"
)
"""Every file the recorder writes in a part (LeRobot's dataset files and ``scene.json``), by its path
in the part; any other file is not ours."""
_ROOT_ENTRIES = frozenset({"README.md", "meta", "data", "videos", "images", ".cache"})
"""Every top-level name of a merged recording (LeRobot's folders, the card, the Hub client's cache)."""
SHARD_FIELDS = ("shard", "merge", "merge_from")
"""RecordConfig fields that say how the work was split across machines; left out of the stored recipe,
so the merge of N shards stores the recipe one machine stores (and writes the same bytes)."""
NOT_STORED = (*SHARD_FIELDS, "resume")
"""RecordConfig fields the stored recipe leaves out: the sharding fields, and ``resume``, so that a
resume or a merge run again writes the bytes of the first run."""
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


def stored_recipe(config: RecordConfig) -> dict[str, Any]:
    """The recipe a recording stores in ``meta/fishbot.json`` and its card.

    ``config`` as JSON, without the fields that say how the work was split across machines or whether
    it continued an earlier run (:data:`NOT_STORED`).
    """
    return {k: v for k, v in jsonable(config).items() if k not in NOT_STORED}


def _hash(x: Any) -> str:
    return hashlib.sha256(json.dumps(x, sort_keys=True).encode()).hexdigest()[:16]


def plan_hashes(plan: list[Scene]) -> dict[str, str]:
    """Per scene folder name, a hash of what the scene is (track, seeds, labels)."""
    return {s.name: _hash(scene_identity(s)) for s in plan}


def differences(stored: Any, wanted: Any, prefix: str = "") -> list[str]:
    """The dotted names of the fields where ``stored`` and ``wanted`` differ."""
    if isinstance(stored, dict) and isinstance(wanted, dict):
        keys = sorted(set(stored) | set(wanted))
        return [d for k in keys for d in differences(stored.get(k), wanted.get(k), f"{prefix}{k}.")]
    return [] if stored == wanted else [prefix.rstrip(".") or "recipe"]


def _refuse_other_recipe(where: Path, fields: list[str]) -> None:
    if fields:
        raise ValueError(
            f"{where} was recorded with another recipe ({', '.join(fields[:4])} "
            f"{'differs' if len(fields) == 1 else 'differ'}); "
            "resume with the recipe and flags of the original recording, or choose another --root"
        )


def read_json(path: Path, what: str) -> Any:
    """``path``'s JSON.

    Raises:
        ValueError: it cannot be read or parsed (one sentence naming ``what`` it should be).
    """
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
    stored = read_json(root / FISHBOT_META, "recording's metadata")
    recipe = stored.get("recipe") if isinstance(stored, dict) else None
    if not isinstance(recipe, dict) or not isinstance(stored.get("episodes"), list):
        raise ValueError(f"{root / FISHBOT_META} holds no recipe and episodes; choose another --root")
    _refuse_other_recipe(root, differences(recipe_identity(recipe), recipe_identity(jsonable(config))))
    for episode in stored["episodes"]:
        index = episode.get("scene") if isinstance(episode, dict) else None
        if not isinstance(index, int) or not 0 <= index < len(plan):
            raise ValueError(
                f"--root {root} holds scene {index!r}, which this plan of {len(plan)} scenes does not "
                "have; resume with the original recipe's scene counts, or choose another --root"
            )
        identity = scene_identity(plan[index])
        _refuse_other_recipe(root, differences({k: episode.get(k) for k in identity}, identity))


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
    scenes = [n for n in names if _SCENE.fullmatch(n)]
    foreign += [n for n in scenes if not (parts / n / SCENE_META).is_file()]  # a finished scene has one
    if foreign:
        raise ValueError(
            f"{parts} holds files a recording does not write ({', '.join(foreign[:3])}); move them out of "
            "it or choose another --root"
        )
    marker = parts / RECORDING_META
    if marker.exists():  # parts written before the marker existed have only the per-scene checks
        stored = read_json(marker, "recording marker")
        if not isinstance(stored, dict) or not isinstance(stored.get("scenes"), dict):
            raise ValueError(
                f"{marker} is not a recording marker; move {parts} away or choose another --root"
            )
        _refuse_other_recipe(parts, differences(stored.get("recipe"), recipe_identity(jsonable(config))))
        wanted = plan_hashes(plan)
        other = [n for n, h in stored["scenes"].items() if n in wanted and wanted[n] != h]
        _refuse_other_recipe(parts, [f"the plan's {n}" for n in other])
    same = {"n_fish": config.n_fish, "motion_mode": config.motion_mode}
    same |= {"fpv": [config.fpv_height, config.fpv_width], "dart_noise": list(config.dart_noise)}
    dagger = scene_identity(plan[0], config).get("dagger") if plan else None  # hashes the checkpoint once
    for scene in plan:
        meta_path = parts / scene.name / SCENE_META
        if meta_path.exists():
            stored = read_json(meta_path, "scene description")
            identity = scene_identity(scene) | ({"dagger": dagger} if dagger is not None else {})
            if {k: stored.get(k) for k in identity} != identity or ("dagger" in stored) != (
                "dagger" in identity
            ):
                raise ValueError(
                    f"{parts / scene.name} was recorded with another recipe (track, seed, labels or DAgger "
                    "policy differ); "
                    "resume with the recipe and flags of the original recording, or choose another --root"
                )
            _refuse_other_recipe(parts / scene.name, differences({k: stored.get(k) for k in same}, same))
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
        "recipe": recipe_identity(jsonable(config)),
        "recipe_hash": _hash(recipe_identity(jsonable(config))),
        "scenes": plan_hashes(plan),
    }
    if shard is not None:
        marker["shard"] = f"{shard[0]}/{shard[1]}"
    tmp = parts / (RECORDING_META + ".tmp")
    tmp.write_text(json.dumps(marker, indent=1, sort_keys=True))
    tmp.replace(parts / RECORDING_META)


def clear_half_written(parts: Path) -> None:
    """Delete what a killed run left half-written in ``parts`` (its ``.tmp`` entries, all our names)."""
    for stale in list(parts.iterdir()):
        if stale.name.endswith(".tmp"):
            remove_path(stale)


def finished_scenes(parts: Path, scenes: list[Scene], where: str, rerun: str) -> dict[int, dict]:
    """The ``scene.json`` of each of ``scenes`` finished in ``parts``, by scene index, once each is whole.

    ``where`` names ``parts`` and ``rerun`` says how to record a scene again, in the refusal (a resume
    records a part that is not there).

    Raises:
        ValueError: a finished part is damaged (:func:`part_damage`) or was recorded by an older fishbot
            without a feature the recorder writes now (:func:`missing_features`): one sentence naming it
            and the fix.
    """
    metas: dict[int, dict] = {}
    for scene in scenes:
        part = parts / scene.name
        if not (part / SCENE_META).is_file():
            continue
        meta = read_json(part / SCENE_META, "scene description")
        damage = part_damage(part, meta)
        if damage is not None:
            raise ValueError(f"{where} has a damaged {scene.name} ({damage}); move {part} away, then {rerun}")
        refuse_older_part(part, f"{where} has {scene.name}", f"move {part} away, then {rerun}")
        metas[scene.index] = meta
    return metas


def missing_features(part: Path) -> list[str]:
    """The features of :func:`fishbot.schema.dataset_features` that the dataset at ``part`` lacks.

    Every feature added after the first recordings is covered without a list of its own: a part recorded
    before ``observation.environment_state`` or ``observation.gate_pose_next`` (and its flag) existed
    lacks it; LeRobot merges only datasets with the same features.
    """
    info = json.loads((part / "meta" / "info.json").read_text())
    return [k for k in schema.dataset_features() if k not in info["features"]]


def refuse_older_part(part: Path, what: str, fix: str) -> None:
    """Refuse ``part`` if it lacks a feature the recorder writes now (:func:`missing_features`).

    Args:
        part: a finished part.
        what: names the part in the refusal (``<where> has scene-00003``).
        fix: how to record it again (``move <part> away, then ...``).

    Raises:
        ValueError: it lacks one (one sentence: which, and that the older part must be re-recorded).
    """
    missing = missing_features(part)
    if missing:
        them = "it" if len(missing) == 1 else "them"
        raise ValueError(
            f"{what} recorded by an older fishbot, without {', '.join(missing)}; parts with and without "
            f"{them} cannot be merged, so re-record the older one: {fix}"
        )


class _DamageError(Exception):
    """What is wrong with a part (internal to :func:`part_damage`)."""


def part_damage(part: Path, meta: dict[str, Any]) -> str | None:
    """What is wrong with the finished part ``part`` whose ``scene.json`` is ``meta``; None if it is whole.

    Its LeRobot metadata must be readable and list one episode per fish of ``meta`` with the fish's
    frames, every table and video those episodes are in must be there, each table readable with the rows
    of its episodes, and each video holding their frames (its header's count and the packets present, so
    a truncated copy is caught before the merge, which would fail on it half-way).
    """
    try:
        _check_part(part, meta)
    except _DamageError as e:
        return str(e)
    except (KeyError, TypeError, ValueError, IndexError) as e:  # files that parse, but not as ours
        return f"its metadata is not what the recorder writes ({type(e).__name__}: {e})"
    return None


def _check_part(part: Path, meta: dict[str, Any]) -> None:
    import pyarrow.parquet as pq

    def table(rel: str, columns: list[str] | None = None) -> Any:
        if not (part / rel).is_file():
            raise _DamageError(f"{rel} is missing")
        try:
            return pq.read_table(part / rel, columns=columns)
        except Exception as e:  # pyarrow raises several types for a damaged file
            raise _DamageError(f"{rel} cannot be read ({type(e).__name__})") from None

    def json_file(rel: str) -> Any:
        if not (part / rel).is_file():
            raise _DamageError(f"{rel} is missing")
        try:
            return json.loads((part / rel).read_text())
        except (OSError, ValueError) as e:
            raise _DamageError(f"{rel} cannot be read ({type(e).__name__})") from None

    info, _ = json_file("meta/info.json"), json_file("meta/stats.json")
    table("meta/tasks.parquet")
    video_keys = [k for k, f in info["features"].items() if f.get("dtype") == "video"]
    listed = sorted(
        p.relative_to(part).as_posix() for p in (part / "meta" / "episodes").glob("chunk-*/file-*.parquet")
    )
    if not listed:
        raise _DamageError("meta/episodes/ holds no episode metadata")
    columns = ["episode_index", "length", "data/chunk_index", "data/file_index"]
    columns += [f"videos/{k}/{n}" for k in video_keys for n in ("chunk_index", "file_index")]
    episodes = sorted(
        (e for rel in listed for e in table(rel, columns).to_pylist()), key=lambda e: e["episode_index"]
    )
    lengths, wanted = [e["length"] for e in episodes], [f["frames"] for f in meta["fish"]]
    if lengths != wanted:
        raise _DamageError(f"meta/episodes/ lists episodes of {lengths} frames, its {SCENE_META} {wanted}")
    rows: dict[str, int] = {}  # per table and per video: the frames of the episodes in it
    frames: dict[str, int] = {}
    for e in episodes:
        rel = info["data_path"].format(chunk_index=e["data/chunk_index"], file_index=e["data/file_index"])
        rows[rel] = rows.get(rel, 0) + e["length"]
        for key in video_keys:
            chunk, file = e[f"videos/{key}/chunk_index"], e[f"videos/{key}/file_index"]
            rel = info["video_path"].format(video_key=key, chunk_index=chunk, file_index=file)
            frames[rel] = frames.get(rel, 0) + e["length"]
    for rel, n in sorted(rows.items()):
        got = table(rel).num_rows
        if got != n:
            raise _DamageError(f"{rel} holds {got} rows, its episodes {n}")
    for rel, n in sorted(frames.items()):
        header, present = _video_frames(part, rel)
        if present != n or header != n:
            raise _DamageError(f"{rel} holds {present} of its {n} frames (its header says {header})")


def _video_frames(part: Path, rel: str) -> tuple[int, int]:
    """The frames of the video ``part/rel``: its header's count, and the packets the file holds."""
    import av
    import av.logging

    if not (part / rel).is_file():
        raise _DamageError(f"{rel} is missing")
    try:
        # The damage is reported in the refusal: FFmpeg's own log lines about it are not printed.
        with av.logging.Capture(), av.open(str(part / rel)) as container:
            stream = container.streams.video[0]
            # The header is written first (faststart), so a truncated copy keeps the full count: the
            # packets say how much of it is there (demuxed, not decoded).
            counts = stream.frames, sum(1 for packet in container.demux(stream) if packet.size)
    except Exception as e:  # PyAV's errors for a damaged file vary (and a file without a stream)
        raise _DamageError(f"{rel} cannot be read ({type(e).__name__})") from None
    return counts


def foreign_files(part: Path) -> list[str]:
    """The files and links under the part ``part`` that the recorder did not write, by path in it."""
    return sorted(
        rel
        for p in part.rglob("*")
        if (p.is_symlink() or not p.is_dir())
        and not _PART_FILE.fullmatch(rel := p.relative_to(part).as_posix())
    )


def remove_parts(parts: Path) -> None:
    """Delete the recorder's own entries of ``parts``, then the folder if nothing else is in it.

    A finished part that holds a file the recorder did not write is kept whole, with a warning naming it.
    """
    kept = False
    for entry in sorted(parts.iterdir()):
        if not _PART_ENTRY.fullmatch(entry.name):
            continue
        part = _SCENE.fullmatch(entry.name) and entry.is_dir() and not entry.is_symlink()
        foreign = foreign_files(entry) if part else []
        if foreign:
            logger.warning(
                "kept %s: it holds %s, which the recorder did not write", entry, ", ".join(foreign[:3])
            )
            kept = True
            continue
        remove_path(entry)
    try:
        parts.rmdir()
    except OSError:  # something appeared in it while recording: not ours to delete
        if not kept:
            logger.warning("kept %s: it holds files the recorder did not write", parts)


def remove_path(path: Path) -> None:
    """Delete a file, a link (not what it points to) or a folder tree."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()
