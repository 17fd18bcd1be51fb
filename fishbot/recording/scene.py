"""One scene of a recording: its rollout by the expert (or the DAgger mix) and its part dataset.

A scene is one reset of a track with ``n_fish`` fish, every fish its own episode. :func:`record_scene`
writes it as a small, finalised LeRobot dataset under ``<parts>/scene-XXXXX.tmp`` and renames it to
``scene-XXXXX`` only once complete, with a ``scene.json`` saying how to reproduce it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import shutil
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from fishbot import __version__, schema
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.envs.school import SchoolConfig
from fishbot.expert.gate_expert import EXPERT_VERSION
from fishbot.policies.checkpoint import checkpoint_fingerprint
from fishbot.recording.configuration import RecordConfig
from fishbot.recording.encoding import rgb_encoder
from fishbot.recording.lerobot_speedups import fast_episode_writes
from fishbot.recording.plan import Scene
from fishbot.rollout import Actor, ExpertActor, MixedActor, Step, load_policy_actor, rollout

SCENE_META = "scene.json"
"""In a part: how to reproduce its scene (:func:`rollout_scene`'s metadata); written last."""


def jsonable(x: Any) -> Any:
    """``x`` with dataclasses, tuples and numpy values turned into JSON's dicts, lists and numbers."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return jsonable(asdict(x))
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


def scene_identity(scene: Scene, config: RecordConfig | None = None) -> dict:
    """What must match for a finished part to count as this plan's scene (resume safety)."""
    identity = {
        "track": jsonable(scene.track),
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
    """The env options of one scene of a recording (the expert's label and the school are always observed)."""
    return SchoolConfig(
        n_fish=config.n_fish,
        task=scene.track,
        motion_mode=config.motion_mode,
        fpv_width=config.fpv_width,
        fpv_height=config.fpv_height,
        observe_gate_pose=True,
        observe_school=True,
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
        gate_pose, env_state = obs[schema.ENV_KEY_GATE_POSE], obs[schema.ENV_KEY_ENV_STATE]
        gate_next, next_valid = obs[schema.ENV_KEY_GATE_POSE_NEXT], obs[schema.ENV_KEY_GATE_POSE_NEXT_VALID]
        ended = step.terminated | step.truncated
        label = step.command.label
        assert label is not None  # an ExpertActor always labels
        for i in np.flatnonzero(step.active):
            frames[i].append(
                {
                    schema.KEY_IMAGE: images[i],
                    schema.KEY_STATE: state[i],
                    schema.KEY_ENV_STATE: env_state[i],
                    schema.KEY_GATE_POSE: gate_pose[i] if scene.labelled else no_label,
                    schema.KEY_GATE_POSE_VALID: valid,
                    # Where there is no gate after the target the env copies the target's label; an
                    # unlabelled frame holds zeros for both, and both flags are 0.
                    schema.KEY_GATE_POSE_NEXT: gate_next[i] if scene.labelled else no_label,
                    schema.KEY_GATE_POSE_NEXT_VALID: next_valid[i] * valid,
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
        "randomization": jsonable(randomization),
        "dart_noise": list(config.dart_noise),
        "neighbour_sensor": jsonable(env.school.neighbour_sensor),
        "expert_version": EXPERT_VERSION,
        "fishbot_version": __version__,
        "fish": fish,
    }
    env.close()
    return frames, meta


def record_scene(
    config: RecordConfig,
    scene: Scene,
    parts: Path,
    fast_writer: bool = True,
    before_rename: Callable[[], None] | None = None,
) -> dict:
    """Record ``scene`` into ``parts/<scene.name>`` (atomically) unless it is already there.

    ``fast_writer=False`` writes it with LeRobot's plain writer instead (PNG frames written and read
    back, no speed-ups): the same bytes, slower; for comparisons. ``before_rename`` runs once the part is
    complete, just before it is renamed into place (a worker process exits there if the recorder died).
    """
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
        rgb_encoder=rgb_encoder(config.vcodec) if video else None,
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
    written = {"table": ds.meta.total_frames} | ({"video": video_frames(tmp)} if video else {})
    if any(n != expected for n in written.values()):
        raise RuntimeError(f"{scene.name}: wrote {written} frames, expected {expected}")
    canonical_stats(tmp)
    (tmp / SCENE_META).write_text(json.dumps(meta, indent=1))
    if before_rename is not None:
        before_rename()
    tmp.rename(final)
    return meta


def video_frames(root: Path) -> int:
    """Frames in the videos of the dataset at ``root`` (from the mp4 headers)."""
    import av

    total = 0
    for path in sorted((root / "videos").rglob("*.mp4")):
        with av.open(str(path)) as container:
            total += container.streams.video[0].frames
    return total


def canonical_stats(root: Path) -> None:
    """Rewrite ``meta/stats.json`` with sorted keys, so two runs of a recipe write the same bytes.

    LeRobot writes the features in set order, which changes with the interpreter's hash seed.
    """
    stats_path = root / "meta" / "stats.json"
    stats_path.write_text(json.dumps(json.loads(stats_path.read_text()), indent=4, sort_keys=True))
