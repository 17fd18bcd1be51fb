"""``CMVAEPolicy``: DroNet encoder, image and gate-pose decoders, behaviour-cloning head.

Architecture in numbers (ANCHORS.md, Bonatti et al. 2020): 5×5 conv 32 stride 2 + max-pool 2; three
residual blocks (BN-ReLU-conv3×3 s2, BN-ReLU-conv3×3, 1×1 s2 skip) with 32, 64, 128 channels →
2×2×128 → Dense 64 → Dense 32 → 2·n_z; image decoder Dense 1024 + six transposed convs → 64×64×3,
tanh; gate decoder linear (or BC_con's per-component MLPs); BC head 256 → 16 → 4.

The KL term is the correct one for a diagonal Gaussian with a log-variance head,
``-½ Σ (1 + log σ² − μ² − σ²)``; the reference code's σ-for-log σ² slip (which drives σ → 0) is not
copied. Labels arrive as ``observation.gate_pose`` in ``forward`` only; ``select_action`` never reads
them, and frames with ``observation.gate_pose_valid`` = 0 train only the image and KL terms.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from lerobot.policies.pretrained import PreTrainedPolicy
from torch import Tensor, nn

from fishbot import schema
from fishbot.policies.cmvae.configuration_cmvae import BCFullConfig, BCImgConfig, BCRegConfig, CMVAEConfig


class ResBlock(nn.Module):
    """DroNet residual block: BN-ReLU-conv3×3 (stride 2), BN-ReLU-conv3×3, 1×1 stride-2 skip."""

    def __init__(self, c_in: int, c_out: int):
        super().__init__()
        self.bn1, self.conv1 = nn.BatchNorm2d(c_in), nn.Conv2d(c_in, c_out, 3, stride=2, padding=1)
        self.bn2, self.conv2 = nn.BatchNorm2d(c_out), nn.Conv2d(c_out, c_out, 3, padding=1)
        self.skip = nn.Conv2d(c_in, c_out, 1, stride=2)

    def forward(self, x: Tensor) -> Tensor:
        y = self.conv1(F.relu(self.bn1(x)))
        y = self.conv2(F.relu(self.bn2(y)))
        return y + self.skip(x)


class DroNetEncoder(nn.Module):
    """64×64×3 in [-1, 1] → (μ, log σ²), each (B, n_z); with ``out`` set, a plain regressor whose
    first ``n_z`` outputs are returned as μ (bc_reg: the pose, bc_full: the action)."""

    def __init__(
        self, n_z: int, channels: tuple[int, int, int], image_hw: tuple[int, int], out: int | None = None
    ):
        super().__init__()
        c1, c2, c3 = channels
        self.stem = nn.Sequential(nn.Conv2d(3, c1, 5, stride=2, padding=2), nn.MaxPool2d(2))
        self.blocks = nn.Sequential(ResBlock(c1, c1), ResBlock(c1, c2), ResBlock(c2, c3))
        with torch.no_grad():
            flat = self.blocks(self.stem(torch.zeros(1, 3, *image_hw))).numel()
        self.head = nn.Sequential(
            nn.Flatten(),
            nn.ReLU(),
            nn.Linear(flat, 64),
            nn.ReLU(),
            nn.Linear(64, 32),
            nn.ReLU(),
            nn.Linear(32, 2 * n_z if out is None else out),
        )
        self.n_z = n_z

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        out = self.head(self.blocks(self.stem(x)))
        return out[:, : self.n_z], out[:, self.n_z :]


class ImageDecoder(nn.Module):
    """z → 64×64×3 in [-1, 1]: Dense 1024, then six transposed convolutions."""

    def __init__(self, n_z: int, image_hw: tuple[int, int]):
        super().__init__()
        self.fc = nn.Linear(n_z, 1024)
        self.net = nn.Sequential(
            nn.ConvTranspose2d(1024, 128, 4), nn.ReLU(),  # 4
            nn.ConvTranspose2d(128, 64, 4, stride=2, padding=1), nn.ReLU(),  # 8
            nn.ConvTranspose2d(64, 32, 4, stride=2, padding=1), nn.ReLU(),  # 16
            nn.ConvTranspose2d(32, 16, 4, stride=2, padding=1), nn.ReLU(),  # 32
            nn.ConvTranspose2d(16, 8, 4, stride=2, padding=1), nn.ReLU(),  # 64
            nn.ConvTranspose2d(8, 3, 3, padding=1),
        )  # fmt: skip
        self.image_hw = image_hw

    def forward(self, z: Tensor) -> Tensor:
        x = self.net(self.fc(z)[:, :, None, None])
        if x.shape[-2:] != self.image_hw:
            x = F.interpolate(x, size=self.image_hw, mode="bilinear", align_corners=False)
        return torch.tanh(x)


class GateDecoder(nn.Module):
    """z → gate pose (4): one linear layer, or BC_con's four 1→64→32→1 MLPs on z[0..3]."""

    def __init__(self, n_z: int, constrained: bool):
        super().__init__()
        self.constrained = constrained
        if constrained:
            self.mlps = nn.ModuleList(
                nn.Sequential(nn.Linear(1, 64), nn.ReLU(), nn.Linear(64, 32), nn.ReLU(), nn.Linear(32, 1))
                for _ in range(4)
            )
        else:
            self.linear = nn.Linear(n_z, 4)

    def forward(self, z: Tensor) -> Tensor:
        if self.constrained:
            return torch.cat([mlp(z[:, k : k + 1]) for k, mlp in enumerate(self.mlps)], dim=1)
        return self.linear(z)


def mlp(sizes: list[int]) -> nn.Sequential:
    """Linear layers with ReLU between them (none after the last)."""
    layers: list[nn.Module] = []
    for a, b in itertools.pairwise(sizes):
        layers += [nn.Linear(a, b), nn.ReLU()]
    return nn.Sequential(*layers[:-1])


def kl_divergence(mu: Tensor, logvar: Tensor) -> Tensor:
    """KL(N(μ, σ²) || N(0, I)) per sample, summed over the latent (log σ² parametrisation)."""
    return -0.5 * torch.sum(1 + logvar - mu.pow(2) - logvar.exp(), dim=1)


class CMVAEPolicy(PreTrainedPolicy):
    """Cross-modal VAE with a behaviour-cloning head (the paper's BC_unc; BC_con when constrained).

    The baselines share this class's code through their config's ``variant``: ``bc_img`` drops the
    gate decoder, ``bc_reg`` regresses the pose deterministically and clones on it, ``bc_full`` maps
    the image straight to the action.
    """

    config_class = CMVAEConfig
    name = "cmvae"

    def __init__(self, config: CMVAEConfig, **kwargs: Any):
        if type(config) is not self.config_class:
            raise ValueError(
                f"{type(self).__name__} got a '{config.type}' config; load that checkpoint with its own "
                f"policy class (or let --policy.path pick it), not as '{self.name}'"
            )
        super().__init__(config)
        config.validate_features()
        self.config = config
        if kwargs.get("dataset_meta") is not None:  # lerobot-train passes the training set's metadata
            self._check_labels(kwargs["dataset_meta"])
        h, w = config.input_features[schema.KEY_IMAGE].shape[1:]
        action_dim = config.output_features[schema.KEY_ACTION].shape[0]
        channels = tuple(config.encoder_channels)
        variant = config.variant
        if variant == "bc_full":  # end to end: the encoder's last layer is the action
            self.encoder = DroNetEncoder(action_dim, channels, (h, w), out=action_dim)
        elif variant == "bc_reg":  # deterministic pose regressor, BC on the pose
            self.encoder = DroNetEncoder(4, channels, (h, w), out=4)
            self.bc_head = mlp([4, *config.bc_hidden, action_dim])
        else:  # cmvae, bc_img: a VAE
            self.encoder = DroNetEncoder(config.n_z, channels, (h, w))
            self.image_decoder = ImageDecoder(config.n_z, (h, w))
            if config.has_gate_decoder:
                self.gate_decoder = GateDecoder(config.n_z, config.constrained)
            self.bc_head = mlp([config.n_z, *config.bc_hidden, action_dim])
        self._apply_stage()

    def _check_labels(self, meta: Any) -> None:
        """Refuse, before any step, a training set that has no gate labels when this stage needs them."""
        if not self.config.needs_gate_labels:
            return
        cfg = self.config
        fix = (
            "record labelled data (fishbot-record --unlabelled_fraction < 1), train --policy.type=bc_img, "
            "or load a trained representation with --policy.train_stage=control"
        )
        if schema.KEY_GATE_POSE not in meta.features:
            raise ValueError(
                f"{cfg.type} with train_stage={cfg.train_stage!r} trains the gate decoder, but the dataset "
                f"has no '{schema.KEY_GATE_POSE}' feature; {fix}"
            )
        valid = (meta.stats or {}).get(schema.KEY_GATE_POSE_VALID, {}).get("max")
        if valid is not None and float(np.max(valid)) <= 0:
            raise ValueError(
                f"{cfg.type} with train_stage={cfg.train_stage!r} trains the gate decoder, but no frame of "
                f"the dataset is labelled ('{schema.KEY_GATE_POSE_VALID}' is 0 everywhere); {fix}"
            )

    @property
    def _representation(self) -> list[nn.Module]:
        return [
            m for m in (getattr(self, n, None) for n in ("encoder", "image_decoder", "gate_decoder")) if m
        ]

    def _apply_stage(self) -> None:
        if self.config.variant == "bc_full":
            return  # one stage: everything trains on the action loss
        frozen = self.config.train_stage == "control"
        for module in self._representation:
            module.requires_grad_(not frozen)
        self.bc_head.requires_grad_(self.config.train_stage != "representation")

    def train(self, mode: bool = True) -> CMVAEPolicy:
        super().train(mode)
        if self.config.train_stage == "control" and self.config.variant != "bc_full":
            self.encoder.eval()  # frozen: keep BatchNorm statistics fixed too
        return self

    def get_optim_params(self) -> list[Tensor]:
        return [p for p in self.parameters() if p.requires_grad]

    def reset(self) -> None:
        pass

    @staticmethod
    def _image(batch: dict[str, Tensor]) -> Tensor:
        return batch[schema.KEY_IMAGE] * 2.0 - 1.0  # [0, 1] → [-1, 1]

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        mu, _ = self.encoder(self._image(batch))
        return mu if self.config.variant == "bc_full" else self.bc_head(mu)

    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        return self.select_action(batch)[:, None]

    def forward(self, batch: dict[str, Tensor], **kwargs: Any) -> tuple[Tensor, dict[str, float]]:
        cfg = self.config
        x = self._image(batch)
        if cfg.variant == "bc_full":
            action_loss = F.mse_loss(self.encoder(x)[0], batch[schema.KEY_ACTION])
            return action_loss, {"action_loss": action_loss.item()}
        logs: dict[str, float] = {}
        loss = x.new_zeros(())
        if cfg.train_stage == "control":
            with torch.no_grad():
                mu, _ = self.encoder(x)
        elif cfg.variant == "bc_reg":
            mu, _ = self.encoder(x)
            gate_loss = self._masked_mse(mu, batch)
            loss = loss + cfg.gate_weight * gate_loss
            logs["gate_loss"] = gate_loss.item()
        else:
            mu, logvar = self.encoder(x)
            z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar) if self.training else mu
            recon = F.mse_loss(self.image_decoder(z), x)
            kl = kl_divergence(mu, logvar).mean()
            loss = loss + cfg.image_weight * recon + cfg.beta * kl
            logs.update(recon_loss=recon.item(), kl=kl.item())
            if cfg.needs_gate_labels:
                gate_loss = self._masked_mse(self.gate_decoder(z), batch)
                loss = loss + cfg.gate_weight * gate_loss
                logs["gate_loss"] = gate_loss.item()
        if cfg.train_stage != "representation":
            # The head learns on the latent mean (or predicted pose); joint mode lets its gradient shape it.
            action_loss = F.mse_loss(self.bc_head(mu), batch[schema.KEY_ACTION])
            loss = loss + cfg.action_weight * action_loss
            logs["action_loss"] = action_loss.item()
        return loss, logs

    def _masked_mse(self, pred: Tensor, batch: dict[str, Tensor]) -> Tensor:
        """Gate-pose MSE over labelled frames only."""
        if schema.KEY_GATE_POSE not in batch:
            raise ValueError(
                f"train_stage={self.config.train_stage!r} trains the gate decoder but the batch has no "
                f"'{schema.KEY_GATE_POSE}'; record labelled data or use --policy.train_stage=control"
            )
        per_frame = F.mse_loss(pred, batch[schema.KEY_GATE_POSE], reduction="none").mean(dim=1)
        valid = batch.get(schema.KEY_GATE_POSE_VALID)
        if valid is None:
            return per_frame.mean()
        w = valid.reshape(-1).to(per_frame.dtype)
        return (per_frame * w).sum() / w.sum().clamp_min(1.0)  # unlabelled frames contribute nothing


class BCImgPolicy(CMVAEPolicy):
    """The paper's BC_img (``--policy.type=bc_img``)."""

    config_class = BCImgConfig
    name = "bc_img"


class BCRegPolicy(CMVAEPolicy):
    """The paper's BC_reg (``--policy.type=bc_reg``)."""

    config_class = BCRegConfig
    name = "bc_reg"


class BCFullPolicy(CMVAEPolicy):
    """The paper's BC_full (``--policy.type=bc_full``)."""

    config_class = BCFullConfig
    name = "bc_full"
