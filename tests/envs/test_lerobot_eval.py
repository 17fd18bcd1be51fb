"""``--env.type=fishbot`` through the stock ``lerobot-eval`` (its entry point in this process, toy size;
the console script itself: ``tests/e2e/test_e2e_lerobot_eval.py``)."""

import json
from pathlib import Path

import pytest


def run_eval(lerobot, tmp_path: Path, *args: str, cli: bool = False) -> dict:
    """``lerobot-eval`` of the gate expert on the short track; the ``eval_info.json`` it wrote."""
    out = tmp_path / "eval"
    lerobot.run(
        "lerobot-eval",
        "--policy.type=gate_expert",
        "--policy.device=cpu",
        "--env.type=fishbot",
        "--env.task=short",
        "--env.observe_gate_pose=true",
        "--eval.use_async_envs=false",
        f"--output_dir={out}",
        *args,
        cli=cli,
    )
    return json.loads((out / "eval_info.json").read_text())


def check_expert_passes_everything(info: dict, n_episodes: int) -> None:
    overall = info["overall"]
    assert overall["n_episodes"] == n_episodes
    # sum_reward is the fraction of gates passed; the expert passes all of them.
    assert overall["avg_sum_reward"] == pytest.approx(1.0)
    assert overall["pc_success"] == 100.0
    videos = overall["video_paths"]
    assert videos and all(Path(v).stat().st_size > 1000 for v in videos)


def test_lerobot_eval_reads_gate_fraction_and_success(tmp_path, lerobot):
    info = run_eval(lerobot, tmp_path, "--env.n_fish=1", "--eval.n_episodes=2", "--eval.batch_size=2")
    check_expert_passes_everything(info, 2)


def test_lerobot_eval_partial_gate_fraction(tmp_path, lerobot):
    """A too-short time limit: the metric is the real fraction, not a constant."""
    args = ["--env.episode_length=45", "--eval.n_episodes=1", "--eval.batch_size=1"]
    overall = run_eval(lerobot, tmp_path, *args)["overall"]
    assert overall["avg_sum_reward"] == pytest.approx(1 / 3)  # 4.5 s: gate 0 (3 m) only
    assert overall["pc_success"] == 0.0
