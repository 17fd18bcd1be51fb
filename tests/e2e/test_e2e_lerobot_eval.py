"""The real ``lerobot-eval`` console script (a subprocess: its own import, plugin discovery and argv) on a
school of three fish with the gate expert."""

import json
from pathlib import Path

import pytest


def test_the_lerobot_eval_console_script_evaluates_a_school(tmp_path, lerobot):
    out = tmp_path / "eval"
    lerobot.run(
        "lerobot-eval",
        "--policy.type=gate_expert",
        "--policy.device=cpu",
        "--env.type=fishbot",
        "--env.task=short",
        "--env.observe_gate_pose=true",
        "--env.n_fish=3",
        "--eval.n_episodes=3",
        "--eval.use_async_envs=false",
        f"--output_dir={out}",
        cli=True,
    )
    overall = json.loads((out / "eval_info.json").read_text())["overall"]
    assert overall["n_episodes"] == 3
    # sum_reward is the fraction of gates passed; the expert passes all of them.
    assert overall["avg_sum_reward"] == pytest.approx(1.0)
    assert overall["pc_success"] == 100.0
    videos = overall["video_paths"]
    assert videos and all(Path(v).stat().st_size > 1000 for v in videos)
