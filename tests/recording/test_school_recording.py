"""``observation.environment_state`` in recordings: the env's values on every frame, older recordings
without it still loading and training, and parts with and without it never merged."""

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
from fishbot.recording import recorder as rec
from fishbot.recording import scene as scene_writer
from fishbot.recording.inspect import contact_sheet, load_dataset
from fishbot.recording.merge import merge
from fishbot.recording.plan import make_plan
from fishbot.recording.resume import parts_dir
from fishbot.rollout import rollout

KEY = schema.KEY_ENV_STATE


def smoke(root: Path, *extra: str):
    return parse_args(["--recipe=fishbot_smoke", f"--root={root}", *extra])


def read_data(root: Path) -> pd.DataFrame:
    tables = sorted((root / "data").rglob("*.parquet"))
    return pd.concat(pd.read_parquet(p) for p in tables).reset_index(drop=True)


def as_recorded_before_environment_state(root: Path) -> None:
    """Rewrite the dataset (a recording or a part) at ``root`` as fishbot recorded it before the feature
    existed: its column, its stats and its feature entry gone (checked once against a recording made
    by that fishbot: the same tables and metadata)."""
    for path in sorted(root.glob("data/*/*.parquet")) + sorted(root.glob("meta/episodes/*/*.parquet")):
        df = pd.read_parquet(path)
        df.drop(columns=[c for c in df.columns if c == KEY or c.startswith(f"stats/{KEY}/")]).to_parquet(
            path, index=False
        )
    info = json.loads((root / "meta" / "info.json").read_text())
    del info["features"][KEY]
    (root / "meta" / "info.json").write_text(json.dumps(info, indent=4))
    stats = json.loads((root / "meta" / "stats.json").read_text())
    del stats[KEY]
    (root / "meta" / "stats.json").write_text(json.dumps(stats, indent=4))
    meta = root / scene_writer.SCENE_META
    if meta.is_file():
        scene = json.loads(meta.read_text())
        del scene["neighbour_sensor"]
        meta.write_text(json.dumps(scene, indent=1))


def tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_every_frame_holds_the_envs_environment_state(smoke_root):
    config = smoke(smoke_root)
    data = read_data(smoke_root)
    recorded = np.stack(data[KEY].to_numpy())
    assert recorded.dtype == np.float32 and recorded.shape == (len(data), 3)
    expected, lanes, partner = [], [], []
    for scene in make_plan(config):
        # The scene swum again by the env and the expert, outside the recorder's frame code.
        env = FishSchoolVectorEnv(config=scene_writer.scene_config(config, scene))
        actor = scene_writer.make_actor(config, scene, env)
        episode = rollout(env, actor, seed=scene.seed, keep=("observations",))
        env.close()
        for i in range(config.n_fish):  # one episode per fish; a frame is the obs the expert acted on
            steps = int(episode.done_step[i])
            expected += [episode.observations[k][schema.ENV_KEY_ENV_STATE][i] for k in range(steps)]
            lanes += [[-0.5, 0.5][i]] * steps  # two fish: right and left lane
            partner += [k < episode.done_step[1 - i] for k in range(steps)]  # not yet finished
    np.testing.assert_array_equal(recorded, np.stack(expected))
    np.testing.assert_array_equal(recorded[:, 0], lanes)
    partner = np.array(partner)
    assert 0 < (~partner).sum() < len(partner)  # some frames after the other fish finished
    assert (recorded[partner, 1] > 0).all() and (recorded[partner, 1] < 0.5).all()  # near, and heard
    np.testing.assert_array_equal(recorded[~partner, 1:], np.tile([1.0, 0.0], ((~partner).sum(), 1)))
    # The fish in the right lane hears its neighbour on its left, and the other way round.
    right, left = partner & (recorded[:, 0] < 0), partner & (recorded[:, 0] > 0)
    assert (recorded[right, 2] > 0).mean() > 0.9 and (recorded[left, 2] < 0).mean() > 0.9
    fb = json.loads((smoke_root / "meta" / "fishbot.json").read_text())
    sensor = {"range": 3.0, "range_noise": 0.05, "bearing_noise": 0.05}
    assert [e["neighbour_sensor"] for e in fb["episodes"]] == [sensor] * 4
    stats = json.loads((smoke_root / "meta" / "stats.json").read_text())[KEY]
    np.testing.assert_allclose(stats["mean"], recorded.mean(axis=0), rtol=1e-5)
    card = (smoke_root / "README.md").read_text()
    assert f"| `{KEY}` | float32 | (3,) | lane, nb_range, nb_bearing |" in card
    assert "acoustic sensor (range 3.0 m, noise 0.05 m and 0.05 rad)" in card


def test_an_older_recording_without_it_loads_inspects_and_trains(smoke_root, tmp_path, lerobot):
    old = tmp_path / "old"
    shutil.copytree(smoke_root, old)
    as_recorded_before_environment_state(old)
    ds = load_dataset("fishbot/smoke", old)
    assert len(ds) == len(read_data(smoke_root)) and KEY not in ds[0] and KEY not in ds.meta.features
    np.testing.assert_array_equal(
        ds[7][schema.KEY_STATE], load_dataset("fishbot/smoke", smoke_root)[7][schema.KEY_STATE]
    )
    assert contact_sheet(ds, tmp_path / "sheet.png", n=4).stat().st_size > 10_000
    # A policy that does not read it trains: the stock ACT (toy size) and fishbot's image-only BC.
    act = ["--policy.type=act", "--policy.pretrained_backbone_weights=null", "--policy.dim_model=32"]
    act += ["--policy.n_heads=2", "--policy.dim_feedforward=64", "--policy.n_encoder_layers=1"]
    act += ["--policy.n_decoder_layers=1", "--policy.n_vae_encoder_layers=1", "--policy.latent_dim=4"]
    act += ["--policy.chunk_size=5", "--policy.n_action_steps=5"]
    for name, args in (("act", act), ("bc_img", ["--policy.type=bc_img"])):
        assert "End of training" in lerobot.train(old, tmp_path / name, *args).log
        checkpoint = tmp_path / name / "checkpoints" / "000002" / "pretrained_model"
        inputs = json.loads((checkpoint / "config.json").read_text())["input_features"]
        assert schema.KEY_IMAGE in inputs and KEY not in inputs


def test_parts_with_and_without_it_are_never_merged(smoke_root, tmp_path):
    root = tmp_path / "ds"
    shutil.copytree(parts_dir(smoke_root), parts_dir(root))
    older = parts_dir(root) / "scene-00000"
    as_recorded_before_environment_state(older)
    before = tree(tmp_path)
    with pytest.raises(ValueError) as refused:
        rec.record(smoke(root, "--resume=true"))
    message = str(refused.value)
    assert "has scene-00000 recorded by an older fishbot, without observation.environment_state" in message
    assert f"re-record the older one: move {older} away, then run this command again" in message
    assert "\n" not in message and tree(tmp_path) == before  # refused before anything was written
    # The merge itself refuses too (LeRobot's own check would name no part and no fix).
    config = smoke(root)
    scenes = make_plan(config)
    metas = [json.loads((parts_dir(root) / s.name / scene_writer.SCENE_META).read_text()) for s in scenes]
    with pytest.raises(
        ValueError, match=rf"the part {older} was recorded by an older fishbot, without {KEY}"
    ):
        merge(config, scenes, metas, root, complete=True)
    assert not root.exists() and tree(tmp_path) == before
    # The fix the message gives: move it away, run again, and the scene is recorded anew, with it.
    os.rename(older, tmp_path / "moved")
    result = rec.record(smoke(root, "--resume=true"))
    assert result.complete and result.frames == len(read_data(smoke_root))
    np.testing.assert_array_equal(
        np.stack(read_data(root)[KEY].to_numpy()), np.stack(read_data(smoke_root)[KEY].to_numpy())
    )
