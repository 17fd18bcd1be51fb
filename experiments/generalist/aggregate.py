"""Merge datasets for a fine-tune, as a DAgger round merges its recordings, and keep a checkpoint's stats.

    python experiments/generalist/aggregate.py --out=<root> --stats_from=<checkpoint> [--repo_id=<id>] \
        <root> [<root> ...]

Features that not every dataset has (a recording made before fishbot wrote them) are dropped from the
others first, with LeRobot's ``remove_feature``, so that ``aggregate_datasets`` can merge them; the
merge gets ``--repo_id`` (default ``fishbot/broad_train``, the repo id a DAgger aggregate keeps).
``--stats_from`` pins the checkpoint's normalisation stats (``fishbot-train --dagger_keep_stats`` does
the same). Skipped when ``--out`` is complete.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path


def main() -> None:
    """Merge, then pin the stats."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--stats_from", type=Path, required=True)
    parser.add_argument("--repo_id", default="fishbot/broad_train")
    parser.add_argument("roots", type=Path, nargs="+")
    args = parser.parse_args()
    from lerobot.datasets.dataset_tools import remove_feature
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from fishbot.training.dagger import aggregate, pin_stats

    if not (args.out / "meta" / "info.json").is_file():
        infos = [json.loads((r / "meta" / "info.json").read_text()) for r in args.roots]
        repo_id = args.repo_id
        shared = set.intersection(*(set(i["features"]) for i in infos))
        roots = []
        for root, info in zip(args.roots, infos, strict=True):
            extra = sorted(set(info["features"]) - shared)
            if extra:
                trimmed = args.out.with_name(f"{args.out.name}.{root.name}.trimmed")
                if not (trimmed / "meta" / "info.json").is_file():
                    shutil.rmtree(trimmed, ignore_errors=True)
                    source = LeRobotDataset(repo_id, root=root, video_backend="pyav")
                    remove_feature(source, extra, output_dir=trimmed, repo_id=repo_id)
                print(f"= {root}: without {', '.join(extra)} -> {trimmed}", flush=True)
                root = trimmed
            roots.append(root)
        aggregate(repo_id, roots, args.out)
    pin_stats(args.out, args.stats_from)
    print(f"= {args.out} normalises with {args.stats_from}'s stats", flush=True)


if __name__ == "__main__":
    main()
