"""``--policy.type=bc_full``: the paper's BC_full.

The DroNet trunk maps the image straight to the velocity command, trained end to end on the
behaviour-cloning loss (no latent, no stages).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from lerobot.configs import PreTrainedConfig

from fishbot.policies.common.config import ImagePolicyConfig


@PreTrainedConfig.register_subclass("bc_full")
@dataclass
class BCFullConfig(ImagePolicyConfig):
    """End-to-end image → action regressor (see the module docstring)."""

    legacy_fields: ClassVar[tuple[str, ...]] = (
        "n_z",
        "constrained",
        "bc_hidden",
        "train_stage",
        "beta",
        "image_weight",
        "gate_weight",
        "action_weight",
    )
    """Up to 4a50b89 ``config.json`` held the staged types' fields; this type has one stage, one loss term."""
