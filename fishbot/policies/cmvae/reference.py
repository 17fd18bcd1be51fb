"""Building untrained policies outside lerobot-train, and their fixed-seed reference outputs (the
committed regression artifacts).

``python scripts/regenerate_policy_artifacts.py`` rewrites ``tests/policies/artifacts/<type>.safetensors``
after an intended change; ``tests/policies/test_cmvae.py`` compares against them. Eval mode (z = μ), so
the values are deterministic on a given torch build.
"""

from __future__ import annotations

import torch
from lerobot.configs import FeatureType, PolicyFeature

from fishbot import schema
from fishbot.policies.cmvae.configuration_cmvae import BCFullConfig, BCImgConfig, BCRegConfig, CMVAEConfig
from fishbot.policies.cmvae.modeling_cmvae import BCFullPolicy, BCImgPolicy, BCRegPolicy, CMVAEPolicy

POLICY_TYPES = {
    "cmvae": (CMVAEConfig, CMVAEPolicy),
    "bc_img": (BCImgConfig, BCImgPolicy),
    "bc_reg": (BCRegConfig, BCRegPolicy),
    "bc_full": (BCFullConfig, BCFullPolicy),
}


def build_policy(policy_type: str = "cmvae", labels: bool = True, **config_kwargs: object) -> CMVAEPolicy:
    """An untrained policy of ``policy_type`` for 64×64 FPV input and 4-d actions, outside
    ``lerobot-train`` (tests, benchmarks); ``labels`` adds the gate-pose features a dataset would give."""
    config_cls, policy_cls = POLICY_TYPES[policy_type]
    cfg = config_cls(device="cpu", **config_kwargs)
    cfg.input_features = {schema.KEY_IMAGE: PolicyFeature(FeatureType.VISUAL, (3, 64, 64))}
    if labels:
        cfg.input_features[schema.KEY_GATE_POSE] = PolicyFeature(FeatureType.STATE, (4,))
        cfg.input_features[schema.KEY_GATE_POSE_VALID] = PolicyFeature(FeatureType.STATE, (1,))
    cfg.output_features = {schema.KEY_ACTION: PolicyFeature(FeatureType.ACTION, (4,))}
    return policy_cls(cfg)


def reference_outputs(policy_type: str, seed: int = 0) -> dict[str, torch.Tensor]:
    """Loss terms and actions of a freshly seeded policy on a seeded batch of 6 frames."""
    torch.manual_seed(seed)
    policy = build_policy(policy_type).eval()
    g = torch.Generator().manual_seed(seed + 1)
    batch = {
        schema.KEY_IMAGE: torch.rand(6, 3, 64, 64, generator=g),
        schema.KEY_GATE_POSE: torch.randn(6, 4, generator=g),
        schema.KEY_GATE_POSE_VALID: torch.tensor([1.0, 1, 1, 0, 0, 1]),
        schema.KEY_ACTION: torch.randn(6, 4, generator=g),
    }
    with torch.no_grad():
        loss, logs = policy.forward(batch)
        actions = policy.select_action(batch)
    out = {"loss": loss.reshape(1), "actions": actions}
    out.update({k: torch.tensor([v]) for k, v in logs.items()})
    return out
