"""Processors of ``gate_expert``: LeRobot's default pipelines (identity normalisation)."""

from __future__ import annotations

from typing import Any

from lerobot.processor import make_default_pre_post_processors

from fishbot.policies.gate_expert.configuration_gate_expert import GateExpertConfig


def make_gate_expert_pre_post_processors(config: GateExpertConfig, dataset_stats: dict | None = None) -> Any:
    """Rename → batch → device → (identity) normalise; unnormalise → cpu.

    Args:
        config: the policy config.
        dataset_stats: unused by identity normalisation.

    Returns:
        The pre- and post-processor pipelines.
    """
    return make_default_pre_post_processors(config, dataset_stats)
