"""``lerobot-train`` CM-VAE throughput against a plain PyTorch loop over already-decoded tensors.

Usage::

    python scripts/benchmark_training.py --root outputs/datasets/fishbot/paper_train \
        --root outputs/datasets/fishbot/paper_train_img [--steps 60] [--torch_threads 1]

* **plain**: frames decoded once into memory, normalised like LeRobot's processor would, then
  ``policy.forward`` + backward + clip + Adam at the same batch size: no dataloader, no decoding;
* **lerobot-train**: the stock CLI on each ``--root`` (its frame storage, video or image, is read from
  ``meta/info.json``), with 0 and ``--num_workers`` dataloader workers; samples/s are read from its own
  log lines (median after warm-up).

All runs use ``--torch_threads`` compute threads (default: torch's default, here one per core), so
``--torch_threads 1`` on a 2-core machine leaves one core free for a dataloader worker, as a
many-core training machine would. Prints samples/s and the ratio to plain (goal >= 0.8).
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

from fishbot import schema


def plain_loop(root: Path, repo_id: str, batch_size: int, steps: int) -> float:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from fishbot.policies.cmvae.reference import build_policy

    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    n = min(len(ds), batch_size * 8)
    items = [ds[i] for i in range(n)]
    stats = ds.meta.stats

    def min_max(key: str) -> torch.Tensor:  # the policy's normalisation of labels and actions
        lo, hi = (torch.as_tensor(stats[key][k], dtype=torch.float32) for k in ("min", "max"))
        return (torch.stack([it[key] for it in items]) - lo) / (hi - lo) * 2 - 1

    data = {
        schema.KEY_IMAGE: torch.stack([it[schema.KEY_IMAGE] for it in items]),
        schema.KEY_GATE_POSE: min_max(schema.KEY_GATE_POSE),
        schema.KEY_GATE_POSE_VALID: torch.stack([it[schema.KEY_GATE_POSE_VALID] for it in items]),
        schema.KEY_ACTION: min_max(schema.KEY_ACTION),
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


def lerobot_train(root: Path, repo_id: str, batch_size: int, steps: int, workers: int, threads: int) -> float:
    exe = str(Path(sys.executable).with_name("lerobot-train"))
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "OMP_NUM_THREADS": str(threads)}
    with tempfile.TemporaryDirectory() as out:
        cmd = [exe, "--policy.type=cmvae", "--policy.device=cpu", "--policy.push_to_hub=false",
               f"--dataset.repo_id={repo_id}", f"--dataset.root={root}", "--dataset.video_backend=pyav",
               f"--steps={steps}", f"--batch_size={batch_size}", f"--num_workers={workers}", "--log_freq=5",
               f"--save_freq={steps}", "--env_eval_freq=0", f"--output_dir={out}/run"]  # fmt: skip
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    rates = [float(x) for x in re.findall(r"smp/s:([0-9.]+)", proc.stdout + proc.stderr)]
    return statistics.median(rates[2:] or rates)


def storage(root: Path) -> str:
    """``video`` or ``image``: how the dataset stores its camera frames."""
    return json.loads((root / "meta" / "info.json").read_text())["features"][schema.KEY_IMAGE]["dtype"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--root", action="append", required=True, help="a dataset root (repeatable)")
    parser.add_argument("--batch_size", type=int, default=32)
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--num_workers", type=int, default=1)
    parser.add_argument("--torch_threads", type=int, default=torch.get_num_threads())
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    roots = [Path(r) for r in args.root]
    repo_ids = [json.loads((r / "meta" / "fishbot.json").read_text())["recipe"]["repo_id"] for r in roots]
    plain = plain_loop(roots[0], repo_ids[0], args.batch_size, args.steps)
    rows = []
    for root, repo_id in zip(roots, repo_ids, strict=True):
        for workers in (0, args.num_workers):
            rate = lerobot_train(root, repo_id, args.batch_size, args.steps, workers, args.torch_threads)
            rows.append((f"lerobot-train, {storage(root)} frames, {workers} dataloader workers", rate))
    print(f"\nCM-VAE, batch {args.batch_size}, {args.steps} steps, torch threads {args.torch_threads}")
    print("| run | samples/s | vs plain |")
    print("|---|---:|---:|")
    print(f"| plain PyTorch loop (decoded tensors) | {plain:.0f} | 1.00 |")
    for name, rate in rows:
        print(f"| {name} | {rate:.0f} | {rate / plain:.2f} |")


if __name__ == "__main__":
    main()
