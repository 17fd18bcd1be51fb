"""``--policy.type=cmvae``: the cross-modal VAE policy of the fish paper (BC_unc; Bonatti et al. 2020).

Image (64×64 RGB) → DroNet/ResNet-8 encoder → latent z (n_z = 10) → image decoder and gate-pose
decoder; a behaviour-cloning head maps the latent mean to the velocity command [u, v, w, r].
``constrained=true`` gives Bonatti's BC_con (z[0..3] each decode one gate-pose component).
"""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from fishbot.policies.common.config import VAEPolicyConfig


@PreTrainedConfig.register_subclass("cmvae")
@dataclass
class CMVAEConfig(VAEPolicyConfig):
    """Cross-modal VAE + behaviour cloning (see the module docstring)."""

    constrained: bool = False
    """BC_con: z[0..3] each decode one of r, θ, ψ, φ_rel through its own 1→64→32→1 MLP."""
    gate_weight: float = 1.0
    """Weight of the gate-pose MSE (labelled frames only; Bonatti: 1, and 0.1 measured worse); 0 drops
    the gate decoder."""

    @property
    def min_n_z(self) -> int:
        """BC_con decodes the gate pose from z[0..3]."""
        return 4 if self.constrained else 1

    @property
    def has_gate_decoder(self) -> bool:
        """Whether the model decodes the gate pose."""
        return self.gate_weight > 0

    @property
    def needs_gate_labels(self) -> bool:
        """Whether the current stage trains the gate decoder."""
        return self.trains_representation and self.has_gate_decoder
