"""``--policy.type=cmvae``: the cross-modal VAE policy of the fish paper (BC_unc; Bonatti et al. 2020).

Image (64×64 RGB) → DroNet/ResNet-8 encoder → latent z (n_z = 10) → image decoder and gate-pose
decoder; a behaviour-cloning head maps the latent mean to the velocity command [u, v, w, r].
``constrained=true`` gives Bonatti's BC_con (z[0..3] each decode one gate-pose component).
``next_gate_weight > 0`` adds a decoder of the gate after the target (a memory of what the fish saw).
"""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import FeatureType, PolicyFeature, PreTrainedConfig

from fishbot import schema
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
    next_gate_weight: float = 0.0
    """Memory of what the fish saw: weight of a second gate decoder's MSE, which decodes from the same
    latent the label of the gate after the target (``observation.gate_pose_next``, on frames whose
    ``observation.gate_pose_next_valid`` is 1), trained in the representation and joint stages. That
    gate is often in view before the fish passes its target, so with ``history_steps`` the latent of a
    past frame tells the head where to turn after the gate. The decoder is read by no action. 0 (the
    default) builds no decoder, so every older checkpoint loads and acts as before; a checkpoint without
    it fine-tunes with ``--policy.next_gate_weight=1`` from a fresh decoder."""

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

    @property
    def has_next_gate_decoder(self) -> bool:
        """Whether the model decodes the gate after the target."""
        return self.next_gate_weight > 0

    @property
    def needs_next_gate_labels(self) -> bool:
        """Whether the current stage trains the next-gate decoder."""
        return self.trains_representation and self.has_next_gate_decoder

    def __post_init__(self) -> None:
        """Raises: ValueError: a negative ``next_gate_weight``."""
        super().__post_init__()
        if not self.next_gate_weight >= 0:
            raise ValueError(f"policy.next_gate_weight must be >= 0, got {self.next_gate_weight!r}")

    def validate_features(self) -> None:
        """As the base; with the next-gate decoder, ``observation.gate_pose_next`` is declared.

        A checkpoint trained before the next label existed lists no such feature, and LeRobot keeps a
        checkpoint's features on a fine-tune, so one that sets ``next_gate_weight`` declares it here: a
        STATE feature of the gate pose's shape, min/max-normalised with the new dataset's stats like the
        gate pose. Its flag is read raw, as ``observation.gate_pose_valid`` is.
        """
        super().validate_features()
        if self.has_next_gate_decoder and schema.KEY_GATE_POSE_NEXT not in self.input_features:
            self.input_features[schema.KEY_GATE_POSE_NEXT] = PolicyFeature(
                FeatureType.STATE, (len(schema.GATE_POSE_NAMES),)
            )
