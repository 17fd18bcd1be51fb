"""How often a recording's next gate lies outside the FPV camera's view, from its gate-pose labels.

    python experiments/gate_visibility/run.py outputs/datasets/fishbot/heldout_eval \
        outputs/datasets/fishbot/broad_train

The label's azimuth θ is the next gate's bearing from the fish's heading (positive: to the left). A
square 64×64 camera of vertical field of view ``fovy`` sees ``|θ| < fovy / 2`` horizontally, so a frame
with a larger ``|θ|`` shows no next gate (the gate's edge may still show a little beyond that). Prints,
per dataset, the share of labelled frames beyond 30°, beyond half the field of view and beyond 60°.
Only labelled frames count (``observation.gate_pose_valid`` = 1).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from fishbot import schema
from fishbot.sim.scene import SceneConfig


def azimuths(root: Path) -> np.ndarray:
    """|θ| (degrees) of every labelled frame of the LeRobot dataset at ``root``.

    Raises:
        SystemExit: ``root`` holds no data files or no gate-pose label.
    """
    files = sorted((root / "data").glob("**/*.parquet"))
    if not files:
        raise SystemExit(f"{root} holds no data/**/*.parquet: not a recorded LeRobot dataset")
    columns = [schema.KEY_GATE_POSE, schema.KEY_GATE_POSE_VALID]
    try:
        df = pd.concat([pd.read_parquet(f, columns=columns) for f in files])
    except (KeyError, ValueError) as e:
        raise SystemExit(f"{root} has no '{schema.KEY_GATE_POSE}' labels ({e})") from e
    pose = np.stack(df[schema.KEY_GATE_POSE].to_numpy())
    valid = np.concatenate([np.atleast_1d(v) for v in df[schema.KEY_GATE_POSE_VALID]]) > 0.5
    return np.degrees(np.abs(pose[valid, 1]))


def main() -> None:
    """Print the table (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("roots", nargs="+", type=Path, help="recorded fishbot datasets")
    p.add_argument("--fovy", type=float, default=SceneConfig.fpv_fovy, help="camera field of view (degrees)")
    a = p.parse_args()
    half = a.fovy / 2
    print(
        f"| dataset | labelled frames | \\|θ\\| > 30° | \\|θ\\| > {half:g}° (out of view) | \\|θ\\| > 60° |"
    )
    print("|---|---:|---:|---:|---:|")
    for root in a.roots:
        th = azimuths(root)
        shares = [f"{(th > limit).mean():.1%}" for limit in (30.0, half, 60.0)]
        print(f"| `{root}` | {len(th):,} | " + " | ".join(shares) + " |")


if __name__ == "__main__":
    main()
