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
depend on the number of workers.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import multiprocessing as mp
import shutil
import threading
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from fishbot import __version__, schema
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.expert.gate_expert import EXPERT_VERSION
from fishbot.logs import quiet_third_party_logs
from fishbot.policies.checkpoint import checkpoint_fingerprint
from fishbot.recording import FISHBOT_META
from fishbot.recording.configuration import RecordConfig
from fishbot.recording.lerobot_speedups import fast_episode_writes
from fishbot.recording.plan import Scene, make_plan
from fishbot.rollout import Actor, ExpertActor, MixedActor, PolicyActor, Step, rollout

logger = logging.getLogger(__name__)
SCENE_META = "scene.json"


def parts_dir(root: Path) -> Path:
    """Folder of the per-scene part datasets of ``root``."""
    return root.with_name(root.name + ".parts")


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


_POLICIES: dict[str, Any] = {}
"""DAgger policies loaded in this process, by path (a worker loads each once)."""


def make_actor(config: RecordConfig, scene: Scene, env: FishSchoolVectorEnv) -> Actor:
    """The expert with DART noise, or, with ``policy_path``, the DAgger mix of a checkpoint and it."""
    expert = ExpertActor.for_env(
        env, noise_std=config.dart_noise, rng=np.random.default_rng(scene.expert_seed)
    )
    if config.policy_path is None:
        return expert
    if config.policy_path not in _POLICIES:
        import torch

        from fishbot.envs.configs import FishbotEnv

        torch.set_num_threads(1)  # one worker per core
        env_cfg = FishbotEnv(fpv_width=config.fpv_width, fpv_height=config.fpv_height)
        _POLICIES[config.policy_path] = PolicyActor.from_pretrained(config.policy_path, env_cfg, device="cpu")
    return MixedActor(
        expert,
        _POLICIES[config.policy_path],
        beta=config.dagger_beta,
        per="episode",
        rng=np.random.default_rng([scene.expert_seed, 1]),
    )


def rollout_scene(config: RecordConfig, scene: Scene) -> tuple[list[list[dict]], dict]:
    """Run the expert (or the DAgger mix) on one scene; returns per-fish frame lists and scene metadata.

    The executed action is the expert's command plus DART noise, or the policy's where it drives; the
    frame always stores the expert's clean command.
    """
    env = FishSchoolVectorEnv(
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


def record_scene(config: RecordConfig, scene: Scene, parts: Path) -> dict:
    """Record ``scene`` into ``parts/<scene.name>`` (atomically) unless it is already there."""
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
        # LeRobot's streaming encoder would skip the PNG round trip, but it updates full image
        # histograms on every frame, which profiled slower here than PNGs plus sampled stats.
        streaming_encoding=False,
        encoder_threads=1,
    )
    with fast_episode_writes(ds):
        for fish_frames in frames:
            for frame in fish_frames:
                ds.add_frame({**frame, "task": meta["task"]})
            ds.save_episode()
    ds.finalize()
    if ds.meta.total_frames != sum(len(f) for f in frames):
        raise RuntimeError(
            f"{scene.name}: wrote {ds.meta.total_frames} frames, expected {sum(map(len, frames))}"
        )
    (tmp / SCENE_META).write_text(json.dumps(meta, indent=1))
    tmp.rename(final)
    return meta


def _import_lerobot_writers() -> None:
    import lerobot.datasets.aggregate
    import lerobot.datasets.lerobot_dataset  # noqa: F401


def _init_worker() -> None:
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


def check_resume(config: RecordConfig, plan: list[Scene], parts: Path) -> None:
    """Refuse to mix scenes of another plan into a resumed recording."""
    if parts.exists() and not config.resume:
        raise ValueError(f"{parts} holds an earlier recording's scenes; pass --resume=true to continue it")
    for scene in plan:
        meta_path = parts / scene.name / SCENE_META
        if meta_path.exists():
            stored = json.loads(meta_path.read_text())
            identity = scene_identity(scene, config)
            if {k: stored.get(k) for k in identity} != identity or ("dagger" in stored) != (
                "dagger" in identity
            ):
                raise ValueError(
                    f"{parts / scene.name} was recorded with another recipe (track, seed, labels or DAgger "
                    "policy differ); "
                    "resume with the recipe and flags of the original recording, or choose another --root"
                )
    existing = (
        {p.name for p in parts.glob("scene-*") if not p.name.endswith(".tmp")} if parts.exists() else set()
    )
    extra = existing - {s.name for s in plan}
    if extra:
        raise ValueError(f"{parts} holds scenes {sorted(extra)[:3]}... that this plan does not have")


def record(config: RecordConfig) -> RecordResult:
    """Record ``config`` (validated first, before any work) into its root; see the module docstring."""
    config.validate()
    root = config.resolved_root()
    plan = make_plan(config)
    parts = parts_dir(root)
    check_resume(config, plan, parts)
    parts.mkdir(parents=True, exist_ok=True)
    for stale in parts.glob("*.tmp"):  # scenes a killed run left half-written
        shutil.rmtree(stale)
    t0 = time.perf_counter()
    metas: dict[int, dict] = {}
    todo = [s for s in plan if not (parts / s.name / SCENE_META).exists()]
    for s in plan:
        if s not in todo:
            metas[s.index] = json.loads((parts / s.name / SCENE_META).read_text())
    bar = tqdm(
        total=len(plan), initial=len(plan) - len(todo), desc=f"recording {config.repo_id}", unit="scene"
    )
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
            with ctx.Pool(min(config.workers, len(todo)), initializer=_init_worker) as pool:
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
    if not done:
        raise KeyboardInterrupt("interrupted before the first scene finished; nothing was written")
    frames = merge(config, done, [metas[s.index] for s in done], root, complete=not interrupted)
    if not config.keep_parts and not interrupted:
        shutil.rmtree(parts)
    episodes = sum(m["n_fish"] for m in metas.values())
    result = RecordResult(root, episodes, frames, time.perf_counter() - t0, complete=not interrupted)
    if interrupted:
        raise RecordingInterrupted(result)
    return result


class RecordingInterrupted(KeyboardInterrupt):
    """Raised after an interrupted recording has merged its finished scenes."""

    def __init__(self, result: RecordResult):
        super().__init__(f"interrupted after {result.episodes} episodes")
        self.result = result


def merge(config: RecordConfig, scenes: list[Scene], metas: list[dict], root: Path, complete: bool) -> int:
    """Aggregate the scene parts into ``root`` (replacing it atomically); returns the frame count."""
    from lerobot.datasets.aggregate import aggregate_datasets

    parts = parts_dir(root)
    tmp = root.with_name(root.name + ".merging")
    shutil.rmtree(tmp, ignore_errors=True)
    aggregate_datasets(
        repo_ids=[config.repo_id] * len(scenes),
        aggr_repo_id=config.repo_id,
        roots=[parts / s.name for s in scenes],
        aggr_root=tmp,
        # LeRobot appends each part to one growing parquet file by reading it back and rewriting it;
        # with PNG frames in the table that re-encodes every earlier frame per part (quadratic).
        # One file per scene keeps the merge linear; video tables are small, so they stay packed.
        concatenate_data=config.image_dtype != "image",
    )
    _labelled_gate_pose_stats(tmp)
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
    fishbot_meta = {"complete": complete, "recipe": _jsonable(config), "episodes": episodes}
    (tmp / FISHBOT_META).write_text(json.dumps(fishbot_meta, indent=1))
    if root.exists():
        shutil.rmtree(root)
    tmp.rename(root)
    from fishbot.recording.card import write_card

    write_card(root)
    return sum(e["frames"] for e in episodes)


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
