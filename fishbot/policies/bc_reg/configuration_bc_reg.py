"""``--policy.type=bc_reg``: the paper's BC_reg.

The DroNet trunk regresses the gate pose (no latent sampling, no image decoder); behaviour cloning on
the predicted pose.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from lerobot.configs import PreTrainedConfig

from fishbot.policies.common.config import StagedPolicyConfig


@PreTrainedConfig.register_subclass("bc_reg")
@dataclass
class BCRegConfig(StagedPolicyConfig):
    """Gate-pose regressor + behaviour cloning (see the module docstring)."""

    legacy_fields: ClassVar[tuple[str, ...]] = ("n_z", "constrained", "beta", "image_weight")
    """Up to 4a50b89 ``config.json`` held the VAE's fields; this type's pose is 4-d, with no KL or image."""

    gate_weight: float = 1.0
    """Weight of the gate-pose MSE (labelled frames only)."""

    @property
    def needs_gate_labels(self) -> bool:
        """Whether the current stage trains the pose regressor on labels."""
        return self.trains_representation and self.gate_weight > 0
