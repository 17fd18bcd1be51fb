"""One command per strategy: train a fishbot policy type with the stock ``lerobot-train``, resumably.

    python scripts/train_policy.py --policy_type=cmvae --dataset_root=outputs/datasets/fishbot/paper_train
    python scripts/train_policy.py --policy_type=cmvae --schedule=joint --steps=6000 --dataset_root=...

``--schedule=two_stage`` (the paper's and Bonatti's method, default for the staged types): stage 1
(``--policy.train_stage=representation``) trains the VAE / regressor losses; stage 2 starts
from stage 1's checkpoint (``--policy.path``) with ``--policy.train_stage=control``: the encoder and
decoders are frozen and only the behaviour-cloning head trains on the expert's actions. A type without
stages (``bc_full``) trains once, end to end. Extra arguments after ``--`` go to every ``lerobot-train``
call.

``--dagger_rounds=N`` then runs N DAgger rounds: record with the checkpoint driving ``--dagger_beta`` of
the fish (the expert's commands stored on the states it visits), merge with the training set and every
earlier round, fine-tune from the checkpoint. ``--dagger_from`` starts the rounds from a trained
checkpoint (a zoo entry) instead of training one; ``--dagger_recipe`` records another recipe than the
training set's, round r at that recipe's seed + r - 1; ``--dagger_merge`` adds earlier rounds (of
another run) to every aggregate, after the training set; ``--dagger_lr`` sets the fine-tunes' learning
rate (``cmvae`` 0.3.0 came from ``--dagger_from=policies/cmvae/0.2.0 --dagger_recipe=fishbot_sharp_dagger``).

``lerobot-train --policy.path`` without ``--resume`` replaces a checkpoint's normalisation stats with
the new dataset's. Images are not normalised with dataset stats at all ([0, 1] → [-1, 1] inside the
model), and the action and state ranges did not move in the rounds measured, but the gate labels'
min-max range grows in a DAgger round: the learner visits states with the gate far off or behind it,
and the rescaled targets move the latent that a joint fine-tune starts from. ``--dagger_keep_stats``
keeps the start checkpoint's stats (as a resumed run does): it writes them into the aggregate's
``meta/stats.json`` for the features the checkpoint normalises, keeps the data's own stats in
``meta/stats_data.json``, and prints each min-max range it changes.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from lerobot.configs import PreTrainedConfig

from fishbot.policies import LEARNED_POLICY_TYPES
from fishbot.recording import FISHBOT_META, read_fishbot_meta, recorded_repo_id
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


def split_passthrough(argv: list[str]) -> tuple[list[str], list[str]]:
    """``argv`` split at its first ``--``: the script's own arguments, and those for ``lerobot-train``.

    Args:
        argv: command-line arguments.

    Returns:
        The arguments before ``--`` and those after it (empty without ``--``).
    """
    if "--" not in argv:
        return argv, []
    i = argv.index("--")
    return argv[:i], argv[i + 1 :]


def lerobot_train(args: list[str]) -> None:
    """Run the stock ``lerobot-train`` next to this interpreter (offline unless HF_HUB_OFFLINE says not).

    Args:
        args: its command-line arguments.
    """
    exe = str(Path(sys.executable).with_name("lerobot-train"))
    print("+ lerobot-train " + " ".join(args), flush=True)
    t0 = time.perf_counter()
    subprocess.run(
        [exe, *args], check=True, env={**os.environ, "HF_HUB_OFFLINE": os.environ.get("HF_HUB_OFFLINE", "1")}
    )
    print(f"= lerobot-train finished in {time.perf_counter() - t0:.0f} s wall time", flush=True)


def finished(out: Path, steps: int) -> bool:
    """Whether the ``lerobot-train`` run in ``out`` saved its final step.

    Args:
        out: its output folder.
        steps: its step budget.

    Returns:
        True when ``checkpoints/last`` is the final step.
    """
    state = out / "checkpoints" / "last" / "training_state" / "training_step.json"
    return state.is_file() and json.loads(state.read_text()).get("step") == steps


def dataset_args(repo_id: str, root: Path, batch_size: int, save_freq: int, extra: list[str]) -> list[str]:
    """The ``lerobot-train`` arguments every run of a dataset shares (offline, PyAV, no Hub push).

    Args:
        repo_id: the dataset's repo id.
        root: its root.
        batch_size: the batch size.
        save_freq: the checkpoint interval.
        extra: the pass-through arguments (after ``--``).

    Returns:
        The arguments.
    """
    return [
        f"--dataset.repo_id={repo_id}",
        f"--dataset.root={root}",
        "--dataset.video_backend=pyav",
        "--policy.push_to_hub=false",
        f"--batch_size={batch_size}",
        f"--save_freq={save_freq}",
        *extra,
    ]


def train_run(out: Path, steps: int, args: list[str]) -> None:
    """One resumable ``lerobot-train`` run: fresh, resumed from its last checkpoint, or skipped if done.

    Args:
        out: its output folder.
        steps: its step budget.
        args: its arguments (without ``--output_dir`` and ``--steps``).
    """
    if finished(out, steps):
        print(f"= {out} already trained {steps} steps", flush=True)
        return
    config = out / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    if config.is_file():
        lerobot_train([f"--config_path={config}", "--resume=true"])
        return
    if out.exists():
        raise SystemExit(
            f"{out} exists but holds no checkpoint (a run killed before its first save, or another "
            "folder): delete it, or pass another --output_dir"
        )
    lerobot_train([*args, f"--steps={steps}", f"--output_dir={out}"])


def record_round(recipe: str, seed: int, checkpoint: Path, beta: float, root: Path, extra: list[str]) -> None:
    """One DAgger round's recording (resumed where a killed one stopped; skipped when complete).

    Args:
        recipe: the recipe recorded.
        seed: its plan seed for this round (new tracks and scenes).
        checkpoint: the policy that drives.
        beta: share of the fish it drives.
        root: the round's dataset root.
        extra: more ``fishbot-record`` arguments.
    """
    meta = root / FISHBOT_META
    if meta.is_file() and json.loads(meta.read_text()).get("complete"):
        print(f"= {root} already recorded", flush=True)
        return
    exe = str(Path(sys.executable).with_name("fishbot-record"))
    args = [f"--recipe={recipe}", f"--seed={seed}", f"--policy_path={checkpoint}", f"--dagger_beta={beta}"]
    args += [f"--root={root}", *extra]
    if root.exists() or root.with_name(root.name + ".parts").exists():
        args.append("--resume=true")
    print("+ fishbot-record " + " ".join(args), flush=True)
    subprocess.run([exe, *args], check=True)


def aggregate(repo_id: str, roots: list[Path], out: Path) -> None:
    """Merge ``roots`` into ``out`` with LeRobot's ``aggregate_datasets`` (atomically; skipped if done).

    Args:
        repo_id: the aggregate's repo id.
        roots: the datasets, in order.
        out: the aggregate's root.
    """
    if (out / "meta" / "info.json").is_file():
        return
    import shutil

    from lerobot.datasets.aggregate import aggregate_datasets

    tmp = out.with_name(out.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    aggregate_datasets(
        repo_ids=[repo_id] * len(roots),
        aggr_repo_id=repo_id,
        roots=roots,
        aggr_root=tmp,
        concatenate_data=False,
    )
    tmp.rename(out)


def pin_stats(dataset_root: Path, checkpoint: Path) -> list[str]:
    """Give ``dataset_root`` the normalisation stats of ``checkpoint`` for the features it normalises.

    ``lerobot-train --policy.path`` normalises with the dataset's ``meta/stats.json``; this makes a
    fine-tune on the dataset normalise exactly as the checkpoint did. The data's own stats are kept in
    ``meta/stats_data.json`` (written once, so that a rerun leaves them). Prints each feature whose
    min-max range the checkpoint's stats change.

    Args:
        dataset_root: a LeRobot dataset (a DAgger aggregate).
        checkpoint: a ``pretrained_model`` folder saved by ``lerobot-train``.

    Returns:
        The features whose stats were replaced.
    """
    from lerobot.processor import NormalizerProcessorStep, PolicyProcessorPipeline

    pipeline = PolicyProcessorPipeline.from_pretrained(checkpoint, config_filename="policy_preprocessor.json")
    normalizers = [s for s in pipeline.steps if isinstance(s, NormalizerProcessorStep)]
    if not normalizers:
        raise SystemExit(
            f"{checkpoint}'s preprocessor has no normaliser: --dagger_keep_stats has nothing to keep"
        )
    kept = {k: v for k, v in normalizers[0].stats.items() if k in normalizers[0].features}
    meta = dataset_root / "meta"
    if not (meta / "stats_data.json").is_file():
        tmp = meta / "stats_data.json.tmp"
        tmp.write_text((meta / "stats.json").read_text())
        tmp.replace(meta / "stats_data.json")
    own = json.loads((meta / "stats_data.json").read_text())
    stats = json.loads((meta / "stats.json").read_text())
    for feature, values in kept.items():
        for stat, value in values.items():
            if stat in stats.get(feature, {}):
                # in the dataset's own layout (LeRobot reshapes some stats when it loads them)
                shape = np.shape(stats[feature][stat])
                stats[feature][stat] = np.asarray(value, dtype=float).reshape(shape).tolist()
        if feature in own and any(own[feature][b] != stats[feature][b] for b in ("min", "max")):
            print(
                f"= {feature}: the data's range {_fmt(own[feature]['min'])} to {_fmt(own[feature]['max'])}, "
                f"kept {_fmt(stats[feature]['min'])} to {_fmt(stats[feature]['max'])}",
                flush=True,
            )
    tmp = meta / "stats.json.tmp"
    tmp.write_text(json.dumps(stats, indent=4))
    tmp.replace(meta / "stats.json")
    return sorted(kept)


def _fmt(values: list[Any]) -> str:
    """A stats vector, rounded for a log line."""
    return "[" + ", ".join(f"{v:.3g}" for v in np.asarray(values, dtype=float).ravel()) + "]"


def dagger(
    a: argparse.Namespace, repo_id: str, root: Path, out: Path, checkpoint: Path, common: list[str]
) -> Path:
    """Run ``a.dagger_rounds`` DAgger rounds from ``checkpoint``; returns the last round's checkpoint.

    Args:
        a: the parsed arguments.
        repo_id: the dataset's repo id.
        root: the original dataset.
        out: the run folder.
        checkpoint: the checkpoint the first round rolls out.
        common: ``lerobot-train`` arguments shared by every run (dataset arguments are replaced).

    Returns:
        The final checkpoint.
    """
    recipe_info = read_fishbot_meta(root)["recipe"]
    seed = int(recipe_info.get("seed", 0))  # round r: seed + r, new scenes of the training recipe
    recipe = a.dagger_recipe
    if recipe is not None:  # a recipe of its own: round r records its plan at its seed + r - 1
        from fishbot.cli.record import parse_args as record_args

        seed = record_args([f"--recipe={recipe}"]).seed - 1
    else:  # the dataset's own recording config, as a recipe file
        import yaml

        per_run = ("root", "recipe", "resume", "push_to_hub", "private", "policy_path", "dagger_beta", "seed")
        recipe_file = out / "dagger" / "recipe.yaml"
        recipe_file.parent.mkdir(parents=True, exist_ok=True)
        recipe_file.write_text(yaml.safe_dump({k: v for k, v in recipe_info.items() if k not in per_run}))
        recipe = str(recipe_file)
    rounds = []
    shared = [c for c in common if not c.startswith(("--dataset.root=", "--dataset.repo_id="))]
    if a.dagger_lr is not None:
        shared.append(f"--policy.optimizer_lr={a.dagger_lr}")
    for r in range(1, a.dagger_rounds + 1):
        base = out / "dagger" / f"round-{r}"
        extra = [f"--max_steps={a.dagger_max_steps}"] if a.dagger_max_steps else []
        record_round(recipe, seed + r, checkpoint, a.dagger_beta, base / "data", extra)
        rounds.append(base / "data")
        aggregate(repo_id, [root, *map(Path, a.dagger_merge), *rounds], base / "aggregate")
        if a.dagger_keep_stats:
            pinned = pin_stats(base / "aggregate", checkpoint)
            print(
                f"= {base / 'aggregate'} normalises {', '.join(pinned)} with {checkpoint}'s stats", flush=True
            )
        train_run(
            base / "train",
            a.dagger_steps,
            [
                f"--policy.path={checkpoint}",
                f"--dataset.repo_id={repo_id}",
                f"--dataset.root={base / 'aggregate'}",
                *shared,
            ],
        )
        checkpoint = base / "train" / "checkpoints" / "last" / "pretrained_model"
    return checkpoint


def main(argv: list[str] | None = None) -> None:
    """Train both stages (see the module docstring).

    Args:
        argv: command-line arguments (default: ``sys.argv[1:]``).
    """
    argv, extra = split_passthrough(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy_type", required=True, choices=LEARNED_POLICY_TYPES)
    p.add_argument("--dataset_root", required=True, help="a recorded fishbot dataset")
    p.add_argument("--repo_id", default=None, help="dataset id (default: the one stored in the dataset)")
    p.add_argument("--schedule", choices=("two_stage", "joint"), default="two_stage")
    p.add_argument("--representation_steps", type=int, default=20000)
    p.add_argument("--control_steps", type=int, default=5000)
    p.add_argument(
        "--steps", type=int, default=None, help="joint / single-stage steps (default control_steps)"
    )
    p.add_argument("--save_freq", type=int, default=1000)
    p.add_argument("--batch_size", type=int, default=64)
    p.add_argument("--dagger_rounds", type=int, default=0, help="DAgger rounds after training (0: none)")
    p.add_argument(
        "--dagger_recipe", default=None, help="recipe each round records (default: the dataset's own config)"
    )
    p.add_argument("--dagger_beta", type=float, default=1.0, help="share of the fish the policy drives")
    p.add_argument("--dagger_steps", type=int, default=1000, help="fine-tuning steps per round")
    p.add_argument("--dagger_max_steps", type=int, default=None, help="cap on a DAgger scene's steps")
    p.add_argument(
        "--dagger_lr",
        type=float,
        default=None,
        help="learning rate of each round's fine-tune (default: the policy's)",
    )
    p.add_argument(
        "--dagger_merge",
        action="append",
        default=[],
        help="an earlier round's dataset (e.g. of another run) merged into every aggregate; repeatable",
    )
    p.add_argument(
        "--dagger_keep_stats",
        action="store_true",
        help="fine-tune each round with the start checkpoint's normalisation stats, not the aggregate's",
    )
    p.add_argument(
        "--dagger_from",
        default=None,
        help="a checkpoint folder (e.g. a zoo entry) the DAgger rounds start from; nothing else trains",
    )
    p.add_argument("--output_dir", default=None, help="default outputs/train/<policy_type>")
    a = p.parse_args(argv)
    root = Path(a.dataset_root)
    if not (root / "meta" / "info.json").is_file():
        p.error(f"--dataset_root {root} is not a LeRobot dataset (no meta/info.json)")
    repo_id = a.repo_id or recorded_repo_id(root)
    frames = json.loads((root / "meta" / "info.json").read_text())["features"].get(KEY_IMAGE, {}).get("dtype")
    if frames == "video":  # see the README's training-throughput table
        print(
            f"note: {root} stores its frames as video, which LeRobot decodes at 3-4 ms a frame on a CPU; "
            "a copy recorded with --image_dtype=image loads 5-8x faster (scripts/benchmark_training.py)",
            flush=True,
        )
    out = Path(a.output_dir or f"outputs/train/{a.policy_type}")
    common = dataset_args(repo_id, root, a.batch_size, a.save_freq, extra)
    single = a.steps or a.control_steps
    for merged in a.dagger_merge:
        if not (Path(merged) / "meta" / "info.json").is_file():
            p.error(f"--dagger_merge {merged} is not a LeRobot dataset (no meta/info.json)")
    if a.dagger_merge and not a.dagger_rounds:
        p.error("--dagger_merge adds data to DAgger rounds: give --dagger_rounds >= 1")
    if a.dagger_from is not None:
        final = Path(a.dagger_from)
        if not a.dagger_rounds:
            p.error("--dagger_from starts DAgger rounds from a checkpoint: give --dagger_rounds >= 1")
        if not (final / "config.json").is_file():
            p.error(f"--dagger_from {final} is not a checkpoint folder (no config.json)")
    elif not is_staged(a.policy_type):
        train_run(out, single, [f"--policy.type={a.policy_type}", *common])
        final = out / "checkpoints" / "last" / "pretrained_model"
    elif a.schedule == "joint":
        train_run(out, single, [f"--policy.type={a.policy_type}", "--policy.train_stage=joint", *common])
        final = out / "checkpoints" / "last" / "pretrained_model"
    else:
        stage1, stage2 = out / "representation", out / "control"
        train_run(
            stage1,
            a.representation_steps,
            [f"--policy.type={a.policy_type}", "--policy.train_stage=representation", *common],
        )
        train_run(
            stage2,
            a.control_steps,
            [
                f"--policy.path={stage1 / 'checkpoints' / 'last' / 'pretrained_model'}",
                "--policy.train_stage=control",
                *common,
            ],
        )
        final = stage2 / "checkpoints" / "last" / "pretrained_model"
    if a.dagger_rounds:
        final = dagger(a, repo_id, root, out, final, common)
    print(f"checkpoint: {final}")


if __name__ == "__main__":
    main()
