"""``--policy.type=cmvae``: the cross-modal VAE policy of the fish paper (BC_unc; Bonatti et al. 2020).

Image (64×64 RGB) → DroNet/ResNet-8 encoder → latent z (n_z = 10) → image decoder and gate-pose
decoder; a behaviour-cloning head maps the latent mean to the velocity command [u, v, w, r].
``constrained=true`` gives Bonatti's BC_con (z[0..3] each decode one gate-pose component).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.optim.optimizers import AdamConfig

from fishbot import schema

TRAIN_STAGES = ("representation", "control", "joint")


@PreTrainedConfig.register_subclass("cmvae")
@dataclass
class CMVAEConfig(PreTrainedConfig):
    """Cross-modal VAE + behaviour cloning (see the module docstring)."""

    variant: ClassVar[str] = "cmvae"
    """Which of the paper's four strategies this type is (fixed per registered type)."""

    n_z: int = 10
    """Latent size (Bonatti: 10)."""
    encoder_channels: tuple[int, int, int] = (32, 64, 128)
    """Channels of DroNet's three residual blocks."""
    constrained: bool = False
    """BC_con: z[0..3] each decode one of r, θ, ψ, φ_rel through its own 1→64→32→1 MLP."""
    bc_hidden: tuple[int, ...] = (256, 16)
    """Hidden sizes of the behaviour-cloning head (Bonatti: 256 → 16 → 4)."""
    train_stage: str = "joint"
    """``representation`` (image, gate and KL terms), ``control`` (encoder and decoders frozen, BC loss
    on the latent mean) or ``joint`` (all terms)."""
    beta: float = 0.01
    """Weight of the KL term (a correct β-VAE: KL of N(μ, σ²) against N(0, I), log σ² parametrised),
    relative to the per-pixel image MSE. 0.01 from ``scripts/ablate_beta.py`` (README): β >= 0.1
    collapses the posterior, β = 0.001 gives a latent whose gate decoding does not generalise."""
    image_weight: float = 1.0
    """Weight of the image reconstruction MSE (on [-1, 1] pixels; Bonatti: 1)."""
    gate_weight: float = 1.0
    """Weight of the gate-pose MSE (labelled frames only; Bonatti: 1, and 0.1 measured worse)."""
    action_weight: float = 1.0
    """Weight of the behaviour-cloning MSE (normalised actions)."""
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

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.train_stage not in TRAIN_STAGES:
            raise ValueError(f"policy.train_stage must be one of {TRAIN_STAGES}, got {self.train_stage!r}")
        if self.n_z < (4 if self.constrained else 1):
            raise ValueError(f"policy.n_z must be >= {4 if self.constrained else 1}, got {self.n_z}")

    @property
    def has_gate_decoder(self) -> bool:
        """The model predicts the gate pose (cmvae, bc_reg)."""
        return self.variant in ("cmvae", "bc_reg") and self.gate_weight > 0

    @property
    def needs_gate_labels(self) -> bool:
        """The current stage trains the gate decoder."""
        return self.train_stage in ("representation", "joint") and self.has_gate_decoder

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> None:
        return None

    @property
    def reward_delta_indices(self) -> None:
        return None

    def get_optimizer_preset(self) -> AdamConfig:
        return AdamConfig(lr=self.optimizer_lr)

    def get_scheduler_preset(self) -> None:
        return None

    def validate_features(self) -> None:
        if schema.KEY_IMAGE not in self.input_features:
            raise ValueError(
                f"cmvae needs the camera feature '{schema.KEY_IMAGE}' (64×64 RGB); the dataset or env has "
                f"{sorted(self.input_features)}"
            )
        # The label flag is read raw in forward(); it must not be normalised.
        self.input_features.pop(schema.KEY_GATE_POSE_VALID, None)


@PreTrainedConfig.register_subclass("bc_img")
@dataclass
class BCImgConfig(CMVAEConfig):
    """The paper's BC_img: an image-only VAE (no gate decoder), behaviour cloning on its latent."""

    variant: ClassVar[str] = "bc_img"


@PreTrainedConfig.register_subclass("bc_reg")
@dataclass
class BCRegConfig(CMVAEConfig):
    """The paper's BC_reg: the same encoder trunk regresses the gate pose (no latent sampling, no image
    decoder); behaviour cloning on the predicted pose."""

    variant: ClassVar[str] = "bc_reg"


@PreTrainedConfig.register_subclass("bc_full")
@dataclass
class BCFullConfig(CMVAEConfig):
    """The paper's BC_full: the encoder trunk maps the image straight to the velocity command, trained
    end to end on the behaviour-cloning loss (no explicit latent, no stages)."""

    variant: ClassVar[str] = "bc_full"
    train_stage: str = "control"
    """Ignored: bc_full always trains end to end on the action loss."""
