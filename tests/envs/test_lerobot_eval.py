"""``--env.type=fishbot`` through the real ``lerobot-eval`` CLI (subprocess, toy size)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

LEROBOT_EVAL = str(Path(sys.executable).with_name("lerobot-eval"))


def run_eval(tmp_path: Path, *args: str) -> dict:
    out = tmp_path / "eval"
    cmd = [
        LEROBOT_EVAL,
        "--policy.type=gate_expert",
        "--policy.device=cpu",
        "--env.type=fishbot",
        "--env.task=short",
        "--env.observe_gate_pose=true",
        "--eval.use_async_envs=false",
        f"--output_dir={out}",
        *args,
    ]
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl"}
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads((out / "eval_info.json").read_text())


@pytest.mark.parametrize(("n_fish", "extra"), [(1, ["--eval.batch_size=2"]), (3, [])])
def test_lerobot_eval_reads_gate_fraction_and_success(tmp_path, n_fish, extra):
    info = run_eval(tmp_path, f"--env.n_fish={n_fish}", f"--eval.n_episodes={max(2, n_fish)}", *extra)
    overall = info["overall"]
    assert overall["n_episodes"] == max(2, n_fish)
    # sum_reward is the fraction of gates passed; the expert passes all of them.
    assert overall["avg_sum_reward"] == pytest.approx(1.0)
    assert overall["pc_success"] == 100.0
    videos = overall["video_paths"]
    assert videos and all(Path(v).stat().st_size > 1000 for v in videos)


def test_lerobot_eval_partial_gate_fraction(tmp_path):
    """A too-short time limit: the metric is the real fraction, not a constant."""
    info = run_eval(tmp_path, "--env.episode_length=45", "--eval.n_episodes=1", "--eval.batch_size=1")
    overall = info["overall"]
    assert overall["avg_sum_reward"] == pytest.approx(1 / 3)  # 4.5 s: gate 0 (3 m) only
    assert overall["pc_success"] == 0.0
