"""Is a circle's direction in the FPV frames of its start at all? A classifier trained on the frames alone.

From the centre of a circle every gate is edge-on and 10-24 m away. A policy turns the right way only if
the frame tells counter-clockwise from clockwise. This draws circles as the ``circles`` suite does
(radius 10-24 m, 10-18 gates, start jitter, default look) on seeds of their own, swims the fish straight
ahead at 1 m/s along its start heading, and trains a small CNN per distance swum to tell the direction
from one frame. Held-out accuracy near 50 % means the frame does not hold the direction; near 100 % means it
does, and a policy could learn it.

    python experiments/generalist/start_separability.py [--circles=600] [--epochs=30]

With ``--policy.path`` it also trains a small MLP on that checkpoint's frozen CM-VAE latent (the
encoder's mean) of the same frames: accuracy there near 50 % while the frame's is near 100 % means the
latent drops what the frame holds.

    python experiments/generalist/start_separability.py --policy.path=policies/cmvae/0.4.0

It prints one markdown row per distance swum: the mean true distance and bearing of the first gate and
the held-out accuracies.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from fishbot.benchmark.suites import Condition
from fishbot.envs.school import FishSchool

SEED0 = 1_900_000
"""The probe's circle seeds (``SEED0 + k``), none of them a suite's."""
STEPS_SWUM = (0, 20, 40, 60)
"""Control steps swum straight ahead (0.1 s each) before the frame is taken."""
SPEED = 1.0
"""The forward command while swimming straight (m/s; within the action bounds: 1.5)."""


def frames(n_circles: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(D, 2n, H, W, 3) frames, (2n,) labels (1 = cw) and (D, 2n, 2) true first-gate (r, θ) labels."""
    images, labels, poses = [], [], []
    for k in tqdm(range(n_circles), desc="circles", unit="circle"):
        for label, direction in enumerate(("ccw", "cw")):
            cond = Condition(
                name="probe", task=f"circle:{{seed}},direction={direction}", seed=SEED0, start_jitter=True
            )
            school = FishSchool(cond.trial_config(k), observe_school=False)
            school.reset(seed=cond.trial_seed(k))
            per_step, per_pose = [], []
            for step in range(max(STEPS_SWUM) + 1):
                if step in STEPS_SWUM:
                    per_step.append(school.fpv(0))
                    per_pose.append(school.gate_pose()[0, :2])
                school.step(np.array([[SPEED, 0.0, 0.0, 0.0]]))
            images.append(per_step)
            poses.append(per_pose)
            labels.append(label)
            school.close()
    return np.stack(images, 1), np.array(labels), np.stack(poses, 1)


def latents(x: np.ndarray, path: str) -> np.ndarray:
    """(n, latent) encoder means of a checkpoint for frames ``x`` (n, H, W, 3) uint8."""
    from fishbot.envs.configs import FishbotEnv
    from fishbot.rollout import PolicyActor

    actor = PolicyActor.from_pretrained(path, FishbotEnv(), device="cpu")
    policy = actor.policy.eval()
    out = []
    with torch.no_grad():
        for chunk in np.array_split(x, max(1, len(x) // 256)):
            # The encoder's input convention: images in [0, 1] (the env's uint8 / 255) mapped to [-1, 1].
            img = torch.from_numpy(chunk).permute(0, 3, 1, 2).float() / 255.0
            mu, _ = policy.encoder(img * 2.0 - 1.0)
            out.append(mu.numpy())
    return np.concatenate(out)


def fit(x: torch.Tensor, target: torch.Tensor, n_train: int, epochs: int, seed: int) -> tuple[float, float]:
    """Train one small net on the first ``n_train`` rows; (final training loss, held-out accuracy)."""
    torch.manual_seed(seed)
    net: nn.Module
    if x.ndim == 4:
        net = nn.Sequential(
            nn.Conv2d(3, 32, 3, padding=1), nn.BatchNorm2d(32), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(32, 64, 3, padding=1), nn.BatchNorm2d(64), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(64, 64, 3, padding=1), nn.BatchNorm2d(64), nn.ReLU(), nn.AdaptiveMaxPool2d((1, 4)),
            nn.Flatten(), nn.Linear(256, 64), nn.ReLU(), nn.Linear(64, 1),
        )  # fmt: skip
    else:
        net = nn.Sequential(nn.Linear(x.shape[1], 128), nn.ReLU(), nn.Linear(128, 1))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    gen = torch.Generator().manual_seed(seed)
    for _ in range(epochs):
        net.train()
        for idx in torch.randperm(n_train, generator=gen).split(64):
            loss = nn.functional.binary_cross_entropy_with_logits(net(x[idx]).squeeze(1), target[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
    net.eval()
    with torch.no_grad():
        logits = net(x[:n_train]).squeeze(1)
        train_loss = nn.functional.binary_cross_entropy_with_logits(logits, target[:n_train])
        pred = net(x[n_train:]).squeeze(1) > 0
    return float(train_loss), float((pred == target[n_train:].bool()).float().mean())


def accuracy(x: np.ndarray, y: np.ndarray, epochs: int, seed: int, inits: int = 3) -> float:
    """Held-out accuracy (last quarter of the circles) of a small net trained on the rest.

    ``x`` is frames (n, H, W, 3) uint8 (a small CNN) or latents (n, d) (an MLP). Of ``inits`` seeded
    initialisations the one with the lowest *training* loss counts (a net stuck at chance is an
    optimiser's failure, not the frame's; the held-out rows choose nothing).
    """
    target = torch.from_numpy(y).float()
    n_train = (len(x) // 8) * 6  # whole circles (both directions) on each side of the split
    if x.ndim == 4:
        t = torch.from_numpy(x).permute(0, 3, 1, 2).float() / 255.0
    else:
        t = torch.from_numpy(x).float()
        t = (t - t[:n_train].mean(0)) / (t[:n_train].std(0) + 1e-6)
    runs = [fit(t, target, n_train, epochs, seed=1000 * seed + k) for k in range(inits)]
    return min(runs)[1]


def main() -> None:
    """Render, train one classifier per distance swum, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--circles", type=int, default=600, help="circles drawn (each flown both ways)")
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--policy.path", dest="path", help="also probe this checkpoint's frozen latent")
    parser.add_argument(
        "--steps_swum", type=int, nargs="+", choices=STEPS_SWUM, default=list(STEPS_SWUM), help="rows printed"
    )
    parser.add_argument("--cache", help="an .npz file: frames are read from it if present, else saved to it")
    args = parser.parse_args()
    torch.set_num_threads(2)
    if args.cache and Path(args.cache).exists():
        data = np.load(args.cache)
        x, y, pose = data["x"], data["y"], data["pose"]
    else:
        x, y, pose = frames(args.circles)
        if args.cache:
            np.savez(args.cache, x=x, y=y, pose=pose)
    latent_col = " latent of the checkpoint |" if args.path else ""
    print(f"| steps swum | first gate r (m) | first gate \\|θ\\| (°) | frame |{latent_col}")
    print("|---:|---:|---:|---:|" + ("---:|" if args.path else ""))
    for d, steps in enumerate(STEPS_SWUM):
        if steps not in args.steps_swum:
            continue
        row = f"| {steps} | {pose[d, :, 0].mean():.1f} | {np.degrees(np.abs(pose[d, :, 1])).mean():.0f} |"
        row += f" {100 * accuracy(x[d], y, args.epochs, seed=d):.1f} % |"
        if args.path:
            row += f" {100 * accuracy(latents(x[d], args.path), y, 4 * args.epochs, seed=d):.1f} % |"
        print(row, flush=True)


if __name__ == "__main__":
    main()
