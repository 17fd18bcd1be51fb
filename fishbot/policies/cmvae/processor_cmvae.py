"""Processors of ``cmvae``: LeRobot's default pipelines (normalisation per ``normalization_mapping``)."""

from __future__ import annotations

from typing import Any

from lerobot.processor import make_default_pre_post_processors

from fishbot.policies.cmvae.configuration_cmvae import CMVAEConfig


def make_cmvae_pre_post_processors(config: CMVAEConfig, dataset_stats: dict | None = None) -> Any:
    """Rename → batch → device → normalise; unnormalise → cpu.

    Args:
        config: the policy config.
        dataset_stats: the training set's statistics.

    Returns:
        The pre- and post-processor pipelines.
    """
    return make_default_pre_post_processors(config, dataset_stats)
