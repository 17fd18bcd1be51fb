"""Untrained policies built outside ``lerobot-train``, and their fixed-seed reference outputs.

The reference outputs are the committed regression artifacts.

``python scripts/regenerate_policy_artifacts.py`` rewrites ``tests/policies/artifacts/<type>.safetensors``
after an intended change; ``tests/policies/test_policies.py`` compares against them. Eval mode (z = μ),
so the values are deterministic on a given torch build.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.policies.factory import get_policy_class, make_policy_config
from lerobot.policies.pretrained import PreTrainedPolicy

import fishbot.policies  # noqa: F401  (registers the types)
from fishbot import schema

STORED_TOL = {"rtol": 1e-3, "atol": 1e-4}
"""Tolerance of a policy's outputs against values stored on another machine (regression artifacts,
the zoo's reference actions): torch's CPU kernels round differently across x86 CPUs, by up to a few
1e-5 on these networks (bc_full's reference actions moved by 2.5e-5 from one CPU to another)."""


def build_policy(
    policy_type: str = "cmvae", labels: bool = True, **config_kwargs: object
) -> PreTrainedPolicy:
    """An untrained policy for 64×64 FPV input and 4-d actions, outside ``lerobot-train``.

    Args:
        policy_type: a registered ``--policy.type``.
        labels: add the gate-pose features a labelled dataset gives.
        **config_kwargs: config fields.

    Returns:
        The policy (in training mode, on the CPU).
    """
    cfg = make_policy_config(policy_type, device="cpu", **config_kwargs)
    cfg.input_features = {schema.KEY_IMAGE: PolicyFeature(FeatureType.VISUAL, (3, 64, 64))}
    if labels:
        cfg.input_features[schema.KEY_GATE_POSE] = PolicyFeature(FeatureType.STATE, (4,))
        cfg.input_features[schema.KEY_GATE_POSE_VALID] = PolicyFeature(FeatureType.STATE, (1,))
    if config_kwargs.get("state_inputs"):
        cfg.input_features[schema.KEY_STATE] = PolicyFeature(FeatureType.STATE, (len(schema.STATE_NAMES),))
    cfg.output_features = {schema.KEY_ACTION: PolicyFeature(FeatureType.ACTION, (4,))}
    return get_policy_class(policy_type)(cfg)


def reference_batch(seed: int = 1) -> dict[str, torch.Tensor]:
    """The seeded batch of 6 frames the artifacts are computed on (frames 3 and 4 unlabelled).

    Args:
        seed: the generator's seed.

    Returns:
        Image, gate pose, its valid flag and action.
    """
    g = torch.Generator().manual_seed(seed)
    return {
        schema.KEY_IMAGE: torch.rand(6, 3, 64, 64, generator=g),
        schema.KEY_GATE_POSE: torch.randn(6, 4, generator=g),
        schema.KEY_GATE_POSE_VALID: torch.tensor([1.0, 1, 1, 0, 0, 1]),
        schema.KEY_ACTION: torch.randn(6, 4, generator=g),
    }


def reference_outputs(policy_type: str, seed: int = 0) -> dict[str, torch.Tensor]:
    """Loss terms and actions of a freshly seeded policy on :func:`reference_batch`.

    Args:
        policy_type: a learned ``--policy.type``.
        seed: the torch seed the weights are drawn with (the batch uses ``seed + 1``).

    Returns:
        ``loss``, ``actions`` and each logged loss term.
    """
    torch.manual_seed(seed)
    policy = build_policy(policy_type).eval()
    batch = reference_batch(seed + 1)
    with torch.no_grad():
        loss, logs = policy.forward(batch)
        actions = policy.select_action(batch)
    out = {"loss": loss.reshape(1), "actions": actions}
    out.update({k: torch.tensor([v]) for k, v in logs.items()})
    return out


def save_toy_checkpoint(
    path: str | Path, policy_type: str = "bc_img", seed: int = 0, **config_kwargs: Any
) -> Path:
    """Save an untrained checkpoint folder with its processors, laid out as ``lerobot-train`` saves one.

    Args:
        path: the ``pretrained_model`` folder to write.
        policy_type: a learned policy type (trained on unlabelled 64×64 frames).
        seed: torch seed of the weights.
        **config_kwargs: config fields (e.g. ``state_inputs``, ``history_steps``); a head branch for
            ``state_inputs`` gets random weights, so that the inputs move the actions.

    Returns:
        The folder.
    """
    from lerobot.policies import make_pre_post_processors

    torch.manual_seed(seed)
    policy = build_policy(policy_type, labels=False, **config_kwargs)
    if getattr(policy, "state_proj", None) is not None:
        torch.nn.init.normal_(policy.state_proj.weight, std=0.5)
    stats = {schema.KEY_ACTION: {"min": schema.ACTION_LOW.tolist(), "max": schema.ACTION_HIGH.tolist()}}
    tensors = {k: {s: torch.tensor(v) for s, v in d.items()} for k, d in stats.items()}
    preprocessor, postprocessor = make_pre_post_processors(policy.config, dataset_stats=tensors)
    path = Path(path)
    policy.save_pretrained(path)
    preprocessor.save_pretrained(path)
    postprocessor.save_pretrained(path)
    return path
