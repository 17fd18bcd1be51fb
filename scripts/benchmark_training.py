"""``lerobot-train`` CM-VAE throughput against a plain PyTorch loop over already-decoded tensors.

Usage: ``python scripts/benchmark_training.py --root outputs/datasets/fishbot/paper_train [--steps 60]``.

* **plain**: the frames decoded once into memory, normalised like LeRobot's processor would, then
  ``policy.forward`` + Adam at the same batch size — no dataloader, no video decoding;
* **lerobot-train**: the stock CLI on the same dataset (video decoded with pyav by its dataloader);
  samples/s are read from its own log lines (median after warm-up).

Prints both and the ratio (goal >= 0.8).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch


def plain_loop(root: Path, repo_id: str, batch_size: int, steps: int) -> float:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from fishbot import schema
    from fishbot.policies.cmvae.reference import build_policy

    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    n = min(len(ds), batch_size * 8)
    items = [ds[i] for i in range(n)]
    stats = ds.meta.stats
    lo, hi = (torch.as_tensor(stats[schema.KEY_ACTION][k], dtype=torch.float32) for k in ("min", "max"))
    mean, std = (
        torch.as_tensor(stats[schema.KEY_GATE_POSE][k], dtype=torch.float32) for k in ("mean", "std")
    )
    data = {
        schema.KEY_IMAGE: torch.stack([it[schema.KEY_IMAGE] for it in items]),
        schema.KEY_GATE_POSE: (torch.stack([it[schema.KEY_GATE_POSE] for it in items]) - mean) / std,
        schema.KEY_GATE_POSE_VALID: torch.stack([it[schema.KEY_GATE_POSE_VALID] for it in items]),
        schema.KEY_ACTION: (torch.stack([it[schema.KEY_ACTION] for it in items]) - lo) / (hi - lo) * 2 - 1,
    }
    policy = build_policy("cmvae").train()
    opt = torch.optim.Adam(policy.get_optim_params(), lr=1e-3)
    g = torch.Generator().manual_seed(0)
    t0 = None
    for step in range(steps):
        if step == 5:
            t0 = time.perf_counter()
        idx = torch.randint(0, n, (batch_size,), generator=g)
        loss, _ = policy.forward({k: v[idx] for k, v in data.items()})
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
        opt.step()
    return batch_size * (steps - 5) / (time.perf_counter() - t0)


def lerobot_train(root: Path, repo_id: str, batch_size: int, steps: int, workers: int) -> float:
    exe = str(Path(sys.executable).with_name("lerobot-train"))
    with tempfile.TemporaryDirectory() as out:
        cmd = [exe, "--policy.type=cmvae", "--policy.device=cpu", "--policy.push_to_hub=false",
               f"--dataset.repo_id={repo_id}", f"--dataset.root={root}", "--dataset.video_backend=pyav",
               f"--steps={steps}", f"--batch_size={batch_size}", f"--num_workers={workers}", "--log_freq=5",
               f"--save_freq={steps}", "--env_eval_freq=0", f"--output_dir={out}/run"]  # fmt: skip
        proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    rates = [float(x) for x in re.findall(r"smp/s:([0-9.]+)", proc.stdout + proc.stderr)]
    return statistics.median(rates[2:] or rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--root", required=True)
    parser.add_argument("--batch_size", type=int, default=32)
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--num_workers", type=int, default=2)
    args = parser.parse_args()
    root = Path(args.root)
    repo_id = json.loads((root / "meta" / "fishbot.json").read_text())["recipe"]["repo_id"]
    plain = plain_loop(root, repo_id, args.batch_size, args.steps)
    cli = lerobot_train(root, repo_id, args.batch_size, args.steps, args.num_workers)
    cli0 = lerobot_train(root, repo_id, args.batch_size, args.steps, 0)
    print(f"\nCM-VAE, batch {args.batch_size}, {args.steps} steps, torch threads {torch.get_num_threads()}")
    print("| run | samples/s | vs plain |")
    print("|---|---:|---:|")
    print(f"| plain PyTorch loop (decoded tensors) | {plain:.0f} | 1.00 |")
    print(f"| lerobot-train, {args.num_workers} dataloader workers | {cli:.0f} | {cli / plain:.2f} |")
    print(f"| lerobot-train, 0 dataloader workers | {cli0:.0f} | {cli0 / plain:.2f} |")


if __name__ == "__main__":
    main()
