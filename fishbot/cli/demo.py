"""``fishbot-demo``: a school of fish swims a gate track; writes a trajectory plot, a video and a summary.

By default the zoo's newest CM-VAE (BC_unc) flies the paper's 3-fish noisy S-track from its 64×64
camera images, loaded and stepped as ``lerobot-eval`` steps a checkpoint; the demo prints its
Table-1-style row (one trial of the paper's protocol: 45 gate traversals). ``--policy=expert`` flies
the privileged :class:`~fishbot.expert.gate_expert.GateExpert` (true gate poses in) instead. Every
actor runs through :func:`fishbot.rollout.rollout`, the episode loop every fishbot caller shares.

Examples::

    fishbot-demo                                   # zoo cmvae, 3 fish, noisy S-track, kinematic
    fishbot-demo --policy=expert                   # the privileged expert
    fishbot-demo --policy=bc_full@0.1.0 --output_dir=outputs/demo_bc_full
    fishbot-demo --policy=expert --task=circle --n_fish=5 --motion_mode=dynamic --output_dir=outputs/circle
    fishbot-demo --randomize=true --seed=3 --video=false
"""

from __future__ import annotations

import json
import sys
import time
from contextlib import closing, nullcontext
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from tqdm import tqdm

from fishbot import viz
from fishbot.benchmark.report import PAPER_TABLE1, metrics, table_header, table_row
from fishbot.benchmark.suites import get_suite
from fishbot.benchmark.trial import EpisodeRecorder, FishResult, fish_results
from fishbot.cli.common import check_output_dir, check_positive, parse_config, run_main
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.policies.checkpoint import checkpoint_kind
from fishbot.policies.strategy import EXPERT, strategy_name
from fishbot.rollout import Actor, ExpertActor, Step, rollout

VIEWS = ("map", "overview", "chase")


@dataclass
class DemoConfig:
    """Run a school of fish through a gate track and save a plot, a video and a JSON summary."""

    policy: str = "cmvae"
    """Who flies: a zoo entry ``NAME[@VERSION]`` (newest version by default; ``fishbot-zoo list``), a
    checkpoint folder (``pretrained_model``), or ``expert`` (the privileged gate expert)."""
    task: str = "noisy_s_curve"
    """Track name (fishbot.tracks.TRACKS): straight, s_curve, circle, noisy_s_curve, short."""
    n_fish: int = 3
    """Number of fish swimming together in the shared scene (>= 1)."""
    motion_mode: str = "kinematic"
    """``kinematic`` (paper's Eq. 1-5) or ``dynamic`` (MuJoCo rigid body + motion controller)."""
    seed: int = 0
    """Seed of the episode (domain randomisation and start jitter when randomize is on)."""
    randomize: bool = False
    """Domain randomisation: water colour, fog, light, gate colour and start pose."""
    output_dir: str = "outputs/demo"
    """Folder for trajectories.png, demo.mp4 and summary.json (created if missing)."""
    fps: int | None = None
    """Video playback rate (frames/s); default: the env's control rate, i.e. real time."""
    video: bool = True
    """Render and write demo.mp4 (the ``view`` panel next to every fish's FPV); off is faster."""
    max_steps: int | None = None
    """Stop after this many control steps; default: the env's time limit."""
    view: str = "map"
    """Video's main panel: ``map`` (schematic top view with trails and a zoom on the school),
    ``overview`` (the env's top-down camera) or ``chase`` (chase camera behind fish 0)."""
    torch_threads: int = 1
    """Threads of torch's CPU inference (as ``fishbot-benchmark``): a 64x64 CNN gains little from more,
    and its spinning threads stall while the renderer and the video encoder share the cores."""


class Pilot(NamedTuple):
    """Who flies the demo, resolved once from ``--policy``."""

    folder: Path | None
    """The checkpoint folder (hash-checked for a zoo entry); None for the expert."""
    strategy: str
    """The paper's name (``BC_unc``, ``Expert``)."""
    name: str
    """The table's name: ``BC_unc (cmvae@0.2.0)``, with the folder for a checkpoint path."""


def resolve_pilot(policy: str) -> Pilot:
    """The :class:`Pilot` of ``--policy``: the expert, a checkpoint folder, or a zoo entry.

    Raises:
        ValueError: neither a checkpoint folder nor a zoo entry on this machine (one sentence).
    """
    from fishbot.zoo.registry import Registry

    if policy == EXPERT:
        return Pilot(None, strategy_name(EXPERT), strategy_name(EXPERT))
    if Path(policy).exists() or "/" in policy or policy.startswith("."):
        # A path, not a zoo name: say what is wrong with the folder, not "no zoo entry named ...".
        kind, _ = checkpoint_kind(Path(policy))
        strategy = strategy_name(kind)
        return Pilot(Path(policy), strategy, f"{strategy} ({policy})")
    registry = Registry.load()
    entry = registry.resolve(policy)
    return Pilot(registry.require_local(entry), entry.strategy, f"{entry.strategy} ({entry.ref})")


def make_actor(pilot: Pilot, env: FishSchoolVectorEnv, torch_threads: int = 1) -> Actor:
    """The actor that drives the school: the expert or the pilot's checkpoint.

    Args:
        pilot: who flies.
        env: the school env.
        torch_threads: torch's CPU threads for a checkpoint (set process-wide).

    Returns:
        The actor.
    """
    if pilot.folder is None:
        return ExpertActor.for_env(env)
    import torch

    from fishbot.rollout import load_policy_actor

    torch.set_num_threads(torch_threads)
    actor = load_policy_actor(pilot.folder)
    actor.name = pilot.name
    return actor


def table(pilot: Pilot, fish: list[FishResult], task: str, n_fish: int) -> list[str]:
    """The episode as a Table-1-style Markdown table: the header and the pilot's row.

    The paper's rate of the pilot's strategy is added on its protocol (the ``paper`` suite's scene).
    """
    protocol = get_suite("paper").conditions[0]
    paper_protocol = (task, n_fish) == (protocol.task, protocol.n_fish)
    paper = PAPER_TABLE1.get(pilot.strategy)
    paper_cell = (f"{paper:.2f} %" if paper is not None else "–") if paper_protocol else None
    row = table_row(pilot.name, metrics([{"fish": [asdict(f) for f in fish]}]), None, paper_cell)
    return [*table_header(condition=False, paper=paper_protocol), row]


def validate(cfg: DemoConfig) -> None:
    """Refuse a bad flag with one sentence before anything is built or written.

    Raises:
        ValueError: the flag, what was wrong, and the allowed values.
    """
    from fishbot.envs.school import MOTION_MODES
    from fishbot.tracks import get_track_spec

    if cfg.view not in VIEWS:
        raise ValueError(f"--view must be one of {VIEWS}, got {cfg.view!r}")
    if cfg.motion_mode not in MOTION_MODES:
        raise ValueError(f"--motion_mode must be one of {MOTION_MODES}, got {cfg.motion_mode!r}")
    check_positive("--n_fish", cfg.n_fish)
    check_positive("--torch_threads", cfg.torch_threads)
    if cfg.max_steps is not None:
        check_positive("--max_steps", cfg.max_steps)
    if cfg.fps is not None:
        check_positive("--fps", cfg.fps)
    get_track_spec(cfg.task)
    check_output_dir(Path(cfg.output_dir))


def run_demo(cfg: DemoConfig) -> dict[str, Any]:
    """Run one episode of the school as configured; write the outputs; return the summary dict."""
    validate(cfg)
    pilot = resolve_pilot(cfg.policy)  # a bad --policy fails here, before anything is written
    out_dir = Path(cfg.output_dir)
    env = FishSchoolVectorEnv(
        n_fish=cfg.n_fish,
        task=cfg.task,
        motion_mode=cfg.motion_mode,
        randomize=cfg.randomize,
        observe_fpv=cfg.video or pilot.folder is not None,  # the expert needs no pixels, a policy does
    )
    with closing(env):
        # Weights that do not load fail here, still before any output.
        actor = make_actor(pilot, env, cfg.torch_threads)
        out_dir.mkdir(parents=True, exist_ok=True)
        s = env.school
        n = env.num_envs
        fps = cfg.fps or int(env.metadata["render_fps"])
        max_steps = cfg.max_steps or env._max_episode_steps
        video_path = out_dir / "demo.mp4"

        t0 = time.perf_counter()
        with (
            viz.VideoWriter(video_path, fps) if cfg.video else nullcontext() as writer,
            tqdm(total=max_steps, desc=f"{cfg.task} x{n}", unit="step", leave=False) as bar,
        ):
            rec = EpisodeRecorder(env, max_steps, cfg.view, writer)

            def on_step(step: Step) -> None:
                rec.on_step(step)
                bar.update(1)
                gates = "/".join(str(int(g)) for g in step.next_info["gates_passed"])
                bar.set_postfix(gates=gates, done=int(step.done.sum()), refresh=False)

            episode = rollout(
                env, actor, seed=cfg.seed, max_steps=max_steps, on_reset=rec.on_reset, on_step=on_step
            )
        wall = time.perf_counter() - t0
        steps = len(episode)

        fish = fish_results(episode, s.control_dt)
        plot_path = viz.plot_trajectories(
            s.track,
            [rec.trajectory(i) for i in range(n)],
            out_dir / "trajectories.png",
            title=f"{cfg.task} · {cfg.motion_mode} · {actor.name} · seed {cfg.seed}",
            labels=[f"fish {i}: {f.gates_passed}/{f.n_gates} ({f.termination})" for i, f in enumerate(fish)],
        )
        summary: dict[str, Any] = {
            "track": s.track.spec.name,
            "motion_mode": cfg.motion_mode,
            "controller": actor.name,
            "seed": cfg.seed,
            "randomize": cfg.randomize,
            "n_fish": n,
            "steps": steps,
            "sim_time_s": round(steps * s.control_dt, 3),
            "wall_time_s": round(wall, 3),
            "success_rate": float(np.mean([f.success for f in fish])),
            "table": table(pilot, fish, s.track.spec.name, n),
            "fish": [asdict(f) for f in fish],
            "outputs": {
                "trajectories": str(plot_path),
                "video": str(video_path) if cfg.video else None,
                "video_fps": fps if cfg.video else None,
            },
            "config": asdict(cfg),
        }
        if s.randomize:
            summary["randomization"] = s.randomization_values
        summary_path = out_dir / "summary.json"
        summary_path.write_text(json.dumps(summary, indent=2) + "\n")
        summary["outputs"]["summary"] = str(summary_path)
        return summary


def format_summary(summary: dict[str, Any]) -> str:
    """Human-readable lines of :func:`run_demo`'s summary."""
    lines = [
        f"{summary['track']} ({summary['motion_mode']}, {summary['controller']}, seed {summary['seed']}): "
        f"{summary['steps']} steps = {summary['sim_time_s']:.1f} s simulated, "
        f"{summary['wall_time_s']:.1f} s wall time"
    ]
    for i, f in enumerate(summary["fish"]):
        coll = "collision" if f["collisions"] == 1 else "collisions"
        if f["success"]:
            outcome = "success"
        elif f["termination"] == "max_steps":
            outcome = "stopped at max_steps"
        else:
            outcome = f"failed ({f['termination']})"
        lines.append(
            f"  fish {i}: {f['gates_passed']}/{f['n_gates']} gates, {f['collisions']} {coll}, {outcome}"
            f" after {f['time_s']:.1f} s"
        )
    out = summary["outputs"]
    lines += ["", *summary["table"], ""]
    lines.append(f"  trajectories: {out['trajectories']}")
    if out["video"]:
        lines.append(f"  video:        {out['video']} ({out['video_fps']} fps)")
    lines.append(f"  summary:      {out['summary']}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """Console entry point ``fishbot-demo``.

    Args:
        argv: command-line arguments (default: ``sys.argv[1:]``).
    """

    def body() -> None:
        args = sys.argv[1:] if argv is None else argv
        summary = run_demo(parse_config(DemoConfig, args))  # bad input: one sentence, no output
        print(format_summary(summary))

    sys.exit(run_main("fishbot-demo", body))


if __name__ == "__main__":
    main()
