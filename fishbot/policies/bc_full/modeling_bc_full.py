"""``BCFullPolicy``: the DroNet trunk's last layer is the action."""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor

from fishbot import schema
from fishbot.policies.bc_full.configuration_bc_full import BCFullConfig
from fishbot.policies.common.modules import DroNetEncoder, image_input
from fishbot.policies.common.policy import ImagePolicy


class BCFullPolicy(ImagePolicy):
    """The paper's BC_full (``--policy.type=bc_full``).

    Args:
        config: a :class:`BCFullConfig` with its features set.
        **kwargs: ignored (LeRobot's factory passes dataset stats and metadata).
    """

    config_class = BCFullConfig
    name = "bc_full"
    config: BCFullConfig

    def __init__(self, config: BCFullConfig, **kwargs: Any) -> None:
        super().__init__(config, **kwargs)
        self.encoder = DroNetEncoder(
            self.action_dim, tuple(config.encoder_channels), self.image_hw, out=self.action_dim
        )

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        """Args: batch: a preprocessed batch (only the image is read). Returns: (B, action_dim)."""
        return self.encoder(image_input(batch))[0]

    def forward(self, batch: dict[str, Tensor], **kwargs: Any) -> tuple[Tensor, dict[str, float]]:
        """The behaviour-cloning MSE.

        Args:
            batch: a preprocessed training batch.
            **kwargs: unused.

        Returns:
            The loss, and its value for the training log.
        """
        action_loss = F.mse_loss(self.encoder(image_input(batch))[0], batch[schema.KEY_ACTION])
        return action_loss, {"action_loss": action_loss.item()}
