"""The networks and losses fishbot's image policies are built from.

From Bonatti et al. 2020, "Learning visuomotor policies for aerial navigation using cross-modal
representations".

Architecture in numbers: 5×5 conv 32 stride 2 + max-pool 2; three residual blocks (BN-ReLU-conv3×3 s2,
BN-ReLU-conv3×3, 1×1 s2 skip) with 32, 64, 128 channels → 2×2×128 → Dense 64 → Dense 32 → 2·n_z; image
decoder Dense 1024 + six transposed convs → 64×64×3, tanh; gate decoder linear (or BC_con's
per-component MLPs), and optionally a second linear one for the gate after that one; behaviour-cloning
head 256 → 16 → 4.

The KL term is the correct one for a diagonal Gaussian with a log-variance head,
``-½ Σ (1 + log σ² − μ² − σ²)``; the paper's reference code puts σ where log σ² belongs, which drives
σ → 0, and that is not copied.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from fishbot import schema


class ResBlock(nn.Module):
    """DroNet residual block: BN-ReLU-conv3×3 (stride 2), BN-ReLU-conv3×3, 1×1 stride-2 skip.

    Args:
        c_in: input channels.
        c_out: output channels.
    """

    def __init__(self, c_in: int, c_out: int) -> None:
        super().__init__()
        self.bn1, self.conv1 = nn.BatchNorm2d(c_in), nn.Conv2d(c_in, c_out, 3, stride=2, padding=1)
        self.bn2, self.conv2 = nn.BatchNorm2d(c_out), nn.Conv2d(c_out, c_out, 3, padding=1)
        self.skip = nn.Conv2d(c_in, c_out, 1, stride=2)

    def forward(self, x: Tensor) -> Tensor:
        """Args: x: (B, c_in, H, W). Returns: (B, c_out, H/2, W/2)."""
        y = self.conv1(F.relu(self.bn1(x)))
        y = self.conv2(F.relu(self.bn2(y)))
        return y + self.skip(x)


class DroNetEncoder(nn.Module):
    """DroNet / ResNet-8 trunk: an image in [-1, 1] → (μ, log σ²), each (B, n_z).

    With ``out`` set it is a plain regressor with ``out`` outputs, of which the first ``n_z`` are
    returned as μ (``bc_reg``: the gate pose, ``bc_full``: the action).

    Args:
        n_z: latent size.
        channels: channels of the three residual blocks.
        image_hw: input height and width.
        out: size of the last layer, if not ``2 * n_z``.
    """

    def __init__(
        self, n_z: int, channels: Sequence[int], image_hw: tuple[int, int], out: int | None = None
    ) -> None:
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
        """Args: x: (B, 3, H, W) in [-1, 1]. Returns: μ (B, n_z) and the remaining outputs."""
        # inference: the same max pool, bit for bit, ~15x faster than torch 2.11's CPU kernel
        x = self.stem(x) if torch.is_grad_enabled() else max_pool_2x2(self.stem[0](x))
        out = self.head(self.blocks(x))
        return out[:, : self.n_z], out[:, self.n_z :]


def max_pool_2x2(x: Tensor) -> Tensor:
    """``nn.MaxPool2d(2)`` without indices or gradient: the maximum of row pairs, then of column pairs.

    A maximum rounds nothing, so the result equals the max pool's exactly (odd rows and columns are
    dropped, as the max pool drops them; a NaN propagates as there). Gradients would split differently
    at ties, so training keeps ``nn.MaxPool2d``.

    Args:
        x: (B, C, H, W).

    Returns:
        (B, C, H // 2, W // 2).
    """
    h, w = x.shape[-2] // 2 * 2, x.shape[-1] // 2 * 2
    x = x[..., :h, :w]
    rows = torch.maximum(x[..., 0::2, :], x[..., 1::2, :])  # row pairs first: contiguous runs, 4x faster
    return torch.maximum(rows[..., 0::2], rows[..., 1::2])


class ImageDecoder(nn.Module):
    """z → 64×64×3 in [-1, 1]: Dense 1024, then six transposed convolutions (resized to other sizes).

    Args:
        n_z: latent size.
        image_hw: output height and width.
    """

    def __init__(self, n_z: int, image_hw: tuple[int, int]) -> None:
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
        """Args: z: (B, n_z). Returns: (B, 3, H, W) in [-1, 1]."""
        x = self.net(self.fc(z)[:, :, None, None])
        if x.shape[-2:] != self.image_hw:
            x = F.interpolate(x, size=self.image_hw, mode="bilinear", align_corners=False)
        return torch.tanh(x)


class GateDecoder(nn.Module):
    """z → gate pose [r, θ, ψ, φ_rel]: one linear layer, or BC_con's four 1→64→32→1 MLPs on z[0..3].

    Args:
        n_z: latent size.
        constrained: BC_con's per-component decoder.
    """

    def __init__(self, n_z: int, constrained: bool) -> None:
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
        """Args: z: (B, n_z). Returns: (B, 4)."""
        if self.constrained:
            return torch.cat([mlp(z[:, k : k + 1]) for k, mlp in enumerate(self.mlps)], dim=1)
        return self.linear(z)


def mlp(sizes: list[int]) -> nn.Sequential:
    """Linear layers with ReLU between them (none after the last), e.g. the behaviour-cloning head.

    Args:
        sizes: input size, hidden sizes, output size.

    Returns:
        The network.
    """
    layers: list[nn.Module] = []
    for a, b in itertools.pairwise(sizes):
        layers += [nn.Linear(a, b), nn.ReLU()]
    return nn.Sequential(*layers[:-1])


def image_input(batch: dict[str, Tensor]) -> Tensor:
    """The camera image mapped from [0, 1] to the networks' [-1, 1] (images bypass dataset stats).

    Args:
        batch: a preprocessed batch holding ``observation.images.fpv``.

    Returns:
        (B, 3, H, W) in [-1, 1].
    """
    return batch[schema.KEY_IMAGE] * 2.0 - 1.0


def kl_divergence(mu: Tensor, logvar: Tensor) -> Tensor:
    """KL(N(μ, σ²) || N(0, I)) per sample, summed over the latent (log σ² parametrisation).

    Args:
        mu: (B, n_z) means.
        logvar: (B, n_z) log variances.

    Returns:
        (B,) divergences.
    """
    return -0.5 * torch.sum(1 + logvar - mu.pow(2) - logvar.exp(), dim=1)


def masked_mse(pred: Tensor, target: Tensor, valid: Tensor | None) -> Tensor:
    """MSE over the frames whose flag is 1: each frame's mean over components, averaged over those.

    Args:
        pred: (B, D) predictions.
        target: (B, D) targets.
        valid: (B,) or (B, 1) flags (1: the frame counts, 0: it contributes nothing), or None (all count).

    Returns:
        The scalar loss (0 when no frame counts).
    """
    per_frame = F.mse_loss(pred, target, reduction="none").mean(dim=1)
    if valid is None:
        return per_frame.mean()
    w = valid.reshape(-1).to(per_frame.dtype)
    return (per_frame * w).sum() / w.sum().clamp_min(1.0)


def masked_gate_mse(pred: Tensor, batch: dict[str, Tensor], train_stage: str) -> Tensor:
    """Gate-pose MSE over labelled frames only (``observation.gate_pose_valid`` = 1).

    Args:
        pred: (B, 4) predicted gate poses.
        batch: the training batch with ``observation.gate_pose`` (and optionally its valid flag).
        train_stage: the policy's stage, named in the error when the batch has no labels.

    Returns:
        The scalar loss; unlabelled frames contribute nothing.

    Raises:
        ValueError: the batch has no gate-pose label.
    """
    if schema.KEY_GATE_POSE not in batch:
        raise ValueError(
            f"train_stage={train_stage!r} trains the gate decoder but the batch has no "
            f"'{schema.KEY_GATE_POSE}'; record labelled data or use --policy.train_stage=control"
        )
    return masked_mse(pred, batch[schema.KEY_GATE_POSE], batch.get(schema.KEY_GATE_POSE_VALID))


def masked_next_gate_mse(pred: Tensor, batch: dict[str, Tensor], train_stage: str) -> Tensor:
    """MSE of the gate after the target over the frames that have one (``gate_pose_next_valid`` = 1).

    Args:
        pred: (B, 4) predicted labels of the next gate.
        batch: the training batch with ``observation.gate_pose_next`` and its flag (both needed: where
            there is no next gate the label copies the target's, which must not train this decoder).
        train_stage: the policy's stage, named in the error when the batch has no such label.

    Returns:
        The scalar loss; frames with the flag 0 contribute nothing.

    Raises:
        ValueError: the batch lacks the next gate's label or its flag.
    """
    missing = [k for k in (schema.KEY_GATE_POSE_NEXT, schema.KEY_GATE_POSE_NEXT_VALID) if k not in batch]
    if missing:
        raise ValueError(
            f"train_stage={train_stage!r} trains the next-gate decoder (next_gate_weight > 0) but the batch "
            f"has no {missing}; record the data with this fishbot, or set --policy.next_gate_weight=0"
        )
    return masked_mse(pred, batch[schema.KEY_GATE_POSE_NEXT], batch[schema.KEY_GATE_POSE_NEXT_VALID])
