"""``CMVAEPolicy``: DroNet encoder, image and gate-pose decoders, behaviour-cloning head.

Labels arrive as ``observation.gate_pose`` (and, with ``next_gate_weight``, ``observation.gate_pose_next``)
in ``forward`` only; ``select_action`` never reads them, frames with ``observation.gate_pose_valid`` = 0
train only the image and KL terms, and frames with ``observation.gate_pose_next_valid`` = 0 do not train
the next-gate decoder.
"""

from __future__ import annotations

from typing import Any

from torch import Tensor

from fishbot.policies.cmvae.configuration_cmvae import CMVAEConfig
from fishbot.policies.common.modules import (
    DroNetEncoder,
    GateDecoder,
    ImageDecoder,
    masked_gate_mse,
    masked_next_gate_mse,
    mlp,
)
from fishbot.policies.common.policy import LossTerms, VAEPolicy


class CMVAEPolicy(VAEPolicy):
    """Cross-modal VAE with a behaviour-cloning head (the paper's BC_unc; BC_con when constrained).

    Forward pass: ``forward`` and ``select_action`` are ``StagedPolicy``'s, in
    ``fishbot/policies/common/policy.py``. Training: the image in [-1, 1] → this type's
    ``representation_loss`` below (the VAE terms of ``VAEPolicy.vae_terms``, the gate-pose decoding and,
    with ``next_gate_weight``, the next gate's) in the representation and joint stages, plus the
    behaviour-cloning loss of ``bc_head(encoder(image))`` in the control and joint stages
    (``mirror_batch`` first when ``hflip_prob`` > 0). Inference: ``bc_head(encoder(image))``, with the
    past frames' features when ``history_steps`` is set → the normalised ``[u, v, w, r]``.

    Args:
        config: a :class:`CMVAEConfig` with its features set.
        **kwargs: ``dataset_meta`` from ``lerobot-train`` (checked for gate labels).
    """

    config_class = CMVAEConfig
    name = "cmvae"
    config: CMVAEConfig

    def __init__(self, config: CMVAEConfig, **kwargs: Any) -> None:
        super().__init__(config, **kwargs)
        self.encoder = DroNetEncoder(config.n_z, tuple(config.encoder_channels), self.image_hw)
        self.image_decoder = ImageDecoder(config.n_z, self.image_hw)
        if config.has_gate_decoder:
            self.gate_decoder = GateDecoder(config.n_z, config.constrained)
        self.bc_head = mlp([config.head_width(config.n_z), *config.bc_hidden, self.action_dim])
        if config.has_next_gate_decoder:  # built last: the other modules draw the weights they always did
            self.next_gate_decoder = GateDecoder(config.n_z, constrained=False)
        self.apply_stage()

    def representation_loss(self, x: Tensor, batch: dict[str, Tensor]) -> tuple[Tensor, LossTerms]:
        """Image reconstruction, KL and (labelled frames) gate-pose terms; the next gate's with its decoder.

        Args:
            x: the image in [-1, 1].
            batch: the training batch.

        Returns:
            The latent mean, and the loss terms.
        """
        mu, z, terms = self.vae_terms(x)
        if self.config.has_gate_decoder:
            gate = masked_gate_mse(self.gate_decoder(z), batch, self.config.train_stage)
            terms["gate_loss"] = (self.config.gate_weight, gate)
        if self.config.has_next_gate_decoder:
            following = masked_next_gate_mse(self.next_gate_decoder(z), batch, self.config.train_stage)
            terms["next_gate_loss"] = (self.config.next_gate_weight, following)
        return mu, terms
