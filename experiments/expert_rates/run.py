"""Expert gate rates per paper track, motion mode and school size (the figures the README quotes).

Usage: ``python experiments/expert_rates/run.py [--seeds 20]``. Domain randomisation is on (start pose,
water), as in the expert test (``tests/expert/test_expert.py``), which asserts >= 99.5 %.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from tqdm import tqdm

from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.rollout import ExpertActor, rollout
from fishbot.tracks import PAPER_TRACKS


def main() -> None:
    """Roll the expert out per track, mode and school size; print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=20, help="episodes (seeds 0..N-1) per configuration")
    args = parser.parse_args()
    rows = []
    configs = [(t, m, n) for t in PAPER_TRACKS for m in ("kinematic", "dynamic") for n in (1, 3)]
    for track, mode, n_fish in tqdm(configs, desc="configurations"):
        env = FishSchoolVectorEnv(
            n_fish=n_fish, task=track, motion_mode=mode, observe_fpv=False, randomize=True
        )
        actor = ExpertActor.for_env(env)
        passed = total = collisions = steps = 0
        t0 = time.perf_counter()
        for seed in range(args.seeds):
            episode = rollout(env, actor, seed=seed)
            info = episode.final_info
            passed += int(info["gates_passed"].sum())
            total += int(info["n_gates"].sum())
            collisions += int(info["collisions"].sum())
            steps += len(episode)
        wall = time.perf_counter() - t0
        rows.append((track, mode, n_fish, passed, total, collisions, steps / args.seeds, wall))
        env.close()
    command = f"python experiments/expert_rates/run.py --seeds {args.seeds}"
    print(f"\nExpert, {args.seeds} seeds per row ({command})\n")
    print("| track | mode | fish | gates passed | rate | collisions | steps/episode |")
    print("|---|---|---|---|---|---|---|")
    for track, mode, n_fish, passed, total, coll, steps, _ in rows:
        rate = passed / total
        print(f"| {track} | {mode} | {n_fish} | {passed}/{total} | {rate:.2%} | {coll} | {steps:.0f} |")
    rates = np.array([r[3] / r[4] for r in rows])
    print(f"\nminimum rate {rates.min():.2%}")


if __name__ == "__main__":
    main()
