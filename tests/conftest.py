"""Test-wide settings (headless EGL rendering, an offline Hugging Face Hub) and shared fixtures."""

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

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


class LeRobotCLI:
    """The stock LeRobot CLIs as subprocesses (offline, CPU, toy size); every call must succeed."""

    def __init__(self) -> None:
        self.env = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl"}
        self.bin = Path(sys.executable).parent

    def run(
        self,
        exe: str,
        *args: str,
        launcher: tuple[str, ...] = (),
        check: bool = True,
        env: dict[str, str] | None = None,
    ) -> subprocess.CompletedProcess:
        """Run ``exe`` (e.g. ``lerobot-eval``); returns the finished process (stdout + stderr in ``.log``).
        With ``check`` (default) it must succeed; without, it must fail. ``env`` adds variables."""
        cmd = [
            *(str(self.bin / part) if i == 0 else part for i, part in enumerate(launcher)),
            str(self.bin / exe),
        ]
        # Output goes to files and the command gets its own session: a torchrun rank that hangs in
        # torch's gloo teardown after the command itself has exited (seen with lerobot-train) must
        # neither hold a pipe open nor outlive the test.
        with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
            child = subprocess.Popen(
                [*cmd, *args],
                stdout=out,
                stderr=err,
                text=True,
                env={**self.env, **(env or {})},
                start_new_session=True,
            )
            try:
                child.wait(timeout=600)
            finally:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(child.pid, signal.SIGKILL)
            out.seek(0)
            err.seek(0)
            proc = subprocess.CompletedProcess(child.args, child.returncode, out.read(), err.read())
        assert (proc.returncode == 0) == check, proc.stderr[-3000:]
        proc.log = proc.stdout + proc.stderr
        return proc

    def train(
        self,
        root: Path,
        out: Path,
        *args: str,
        steps: int = 2,
        batch_size: int = 4,
        launcher: tuple[str, ...] = (),
        check: bool = True,
        env: dict[str, str] | None = None,
    ) -> subprocess.CompletedProcess:
        """``lerobot-train`` on the smoke dataset (``fishbot/smoke``) at ``root``, saving at the end."""
        return self.run(
            "lerobot-train",
            "--policy.device=cpu",
            "--policy.push_to_hub=false",
            "--dataset.repo_id=fishbot/smoke",
            f"--dataset.root={root}",
            "--dataset.video_backend=pyav",
            f"--steps={steps}",
            f"--batch_size={batch_size}",
            "--num_workers=0",
            "--log_freq=1",
            f"--save_freq={steps}",
            "--env_eval_freq=0",
            f"--output_dir={out}",
            *args,
            launcher=launcher,
            check=check,
            env=env,
        )


@pytest.fixture(scope="session")
def lerobot() -> LeRobotCLI:
    """The stock LeRobot CLIs (see :class:`LeRobotCLI`)."""
    return LeRobotCLI()
