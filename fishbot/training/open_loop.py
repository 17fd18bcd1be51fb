"""Open-loop metrics of a CM-VAE checkpoint on a dataset, scored with the checkpoint's own processors.

* **recon**: image MSE of the decoded latent mean, on [-1, 1] pixels (and, for scale,
  ``recon_mean_image``: that of predicting the dataset's mean image for every frame);
* **gate**: the gate-pose MSE on labelled frames in the policy's normalised units (the training
  objective: each component min/max-mapped to [-1, 1]), and the median absolute error of each
  component in physical units (``r_m`` in m, ``theta_deg``, ``psi_deg``, ``phi_deg`` in degrees);
* **bc**: the behaviour-cloning MSE on normalised actions (the open-loop error);
* **kl** per frame and **active**: latent dimensions whose posterior mean varies (var(μ) > 0.01),
  a direct read-out of posterior collapse.

The β ablation and the latent report (``experiments/beta_ablation``, ``experiments/latent_report``)
share this one definition.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import torch

from fishbot import schema


@torch.no_grad()
def score(ckpt: Path, eval_root: Path, batch_size: int = 256) -> dict[str, float]:
    """The metrics of the module docstring for one CM-VAE checkpoint on one dataset.

    Args:
        ckpt: a ``cmvae`` ``pretrained_model`` folder.
        eval_root: a recorded fishbot dataset.
        batch_size: frames per forward pass.

    Returns:
        Metric name to value.
    """
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from lerobot.policies.factory import make_pre_post_processors

    from fishbot.policies.cmvae.modeling_cmvae import CMVAEPolicy
    from fishbot.policies.common.modules import image_input, kl_divergence

    policy = CMVAEPolicy.from_pretrained(ckpt, strict=True).eval()
    pre, _ = make_pre_post_processors(policy.config, pretrained_path=str(ckpt))
    meta = json.loads((eval_root / "meta" / "fishbot.json").read_text())
    ds = LeRobotDataset(meta["recipe"]["repo_id"], root=eval_root, video_backend="pyav")
    loader = torch.utils.data.DataLoader(ds, batch_size=batch_size, shuffle=False, num_workers=0)
    stats = next(s for s in pre.steps if hasattr(s, "stats")).stats[schema.KEY_GATE_POSE]
    # Min/max normalisation: a unit of the normalised label is half the component's training range.
    half_range = torch.as_tensor(np.asarray(stats["max"]) - np.asarray(stats["min"]), dtype=torch.float32) / 2
    sums = {"recon": 0.0, "bc": 0.0, "kl": 0.0}
    n = 0
    mus, errors = [], []
    s1 = s2 = torch.zeros(())
    for raw in loader:
        b = pre(raw)
        x = image_input(b)
        mu, logvar = policy.encoder(x)
        sums["recon"] += torch.nn.functional.mse_loss(policy.image_decoder(mu), x, reduction="sum").item() / (
            x[0].numel()
        )
        s1, s2 = s1 + x.sum(0), s2 + x.pow(2).sum(0)  # for the mean-image baseline
        sums["kl"] += kl_divergence(mu, logvar).sum().item()
        sums["bc"] += (policy.bc_head(mu) - b[schema.KEY_ACTION]).pow(2).mean(1).sum().item()
        valid = b[schema.KEY_GATE_POSE_VALID].reshape(-1) > 0.5
        pred = policy.gate_decoder(mu)[valid]
        target = b[schema.KEY_GATE_POSE][valid]
        errors.append(pred - target)
        n += len(x)
        mus.append(mu)
    e = torch.cat(errors)
    err = (e * half_range).abs().median(0).values  # physical units
    return {
        "recon": sums["recon"] / n,
        "recon_mean_image": float((s2 / n - (s1 / n).pow(2)).mean()),
        "gate": float(e.pow(2).mean()),
        "bc": sums["bc"] / n,
        "kl": sums["kl"] / n,
        "active": int((torch.cat(mus).var(0) > 0.01).sum()),
        "r_m": float(err[0]),
        "theta_deg": math.degrees(float(err[1])),
        "psi_deg": math.degrees(float(err[2])),
        "phi_deg": math.degrees(float(err[3])),
    }
