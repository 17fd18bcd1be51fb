"""The recorder: real LeRobot datasets on disk, its entry point in this process (the console script under
real signals: ``tests/e2e/test_e2e_recording.py``)."""

import functools
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fishbot import schema
from fishbot.cli.record import parse_args
from fishbot.recording import recorder as rec
from fishbot.recording import scene as scene_writer
from fishbot.recording import workers
from fishbot.recording.configuration import RecordConfig
from fishbot.recording.inspect import contact_sheet, episode_video, load_dataset
from fishbot.recording.plan import make_plan


def smoke(root: Path, *extra: str) -> RecordConfig:
    return parse_args(["--recipe=fishbot_smoke", f"--root={root}", *extra])


def read_data(root: Path) -> pd.DataFrame:
    return pd.concat(pd.read_parquet(p) for p in sorted((root / "data").rglob("*.parquet"))).reset_index(
        drop=True
    )


@pytest.fixture(scope="module")
def smoke_dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("smoke") / "ds"
    result = rec.record(smoke(root))
    return root, result


def test_round_trip_features_counts_and_decoding(smoke_dataset):
    root, result = smoke_dataset
    ds = load_dataset("fishbot/smoke", root)
    fb = json.loads((root / "meta" / "fishbot.json").read_text())
    assert fb["complete"] and len(fb["episodes"]) == 4 == ds.meta.total_episodes == result.episodes
    assert ds.meta.total_frames == sum(e["frames"] for e in fb["episodes"]) == len(ds) == result.frames
    expected = schema.dataset_features()
    for key, feat in expected.items():
        assert ds.features[key]["dtype"] == feat["dtype"]
        assert tuple(ds.features[key]["shape"]) == feat["shape"]
    item = ds[5]
    assert item[schema.KEY_IMAGE].shape == (3, 64, 64)
    assert item[schema.KEY_ENV_STATE].shape == (len(schema.ENV_STATE_NAMES),)
    info = json.loads((root / "meta" / "info.json").read_text())
    assert info["features"][schema.KEY_ENV_STATE]["names"] == list(schema.ENV_STATE_NAMES)
    assert item[schema.KEY_STATE].shape == (8,) and item[schema.KEY_ACTION].shape == (4,)
    assert item["task"] == "swim through the gates of the short track"
    assert all(e["gates_passed"] == e["n_gates"] for e in fb["episodes"])  # the expert did its job
    # Every episode is reproducible from what is stored.
    for e in fb["episodes"]:
        assert {"track", "seed", "expert_seed", "fish", "randomization", "labelled", "expert_version"} <= set(
            e
        )


def test_labels_and_actions_equal_the_expert_side_computation(smoke_dataset):
    root, _ = smoke_dataset
    config = smoke(root)
    data = read_data(root)
    ds = load_dataset("fishbot/smoke", root)
    row = 0
    for scene in make_plan(config):
        frames, _ = scene_writer.rollout_scene(config, scene)  # the same scene, rolled out again
        for fish_frames in frames:
            for k, frame in enumerate(fish_frames):
                got = data.iloc[row]
                np.testing.assert_array_equal(got[schema.KEY_ACTION], frame[schema.KEY_ACTION])
                np.testing.assert_array_equal(got[schema.KEY_GATE_POSE], frame[schema.KEY_GATE_POSE])
                np.testing.assert_array_equal(
                    got[schema.KEY_GATE_POSE_NEXT], frame[schema.KEY_GATE_POSE_NEXT]
                )
                np.testing.assert_array_equal(
                    np.atleast_1d(got[schema.KEY_GATE_POSE_NEXT_VALID]),
                    frame[schema.KEY_GATE_POSE_NEXT_VALID],
                )
                np.testing.assert_array_equal(got[schema.KEY_STATE], frame[schema.KEY_STATE])
                np.testing.assert_array_equal(got[schema.KEY_ENV_STATE], frame[schema.KEY_ENV_STATE])
                if k % 40 == 0 and k + 20 < len(fish_frames):
                    # The video frame decodes to (nearly, h264 is lossy) this rendered image, and
                    # much nearer to it than to the image 2 s later.
                    decoded = ds[row][schema.KEY_IMAGE].numpy().transpose(1, 2, 0)
                    err = np.abs(decoded - frame[schema.KEY_IMAGE] / 255.0).mean()
                    other = np.abs(decoded - fish_frames[k + 20][schema.KEY_IMAGE] / 255.0).mean()
                    assert err < 0.05 and err < 0.6 * other, (err, other)
                row += 1
    assert row == len(data)


def test_labelled_and_unlabelled_frames(smoke_dataset):
    root, _ = smoke_dataset
    data = read_data(root)
    valid = np.asarray(data[schema.KEY_GATE_POSE_VALID]).reshape(-1)
    labels = np.stack(data[schema.KEY_GATE_POSE].to_numpy())
    assert set(np.unique(valid)) == {0.0, 1.0}  # the smoke recipe has one scene of each
    assert (labels[valid == 0] == 0).all() and (labels[valid == 1][:, 0] > 0).all()
    stats = json.loads((root / "meta" / "stats.json").read_text())[schema.KEY_GATE_POSE]
    np.testing.assert_allclose(stats["mean"], labels[valid == 1].mean(axis=0), rtol=1e-5)
    assert stats["count"] == [int((valid == 1).sum())]


@pytest.mark.slow  # two recordings, one with two worker processes: ~45 s on 2 busy cores
def test_same_recipe_same_dataset_images_identical(tmp_path):
    """With the lossless image dtype: identical frames, actions and labels, 1 worker or 2."""
    a = rec.record(smoke(tmp_path / "a", "--image_dtype=image"))
    b = rec.record(smoke(tmp_path / "b", "--image_dtype=image", "--workers=2"))
    da, db = read_data(a.root), read_data(b.root)
    assert len(da) == len(db)
    for key in (schema.KEY_ACTION, schema.KEY_GATE_POSE, schema.KEY_STATE, "episode_index"):
        np.testing.assert_array_equal(np.stack(da[key].to_numpy()), np.stack(db[key].to_numpy()))
    assert [x["bytes"] for x in da[schema.KEY_IMAGE]] == [x["bytes"] for x in db[schema.KEY_IMAGE]]


@pytest.mark.parametrize("image_dtype", ["video", "image"])
def test_fast_writer_records_the_plain_writers_bytes(tmp_path, monkeypatch, image_dtype):
    # Streamed encoding, sampled stats and the batched embedding against LeRobot's plain writer (PNGs
    # written and read back, no speed-ups): every file of the recording is the same.
    def files(root: Path) -> dict[str, bytes]:
        return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}

    root = tmp_path / "ds"
    config = smoke(root, f"--image_dtype={image_dtype}", "--keep_parts=false")
    plain_scene = functools.partial(scene_writer.record_scene, fast_writer=False)
    with monkeypatch.context() as m:
        m.setattr(workers, "record_scene", plain_scene)  # what the scene loop calls
        rec.record(config)
    plain = files(root)
    shutil.rmtree(root)
    rec.record(config)
    fast = files(root)
    assert any(name.endswith(".mp4" if image_dtype == "video" else ".parquet") for name in fast)
    assert sorted(fast) == sorted(plain)
    assert [name for name in fast if fast[name] != plain[name]] == []


def test_sampled_stats_tracker_equals_lerobots_episode_stats(tmp_path):
    from lerobot.datasets.compute_stats import compute_episode_stats

    from fishbot.recording.lerobot_speedups import SampledImageStats

    rng = np.random.default_rng(0)
    frames = rng.integers(0, 256, size=(137, 64, 48, 3), dtype=np.uint8)
    tracker = SampledImageStats((3, 64, 48))
    for f in frames:  # as LeRobot's encoder thread hands an (H, W, C) frame over: (H*W, C)
        tracker.update(f.reshape(-1, 3))
    streamed = {k: v if k == "count" else np.squeeze(v.reshape(1, -1, 1, 1) / 255.0, axis=0)
                for k, v in tracker.get_statistics().items()}  # fmt: skip
    paths = []
    from PIL import Image

    for i, f in enumerate(frames):
        paths.append(str(tmp_path / f"frame_{i}.png"))
        Image.fromarray(f).save(paths[-1])
    features = {"cam": {"dtype": "video", "shape": (64, 48, 3)}}
    plain = compute_episode_stats({"cam": paths}, features)["cam"]
    assert sorted(streamed) == sorted(plain)
    for k in plain:
        np.testing.assert_array_equal(streamed[k], plain[k])


def test_a_streamed_scene_with_a_lost_frame_is_refused(tmp_path, monkeypatch):
    # LeRobot's streaming encoder drops a frame when its queue is full; the recorder counts them.
    from lerobot.datasets import video_utils

    feed = video_utils.StreamingVideoEncoder.feed_frame
    calls = {"n": 0}

    def lossy(self, key, image):
        calls["n"] += 1
        if calls["n"] != 7:
            feed(self, key, image)

    monkeypatch.setattr(video_utils.StreamingVideoEncoder, "feed_frame", lossy)
    config = smoke(tmp_path / "x")
    with pytest.raises(RuntimeError, match="expected"):
        scene_writer.record_scene(config, make_plan(config)[0], tmp_path)
    assert not (tmp_path / make_plan(config)[0].name).exists()


def test_inspection_outputs(smoke_dataset, tmp_path):
    root, _ = smoke_dataset
    ds = load_dataset("fishbot/smoke", root)
    sheet = contact_sheet(ds, tmp_path / "sheet.png", n=8)
    video = episode_video(ds, 1, tmp_path / "ep1.mp4")
    import av
    import cv2

    img = cv2.imread(str(sheet))
    assert img.shape[0] > 256 and img.shape[1] == 4 * 256
    with av.open(str(video)) as container:
        n = sum(1 for _ in container.decode(video=0))
    assert n == int(ds.meta.episodes[1]["length"])
    assert (root / "README.md").read_text().count("fishbot") > 3
    assert (root / "meta" / "fishbot_sample.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--tracks=[moon]"], "unknown track"),
        (["--scenes_per_track=-1"], "scenes_per_track must be an integer >= 0"),
        (["--n_fish=0"], "n_fish must be an integer >= 1"),
        (["--unlabelled_fraction=1.5"], "unlabelled_fraction must be in"),
        (["--root=/proc/fishbot/ds"], "not writable"),
        (["--root=/etc/hostname/ds"], "not writable"),
    ],
)
def test_bad_arguments_fail_before_any_work(tmp_path, capsys, args, message):
    from fishbot.cli.record import main

    root_args = [] if any(a.startswith("--root") for a in args) else [f"--root={tmp_path / 'ds'}"]
    capsys.readouterr()
    assert main(["--recipe=fishbot_smoke", *root_args, *args]) == 2
    stderr = capsys.readouterr().err
    assert message in stderr and "Traceback" not in stderr
    assert not (tmp_path / "ds").exists() and not (tmp_path / "ds.parts").exists()


def test_existing_root_needs_resume(smoke_dataset):
    root, _ = smoke_dataset
    with pytest.raises(ValueError, match="already exists; pass --resume=true"):
        rec.record(smoke(root))


def test_unknown_recipe():
    with pytest.raises(ValueError, match="no recipe 'nope'.*fishbot_smoke"):
        parse_args(["--recipe=nope"])


def test_resume_refuses_another_recipe(smoke_dataset):
    root, _ = smoke_dataset
    with pytest.raises(ValueError, match="another recipe"):
        rec.record(smoke(root, "--resume=true", "--seed=99"))


def test_push_to_hub_offline_is_one_clear_sentence(smoke_dataset, capsys):
    from fishbot.cli.record import main

    root, _ = smoke_dataset
    capsys.readouterr()
    assert main(["--recipe=fishbot_smoke", f"--root={root}", "--resume=true", "--push_to_hub=true"]) == 1
    stderr = capsys.readouterr().err
    errors = [line for line in stderr.splitlines() if line.startswith("fishbot-record: error")]
    assert len(errors) == 1 and "could not push fishbot/smoke" in errors[0] and "HF_HUB_OFFLINE" in errors[0]
    assert "Traceback" not in stderr
    assert load_dataset("fishbot/smoke", root).meta.total_episodes == 4  # nothing lost


def test_lerobot_train_dataset_factory_loads_it(smoke_dataset, tmp_path, lerobot):
    """The stock ``lerobot-train`` (built-in ACT, toy size, offline flags) trains on the recording."""
    root, _ = smoke_dataset
    act = ["--policy.type=act", "--policy.pretrained_backbone_weights=null", "--policy.dim_model=32"]
    act += ["--policy.n_heads=2", "--policy.dim_feedforward=64", "--policy.n_encoder_layers=1"]
    act += ["--policy.n_decoder_layers=1", "--policy.n_vae_encoder_layers=1", "--policy.latent_dim=4"]
    act += ["--policy.chunk_size=5", "--policy.n_action_steps=5"]
    assert "End of training" in lerobot.train(root, tmp_path / "train", *act).log
    checkpoint = tmp_path / "train" / "checkpoints" / "000002" / "pretrained_model"
    assert (checkpoint / "model.safetensors").is_file()


def test_gate_visibility_script_counts_the_labelled_frames(smoke_root):
    """experiments/gate_visibility/run.py: one row per dataset, over its labelled frames, shares in [0, 1]."""
    import re
    from pathlib import Path

    import numpy as np
    import pandas as pd

    script = Path(__file__).resolve().parents[2] / "experiments" / "gate_visibility" / "run.py"
    out = subprocess.run(
        [sys.executable, str(script), str(smoke_root)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    ).stdout.splitlines()
    frames = pd.concat(pd.read_parquet(f) for f in sorted((smoke_root / "data").glob("**/*.parquet")))
    valid = np.concatenate([np.atleast_1d(v) for v in frames["observation.gate_pose_valid"]]) > 0.5
    labelled = int(np.sum(valid))
    azimuth = np.degrees(np.abs(np.stack(frames["observation.gate_pose"].to_numpy())[valid, 1]))
    row = out[-1].split("|")
    assert str(smoke_root) in row[1] and int(row[2].replace(",", "")) == labelled
    shares = [float(x) for x in re.findall(r"([\d.]+)%", out[-1])]
    assert len(shares) == 3 and shares[0] >= shares[1] >= shares[2] >= 0.0  # wider angles, fewer frames
    from fishbot.sim.scene import SceneConfig

    half = SceneConfig.fpv_fovy / 2
    expected = [float(f"{np.mean(azimuth > limit):.1%}"[:-1]) for limit in (30.0, half, 60.0)]
    assert shares == expected  # the printed shares are the labels' own, at the camera's half angle
    bad = subprocess.run(
        [sys.executable, str(script), str(smoke_root / "meta")], capture_output=True, text=True
    )
    assert bad.returncode != 0 and "not a recorded LeRobot dataset" in bad.stderr
