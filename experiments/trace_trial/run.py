"""Why a benchmark trial failed: the policy's and the expert's commands around its last gate, and the FPV.

    python experiments/trace_trial/run.py --suite=heldout --condition=small_gates --trial=1 \
        --policy.path=policies/cmvae/0.3.0 --policy.path=<another checkpoint> --png=trace.png

Each checkpoint flies the trial's track alone (one fish, as the suite builds it) while the privileged
expert runs beside it without acting, so every step shows what the expert would command in the state
the policy reached. Printed per checkpoint, around the step where it passed its last gate (or where
``--gate`` K became its target): the next gate's distance and bearing as the env's gate-pose label
gives them (body frame, positive bearing to the left; the camera sees ±``fpv_fovy / 2``) in the
observation the policy answered, then the commanded surge, heave and yaw rate of the policy and of
the expert. The
PNG holds one row of FPV frames per checkpoint (the same steps relative to that passage), 4× enlarged.

A benchmark steps a condition's trials in lockstep batches, so its numbers can differ from a lone run
in the last float bits; the gates this script's run passed are printed with it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from fishbot import schema
from fishbot.benchmark.runner import TrialRunner
from fishbot.benchmark.suites import get_suite
from fishbot.rollout import ExpertActor, MixedActor, load_policy_actor, rollout
from fishbot.sim.scene import SceneConfig

FRAME_OFFSETS = (-3, 1, 5, 9, 13, 17)
"""Steps after the last gate passage whose FPV frames the PNG shows."""


def trace(suite: str, condition: str, trial: int, path: str) -> dict[str, np.ndarray]:
    """Fly one trial with ``path`` driving and the expert labelling; returns the per-step arrays.

    Raises:
        SystemExit: an unknown condition.
    """
    conditions = {c.name: c for c in get_suite(suite).conditions}
    if condition not in conditions:
        raise SystemExit(f"suite {suite!r} has no condition {condition!r}; it has {sorted(conditions)}")
    cond = conditions[condition]
    runner = TrialRunner(motion_mode="kinematic", fpv_width=64, fpv_height=64, device="cpu", time_env=False)
    env = runner.env(cond, trial, pixels=True, gate_pose=True)
    policy = load_policy_actor(path)
    actor = MixedActor(ExpertActor.for_env(env), policy, beta=1.0)
    episode = rollout(
        env,
        actor,
        seed=cond.trial_seed(trial),
        max_steps=int(env._max_episode_steps),
        keep=("observations", "infos"),
    )
    assert episode.observations is not None and episode.infos is not None and episode.labels is not None
    env.close()
    # Step k's command answers observation k (the reset's is the first), so both are shown together.
    seen = episode.observations[:-1]
    label = np.stack([o[schema.ENV_KEY_GATE_POSE][0] for o in seen])
    return {
        "target": np.array([i["target_gate"][0] for i in episode.infos[:-1]]),
        "range": label[:, 0],
        "bearing": np.degrees(label[:, 1]),
        "policy": episode.actions[:, 0],
        "expert": episode.labels[:, 0],
        "fpv": np.stack([o[schema.ENV_KEY_PIXELS][schema.ENV_CAMERA][0] for o in seen]),
        "passed": np.array(int(episode.final_info["gates_passed"][0])),
    }


def main(argv: list[str] | None = None) -> None:
    """Print each checkpoint's trace and write the FPV strip (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="heldout")
    ap.add_argument("--condition", required=True)
    ap.add_argument("--trial", type=int, required=True)
    ap.add_argument(
        "--policy.path",
        "--policy_path",
        dest="policy_path",
        action="append",
        required=True,
        help="a checkpoint; repeat for more",
    )
    ap.add_argument(
        "--gate",
        type=int,
        default=None,
        help="centre on the passage that makes gate K the target (default: the last)",
    )
    ap.add_argument("--before", type=int, default=12, help="steps shown before the last gate passage")
    ap.add_argument("--after", type=int, default=24, help="steps shown after it")
    ap.add_argument("--every", type=int, default=3, help="show every n-th step")
    ap.add_argument("--png", type=Path, default=None, help="write the FPV strip here")
    a = ap.parse_args(argv)
    rows = []
    for path in a.policy_path:
        t = trace(a.suite, a.condition, a.trial, path)
        steps = np.flatnonzero(np.diff(t["target"]) > 0) + 1
        if a.gate is not None:
            steps = np.flatnonzero(t["target"] == a.gate)[:1]
            if not len(steps):
                raise SystemExit(f"{path} never made gate {a.gate} its target")
        last = int(steps[-1]) if len(steps) else 0
        print(
            f"\n{path}: {int(t['passed'])} gates passed; centred on step {last}, gate {t['target'][last]} "
            f"the target (camera half angle {SceneConfig().fpv_fovy / 2:.0f} deg)"
        )
        print(" step gate  range bearing |  policy u     w     r |  expert u     w     r")
        for k in range(max(0, last - a.before), min(len(t["target"]), last + a.after + 1), a.every):
            p, e = t["policy"][k], t["expert"][k]
            print(
                f"{k:5d} {t['target'][k]:4d} {t['range'][k]:5.1f} m {t['bearing'][k]:+5.0f} deg | "
                f"{p[0]:9.2f} {p[2]:+5.2f} {p[3]:+5.2f} | {e[0]:9.2f} {e[2]:+5.2f} {e[3]:+5.2f}"
            )
        frames = [t["fpv"][min(max(last + d, 0), len(t["fpv"]) - 1)] for d in FRAME_OFFSETS]
        rows.append(
            np.concatenate([cv2.resize(f, (256, 256), interpolation=cv2.INTER_NEAREST) for f in frames], 1)
        )
    if a.png is not None:
        a.png.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(a.png), cv2.cvtColor(np.concatenate(rows, 0), cv2.COLOR_RGB2BGR))
        print(f"\nwrote {a.png}: one row per checkpoint, steps {list(FRAME_OFFSETS)} after the centre step")


if __name__ == "__main__":
    main()
