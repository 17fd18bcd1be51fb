"""``BCImgPolicy``: DroNet encoder, image decoder, behaviour-cloning head on the latent mean."""

from __future__ import annotations

from typing import Any

from torch import Tensor

from fishbot.policies.bc_img.configuration_bc_img import BCImgConfig
from fishbot.policies.common.modules import DroNetEncoder, ImageDecoder, mlp
from fishbot.policies.common.policy import LossTerms, VAEPolicy


class BCImgPolicy(VAEPolicy):
    """The paper's BC_img (``--policy.type=bc_img``).

    Forward pass: ``forward`` and ``select_action`` are ``StagedPolicy``'s, in
    ``fishbot/policies/common/policy.py``. Training: the image in [-1, 1] → this type's
    ``representation_loss`` below (the image VAE terms of ``VAEPolicy.vae_terms``) in the representation
    and joint stages, plus the behaviour-cloning loss of ``bc_head(encoder(image))`` in the control and
    joint stages (``mirror_batch`` first when ``hflip_prob`` > 0). Inference: ``bc_head(encoder(image))``,
    with the past frames' features when ``history_steps`` is set → the normalised ``[u, v, w, r]``.

    Args:
        config: a :class:`BCImgConfig` with its features set.
        **kwargs: ignored (LeRobot's factory passes dataset stats and metadata).
    """

    config_class = BCImgConfig
    name = "bc_img"
    config: BCImgConfig

    def __init__(self, config: BCImgConfig, **kwargs: Any) -> None:
        super().__init__(config, **kwargs)
        self.encoder = DroNetEncoder(config.n_z, tuple(config.encoder_channels), self.image_hw)
        self.image_decoder = ImageDecoder(config.n_z, self.image_hw)
        self.bc_head = mlp([config.head_width(config.n_z), *config.bc_hidden, self.action_dim])
        self.apply_stage()

    def representation_loss(self, x: Tensor, batch: dict[str, Tensor]) -> tuple[Tensor, LossTerms]:
        """Image reconstruction and KL terms.

        Args:
            x: the image in [-1, 1].
            batch: the training batch (unused: no labels).

        Returns:
            The latent mean, and the loss terms.
        """
        mu, _, terms = self.vae_terms(x)
        return mu, terms
