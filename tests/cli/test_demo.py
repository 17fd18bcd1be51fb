"""``fishbot-demo`` end to end on a short track: summary, printed lines, plot and a streamed video."""

import json

import av

from fishbot.cli.demo import DemoConfig, format_summary, run_demo


def test_demo_writes_summary_plot_and_video(tmp_path):
    cfg = DemoConfig(task="short", n_fish=2, max_steps=15, output_dir=str(tmp_path), view="overview")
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
    summary = run_demo(DemoConfig(task="short", n_fish=1, video=False, output_dir=str(tmp_path)))
    fish = summary["fish"][0]
    assert fish["success"] and fish["termination"] == "success" and fish["steps"] == summary["steps"]
    assert summary["outputs"]["video"] is None and not (tmp_path / "demo.mp4").exists()
