r"""Fine-tuning a zoo policy on a condition it flies badly: before, after, and from scratch.

Three checkpoints are benchmarked on one suite, side by side:

* ``before``: the zoo entry as shipped;
* ``finetuned``: ``lerobot-train --policy.path=<zoo entry>`` on the new dataset for ``--steps`` steps
  (LeRobot replaces the entry's normalisation stats with the new dataset's);
* ``scratch``: the same policy type and training stage from a fresh initialisation, same data, same
  steps.

Several ``--dataset_root`` are merged first (LeRobot's ``aggregate_datasets``, into
``<output_dir>/dataset``), e.g. the entry's own data plus the new data against forgetting. Every run is
resumable (a killed one continues from its last checkpoint; finished ones are skipped), and so is the
benchmark (per trial). The zoo card's numbers::

    python experiments/finetune/run.py --entry=cmvae@0.2.0 \\
        --dataset_root outputs/datasets/fishbot/sharp_train --steps=1500 --suites sharp heldout \\
        --output_dir=outputs/finetune/sharp -- --policy.device=cpu --num_workers=1 --log_freq=100

Extra arguments after ``--`` go to both ``lerobot-train`` runs. Prints one table per suite and writes
``<output_dir>/results.json`` (the benchmark's own reports are in ``<output_dir>/benchmark/<suite>``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from fishbot.recording import recorded_repo_id
from fishbot.training import Stage, aggregate, dataset_args, split_passthrough, train_run
from fishbot.zoo.registry import Registry, ZooError

LABELS = ("before", "finetuned", "scratch")


def main(argv: list[str] | None = None) -> None:
    """Train the fine-tuned and from-scratch runs, benchmark all three, print and save the numbers."""
    own, extra = split_passthrough(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--entry", required=True, help="zoo entry NAME[@VERSION]")
    p.add_argument("--dataset_root", nargs="+", required=True, help="the new dataset(s); several are merged")
    p.add_argument("--aggregate_repo_id", default="fishbot/finetune_mix", help="repo id of a merge")
    p.add_argument("--steps", type=int, default=1500, help="training steps of both runs")
    p.add_argument("--batch_size", type=int, default=64)
    p.add_argument("--save_freq", type=int, default=500)
    p.add_argument(
        "--suites", nargs="+", default=["sharp"], help="benchmark suites the three are compared on"
    )
    p.add_argument("--output_dir", default="outputs/finetune")
    a = p.parse_args(own)
    try:
        registry = Registry.load()
        entry = registry.resolve(a.entry)
        folder = registry.require_local(entry)
    except ZooError as e:
        p.error(str(e))
    roots = [Path(r) for r in a.dataset_root]
    for root in roots:
        if not (root / "meta" / "info.json").is_file():
            p.error(f"--dataset_root {root} is not a LeRobot dataset (no meta/info.json)")
    out = Path(a.output_dir)
    if len(roots) == 1:
        root = roots[0]
        repo_id = recorded_repo_id(root)
    else:
        root, repo_id = out / "dataset", a.aggregate_repo_id
        aggregate(repo_id, roots, root)
    common = dataset_args(repo_id, root, a.batch_size, a.save_freq, extra)
    config = json.loads((folder / "config.json").read_text())
    same_kind = [f"--policy.type={config['type']}"]
    for name in ("train_stage", "constrained"):  # what makes the entry the variant it is
        if name in config:
            same_kind.append(f"--policy.{name}={str(config[name]).lower()}")
    train_run(Stage("finetuned", out / "finetuned", a.steps, [f"--policy.path={folder}", *common]))
    train_run(Stage("scratch", out / "scratch", a.steps, [*same_kind, *common]))

    here = Path.cwd()
    shown = folder.relative_to(here) if folder.is_relative_to(here) else folder  # reports name it as typed
    paths = [shown] + [out / run / "checkpoints" / "last" / "pretrained_model" for run in LABELS[1:]]
    exe = str(Path(sys.executable).with_name("fishbot-benchmark"))
    suites = {}
    for suite in a.suites:
        bench = out / "benchmark" / suite
        cmd = [f"--suite={suite}", f"--output_dir={bench}", "--video=false", "--time_env=false"]
        cmd += [f"--policy.path={p}" for p in paths] + ["--labels=[" + ",".join(LABELS) + "]"]
        print("+ fishbot-benchmark " + " ".join(cmd), flush=True)
        subprocess.run([exe, *cmd], check=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})
        summary = json.loads((bench / "results.json").read_text())["summary"]
        suites[suite] = {label: summary[label] for label in LABELS}
    result = {"entry": entry.ref, "dataset": repo_id, "steps": a.steps, "suites": suites}
    (out / "results.json").write_text(json.dumps(result, indent=2) + "\n")
    for suite, runs in suites.items():
        print(f"suite {suite}:")
        for label, summary in runs.items():
            m = summary["all"]
            lo, hi = m["ci95"]
            per = ", ".join(
                f"{c} {v['gates_passed']}/{v['gates_total']}" for c, v in summary["conditions"].items()
            )
            print(
                f"  {label:>9}: {m['gates_passed']}/{m['gates_total']} = {100 * m['rate']:.1f} % "
                f"({100 * lo:.1f}-{100 * hi:.1f} %)  [{per}]"
            )


if __name__ == "__main__":
    main()
