"""What a checkpoint's CM-VAE latent decodes at the first frame of a circle started from its centre.

From the centre every gate is seen edge-on, 10-24 m away. The policy can only turn the right way if its
latent sees the first gate; this prints, per circle and direction, the true gate-pose label of the first
frame beside the one the checkpoint's gate decoder reads from that frame, and the command it gives.

    python experiments/generalist/probe_start.py --policy.path=<checkpoint> [--seed=0]
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from fishbot import schema
from fishbot.envs.configs import FishbotEnv
from fishbot.envs.fish_gates_v0 import FishGatesEnv
from fishbot.rollout import PolicyActor

TASKS = ("circle", "circle_cw", "circle:1010000,direction=ccw", "circle:1010000,direction=cw")
"""The paper's circle both ways round, and the first circle of the circles suite both ways round."""


def main() -> None:
    """Print one markdown row per task."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy.path", dest="path", required=True)
    parser.add_argument("--seed", type=int, default=0, help="the env's reset seed (default look, no jitter)")
    args = parser.parse_args()
    from lerobot.envs.utils import preprocess_observation
    from lerobot.processor import NormalizerProcessorStep

    actor = PolicyActor.from_pretrained(args.path, FishbotEnv(), device="cpu")
    policy = actor.policy.eval()
    norm = next(s for s in actor.preprocessor.steps if isinstance(s, NormalizerProcessorStep))
    lo, hi = (np.asarray(norm.stats[schema.KEY_GATE_POSE][k], dtype=np.float64) for k in ("min", "max"))
    print("| task | true r (m) | true θ (°) | decoded r (m) | decoded θ (°) | command r (rad/s) |")
    print("|---|---:|---:|---:|---:|---:|")
    for task in TASKS:
        env = FishGatesEnv(task=task, observe_gate_pose=True)
        obs, _ = env.reset(seed=args.seed)
        image = obs[schema.ENV_KEY_PIXELS][schema.ENV_CAMERA]
        batch = preprocess_observation(
            {
                schema.ENV_KEY_PIXELS: {schema.ENV_CAMERA: image[None]},
                schema.ENV_KEY_STATE: obs[schema.ENV_KEY_STATE][None],
                schema.ENV_KEY_ENV_STATE: obs[schema.ENV_KEY_ENV_STATE][None],
            }
        )
        batch = actor.preprocessor({**batch, "task": [""]})
        with torch.no_grad():
            mu, _ = policy.encoder(batch[schema.KEY_IMAGE] * 2.0 - 1.0)
            decoded = (policy.gate_decoder(mu).numpy()[0] + 1) / 2 * (hi - lo) + lo
            policy.reset()
            command = actor.postprocessor(policy.select_action(batch)).numpy()[0]
        true = obs[schema.ENV_KEY_GATE_POSE]
        print(
            f"| {task} | {true[0]:.1f} | {np.degrees(true[1]):+.0f} | {decoded[0]:.1f} | "
            f"{np.degrees(decoded[1]):+.0f} | {command[3]:+.2f} |"
        )
        env.close()


if __name__ == "__main__":
    main()
