"""The MSE a constant would score on a dataset's gate labels, in the units the CM-VAE's gate losses use.

Each label is min/max-normalised to [-1, 1] with the dataset's ``meta/stats.json`` (as LeRobot's
normaliser does) over the frames its flag marks real; the best constant is the mean, so its MSE is the
variance averaged over the four components. A gate decoder's loss below it is what the latent knows.

    python experiments/generalist/label_spread.py <dataset root>
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from fishbot import schema


def main() -> None:
    """Print one line per label."""
    root = Path(sys.argv[1])
    stats = json.loads((root / "meta" / "stats.json").read_text())
    data = pd.concat(pd.read_parquet(p) for p in sorted((root / "data").rglob("*.parquet")))
    for label, flag in schema.LABEL_FLAGS.items():
        valid = np.asarray(data[flag], dtype=np.float32).reshape(-1) > 0.5
        x = np.stack(data[label].to_numpy())[valid].astype(np.float64)
        lo, hi = np.asarray(stats[label]["min"]), np.asarray(stats[label]["max"])
        n = 2 * (x - lo) / np.where(hi > lo, hi - lo, 1e-8) - 1
        print(f"{label}: {valid.sum()} frames, constant-predictor MSE {n.var(axis=0).mean():.3f}")


if __name__ == "__main__":
    main()
