"""Config fields and LeRobot hooks shared by fishbot's image policies, and the ``config.json`` migration.

Three unregistered bases, each adding only what its types use: :class:`ImagePolicyConfig` (every image
policy: the DroNet trunk, the optimiser, normalisation), :class:`StagedPolicyConfig` (a representation
plus a behaviour-cloning head, trained in stages) and :class:`VAEPolicyConfig` (a latent with an image
decoder and a KL term).

Checkpoint format: a ``config.json`` written by fishbot up to commit 4a50b89 holds every image type's
fields, and LeRobot decodes ``config.json`` strictly (an unknown field is a ``DecodingError``; draccus
allows no custom decoder on a ``--policy.type`` class). So each config lists in ``legacy_fields`` the
fields of that format its type never reads, and they become hidden fields: accepted when a
``config.json`` or ``train_config.json`` is decoded (``--policy.path``, ``--resume``,
``from_pretrained``), dropped on assignment, absent from the command line (``init=False``) and from a
saved ``config.json``. Such a checkpoint loads strictly and acts the same.
"""

from __future__ import annotations

import inspect
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import draccus
from huggingface_hub.constants import CONFIG_NAME
from lerobot.configs import FeatureType, NormalizationMode, PolicyFeature, PreTrainedConfig
from lerobot.optim.optimizers import AdamConfig

from fishbot import schema

TRAIN_STAGES = ("representation", "control", "joint")
INPUT_NAMES = schema.STATE_NAMES + schema.ENV_STATE_NAMES
"""What ``state_inputs`` can name: the components of ``observation.state``, then of
``observation.environment_state``."""


@dataclass
class ImagePolicyConfig(PreTrainedConfig):
    """Fields and LeRobot hooks of every fishbot image policy (a base, not a ``--policy.type``)."""

    legacy_fields: ClassVar[tuple[str, ...]] = ()
    """Fields a ``config.json`` of this type up to commit 4a50b89 holds that the type never reads (see the
    module docstring); a concrete config sets it in its own body."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Declare the subclass's own ``legacy_fields`` as hidden fields, before ``@dataclass`` runs."""
        super().__init_subclass__(**kwargs)
        legacy = cls.__dict__.get("legacy_fields", ())
        if legacy:
            cls.__annotations__ = {**inspect.get_annotations(cls), **dict.fromkeys(legacy, Any)}
            for name in legacy:
                setattr(cls, name, field(default=None, init=False, repr=False, compare=False))

    def __setattr__(self, name: str, value: Any) -> None:
        """Drop a legacy field's value (decoding sets it); set anything else."""
        if name not in self.legacy_fields:
            super().__setattr__(name, value)

    def _save_pretrained(self, save_directory: Path) -> None:
        """``config.json`` as LeRobot writes it, without the legacy fields."""
        config = draccus.encode(self, PreTrainedConfig)
        for name in self.legacy_fields:
            config.pop(name, None)
        with open(save_directory / CONFIG_NAME, "w") as f:
            json.dump(config, f, indent=4)

    encoder_channels: tuple[int, int, int] = (32, 64, 128)
    """Channels of DroNet's three residual blocks."""
    optimizer_lr: float = 1e-3
    """Adam learning rate."""
    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,  # mapped to [-1, 1] inside the model
            # Gate-pose label, labelled-frame stats. Not mean/std: ψ is nearly constant on level tracks
            # (std 0.03 rad), and unit variance would make its noise a quarter of the gate loss.
            # Min/max maps each component linearly to [-1, 1], as Bonatti's fixed ranges do.
            "STATE": NormalizationMode.MIN_MAX,
            "ACTION": NormalizationMode.MIN_MAX,  # [-1, 1] per component
        }
    )
    """Per feature type: images [0, 1] → [-1, 1] in the model; labels and actions min/max → [-1, 1]."""

    @property
    def needs_gate_labels(self) -> bool:
        """Whether training this config needs gate-pose labels in the dataset."""
        return False

    @property
    def needs_next_gate_labels(self) -> bool:
        """Whether training this config needs the label of the gate after the target in the dataset."""
        return False

    @property
    def observation_delta_indices(self) -> list[int] | None:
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
        """Returns: Adam at ``optimizer_lr``."""
        return AdamConfig(lr=self.optimizer_lr)

    def get_scheduler_preset(self) -> None:
        """Returns: None (a constant learning rate)."""
        return None

    def validate_features(self) -> None:
        """Require the camera and drop the label flags, which ``forward`` reads raw (never normalised).

        Raises:
            ValueError: the dataset or env has no ``observation.images.fpv``.
        """
        if schema.KEY_IMAGE not in self.input_features:
            raise ValueError(
                f"{self.type} needs the camera feature '{schema.KEY_IMAGE}' (64×64 RGB); the dataset or env "
                f"has {sorted(self.input_features)}"
            )
        for flag in schema.LABEL_FLAGS.values():
            self.input_features.pop(flag, None)


@dataclass
class StagedPolicyConfig(ImagePolicyConfig):
    """An image representation plus a behaviour-cloning head, trained in stages (a base)."""

    bc_hidden: tuple[int, ...] = (256, 16)
    """Hidden sizes of the behaviour-cloning head (Bonatti: 256 → 16 → 4)."""
    train_stage: str = "joint"
    """``representation`` (the representation's loss terms), ``control`` (representation frozen, BC
    loss only) or ``joint`` (all terms; the BC gradient shapes the representation too)."""
    action_weight: float = 1.0
    """Weight of the behaviour-cloning MSE (normalised actions)."""
    history_steps: tuple[int, ...] = ()
    """Memory: how many control steps back lie the past frames whose representation the head also reads
    (e.g. ``[5,15]``: 0.5 s and 1.5 s ago at 10 Hz). ``()`` reads the current frame only. The past
    frames' representations are not trained through the head (no gradient), and before an episode's first
    step the first frame stands in for them, as LeRobot pads a training sample at an episode start."""
    state_inputs: tuple[str, ...] = ()
    """Non-image inputs of the behaviour-cloning head, by name, read beside the image's representation:
    components of ``observation.state`` (``schema.STATE_NAMES``: the fish's own motion, e.g.
    ``[u,v,w,r]``; in kinematic mode the body velocity is the command executed last, so the head knows
    which way the fish was turning when the gate left its view) and of
    ``observation.environment_state`` (``schema.ENV_STATE_NAMES``: its lane slot and nearest neighbour,
    e.g. ``[u,v,w,r,lane]``). They enter through a branch added to the head's first layer and
    initialised to zero, so a checkpoint trained without them fine-tunes from exactly its own actions
    (``--policy.path=... --policy.state_inputs=[u,v,w,r,lane]``). ``()`` reads none."""
    hflip_prob: float = 0.0
    """Training only: the share of each batch mirrored left to right, the image together with its action
    and gate-pose targets (``schema.MIRROR``), so that a gate at the image's left edge teaches the same
    turn as one at its right. The targets are mirrored in normalised units through the dataset's stats,
    which ``lerobot-train`` hands to the policy. 0 mirrors nothing; inference never mirrors."""

    def __post_init__(self) -> None:
        """Raises: ValueError: a bad ``train_stage``, ``history_steps`` or ``hflip_prob``."""
        super().__post_init__()
        if self.train_stage not in TRAIN_STAGES:
            raise ValueError(f"policy.train_stage must be one of {TRAIN_STAGES}, got {self.train_stage!r}")
        steps = tuple(self.history_steps)
        if any(not isinstance(k, int) or k < 1 for k in steps) or len(set(steps)) != len(steps):
            raise ValueError(
                f"policy.history_steps must be distinct whole numbers of steps >= 1 (e.g. [5,15]), "
                f"got {steps!r}"
            )
        self.history_steps = tuple(sorted(steps, reverse=True))
        names = tuple(self.state_inputs)
        if names[:1] == ("[",) and all(isinstance(c, str) and len(c) == 1 for c in names):
            # LeRobot decodes a --policy.path override as JSON, where `[u,v,w,r]` is no list: it
            # arrives as its characters. Read it as the list it spells.
            names = tuple(n.strip() for n in "".join(names).strip("[]").split(",") if n.strip())
        if any(n not in INPUT_NAMES for n in names) or len(set(names)) != len(names):
            raise ValueError(
                f"policy.state_inputs must be distinct names of observation.state components "
                f"{list(schema.STATE_NAMES)} or observation.environment_state components "
                f"{list(schema.ENV_STATE_NAMES)} (e.g. [u,v,w,r,lane]), got {list(names)!r}"
            )
        self.state_inputs = names
        if not 0.0 <= self.hflip_prob <= 1.0:
            raise ValueError(f"policy.hflip_prob must be in [0, 1], got {self.hflip_prob!r}")

    @property
    def state_indices(self) -> list[int]:
        """Indices of ``state_inputs`` into the joined state (``observation.state``, then the env state)."""
        return [INPUT_NAMES.index(n) for n in self.state_inputs]

    @property
    def state_keys(self) -> tuple[str, ...]:
        """The features ``state_inputs`` read, in the order they are concatenated."""
        keys = []
        if any(n in schema.STATE_NAMES for n in self.state_inputs):
            keys.append(schema.KEY_STATE)
        if any(n in schema.ENV_STATE_NAMES for n in self.state_inputs):
            keys.append(schema.KEY_ENV_STATE)
        return tuple(keys)

    def validate_features(self) -> None:
        """As the base; ``state_inputs`` need their features.

        ``observation.state`` must be there. ``observation.environment_state`` is declared where they read
        it: a checkpoint trained before the environment state existed lists no such feature, so a fine-tune
        that adds ``lane`` to its ``state_inputs`` declares it here (its shape is fixed by the schema, and
        it is dimensionless, so it needs no dataset statistics).

        Raises:
            ValueError: no camera, or ``state_inputs`` of ``observation.state`` without that feature.
        """
        super().validate_features()
        if schema.KEY_STATE in self.state_keys and schema.KEY_STATE not in self.input_features:
            raise ValueError(
                f"policy.state_inputs={list(self.state_inputs)} reads '{schema.KEY_STATE}', which the "
                f"dataset or env lacks (it has {sorted(self.input_features)}); set policy.state_inputs=[]"
            )
        if schema.KEY_ENV_STATE in self.state_keys and schema.KEY_ENV_STATE not in self.input_features:
            self.input_features[schema.KEY_ENV_STATE] = PolicyFeature(
                FeatureType.ENV, (len(schema.ENV_STATE_NAMES),)
            )

    @property
    def observation_delta_indices(self) -> list[int] | None:
        """The past frames (oldest first), then the current one; None without history."""
        if not self.history_steps:
            return None
        return [-k for k in self.history_steps] + [0]

    def head_width(self, feature_dim: int) -> int:
        """Input size of the behaviour-cloning head: the representation of each frame it reads.

        Args:
            feature_dim: size of one frame's representation.

        Returns:
            ``feature_dim`` times the number of frames.
        """
        return feature_dim * (1 + len(self.history_steps))

    @property
    def trains_representation(self) -> bool:
        """Whether this stage trains the representation's own loss terms."""
        return self.train_stage in ("representation", "joint")


@dataclass
class VAEPolicyConfig(StagedPolicyConfig):
    """A variational latent with an image decoder and a β-weighted KL term (a base)."""

    n_z: int = 10
    """Latent size (Bonatti: 10)."""
    beta: float = 0.01
    """Weight of the KL term (a correct β-VAE: KL of N(μ, σ²) against N(0, I), log σ² parametrised),
    relative to the per-pixel image MSE. 0.01 from ``experiments/beta_ablation/run.py``: β >= 0.1
    collapses the posterior, β = 0.001 gives a latent whose gate decoding does not generalise."""
    image_weight: float = 1.0
    """Weight of the image reconstruction MSE (on [-1, 1] pixels; Bonatti: 1)."""

    @property
    def min_n_z(self) -> int:
        """The smallest latent this config can decode."""
        return 1

    def __post_init__(self) -> None:
        """Raises: ValueError: ``n_z`` too small for this type."""
        super().__post_init__()
        if self.n_z < self.min_n_z:
            raise ValueError(f"policy.n_z must be >= {self.min_n_z}, got {self.n_z}")
