"""Compare two recorded LeRobot datasets column by column, for exact equality.

Usage: ``python scripts/compare_datasets.py ROOT_A ROOT_B``. Reads every ``data/**/*.parquet`` of both
roots (in path order), prints one line per column (equal, or how many rows differ) and exits with 1
on any difference: a column only one side has, a different row count, or any differing value. Image
columns (``{"bytes", "path"}`` structs) are compared by their bytes, so an ``--image_dtype=image``
recording compares its lossless PNGs exactly. Also compares ``meta/stats.json`` and the episode
table of ``meta/fishbot.json`` (without the ``fishbot_version`` field).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd


def read_data(root: Path) -> pd.DataFrame:
    """All frames of the dataset at ``root``, in file order."""
    files = sorted((root / "data").rglob("*.parquet"))
    if not files:
        raise FileNotFoundError(f"no parquet files under {root / 'data'}")
    return pd.concat(pd.read_parquet(p) for p in files).reset_index(drop=True)


def _cell(value: Any) -> Any:
    """A hashable, exactly comparable form of one parquet cell."""
    if isinstance(value, dict):  # image struct: the encoded bytes are the content
        return ("image", value.get("bytes"))
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    return ("scalar", value)


def compare_columns(a: pd.DataFrame, b: pd.DataFrame) -> dict[str, int | None]:
    """Per column, the number of differing rows (None: the column is missing on one side)."""
    result: dict[str, int | None] = {}
    for column in sorted(set(a.columns) | set(b.columns)):
        if column not in a.columns or column not in b.columns:
            result[column] = None
            continue
        left, right = a[column].map(_cell), b[column].map(_cell)
        result[column] = int(sum(x != y for x, y in zip(left, right, strict=True)))
    return result


def _episodes(root: Path) -> list[dict] | None:
    path = root / "meta" / "fishbot.json"
    if not path.exists():
        return None
    episodes = json.loads(path.read_text())["episodes"]
    return [{k: v for k, v in e.items() if k != "fishbot_version"} for e in episodes]


def compare(root_a: Path, root_b: Path) -> bool:
    """Print the comparison of the two dataset roots; returns True when they are identical."""
    a, b = read_data(root_a), read_data(root_b)
    same = True
    if len(a) != len(b):
        print(f"row count: {len(a)} vs {len(b)}  DIFFERENT")
        return False
    print(f"rows: {len(a)}")
    for column, differing in compare_columns(a, b).items():
        if differing is None:
            print(f"{column}: only in one dataset  DIFFERENT")
            same = False
        elif differing:
            print(f"{column}: {differing}/{len(a)} rows differ  DIFFERENT")
            same = False
        else:
            print(f"{column}: equal")
    stats_a, stats_b = (json.loads((r / "meta" / "stats.json").read_text()) for r in (root_a, root_b))
    print(f"meta/stats.json: {'equal' if stats_a == stats_b else 'DIFFERENT'}")
    same &= stats_a == stats_b
    episodes_a, episodes_b = _episodes(root_a), _episodes(root_b)
    print(f"meta/fishbot.json episodes: {'equal' if episodes_a == episodes_b else 'DIFFERENT'}")
    return same and episodes_a == episodes_b


def main() -> None:
    """Compare the two roots given on the command line; exit 1 on any difference."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("root_a", type=Path, help="first dataset root")
    parser.add_argument("root_b", type=Path, help="second dataset root")
    args = parser.parse_args()
    identical = compare(args.root_a, args.root_b)
    print("identical" if identical else "DIFFERENT")
    sys.exit(0 if identical else 1)


if __name__ == "__main__":
    main()
