"""``--policy.type=bc_img``: the paper's BC_img.

An image-only VAE (no gate decoder) with behaviour cloning on its latent mean; it needs no gate labels.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from lerobot.configs import PreTrainedConfig

from fishbot.policies.common.config import VAEPolicyConfig


@PreTrainedConfig.register_subclass("bc_img")
@dataclass
class BCImgConfig(VAEPolicyConfig):
    """Image-only VAE + behaviour cloning (see the module docstring)."""

    legacy_fields: ClassVar[tuple[str, ...]] = ("constrained", "gate_weight")
    """Up to 4a50b89 ``config.json`` held the gate decoder's fields; this type has no gate decoder."""
