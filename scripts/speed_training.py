"""``lerobot-train`` CM-VAE throughput against a plain PyTorch loop over already-decoded tensors.

Usage::

    python scripts/speed_training.py --root outputs/datasets/fishbot/paper_train \
        --root outputs/datasets/fishbot/paper_train_img [--steps 60] [--torch_threads 1]

* **plain**: frames decoded once into memory, normalised by the policy's own preprocessor, then
  ``policy.forward`` + backward + clip + Adam at the same batch size: no dataloader, no decoding; and
  the same with LeRobot's ``update_policy`` doing the step (is the training step itself slower?);
* **lerobot-train**: the stock CLI on each ``--root`` (its frame storage, video or image, is read from
  ``meta/info.json``), with 0 and ``--num_workers`` dataloader workers; samples/s are read from its own
  log lines (median after warm-up). A video recording runs three ways: through fishbot's decoded-video
  cache (``fishbot.recording.video_cache``, on by default once LeRobot loads the fishbot plugin), through
  LeRobot's own PyAV reader (``FISHBOT_VIDEO_CACHE_MB=0``), and through torchcodec where it can load
  (it needs FFmpeg's shared libraries).

It also prints what one ``LeRobotDataset`` item costs per storage and reader. All runs use ``--torch_threads``
compute threads (default: torch's default, here one per core), so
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
from fishbot.recording import recorded_repo_id


def decoded_batch(root: Path, repo_id: str, n: int) -> tuple[dict[str, torch.Tensor], object]:
    """``n`` frames decoded once and normalised by the policy's own preprocessor, and the policy."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from fishbot.policies.cmvae.processor_cmvae import make_cmvae_pre_post_processors
    from fishbot.policies.reference import build_policy

    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    policy = build_policy("cmvae").train()
    preprocessor, _ = make_cmvae_pre_post_processors(policy.config, ds.meta.stats)
    keys = (schema.KEY_IMAGE, schema.KEY_GATE_POSE, schema.KEY_GATE_POSE_VALID, schema.KEY_ACTION)
    batch = torch.utils.data.default_collate([ds[i] for i in range(min(len(ds), n))])
    batch = preprocessor(batch)
    return {k: batch[k] for k in keys}, policy


def plain_loop(root: Path, repo_id: str, batch_size: int, steps: int, via_lerobot_update: bool) -> float:
    """Samples/s of forward + backward + clip + Adam on decoded tensors.

    With ``via_lerobot_update`` the step is LeRobot's own ``update_policy`` (accelerate-prepared),
    still without a dataloader.
    """
    data, policy = decoded_batch(root, repo_id, batch_size * 8)
    n = len(data[schema.KEY_ACTION])
    opt = torch.optim.Adam(policy.get_optim_params(), lr=1e-3)
    if via_lerobot_update:
        from accelerate import Accelerator
        from lerobot.scripts.lerobot_train import update_policy
        from lerobot.utils.logging_utils import AverageMeter, MetricsTracker

        accelerator = Accelerator(cpu=True)
        policy, opt = accelerator.prepare(policy, opt)
        meters = {k: AverageMeter(k) for k in ("loss", "grad_norm", "lr", "update_s", "dataloading_s")}
        tracker = MetricsTracker(batch_size, n, 1, meters)

        def step(batch: dict[str, torch.Tensor]) -> None:
            update_policy(tracker, policy, batch, opt, 10.0, accelerator=accelerator)

    else:

        def step(batch: dict[str, torch.Tensor]) -> None:
            loss, _ = policy.forward(batch)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
            opt.step()

    g = torch.Generator().manual_seed(0)
    t0 = None
    for i in range(steps):
        if i == 5:
            t0 = time.perf_counter()
        idx = torch.randint(0, n, (batch_size,), generator=g)
        step({k: v[idx] for k, v in data.items()})
    return batch_size * (steps - 5) / (time.perf_counter() - t0)


def read_ms(root: Path, repo_id: str, reader: str, n: int = 300) -> float:
    """Milliseconds LeRobotDataset takes to return one random frame (what each dataloader item costs).

    ``reader``: ``cache`` (fishbot's decoded-video cache, warmed by one pass first), ``pyav`` or
    ``torchcodec`` (LeRobot's readers).
    """
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from fishbot.recording import video_cache

    video_cache.uninstall()
    if reader == "cache":
        video_cache.install()
    ds = LeRobotDataset(repo_id, root=root, video_backend="torchcodec" if reader == "torchcodec" else "pyav")
    idx = torch.randperm(len(ds), generator=torch.Generator().manual_seed(0))[:n].tolist()
    for i in idx[:20]:
        ds[i]
    t0 = time.perf_counter()
    for i in idx:
        ds[i]
    ms = (time.perf_counter() - t0) / n * 1e3
    video_cache.uninstall()
    return ms


def torchcodec_loads() -> bool:
    """Whether torchcodec can load here (it needs FFmpeg's shared libraries on the system)."""
    proc = subprocess.run([sys.executable, "-c", "import torchcodec.decoders"], capture_output=True)
    return proc.returncode == 0


def lerobot_train(
    root: Path, repo_id: str, batch_size: int, steps: int, workers: int, threads: int, reader: str
) -> float:
    """Samples per second of ``lerobot-train`` on ``root`` (timed from its step logs)."""
    exe = str(Path(sys.executable).with_name("lerobot-train"))
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "OMP_NUM_THREADS": str(threads)}
    if reader != "cache":
        env["FISHBOT_VIDEO_CACHE_MB"] = "0"
    backend = "torchcodec" if reader == "torchcodec" else "pyav"
    with tempfile.TemporaryDirectory() as out:
        cmd = [exe, "--policy.type=cmvae", "--policy.device=cpu", "--policy.push_to_hub=false",
               f"--dataset.repo_id={repo_id}", f"--dataset.root={root}", f"--dataset.video_backend={backend}",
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
    """Run every configuration; print the table."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--root", action="append", required=True, help="a dataset root (repeatable)")
    parser.add_argument("--batch_size", type=int, default=32)
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--num_workers", type=int, default=1)
    parser.add_argument("--torch_threads", type=int, default=torch.get_num_threads())
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    roots = [Path(r) for r in args.root]
    repo_ids = [recorded_repo_id(r) for r in roots]
    # Best of two rounds each, alternating: the first loop in a process runs slow (warm-up).
    rates = {False: 0.0, True: 0.0}
    for _ in range(2):
        for via in rates:
            rates[via] = max(rates[via], plain_loop(roots[0], repo_ids[0], args.batch_size, args.steps, via))
    plain = rates[False]
    rows = [("plain loop, the step by LeRobot's update_policy", rates[True])]
    reads = []
    video_readers = ["cache", "pyav"] + (["torchcodec"] if torchcodec_loads() else [])
    names = {
        "cache": "fishbot's decoded-video cache",
        "pyav": "LeRobot's PyAV reader",
        "torchcodec": "torchcodec",
    }
    for root, repo_id in zip(roots, repo_ids, strict=True):
        kind = storage(root)
        for reader in video_readers if kind == "video" else ["image"]:
            label = f"{kind} frames" + (f", {names[reader]}" if kind == "video" else "")
            reads.append(f"{label}: {read_ms(root, repo_id, reader):.2f} ms per LeRobotDataset item")
            for workers in (0, args.num_workers):
                rate = lerobot_train(
                    root, repo_id, args.batch_size, args.steps, workers, args.torch_threads, reader
                )
                rows.append((f"lerobot-train, {label}, {workers} dataloader workers", rate))
    print(f"\nCM-VAE, batch {args.batch_size}, {args.steps} steps, torch threads {args.torch_threads}")
    print("| run | samples/s | vs plain |")
    print("|---|---:|---:|")
    print(f"| plain PyTorch loop (decoded tensors) | {plain:.0f} | 1.00 |")
    for name, rate in rows:
        print(f"| {name} | {rate:.0f} | {rate / plain:.2f} |")
    print("\n".join(["", *reads]))


if __name__ == "__main__":
    main()
