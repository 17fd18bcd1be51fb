"""``--policy.type=gate_expert``: the privileged expert's steering law as a LeRobot policy.

It reads only the gate-pose label ``observation.gate_pose`` (run the env with
``--env.observe_gate_pose=true``), so ``lerobot-eval`` can score the expert with the same loop and
metrics as a learned policy. It has no weights and is not trainable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.optim.optimizers import AdamConfig

from fishbot import schema


@PreTrainedConfig.register_subclass("gate_expert")
@dataclass
class GateExpertConfig(PreTrainedConfig):
    """Scripted gate-pose expert (see :func:`fishbot.expert.gate_expert.steering_law`)."""

    cruise_speed: float = 1.2
    """Surge speed on straight segments (m/s)."""
    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.IDENTITY,
            "ACTION": NormalizationMode.IDENTITY,
        }
    )
    """Everything in physical units: the steering law works on metres and radians."""

    @property
    def observation_delta_indices(self) -> None:
        """Single frame: no observation history."""
        return None

    @property
    def action_delta_indices(self) -> None:
        """One action per step: no chunk."""
        return None

    @property
    def reward_delta_indices(self) -> None:
        """Rewards are not read."""
        return None

    def get_optimizer_preset(self) -> AdamConfig:
        """Returns: a zero-rate Adam (LeRobot asks for one; there is nothing to optimise)."""
        return AdamConfig(lr=0.0)

    def get_scheduler_preset(self) -> None:
        """Returns: None."""
        return None

    def validate_features(self) -> None:
        """Raises: ValueError: the env does not provide the gate-pose label."""
        if schema.KEY_GATE_POSE not in self.input_features:
            raise ValueError(
                f"gate_expert steers on '{schema.KEY_GATE_POSE}', which the env does not provide; "
                "run it with --env.observe_gate_pose=true"
            )
