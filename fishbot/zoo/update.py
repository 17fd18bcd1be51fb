"""``fishbot-zoo update``: fill in the registry's measured fields and regenerate the generated pages.

For every entry of ``policies/registry.yaml`` it writes:

* ``scores``: one per (suite, motion mode), each from a ``results.json`` of a report folder the
  entry's ``reports`` lists (a person writes that list). The checkpoint is found in a report by the
  sha256 of its config and weights (the benchmark's fingerprint). A listed report that does not hold
  this checkpoint, was made on an earlier definition of its suite (other conditions or trials), or
  gives a second score for a suite and mode is refused: every score names its one source;
* ``dataset.recipe_sha256``: the sha256 of the shipped recipe file;
* ``reference_actions``: its actions on ``policies/reference_frames.png`` (through its processors);
* ``finetuning.suites``: from the ``results`` file the fine-tuning experiment wrote;
* its card (``README.md`` in its folder), then ``files``: the sha256 of every file, the card included;

then ``policies/README.md`` and the generated block of ``docs/results.md``
(:func:`fishbot.zoo.report.results_page`). Run it after adding an entry or a report::

    fishbot-zoo update
    fishbot-zoo update --reference_frames_from=outputs/datasets/fishbot/broad_train  # first time
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fishbot.benchmark.suites import suites
from fishbot.zoo.registry import (
    CARD_FILE,
    REFERENCE_FRAMES_FILE,
    REGISTRY_FILE,
    Registry,
    ZooError,
    entry_from_dict,
    folder_hashes,
    sha256_file,
)

HEADER = """\
# The model zoo's registry: one entry per (name, version), the one table of the zoo (fishbot.zoo).
# People write name .. hub_repo, reports (the benchmark report folders its scores come from) and
# finetuning's description/commands/results; `fishbot-zoo update` fills in scores,
# dataset.recipe_sha256, reference_actions, finetuning.suites and files, and generates every entry's
# README.md (its model card), policies/README.md and the tables of docs/results.md from this file.
"""
N_FRAMES = 8
SCORE_KEYS = ("gates_passed", "gates_total", "rate", "ci95", "full_track_successes", "fish", "collisions")
"""The benchmark metrics a registry score keeps."""
RESULTS_FILE = "results.json"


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
        raise ZooError(f"{root} has no image-dtype frames; pass a dataset recorded with --image_dtype=image")
    picks = np.linspace(0, len(files) - 1, N_FRAMES).round().astype(int)
    frames: list[np.ndarray] = []
    for k, i in enumerate(picks):
        table = pq.read_table(files[i], columns=[schema.KEY_IMAGE])
        row = table.num_rows * (k + 1) // (N_FRAMES + 1)  # different phases of a flight
        png = table.column(schema.KEY_IMAGE)[row].as_py()["bytes"]
        frame = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
        if frame is None:
            raise ZooError(f"{files[i]}: a frame of row {row} is not a readable image")
        frames.append(frame)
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


def suite_rank(suite: str) -> int:
    """A suite's place in report order: its place in the suite file; suites it lacks come last."""
    names = list(suites())
    return names.index(suite) if suite in names else len(names)


def score_order(key: tuple[str, str]) -> tuple[int, str, bool, str]:
    """Sort key of a (suite, motion mode): suite-file order, kinematic before the other modes."""
    return (suite_rank(key[0]), key[0], key[1] != "kinematic", key[1])


def scores_for(ref: str, fingerprint: str, reports: list[str], repo: Path) -> list[dict[str, Any]]:
    """The scores of the checkpoint with ``fingerprint`` from its listed report folders.

    Args:
        ref: the entry's ``name@version`` (messages).
        fingerprint: the checkpoint's :func:`~fishbot.policies.checkpoint.checkpoint_fingerprint`.
        reports: report folders, relative to ``repo`` (the entry's ``reports``).
        repo: the repository root the folders and the scores' ``source`` are relative to.

    Returns:
        One score per (suite, motion mode), in :func:`score_order`.

    Raises:
        ZooError: a folder without a benchmark ``results.json``, without this checkpoint, made on an
            earlier definition of its suite, or a second report of the same suite and mode.
    """
    out: dict[tuple[str, str], dict[str, Any]] = {}
    for folder in reports:
        path = repo / folder / RESULTS_FILE
        source = f"{folder.rstrip('/')}/{RESULTS_FILE}"
        if not path.is_file():
            raise ZooError(f"{ref}: its report {folder} has no {RESULTS_FILE}; fix reports in the registry")
        results = json.loads(path.read_text())
        if not isinstance(results, dict) or "strategies" not in results:
            raise ZooError(f"{ref}: {source} is not a fishbot-benchmark report; remove it from reports")
        if not on_current_suite(results):
            raise ZooError(
                f"{ref}: {source} was run on another definition of the suite {results['suite']!r} than "
                "fishbot/benchmark/suites.yaml's; rerun it, or remove it from reports"
            )
        mine = [s for s in results["strategies"] if s["fingerprint"] == fingerprint]
        if not mine:
            raise ZooError(f"{ref}: {source} holds no run of this checkpoint; remove it from reports")
        key = (results["suite"], results["motion_mode"])
        if key in out or len(mine) > 1:
            other = out[key]["source"] if key in out else source
            raise ZooError(
                f"{ref}: {source} and {other} both score it on {key[0]} ({key[1]}); "
                "list one report per suite and mode in reports"
            )
        summary = results["summary"][mine[0]["name"]]
        m = summary["all"]
        # fish_collisions: None in a report made before the benchmark counted it apart
        conditions = {
            c: {**{k: v[k] for k in SCORE_KEYS}, "fish_collisions": v.get("fish_collisions")}
            for c, v in summary["conditions"].items()
        }
        out[key] = {
            "suite": key[0],
            "motion_mode": key[1],
            **{k: m[k] for k in SCORE_KEYS},
            "fish_collisions": m.get("fish_collisions"),
            "source": source,
            "conditions": conditions if len(conditions) > 1 else {},
        }
    return [out[k] for k in sorted(out, key=score_order)]


def finetuning_suites(ft: dict[str, Any], repo: Path) -> dict[str, Any]:
    """``finetuning.suites``: the gate counts of every run of the fine-tuning experiment's results."""
    path = repo / ft["results"]
    if not path.is_file():
        raise ZooError(f"finetuning.results {ft['results']} does not exist; fix it in the registry")
    runs_by_suite = json.loads(path.read_text())["suites"]
    return {
        suite: {
            label: {k: m["all"][k] for k in ("gates_passed", "gates_total", "rate", "ci95")}
            for label, m in runs.items()
        }
        for suite, runs in runs_by_suite.items()
    }


def _ordered(e: dict[str, Any]) -> dict[str, Any]:
    """The entry's keys with ``reports`` right after ``hub_repo`` (the fields people write)."""
    out = {}
    for k, v in e.items():
        if k == "reports":
            continue
        out[k] = v
        if k == "hub_repo":
            out["reports"] = e.get("reports", [])
    return out


def update(
    zoo_dir: Path,
    repo: Path,
    *,
    reference_frames_from: Path | None = None,
    results_page: Path | None = None,
    log: Any = print,
) -> None:
    """Update every entry, its card, the index and (``results_page``) the results page.

    Args:
        zoo_dir: the zoo folder (``registry.yaml``, the entry folders, the reference frames).
        repo: the repository root the ``reports`` and ``source`` paths are relative to.
        reference_frames_from: a dataset root to (re)cut the reference frames from.
        results_page: the Markdown page whose generated block holds the suite tables; None: none.
        log: where the one line per entry goes.

    Raises:
        ZooError: a report that cannot give a score, or an entry the registry cannot hold; the
            registry and the cards are written only after every entry was measured.
    """
    from fishbot.policies.checkpoint import checkpoint_fingerprint
    from fishbot.recipes import recipe_path
    from fishbot.zoo.cards import model_card, zoo_index
    from fishbot.zoo.verify import load_actor, load_reference_frames, reference_actions

    frames_file = zoo_dir / REFERENCE_FRAMES_FILE
    if reference_frames_from is not None:
        make_reference_frames(reference_frames_from, frames_file)
    frames = load_reference_frames(zoo_dir)
    registry_file = zoo_dir / REGISTRY_FILE
    Registry.load(zoo_dir)  # every hand-written field checked before anything is measured
    raw = yaml.safe_load(registry_file.read_text())
    raw["entries"] = [_ordered(e) for e in raw["entries"]]
    for e in raw["entries"]:  # measure everything first: a refused report writes nothing
        ref = f"{e['name']}@{e['version']}"
        folder = zoo_dir / e["name"] / str(e["version"])
        e["dataset"]["recipe_sha256"] = sha256_file(recipe_path(e["dataset"]["recipe"]))
        e["scores"] = scores_for(ref, checkpoint_fingerprint(folder), e["reports"], repo)
        actions = reference_actions(load_actor(folder), frames)
        e["reference_actions"] = [[round(float(x), 6) for x in row] for row in actions]
        if e.get("finetuning"):
            e["finetuning"]["suites"] = finetuning_suites(e["finetuning"], repo)
    for e in raw["entries"]:
        folder = zoo_dir / e["name"] / str(e["version"])
        e["files"] = {n: h for n, h in folder_hashes(folder).items() if n != CARD_FILE}
        (folder / CARD_FILE).write_text(model_card(entry_from_dict(e, str(registry_file))))
        e["files"] = folder_hashes(folder)
        log(f"{e['name']}@{e['version']}: {len(e['scores'])} scores, {len(e['files'])} files")
    body = yaml.dump(raw, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=110)
    registry_file.write_text(HEADER + body)
    registry = Registry.load(zoo_dir)
    (zoo_dir / "README.md").write_text(zoo_index(registry))
    written = [registry_file, zoo_dir / "README.md"]
    if results_page is not None:
        from fishbot.zoo.report import results_page as render

        results_page.write_text(render(results_page.read_text(), registry))
        written.append(results_page)
    log("wrote " + ", ".join(str(p) for p in written))
