"""One command, both stages: train a fishbot policy type with the stock ``lerobot-train``.

    python scripts/train_policy.py --policy_type=cmvae --dataset_root=outputs/datasets/fishbot/paper_train

Stage 1 (``--policy.train_stage=representation``) trains the VAE / regressor losses; stage 2 starts
from stage 1's checkpoint (``--policy.path``) with ``--policy.train_stage=control``: the encoder and
decoders are frozen and only the behaviour-cloning head trains on the expert's actions. A type without
stages (``bc_full``) trains once, end to end. Extra arguments after ``--`` go to every ``lerobot-train``
call.

``lerobot-train --policy.path`` without ``--resume`` replaces a checkpoint's normalisation stats with
the new dataset's; for these policies that cannot unsettle the frozen encoder: images are not
normalised with dataset stats at all ([0, 1] → [-1, 1] inside the model), and the action stats the
head is trained against are the ones of the dataset it is trained on.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

from lerobot.configs import PreTrainedConfig

from fishbot.policies import LEARNED_POLICY_TYPES
from fishbot.schema import KEY_IMAGE


def is_staged(policy_type: str) -> bool:
    """Whether ``policy_type`` trains in stages (its config takes ``train_stage``).

    Args:
        policy_type: a registered ``--policy.type``.

    Returns:
        True for the two-stage types.
    """
    config_cls = PreTrainedConfig.get_choice_class(policy_type)
    return any(f.name == "train_stage" and f.init for f in dataclasses.fields(config_cls))


def lerobot_train(args: list[str]) -> None:
    """Run the stock ``lerobot-train`` next to this interpreter (offline unless HF_HUB_OFFLINE says not).

    Args:
        args: its command-line arguments.
    """
    exe = str(Path(sys.executable).with_name("lerobot-train"))
    print("+ lerobot-train " + " ".join(args), flush=True)
    subprocess.run(
        [exe, *args], check=True, env={**os.environ, "HF_HUB_OFFLINE": os.environ.get("HF_HUB_OFFLINE", "1")}
    )


def main(argv: list[str] | None = None) -> None:
    """Train both stages (see the module docstring).

    Args:
        argv: command-line arguments (default: ``sys.argv[1:]``).
    """
    argv = sys.argv[1:] if argv is None else argv
    extra: list[str] = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1 :]
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy_type", required=True, choices=LEARNED_POLICY_TYPES)
    p.add_argument("--dataset_root", required=True, help="a recorded fishbot dataset")
    p.add_argument("--repo_id", default=None, help="dataset id (default: the one stored in the dataset)")
    p.add_argument("--representation_steps", type=int, default=20000)
    p.add_argument("--control_steps", type=int, default=5000)
    p.add_argument("--batch_size", type=int, default=64)
    p.add_argument("--output_dir", default=None, help="default outputs/train/<policy_type>")
    a = p.parse_args(argv)
    root = Path(a.dataset_root)
    if not (root / "meta" / "info.json").is_file():
        p.error(f"--dataset_root {root} is not a LeRobot dataset (no meta/info.json)")
    repo_id = a.repo_id or json.loads((root / "meta" / "fishbot.json").read_text())["recipe"]["repo_id"]
    frames = json.loads((root / "meta" / "info.json").read_text())["features"].get(KEY_IMAGE, {}).get("dtype")
    if frames == "video":  # see the README's training-throughput table
        print(
            f"note: {root} stores its frames as video, which LeRobot decodes at 3-4 ms a frame on a CPU; "
            "a copy recorded with --image_dtype=image loads 5-8x faster (scripts/benchmark_training.py)",
            flush=True,
        )
    out = Path(a.output_dir or f"outputs/train/{a.policy_type}")
    common = [
        f"--dataset.repo_id={repo_id}",
        f"--dataset.root={root}",
        "--dataset.video_backend=pyav",
        "--policy.push_to_hub=false",
        f"--batch_size={a.batch_size}",
        *extra,
    ]
    if not is_staged(a.policy_type):
        lerobot_train(
            [f"--policy.type={a.policy_type}", f"--steps={a.control_steps}", f"--output_dir={out}", *common]
        )
        print(f"checkpoint: {out / 'checkpoints' / 'last' / 'pretrained_model'}")
        return
    stage1, stage2 = out / "representation", out / "control"
    lerobot_train(
        [
            f"--policy.type={a.policy_type}",
            "--policy.train_stage=representation",
            f"--steps={a.representation_steps}",
            f"--output_dir={stage1}",
            *common,
        ]
    )
    lerobot_train(
        [
            f"--policy.path={stage1 / 'checkpoints' / 'last' / 'pretrained_model'}",
            "--policy.train_stage=control",
            f"--steps={a.control_steps}",
            f"--output_dir={stage2}",
            *common,
        ]
    )
    print(f"checkpoint: {stage2 / 'checkpoints' / 'last' / 'pretrained_model'}")


if __name__ == "__main__":
    main()
