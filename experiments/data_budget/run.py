"""Data-budget study: held-out gate rate against the number of training scenes, per policy type.

    python experiments/data_budget/run.py --dataset_root=outputs/datasets/fishbot/broad_train \
        --scenes 8 24 64 --policy_types bc_full cmvae --steps=2000 \
        --out=docs/results/heldout-kinematic-data-budget -- --policy.device=cpu --num_workers=1 --log_freq=100

For each policy type and scene count ``n`` it trains on the first ``n`` scenes of the dataset (one
``fishbot-train`` run through ``fishbot.training``, ``--dataset.episodes`` set to their episodes; the
CM-VAE trains jointly) for the same number of steps, then benchmarks every checkpoint on the
``heldout`` suite with ``fishbot-benchmark`` (one output folder, so the table holds every run). Both
steps resume: a finished run or trial is not redone. Writes the benchmark's table, JSON and plots
under ``--out``, plus ``budget.md`` (rate and 95 % interval per run) and ``budget.png`` (rate against
scenes). Extra arguments after ``--`` go to every ``lerobot-train`` call.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from fishbot.policies import LEARNED_POLICY_TYPES
from fishbot.policies.strategy import strategy_name
from fishbot.training import TrainConfig, split_passthrough, train
from fishbot.training.configuration import DatasetArgs, PolicyArgs


def scene_episodes(root: Path) -> list[list[int]]:
    """The episode indices of each scene of a fishbot dataset, in scene order."""
    episodes = json.loads((root / "meta" / "fishbot.json").read_text())["episodes"]
    scenes: dict[int, list[int]] = {}
    for e in episodes:
        scenes.setdefault(int(e["scene"]), []).append(int(e["episode_index"]))
    return [sorted(scenes[s]) for s in sorted(scenes)]


def plot(rows: list[dict], path: Path) -> None:
    """Gate rate with its 95 % interval against the number of scenes, one line per strategy."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for name in dict.fromkeys(r["strategy"] for r in rows):
        mine = [r for r in rows if r["strategy"] == name]
        x = [r["scenes"] for r in mine]
        y = [100 * r["rate"] for r in mine]
        err = [
            [100 * (r["rate"] - r["ci95"][0]) for r in mine],
            [100 * (r["ci95"][1] - r["rate"]) for r in mine],
        ]
        ax.errorbar(x, y, yerr=err, marker="o", capsize=3, label=name)
    ax.set_xscale("log")
    ax.minorticks_off()
    ax.set_xticks(sorted({r["scenes"] for r in rows}), [str(s) for s in sorted({r["scenes"] for r in rows})])
    ax.set_xlabel("training scenes")
    ax.set_ylabel("held-out gates passed (%)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv: list[str] | None = None) -> None:
    """Train, benchmark, tabulate and plot every (policy type, scene count) run."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset_root", required=True)
    p.add_argument("--scenes", type=int, nargs="+", default=[8, 24, 64])
    p.add_argument("--policy_types", nargs="+", default=["cmvae", "bc_full"], choices=LEARNED_POLICY_TYPES)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--train_dir", default="outputs/train/data_budget")
    p.add_argument("--out", default="outputs/data_budget")
    argv, extra = split_passthrough(sys.argv[1:] if argv is None else argv)
    a = p.parse_args(argv)
    root = Path(a.dataset_root)
    scenes = scene_episodes(root)
    if max(a.scenes) > len(scenes) or min(a.scenes) < 1:
        p.error(f"--scenes must lie in 1..{len(scenes)} (the scenes of {root}), got {a.scenes}")
    out = Path(a.out)
    labels, paths, runs = [], [], []
    for policy_type in a.policy_types:
        for n in sorted(a.scenes):
            run = Path(a.train_dir) / f"{policy_type}_{n}"
            episodes = [e for s in scenes[:n] for e in s]
            config = TrainConfig(
                policy=PolicyArgs(type=policy_type),
                dataset=DatasetArgs(root=str(root)),
                schedule="joint",
                steps=a.steps,
                save_freq=a.steps,
                output_dir=str(run),
            )
            train(config, [f"--dataset.episodes=[{','.join(map(str, episodes))}]", *extra])
            label = f"{strategy_name(policy_type)}-{n}"
            labels.append(label)
            paths.append(str(run / "checkpoints" / "last" / "pretrained_model"))
            runs.append(
                {
                    "strategy": strategy_name(policy_type),
                    "label": label,
                    "scenes": n,
                    "episodes": len(episodes),
                }
            )
            # The benchmark reuses every finished trial, so each call only runs the new checkpoint.
            bench = [str(Path(sys.executable).with_name("fishbot-benchmark")), "--suite=heldout"]
            bench += [f"--policy.path={x}" for x in paths] + [f"--labels=[{','.join(labels)}]"]
            bench += ["--video=false", "--time_env=false", f"--output_dir={out}"]
            print("+ " + " ".join(bench), flush=True)
            subprocess.run(bench, check=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})
    summary = json.loads((out / "results.json").read_text())["summary"]
    rows = [r | summary[r["label"]]["all"] for r in runs]
    lines = [
        f"Held-out gate rate against training scenes ({a.steps} steps each, batch 64, `{root.name}`):",
        "",
        "| strategy | scenes | episodes | gates traversed | rate | 95 % Wilson |",
        "|---|---:|---:|---|---|---|",
    ]
    lines += [
        f"| {r['strategy']} | {r['scenes']} | {r['episodes']} | {r['gates_passed']}/{r['gates_total']} | "
        f"{100 * r['rate']:.2f} % | {100 * r['ci95'][0]:.1f}–{100 * r['ci95'][1]:.1f} % |"
        for r in rows
    ]
    (out / "budget.md").write_text("\n".join(lines) + "\n")
    plot(rows, out / "budget.png")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
