"""Can LeRobot's ACT and Diffusion Policy be trained here within the 1 h baseline budget? Measure it.

    python scripts/reference_policies.py --dataset_root=outputs/datasets/fishbot/broad_train

Runs the stock ``lerobot-train`` for a few logged steps of each reference type on a fishbot dataset
(batch 64 on the CPU, LeRobot's default architecture with the backbone trained from scratch, since
ImageNet weights cannot be downloaded offline) and prints the median update time per step, the steps
one hour allows, and that against ``--reference_steps`` (what such policies are usually trained for).
Extra arguments after ``--`` go to every ``lerobot-train`` call.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from fishbot.recording import recorded_repo_id
from fishbot.training import dataset_args, split_passthrough

OVERRIDES = {
    "act": ["--policy.pretrained_backbone_weights=null"],
    "diffusion": ["--policy.pretrained_backbone_weights=null", "--policy.crop_shape=[56,56]"],
}
"""Per type: what it needs to run offline on 64x64 frames."""


def update_seconds(policy_type: str, root: Path, repo_id: str, steps: int, extra: list[str]) -> list[float]:
    """``updt_s`` of every logged step of a short ``lerobot-train`` run of ``policy_type``."""
    exe = str(Path(sys.executable).with_name("lerobot-train"))
    with tempfile.TemporaryDirectory() as tmp:
        args = [
            exe,
            f"--policy.type={policy_type}",
            *OVERRIDES.get(policy_type, []),
            *dataset_args(repo_id, root, batch_size=64, save_freq=steps, extra=[]),
            "--policy.device=cpu",
            f"--steps={steps}",
            "--log_freq=1",
            "--save_checkpoint=false",
            "--num_workers=1",
            f"--output_dir={Path(tmp) / 'run'}",
            *extra,
        ]
        print("+ " + " ".join(args[1:]), flush=True)
        proc = subprocess.run(
            args, capture_output=True, text=True, env={**os.environ, "HF_HUB_OFFLINE": "1"}, check=False
        )
    if proc.returncode != 0:
        raise SystemExit(f"lerobot-train --policy.type={policy_type} failed:\n{proc.stderr[-3000:]}")
    return [float(x) for x in re.findall(r"updt_s:([0-9.]+)", proc.stdout + proc.stderr)]


def main(argv: list[str] | None = None) -> None:
    """Measure each type and print its table row."""
    argv, extra = split_passthrough(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset_root", required=True)
    p.add_argument("--policy_types", nargs="+", default=["act", "diffusion"])
    p.add_argument("--steps", type=int, default=4, help="logged steps per type (the first is warm-up)")
    p.add_argument("--reference_steps", type=int, default=100_000)
    a = p.parse_args(argv)
    root = Path(a.dataset_root)
    repo_id = recorded_repo_id(root)
    rows = [
        "| policy type | s per update (batch 64) | steps in 1 h | share of reference steps |",
        "|---|---:|---:|---:|",
    ]
    for policy_type in a.policy_types:
        seconds = update_seconds(policy_type, root, repo_id, a.steps, extra)[1:]
        if not seconds:
            raise SystemExit(f"no updt_s lines in the {policy_type} run; raise --steps")
        per_step = statistics.median(seconds)
        in_hour = int(3600 / per_step)
        rows.append(f"| {policy_type} | {per_step:.2f} | {in_hour} | {in_hour / a.reference_steps:.2%} |")
        print(rows[-1], flush=True)
    print("\n".join(rows))


if __name__ == "__main__":
    main()
