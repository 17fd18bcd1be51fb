"""The stock ``lerobot-train`` on fishbot data: bad datasets are refused before any step with a
sentence that says what to do; the built-in Diffusion baseline trains offline."""

import json

import pytest

from fishbot import schema


@pytest.fixture(scope="module")
def derived(smoke_root, tmp_path_factory):
    """The smoke dataset without its gate labels, and without its camera (LeRobot's own dataset tools)."""
    from lerobot.datasets.dataset_tools import remove_feature
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    base = tmp_path_factory.mktemp("derived")
    src = LeRobotDataset("fishbot/smoke", root=smoke_root, video_backend="pyav")
    labels = [schema.KEY_GATE_POSE, schema.KEY_GATE_POSE_VALID]
    remove_feature(src, labels, output_dir=base / "no_labels", repo_id="fishbot/smoke")
    remove_feature(src, schema.KEY_IMAGE, output_dir=base / "no_image", repo_id="fishbot/smoke")
    remove_feature(src, schema.KEY_ENV_STATE, output_dir=base / "no_env_state", repo_id="fishbot/smoke")
    return base


@pytest.fixture(scope="module")
def unlabelled_root(tmp_path_factory):
    """The smoke recipe recorded with every frame unlabelled (the feature exists, the flag is 0)."""
    from fishbot.cli.record import parse_args
    from fishbot.recording.recorder import record

    root = tmp_path_factory.mktemp("unlabelled") / "ds"
    record(parse_args(["--recipe=fishbot_smoke", f"--root={root}", "--unlabelled_fraction=1.0"]))
    return root


def test_a_dataset_without_gate_labels(derived, tmp_path, lerobot):
    log = lerobot.train(derived / "no_labels", tmp_path / "a", "--policy.type=cmvae", check=False).log
    assert "has no 'observation.gate_pose' feature" in log and "--policy.type=bc_img" in log
    assert not (tmp_path / "a" / "checkpoints").exists()  # refused before any step
    # The image-only VAE needs no labels, so the same dataset trains it.
    lerobot.train(derived / "no_labels", tmp_path / "b", "--policy.type=bc_img")
    assert (tmp_path / "b" / "checkpoints" / "last" / "pretrained_model" / "model.safetensors").is_file()


def test_a_dataset_with_every_frame_unlabelled(unlabelled_root, tmp_path, lerobot):
    log = lerobot.train(unlabelled_root, tmp_path / "a", "--policy.type=bc_reg", check=False).log
    assert "no frame of the dataset is labelled" in log


def test_a_dataset_recorded_before_the_school_input(derived, tmp_path, lerobot):
    school = "--policy.state_inputs=[u,v,w,r,lane]"
    log = lerobot.train(
        derived / "no_env_state", tmp_path / "a", "--policy.type=cmvae", school, check=False
    ).log
    assert "recorded before fishbot wrote the school's lane" in log
    assert not (tmp_path / "a" / "checkpoints").exists()


def test_a_dataset_without_the_camera(derived, tmp_path, lerobot):
    log = lerobot.train(derived / "no_image", tmp_path / "a", "--policy.type=bc_full", check=False).log
    assert "needs the camera feature 'observation.images.fpv'" in log


def test_builtin_diffusion_trains_offline(smoke_root, tmp_path, lerobot):
    """The README's Diffusion flags: no torchvision download, a UNet small enough for 64×64 frames."""
    diffusion = ["--policy.type=diffusion", "--policy.pretrained_backbone_weights=null"]
    diffusion += ["--policy.down_dims=[32,64]", "--policy.diffusion_step_embed_dim=32"]
    diffusion += ["--policy.horizon=16", "--policy.n_action_steps=8", "--policy.drop_n_last_frames=7"]
    log = lerobot.train(smoke_root, tmp_path / "d", *diffusion).log
    assert "End of training" in log
    ckpt = tmp_path / "d" / "checkpoints" / "last" / "pretrained_model"
    assert json.loads((ckpt / "config.json").read_text())["type"] == "diffusion"
