"""``fishbot-demo`` end to end on a short track: summary, printed lines, plot and a streamed video."""

import json

import av
import pytest

from fishbot.cli.demo import DemoConfig, format_summary, run_demo


def test_demo_writes_summary_plot_and_video(tmp_path):
    cfg = DemoConfig(
        policy="expert", task="short", n_fish=2, max_steps=15, output_dir=str(tmp_path), view="overview"
    )
    summary = run_demo(cfg)
    assert summary["steps"] == 15 and summary["controller"] == "gate_expert"
    assert [f["termination"] for f in summary["fish"]] == ["max_steps", "max_steps"]
    assert all(f["steps"] == 15 and f["time_s"] == 1.5 for f in summary["fish"])
    assert json.loads((tmp_path / "summary.json").read_text())["steps"] == 15
    assert (tmp_path / "trajectories.png").stat().st_size > 10_000
    with av.open(str(tmp_path / "demo.mp4")) as container:
        frames = sum(1 for _ in container.decode(video=0))
    assert frames == 16  # the reset's frame and one per step
    lines = format_summary(summary).splitlines()
    assert lines[0].startswith("short (kinematic, gate_expert, seed 0): 15 steps = 1.5 s simulated")
    assert "stopped at max_steps after 1.5 s" in lines[1] and lines[-1].endswith("summary.json")


def test_demo_runs_to_the_end_without_video(tmp_path):
    cfg = DemoConfig(policy="expert", task="short", n_fish=1, video=False, output_dir=str(tmp_path))
    summary = run_demo(cfg)
    fish = summary["fish"][0]
    assert fish["success"] and fish["termination"] == "success" and fish["steps"] == summary["steps"]
    assert summary["outputs"]["video"] is None and not (tmp_path / "demo.mp4").exists()


def test_demo_flies_the_zoo_cmvae_by_default_and_prints_its_row(tmp_path):
    from fishbot.zoo.registry import Registry

    newest = Registry.load().versions("cmvae")[-1]
    summary = run_demo(DemoConfig(task="short", n_fish=1, video=False, output_dir=str(tmp_path)))
    assert summary["controller"] == f"BC_unc (cmvae@{newest})"
    fish = summary["fish"][0]
    header, rule, row = summary["table"]
    assert header.startswith("| strategy | gates traversed | rate | 95 % Wilson |")
    assert rule.startswith("|---|")
    assert row.startswith(f"| BC_unc (cmvae@{newest}) | {fish['gates_passed']}/{fish['n_gates']} |")
    assert row in format_summary(summary)


def test_demo_with_a_bad_policy_says_so_and_writes_nothing(tmp_path):
    out = tmp_path / "demo"
    with pytest.raises(ValueError, match="no zoo entry named 'nope'"):
        run_demo(DemoConfig(policy="nope", task="short", output_dir=str(out)))
    assert not out.exists()
