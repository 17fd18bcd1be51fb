"""Fill in the registry's measured fields and regenerate the model cards and the zoo's index.

For every entry of ``policies/registry.yaml`` it writes:

* ``scores``: from every ``docs/results/*/results.json`` whose strategies include this checkpoint
  (matched by the sha256 of its config and weights, the benchmark's fingerprint) and whose trials are
  its suite's as defined now; one per suite and motion mode, the first folder in name order winning;
* ``dataset.recipe_sha256``: the sha256 of the shipped recipe file;
* ``reference_actions``: its actions on ``policies/reference_frames.png`` (through its processors);
* ``finetuning.suites``: from the ``results`` file that ``scripts/finetune_experiment.py`` wrote;
* its card (``README.md`` in its folder), then ``files``: the sha256 of every file, the card included;

then ``policies/README.md``. People write the other fields. Run after adding an entry or a result::

    python scripts/update_zoo.py
    python scripts/update_zoo.py --reference_frames_from=outputs/datasets/fishbot/broad_train  # first time
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fishbot.benchmark.suites import suites
from fishbot.policies.checkpoint import checkpoint_fingerprint
from fishbot.recipes import recipe_path
from fishbot.zoo.cards import model_card, zoo_index
from fishbot.zoo.registry import (
    CARD_FILE,
    REFERENCE_FRAMES_FILE,
    REGISTRY_FILE,
    Registry,
    default_zoo_dir,
    entry_from_dict,
    folder_hashes,
    sha256_file,
)
from fishbot.zoo.verify import load_actor, load_reference_frames, reference_actions

REPO = Path(__file__).resolve().parents[1]
HEADER = """\
# The model zoo's registry: one entry per (name, version), the one table of the zoo (fishbot.zoo).
# People write name .. hub_repo and finetuning's description/commands/results; scripts/update_zoo.py
# fills in scores, dataset.recipe_sha256, reference_actions, finetuning.suites and files, and generates
# every entry's README.md (its model card) and policies/README.md from this file.
"""
N_FRAMES = 8
SCORE_KEYS = ("gates_passed", "gates_total", "rate", "ci95", "full_track_successes", "fish", "collisions")
"""The benchmark metrics a registry score keeps."""


class _Dumper(yaml.SafeDumper):
    """Lists of numbers on one line (intervals, actions); everything else in block style."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = bool(data) and all(isinstance(x, int | float) for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


def make_reference_frames(root: Path, out: Path) -> None:
    """Cut :data:`N_FRAMES` FPV frames, evenly spread over ``root``'s episodes, into one PNG strip."""
    import cv2
    import pyarrow.parquet as pq

    from fishbot import schema

    files = sorted((root / "data").glob("*/*.parquet"))
    if not files or schema.KEY_IMAGE not in pq.read_schema(files[0]).names:
        raise SystemExit(
            f"{root} has no image-dtype frames; pass a dataset recorded with --image_dtype=image"
        )
    picks = np.linspace(0, len(files) - 1, N_FRAMES).round().astype(int)
    frames = []
    for k, i in enumerate(picks):
        table = pq.read_table(files[i], columns=[schema.KEY_IMAGE])
        row = table.num_rows * (k + 1) // (N_FRAMES + 1)  # different phases of a flight
        png = table.column(schema.KEY_IMAGE)[row].as_py()["bytes"]
        frames.append(cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR))
    cv2.imwrite(str(out), np.concatenate(frames, axis=1))


def on_current_suite(results: dict[str, Any]) -> bool:
    """Whether a report's trials are those of its suite as defined now (a suite can grow, e.g. ``val``)."""
    suite = suites().get(results["suite"])
    if suite is None:
        return False
    want = {(c.name, c.trial_seed(k)) for c in suite.conditions for k in range(c.trials)}
    by_strategy: dict[str, set[tuple[str, int]]] = {}
    for t in results["trials"]:
        by_strategy.setdefault(t["strategy"], set()).add((t["condition"], t["seed"]))
    return all(got == want for got in by_strategy.values())


def scores_for(fingerprint: str, results_dir: Path) -> list[dict[str, Any]]:
    """The benchmark results of the checkpoint with ``fingerprint``, one per (suite, motion mode).

    A report made on an earlier definition of its suite (other conditions or trials) is skipped.
    """
    out: dict[tuple[str, str], dict[str, Any]] = {}
    for path in sorted(results_dir.glob("*/results.json")):
        results = json.loads(path.read_text())
        if not isinstance(results, dict) or "strategies" not in results:
            continue  # another report's JSON (data budget, latent)
        if not on_current_suite(results):
            continue
        for s in results["strategies"]:
            key = (results["suite"], results["motion_mode"])
            if s["fingerprint"] != fingerprint or key in out:
                continue
            summary = results["summary"][s["name"]]
            m = summary["all"]
            conditions = {c: {k: v[k] for k in SCORE_KEYS} for c, v in summary["conditions"].items()}
            out[key] = {
                "suite": key[0],
                "motion_mode": key[1],
                **{k: m[k] for k in SCORE_KEYS},
                "source": str(path.relative_to(REPO)),
                "conditions": conditions if len(conditions) > 1 else {},
            }
    order = {"paper": 0, "heldout": 1, "single": 2, "sharp": 3}
    return [out[k] for k in sorted(out, key=lambda k: (order.get(k[0], 9), k[0], k[1] != "kinematic", k[1]))]


def main() -> None:
    """Update every entry, its card, and the index."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--zoo_dir", type=Path, default=default_zoo_dir())
    p.add_argument("--results_dir", type=Path, default=REPO / "docs" / "results")
    p.add_argument("--reference_frames_from", type=Path, default=None, help="(re)make the reference frames")
    a = p.parse_args()
    frames_file = a.zoo_dir / REFERENCE_FRAMES_FILE
    if a.reference_frames_from is not None:
        make_reference_frames(a.reference_frames_from, frames_file)
    frames = load_reference_frames(a.zoo_dir)
    registry_file = a.zoo_dir / REGISTRY_FILE
    raw = yaml.safe_load(registry_file.read_text())
    for e in raw["entries"]:
        folder = a.zoo_dir / e["name"] / str(e["version"])
        e["dataset"]["recipe_sha256"] = sha256_file(recipe_path(e["dataset"]["recipe"]))
        e["scores"] = scores_for(checkpoint_fingerprint(folder), a.results_dir)
        actions = reference_actions(load_actor(folder), frames)
        e["reference_actions"] = [[round(float(x), 6) for x in row] for row in actions]
        ft = e.get("finetuning")
        if ft:
            suites = json.loads((REPO / ft["results"]).read_text())["suites"]
            ft["suites"] = {
                suite: {
                    label: {k: m["all"][k] for k in ("gates_passed", "gates_total", "rate", "ci95")}
                    for label, m in runs.items()
                }
                for suite, runs in suites.items()
            }
        e["files"] = {n: h for n, h in folder_hashes(folder).items() if n != CARD_FILE}
        (folder / CARD_FILE).write_text(model_card(entry_from_dict(e, str(registry_file))))
        e["files"] = folder_hashes(folder)
        print(f"{e['name']}@{e['version']}: {len(e['scores'])} scores, {len(e['files'])} files")
    body = yaml.dump(raw, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=110)
    registry_file.write_text(HEADER + body)
    (a.zoo_dir / "README.md").write_text(zoo_index(Registry.load(a.zoo_dir)))
    print(f"wrote {registry_file} and {a.zoo_dir / 'README.md'}")


if __name__ == "__main__":
    main()
