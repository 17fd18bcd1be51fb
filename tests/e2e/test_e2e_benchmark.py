"""``fishbot-benchmark``, the real console script, end to end at toy size: two strategies, table, JSON,
plots, videos, and counts that are the env's own."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fishbot.benchmark.suites import get_suite

BIN = Path(sys.executable).parent
ENV = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl"}


def bench(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [str(BIN / "fishbot-benchmark"), "--progress=false", *args],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=600,
    )
    assert (proc.returncode == 0) == check, proc.stderr[-3000:]
    return proc


@pytest.fixture(scope="module")
def toy_checkpoint(tmp_path_factory):
    from fishbot.policies.reference import save_toy_checkpoint

    return save_toy_checkpoint(tmp_path_factory.mktemp("ckpt") / "pretrained_model", "bc_full")


def test_two_strategies_write_table_json_plots_and_videos_with_the_envs_counts(toy_checkpoint, tmp_path):
    out = tmp_path / "run"
    proc = bench(
        "--suite=smoke",
        f"--policy.path={toy_checkpoint}",
        "--expert=true",
        f"--output_dir={out}",
        "--batch_trials=1",
    )
    table = (out / "table.md").read_text()
    assert "| BC_full | short |" in table and "| Expert | short |" in table
    for name in ("BC_full", "Expert"):
        assert (out / f"trajectories_{name}.png").stat().st_size > 10_000
        assert (out / f"{name}.mp4").stat().st_size > 1_000
    results = json.loads((out / "results.json").read_text())
    for name in ("BC_full", "Expert"):  # the worst trial is drawn where a fish failed, and only there
        mine = [t for t in results["trials"] if t["strategy"] == name]
        any_failed = not all(f["success"] for t in mine for f in t["fish"])
        assert (out / f"worst_{name}.png").is_file() == any_failed
    assert not (out / "worst_Expert.png").exists()
    assert "policy-driven" in proc.stdout and "env only" in proc.stdout
    timing = json.loads((out / "timing.json").read_text())
    assert {(t["strategy"], t["condition"]) for t in timing} == {
        (s, c) for s in ("BC_full", "Expert") for c in ("short", "short_random")
    }
    for t in timing:
        assert t["steps"] > 0 and t["env_only_steps_per_s"] > 0 and t["policy_steps_per_s"] > 0
        # ratio = env-only time / policy-driven time of the same steps
        assert t["ratio"] == pytest.approx(t["policy_steps_per_s"] / t["env_only_steps_per_s"], rel=0.05)
    results = json.loads((out / "results.json").read_text())
    assert [s["name"] for s in results["strategies"]] == ["BC_full", "Expert"]
    assert len(results["trials"]) == 2 * 3
    expert = results["summary"]["Expert"]["all"]
    assert expert["gates_passed"] == expert["gates_total"] == 2 * 2 * 3 + 3

    # The counts are the env's own: the same trial run here by hand gives the same info.
    from fishbot.benchmark.trial import fish_results
    from fishbot.envs.configs import FishbotEnv
    from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
    from fishbot.rollout import PolicyActor, rollout

    cond = get_suite("smoke").conditions[0]
    env = FishSchoolVectorEnv(config=cond.trial_config(1), observe_fpv=True)
    actor = PolicyActor.from_pretrained(toy_checkpoint, FishbotEnv(), device="cpu")
    episode = rollout(env, actor, seed=cond.trial_seed(1))
    env.close()
    trial = next(t for t in results["trials"] if t["strategy"] == "BC_full" and t["trial"] == 1)
    info = episode.final_info
    assert [f["gates_passed"] for f in trial["fish"]] == info["gates_passed"].tolist()
    assert [f["collisions"] for f in trial["fish"]] == info["collisions"].tolist()
    assert [f["termination"] for f in trial["fish"]] == list(info["termination"])
    assert trial["fish"] == [vars(f) for f in fish_results(episode, env.school.control_dt)]
