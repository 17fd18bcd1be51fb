"""``BCRegPolicy``: the DroNet trunk regresses the 4-d gate pose; a behaviour-cloning head acts on it."""

from __future__ import annotations

from typing import Any

from torch import Tensor

from fishbot.policies.bc_reg.configuration_bc_reg import BCRegConfig
from fishbot.policies.common.modules import DroNetEncoder, masked_gate_mse, mlp
from fishbot.policies.common.policy import LossTerms, StagedPolicy

POSE_DIM = 4
"""[r, θ, ψ, φ_rel]."""


class BCRegPolicy(StagedPolicy):
    """The paper's BC_reg (``--policy.type=bc_reg``).

    Forward pass: ``forward`` and ``select_action`` are ``StagedPolicy``'s, in
    ``fishbot/policies/common/policy.py``. Training: the image in [-1, 1] → this type's
    ``representation_loss`` below (the gate-pose regression) in the representation and joint stages, plus
    the behaviour-cloning loss of ``bc_head(encoder(image))`` in the control and joint stages
    (``mirror_batch`` first when ``hflip_prob`` > 0). Inference: ``bc_head(encoder(image))``, with the
    past frames' features when ``history_steps`` is set → the normalised ``[u, v, w, r]``.

    Args:
        config: a :class:`BCRegConfig` with its features set.
        **kwargs: ``dataset_meta`` from ``lerobot-train`` (checked for gate labels).
    """

    config_class = BCRegConfig
    name = "bc_reg"
    config: BCRegConfig

    def __init__(self, config: BCRegConfig, **kwargs: Any) -> None:
        super().__init__(config, **kwargs)
        self.encoder = DroNetEncoder(POSE_DIM, tuple(config.encoder_channels), self.image_hw, out=POSE_DIM)
        self.bc_head = mlp([config.head_width(POSE_DIM), *config.bc_hidden, self.action_dim])
        self.apply_stage()

    def representation_loss(self, x: Tensor, batch: dict[str, Tensor]) -> tuple[Tensor, LossTerms]:
        """The gate-pose regression term (labelled frames only).

        Args:
            x: the image in [-1, 1].
            batch: the training batch.

        Returns:
            The predicted pose, and the loss terms.
        """
        pose, _ = self.encoder(x)
        return pose, {
            "gate_loss": (self.config.gate_weight, masked_gate_mse(pose, batch, self.config.train_stage))
        }
