"""Processors of ``bc_full``: LeRobot's default pipelines (normalisation per ``normalization_mapping``)."""

from __future__ import annotations

from typing import Any

from lerobot.processor import make_default_pre_post_processors

from fishbot.policies.bc_full.configuration_bc_full import BCFullConfig


def make_bc_full_pre_post_processors(config: BCFullConfig, dataset_stats: dict | None = None) -> Any:
    """Rename → batch → device → normalise; unnormalise → cpu.

    Args:
        config: the policy config.
        dataset_stats: the training set's statistics.

    Returns:
        The pre- and post-processor pipelines.
    """
    return make_default_pre_post_processors(config, dataset_stats)
