"""Test-wide settings (headless EGL rendering, an offline Hugging Face Hub) and shared fixtures."""

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")  # two pytest workers on two cores: no oversubscription
os.environ.setdefault("HF_HUB_OFFLINE", "1")


@pytest.fixture(scope="session")
def smoke_root(tmp_path_factory):
    """The ``fishbot_smoke`` recipe recorded once per test process (a real LeRobot dataset)."""
    from fishbot.cli.record import parse_args
    from fishbot.recording.recorder import record

    root = tmp_path_factory.mktemp("smoke_shared") / "ds"
    record(parse_args(["--recipe=fishbot_smoke", f"--root={root}"]))
    return root
