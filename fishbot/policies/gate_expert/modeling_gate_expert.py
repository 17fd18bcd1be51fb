"""``GateExpertPolicy``: the expert's steering law on the gate-pose label, batched over fish."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import torch
from lerobot.policies.pretrained import PreTrainedPolicy

from fishbot import schema
from fishbot.expert.gate_expert import ExpertParams, rate_limit, steering_law
from fishbot.geometry import gate_point_from_label
from fishbot.policies.gate_expert.configuration_gate_expert import GateExpertConfig


class GateExpertPolicy(PreTrainedPolicy):
    """Scripted policy: [r, θ, ψ, φ_rel] → body-frame velocity command [u, v, w, r].

    Each command moves at most ``ExpertParams.max_delta`` per component from the previous one (the
    expert's rate limit), within the action bounds; :meth:`reset` starts again from rest.

    Args:
        config: a :class:`GateExpertConfig` whose input features include ``observation.gate_pose``.
        **kwargs: ignored (LeRobot's factory passes dataset stats and metadata).
    """

    config_class = GateExpertConfig
    name = "gate_expert"

    def __init__(self, config: GateExpertConfig, **kwargs: Any) -> None:
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.params = dataclasses.replace(ExpertParams(), cruise_speed=config.cruise_speed)
        # A parameter-free module still needs one buffer so .to(device) and save/load work.
        self.register_buffer("anchor", torch.zeros(1))
        self._previous: np.ndarray | None = None

    def get_optim_params(self) -> list:
        """Returns: no parameters."""
        return []

    def reset(self) -> None:
        """Start the rate limit from rest."""
        self._previous = None

    @torch.no_grad()
    def select_action(self, batch: dict[str, torch.Tensor], **kwargs: Any) -> torch.Tensor:
        """Args: batch: holds ``observation.gate_pose`` (B, 4), physical units. Returns: (B, 4) commands."""
        label = batch[schema.KEY_GATE_POSE].detach().cpu().double().numpy()
        cmd = steering_law(gate_point_from_label(label), label[:, 3] + np.pi / 2, self.params)
        if self._previous is None or self._previous.shape != cmd.shape:
            self._previous = np.zeros_like(cmd)
        cmd = rate_limit(cmd, self._previous, self.params.max_delta)
        self._previous = cmd
        return torch.as_tensor(cmd, dtype=torch.float32, device=batch[schema.KEY_GATE_POSE].device)

    def predict_action_chunk(self, batch: dict[str, torch.Tensor], **kwargs: Any) -> torch.Tensor:
        """Args: batch: as for :meth:`select_action`. Returns: (B, 1, 4), one step."""
        return self.select_action(batch)[:, None]

    def forward(self, batch: dict[str, torch.Tensor], **kwargs: Any) -> tuple[torch.Tensor, dict]:
        """Raises: NotImplementedError: always (nothing to train)."""
        raise NotImplementedError("gate_expert is scripted; it has nothing to train")
