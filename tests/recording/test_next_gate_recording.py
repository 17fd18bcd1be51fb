"""``observation.gate_pose_next`` and its flag in recordings: on every frame the label of the gate after
the target, found again from the track and the fish's poses; its stats over the flagged frames only; and
parts recorded before it existed never merged with newer ones."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fishbot import schema
from fishbot.cli.record import parse_args
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.geometry import gate_pose_label
from fishbot.recording import recorder as rec
from fishbot.recording import scene as scene_writer
from fishbot.recording.merge import merge
from fishbot.recording.plan import make_plan
from fishbot.recording.resume import parts_dir
from fishbot.rollout import rollout
from fishbot.sim import kinematics

NEXT, FLAG = schema.KEY_GATE_POSE_NEXT, schema.KEY_GATE_POSE_NEXT_VALID


def smoke(root: Path, *extra: str):
    return parse_args(["--recipe=fishbot_smoke", f"--root={root}", *extra])


def read_data(root: Path) -> pd.DataFrame:
    tables = sorted((root / "data").rglob("*.parquet"))
    return pd.concat(pd.read_parquet(p) for p in tables).reset_index(drop=True)


def tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def as_recorded_before_the_next_label(root: Path) -> None:
    """Rewrite the dataset (a part) at ``root`` as fishbot recorded it before the next gate's label:
    its columns, their stats and their feature entries gone."""
    keys = (NEXT, FLAG)
    for path in sorted(root.glob("data/*/*.parquet")) + sorted(root.glob("meta/episodes/*/*.parquet")):
        df = pd.read_parquet(path)
        drop = [c for c in df.columns if c in keys or any(c.startswith(f"stats/{k}/") for k in keys)]
        df.drop(columns=drop).to_parquet(path, index=False)
    for rel in ("meta/info.json", "meta/stats.json"):
        data = json.loads((root / rel).read_text())
        for key in keys:
            del (data["features"] if rel == "meta/info.json" else data)[key]
        (root / rel).write_text(json.dumps(data, indent=4))


def test_every_frame_holds_the_label_of_the_gate_after_the_target(smoke_root):
    config = smoke(smoke_root)
    data = read_data(smoke_root)
    label = np.stack(data[NEXT].to_numpy())
    flag = np.concatenate([np.atleast_1d(v) for v in data[FLAG]])  # a (1,) feature is one column
    assert label.dtype == np.float32 and label.shape == (len(data), 4) and flag.shape == (len(data),)
    expected, expected_flag = [], []
    for scene in make_plan(config):
        # The scene swum again by the env and the expert; the label from the track and the poses alone.
        env = FishSchoolVectorEnv(config=scene_writer.scene_config(config, scene))
        track = env.school.track
        actor = scene_writer.make_actor(config, scene, env)
        episode = rollout(env, actor, seed=scene.seed, keep=("observations", "infos"))
        env.close()
        n_passages = track.spec.n_gates * track.spec.laps
        for i in range(config.n_fish):
            for k in range(int(episode.done_step[i])):  # a frame is the obs the expert acted on
                info, obs = episode.infos[k], episode.observations[k]
                passage = int(info["gates_passed"][i] + info["gates_missed"][i])
                if not scene.labelled:
                    expected.append(np.zeros(4, np.float32))
                    expected_flag.append(0.0)
                elif passage + 1 < n_passages:
                    gate = (passage + 1) % track.spec.n_gates
                    pose = info["fish_pose"][i][None]
                    expected.append(
                        gate_pose_label(
                            pose[:, :3],
                            kinematics.rotation_S(pose[:, 3:]),
                            pose[:, 5],
                            track.gate_pos[gate][None],
                            track.gate_yaw[gate : gate + 1],
                        )[0]
                    )
                    expected_flag.append(1.0)
                else:  # the last gate: no next one, the target's own label
                    expected.append(obs[schema.ENV_KEY_GATE_POSE][i])
                    expected_flag.append(0.0)
    np.testing.assert_allclose(label, np.stack(expected), rtol=0, atol=1e-5)
    np.testing.assert_array_equal(flag, expected_flag)
    valid = flag > 0.5
    labelled = np.concatenate([np.atleast_1d(v) for v in data[schema.KEY_GATE_POSE_VALID]]) > 0.5
    assert valid.any() and (labelled & ~valid).any() and not (valid & ~labelled).any()
    # Where no gate follows, the label copies the target's as recorded (zeros when unlabelled).
    np.testing.assert_array_equal(label[~valid], np.stack(data[schema.KEY_GATE_POSE].to_numpy())[~valid])
    # The stats cover the flagged frames only: the copies at the last gate (close to it) widen nothing.
    stats = json.loads((smoke_root / "meta" / "stats.json").read_text())[NEXT]
    assert stats["count"] == [int(valid.sum())]
    np.testing.assert_allclose(stats["min"], label[valid].min(axis=0), rtol=1e-6)
    np.testing.assert_allclose(stats["mean"], label[valid].mean(axis=0), rtol=1e-5)
    assert label[labelled & ~valid, 0].min() < stats["min"][0]
    card = (smoke_root / "README.md").read_text()
    assert f"| `{NEXT}` | float32 | (4,) | r, theta, psi, phi_rel |" in card
    assert f"| `{FLAG}` | float32 | (1,) | next_labelled |" in card
    assert "`observation.gate_pose_next` is the same label of the gate after that one" in card


def test_parts_with_and_without_it_are_never_merged(smoke_root, tmp_path):
    root = tmp_path / "ds"
    shutil.copytree(parts_dir(smoke_root), parts_dir(root))
    older = parts_dir(root) / "scene-00001"
    as_recorded_before_the_next_label(older)
    before = tree(tmp_path)
    with pytest.raises(ValueError) as refused:
        rec.record(smoke(root, "--resume=true"))
    message = str(refused.value)
    assert (
        f"has scene-00001 recorded by an older fishbot, without {NEXT}, {FLAG}; parts with and without "
        "them cannot be merged, so re-record the older one: move "
    ) in message
    assert "\n" not in message and tree(tmp_path) == before  # refused before anything was written
    config = smoke(root)
    scenes = make_plan(config)
    metas = [json.loads((parts_dir(root) / s.name / scene_writer.SCENE_META).read_text()) for s in scenes]
    with pytest.raises(
        ValueError, match=rf"the part {older} was recorded by an older fishbot, without {NEXT}"
    ):
        merge(config, scenes, metas, root, complete=True)
    assert not root.exists() and tree(tmp_path) == before
    # The fix the message gives: move it away and run again; the scene is recorded anew, with it.
    os.rename(older, tmp_path / "moved")
    result = rec.record(smoke(root, "--resume=true"))
    assert result.complete
    for key in (NEXT, FLAG):
        np.testing.assert_array_equal(
            np.stack(read_data(root)[key].to_numpy()), np.stack(read_data(smoke_root)[key].to_numpy())
        )
