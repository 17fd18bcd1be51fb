"""Processors of ``cmvae``: LeRobot's default pipelines (normalisation per ``normalization_mapping``)."""

from __future__ import annotations

from typing import Any

from lerobot.processor import make_default_pre_post_processors

from fishbot.policies.cmvae.configuration_cmvae import BCFullConfig, BCImgConfig, BCRegConfig, CMVAEConfig


def make_cmvae_pre_post_processors(config: CMVAEConfig, dataset_stats: dict | None = None) -> Any:
    """Rename → batch → device → normalise; unnormalise → cpu."""
    return make_default_pre_post_processors(config, dataset_stats)


def make_bc_img_pre_post_processors(config: BCImgConfig, dataset_stats: dict | None = None) -> Any:
    """As for ``cmvae``."""
    return make_default_pre_post_processors(config, dataset_stats)


def make_bc_reg_pre_post_processors(config: BCRegConfig, dataset_stats: dict | None = None) -> Any:
    """As for ``cmvae``."""
    return make_default_pre_post_processors(config, dataset_stats)


def make_bc_full_pre_post_processors(config: BCFullConfig, dataset_stats: dict | None = None) -> Any:
    """As for ``cmvae``."""
    return make_default_pre_post_processors(config, dataset_stats)
