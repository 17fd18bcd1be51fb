r"""Fine-tuning a zoo policy on a condition it flies badly: before, after, and from scratch.

Three checkpoints are benchmarked on one suite, side by side:

* ``before``: the zoo entry as shipped;
* ``finetuned``: ``lerobot-train --policy.path=<zoo entry>`` on the new dataset for ``--steps`` steps
  (LeRobot replaces the entry's normalisation stats with the new dataset's);
* ``scratch``: the same policy type and training stage from a fresh initialisation, same data, same
  steps.

Every run is resumable (a killed one continues from its last checkpoint; finished ones are skipped),
and so is the benchmark (per trial). Example (the zoo card's numbers)::

    python scripts/finetune_experiment.py --entry=cmvae@0.2.0 \\
        --dataset_root=outputs/datasets/fishbot/sharp_train --steps=1500 --suite=sharp \\
        --output_dir=outputs/finetune/sharp -- --policy.device=cpu --num_workers=1 --log_freq=100

Extra arguments after ``--`` go to both ``lerobot-train`` runs. Prints the table and writes
``<output_dir>/results.json`` (the benchmark's own report is in ``<output_dir>/benchmark``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from train_policy import split_passthrough, train_run

from fishbot.zoo.registry import Registry, ZooError

LABELS = ("before", "finetuned", "scratch")


def main(argv: list[str] | None = None) -> None:
    """Train the fine-tuned and from-scratch runs, benchmark all three, print and save the numbers."""
    own, extra = split_passthrough(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--entry", required=True, help="zoo entry NAME[@VERSION]")
    p.add_argument("--dataset_root", required=True, help="the new dataset (a recorded fishbot dataset)")
    p.add_argument("--steps", type=int, default=1500, help="training steps of both runs")
    p.add_argument("--batch_size", type=int, default=64)
    p.add_argument("--save_freq", type=int, default=500)
    p.add_argument("--suite", default="sharp", help="benchmark suite the three are compared on")
    p.add_argument("--output_dir", default="outputs/finetune")
    a = p.parse_args(own)
    try:
        registry = Registry.load()
        entry = registry.resolve(a.entry)
    except ZooError as e:
        p.error(str(e))
    folder = registry.local_path(entry)
    if folder is None:
        p.error(f"{entry.ref} is not on this machine; fishbot-zoo pull {entry.ref}")
    root = Path(a.dataset_root)
    if not (root / "meta" / "info.json").is_file():
        p.error(f"--dataset_root {root} is not a LeRobot dataset (no meta/info.json)")
    repo_id = json.loads((root / "meta" / "fishbot.json").read_text())["recipe"]["repo_id"]
    out = Path(a.output_dir)
    common = [
        f"--dataset.repo_id={repo_id}",
        f"--dataset.root={root}",
        "--dataset.video_backend=pyav",
        "--policy.push_to_hub=false",
        f"--batch_size={a.batch_size}",
        f"--save_freq={a.save_freq}",
        *extra,
    ]
    config = json.loads((folder / "config.json").read_text())
    same_kind = [f"--policy.type={config['type']}"]
    for name in ("train_stage", "constrained"):  # what makes the entry the variant it is
        if name in config:
            same_kind.append(f"--policy.{name}={str(config[name]).lower()}")
    train_run(out / "finetuned", a.steps, [f"--policy.path={folder}", *common])
    train_run(out / "scratch", a.steps, [*same_kind, *common])

    paths = [folder] + [out / run / "checkpoints" / "last" / "pretrained_model" for run in LABELS[1:]]
    bench = out / "benchmark"
    exe = str(Path(sys.executable).with_name("fishbot-benchmark"))
    cmd = [exe, f"--suite={a.suite}", f"--output_dir={bench}", "--video=false", "--time_env=false"]
    cmd += [f"--policy.path={p}" for p in paths] + ["--labels=[" + ",".join(LABELS) + "]"]
    print("+ " + " ".join(cmd[1:]), flush=True)
    subprocess.run([exe, *cmd[1:]], check=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})

    summary = json.loads((bench / "results.json").read_text())["summary"]
    result = {
        "entry": entry.ref,
        "dataset": repo_id,
        "steps": a.steps,
        "suite": a.suite,
        "runs": {label: summary[label] for label in LABELS},
    }
    (out / "results.json").write_text(json.dumps(result, indent=2) + "\n")
    for label in LABELS:
        m = summary[label]["all"]
        lo, hi = m["ci95"]
        per = ", ".join(
            f"{c} {v['gates_passed']}/{v['gates_total']}" for c, v in summary[label]["conditions"].items()
        )
        print(
            f"{label:>9}: {m['gates_passed']}/{m['gates_total']} = {100 * m['rate']:.1f} % "
            f"({100 * lo:.1f}-{100 * hi:.1f} %)  [{per}]"
        )


if __name__ == "__main__":
    main()
