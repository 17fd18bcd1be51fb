"""Policy plumbing shared by fishbot's image policies.

The checks every ``__init__`` makes, and staged training (freezing, the stage's loss terms) around a
per-type representation.
"""

from __future__ import annotations

import abc
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F
from lerobot.configs import NormalizationMode
from lerobot.policies.pretrained import PreTrainedPolicy
from torch import Tensor, nn

from fishbot import schema
from fishbot.policies.common.config import ImagePolicyConfig, StagedPolicyConfig, VAEPolicyConfig
from fishbot.policies.common.modules import image_input, kl_divergence

LossTerms = dict[str, tuple[float, Tensor]]
"""Named loss terms, each ``(weight, value)``; the loss is their weighted sum, in order."""


class ImagePolicy(PreTrainedPolicy):
    """Base of fishbot's image policies (not a ``--policy.type``).

    LeRobot requires ``config_class`` and ``name`` on every subclass, so the base sets its own.

    Args:
        config: the policy's config, of exactly ``config_class``.
        **kwargs: ``dataset_meta`` (passed by ``lerobot-train``) is checked for gate labels when the
            config's stage needs them; the rest is ignored.
    """

    config_class = ImagePolicyConfig
    name = "fishbot_image_policy"
    config: ImagePolicyConfig

    def __init__(self, config: ImagePolicyConfig, **kwargs: Any) -> None:
        # A checkpoint of one type must not load silently as another with the same weight names.
        if type(config) is not self.config_class:
            raise ValueError(
                f"{type(self).__name__} got a '{config.type}' config; load that checkpoint with its own "
                f"policy class (or let --policy.path pick it), not as '{self.name}'"
            )
        super().__init__(config)
        config.validate_features()
        self.config = config
        if kwargs.get("dataset_meta") is not None:
            check_gate_labels(config, kwargs["dataset_meta"])

    @property
    def image_hw(self) -> tuple[int, int]:
        """Height and width of the camera feature."""
        h, w = self.config.input_features[schema.KEY_IMAGE].shape[1:]
        return h, w

    @property
    def action_dim(self) -> int:
        """Size of the action feature."""
        return self.config.output_features[schema.KEY_ACTION].shape[0]

    def get_optim_params(self) -> list[Tensor]:
        """Returns: the parameters this stage trains."""
        return [p for p in self.parameters() if p.requires_grad]

    def reset(self) -> None:
        """Stateless: nothing to clear between episodes."""

    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        """Args: batch: a preprocessed batch. Returns: (B, 1, action_dim), one step."""
        return self.select_action(batch)[:, None]


class StagedPolicy(ImagePolicy):
    """Base of the policies with a representation and a behaviour-cloning head, trained in stages.

    The representation is ``encoder`` plus any decoders; ``bc_head`` reads the encoder's first output.
    ``config.train_stage`` decides what trains.

    A subclass builds its modules, then calls :meth:`apply_stage`, and implements
    :meth:`representation_loss`.
    """

    config_class = StagedPolicyConfig
    config: StagedPolicyConfig
    encoder: nn.Module
    bc_head: nn.Module

    REPRESENTATION = ("encoder", "image_decoder", "gate_decoder", "next_gate_decoder")
    """Attribute names of the modules ``control`` freezes (those a type has)."""

    def __init__(self, config: StagedPolicyConfig, **kwargs: Any) -> None:
        super().__init__(config, **kwargs)
        meta = kwargs.get("dataset_meta")
        if (
            meta is not None
            and schema.KEY_ENV_STATE in config.state_keys
            and schema.KEY_ENV_STATE not in meta.features
        ):
            raise ValueError(
                f"policy.state_inputs={list(config.state_inputs)} reads '{schema.KEY_ENV_STATE}', which the "
                "dataset lacks: it was recorded before fishbot wrote the school's lane and neighbour input. "
                "Record it again with this fishbot, or drop lane, nb_range and nb_bearing from state_inputs"
            )
        self._history: list[Tensor] = []
        stats = kwargs.get("dataset_stats")
        self._mirror = mirror_maps(config, stats) if config.hflip_prob > 0 and stats is not None else None
        self.state_proj: nn.Linear | None = None
        if config.state_inputs:
            width = (list(config.bc_hidden) or [self.action_dim])[0]
            self.state_proj = nn.Linear(len(config.state_inputs), width, bias=False)
            nn.init.zeros_(self.state_proj.weight)  # starts as the head without state (warm starts)
        self.register_buffer(
            "_state_index", torch.tensor(config.state_indices, dtype=torch.long), persistent=False
        )

    OPTIONAL_WEIGHTS: ClassVar[dict[str, str]] = {
        "state_proj.": (
            "no state_inputs branch; it starts at zero, so the policy first acts as the checkpoint did"
        ),
        "next_gate_decoder.": (
            "no next-gate decoder (next_gate_weight); it keeps its fresh initialisation, and no action "
            "reads it, so the policy first acts as the checkpoint did"
        ),
    }
    """Weight groups (by name prefix) a checkpoint may lack as a whole: a module added to an older
    checkpoint's model by a fine-tune, each with the line its warm start prints."""

    @classmethod
    def _load_as_safetensor(cls, model: Any, model_file: str, map_location: str, strict: bool) -> Any:
        """Load the weights strictly, except whole optional groups the file lacks (:attr:`OPTIONAL_WEIGHTS`).

        LeRobot loads non-strictly by default; a fishbot checkpoint must match its class exactly, so any
        other missing weight, a group missing in part, or an unexpected weight is refused. A group the
        file lacks keeps the model's own initialisation (the ``state_inputs`` branch: zero), and one line
        says so.

        Raises:
            ValueError: the file's weights do not match the policy's.
        """
        from safetensors import safe_open

        with safe_open(model_file, framework="pt") as f:
            keys = set(f.keys())
        expected = set(model.state_dict())
        missing, unexpected = expected - keys, keys - expected
        groups = {prefix: {k for k in expected if k.startswith(prefix)} for prefix in cls.OPTIONAL_WEIGHTS}
        warm = [prefix for prefix, group in groups.items() if group and group <= missing]
        if missing - set().union(*(groups[prefix] for prefix in warm)) or unexpected:
            raise ValueError(
                f"{model_file} does not match a {model.name} policy with this config: missing "
                f"{sorted(missing)}, unexpected {sorted(unexpected)}; load it with the config it was "
                "trained with (its own config.json)"
            )
        model = super()._load_as_safetensor(model, model_file, map_location, strict=not warm)
        for prefix in warm:
            print(f"{model.name}: the checkpoint has {cls.OPTIONAL_WEIGHTS[prefix]}", flush=True)
        return model

    def head(self, features: Tensor, batch: dict[str, Tensor]) -> Tensor:
        """The behaviour-cloning head on ``features`` and, with ``state_inputs``, the fish's motion.

        Args:
            features: what the head reads of the image(s), (B, head width).
            batch: the preprocessed batch, whose ``observation.state`` (at the current step) is read.

        Returns:
            The normalised action (B, action_dim).
        """
        if self.state_proj is None:
            return self.bc_head(features)
        state = self.state_vector(batch)
        # [-1, 1] over the training data's range; clamped, as the dynamic body turns faster than that.
        state = state.index_select(-1, self._state_index).clamp(-1.0, 1.0)
        head = self.bc_head
        assert isinstance(head, nn.Sequential)  # fishbot's heads are ``modules.mlp``
        return head[1:](head[0](features) + self.state_proj(state))

    def state_vector(self, batch: dict[str, Tensor]) -> Tensor:
        """``observation.state`` and ``observation.environment_state`` joined (``state_indices`` index it).

        A feature no input reads may be absent: zeros of its width keep the offsets.

        Raises:
            ValueError: the batch lacks a feature that ``state_inputs`` read.
        """
        parts = []
        for key, width in (
            (schema.KEY_STATE, len(schema.STATE_NAMES)),
            (schema.KEY_ENV_STATE, len(schema.ENV_STATE_NAMES)),
        ):
            if key in self.config.state_keys:
                if key not in batch:
                    raise ValueError(
                        f"policy.state_inputs={list(self.config.state_inputs)} reads '{key}', which this "
                        f"batch lacks (it has {sorted(batch)}); record the data or run the env with a "
                        "fishbot that produces it"
                    )
                parts.append(batch[key].to(torch.float32))
            else:
                ref = batch[schema.KEY_IMAGE]
                parts.append(ref.new_zeros((*ref.shape[:-3], width)))
        return torch.cat(parts, dim=-1)

    def reset(self) -> None:
        """Forget the past frames' representations (``history_steps``): call it before each episode."""
        self._history = []

    def apply_stage(self) -> None:
        """Freeze what ``config.train_stage`` does not train."""
        frozen = self.config.train_stage == "control"
        for name in self.REPRESENTATION:
            if (module := getattr(self, name, None)) is not None:
                module.requires_grad_(not frozen)
        self.bc_head.requires_grad_(self.config.train_stage != "representation")
        if self.state_proj is not None:
            self.state_proj.requires_grad_(self.config.train_stage != "representation")

    def train(self, mode: bool = True) -> StagedPolicy:
        """``nn.Module.train``, keeping a frozen encoder in eval mode (its BatchNorm statistics fixed).

        Args:
            mode: training (True) or eval mode.

        Returns:
            self.
        """
        super().train(mode)
        if self.config.train_stage == "control":
            self.encoder.eval()
        return self

    @abc.abstractmethod
    def representation_loss(self, x: Tensor, batch: dict[str, Tensor]) -> tuple[Tensor, LossTerms]:
        """The representation's forward pass and loss terms.

        Args:
            x: the image in [-1, 1].
            batch: the training batch (labels, flags).

        Returns:
            What the behaviour-cloning head reads (B, ·), and the named loss terms.
        """

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        """Args: batch: a preprocessed batch (the image, and ``observation.state`` with ``state_inputs``).

        Returns: (B, action_dim).

        Raises:
            ValueError: with ``history_steps``, a batch size other than the episode's (no ``reset()``).
        """
        features, _ = self.encoder(image_input(batch))
        steps = self.config.history_steps
        if not steps:
            return self.head(features, batch)
        if self._history and self._history[-1].shape != features.shape:
            raise ValueError(
                f"this policy remembers past frames (history_steps={list(steps)}) of a batch of "
                f"{self._history[-1].shape[0]}, got {features.shape[0]}; call policy.reset() between episodes"
            )
        if not self._history:  # the episode's first frame stands in for the frames before it
            self._history = [features] * steps[0]
        past = [self._history[-k] for k in steps]
        self._history = [*self._history[1:], features]
        return self.head(torch.cat([*past, features], dim=1), batch)

    def forward(self, batch: dict[str, Tensor], **kwargs: Any) -> tuple[Tensor, dict[str, float]]:
        """The stage's loss.

        Args:
            batch: a preprocessed training batch.
            **kwargs: unused.

        Returns:
            The weighted sum of the stage's terms, and each term's value for the training log.
        """
        cfg = self.config
        if self.training and cfg.hflip_prob > 0:
            batch = self.mirror_batch(batch)
        past_features = None
        if cfg.history_steps:
            batch, past_images = split_history(batch, len(cfg.history_steps))
            if cfg.train_stage != "representation":
                with torch.no_grad():
                    b, t = past_images.shape[:2]
                    past, _ = self.encoder(image_input({schema.KEY_IMAGE: past_images.flatten(0, 1)}))
                    past_features = past.reshape(b, t * past.shape[1])
        x = image_input(batch)
        if cfg.train_stage == "control":
            with torch.no_grad():
                features, _ = self.encoder(x)
            terms: LossTerms = {}
        else:
            features, terms = self.representation_loss(x, batch)
        if cfg.train_stage != "representation":
            # The head learns on the latent mean (or predicted pose); joint mode lets its gradient shape it.
            head_input = features if past_features is None else torch.cat([past_features, features], dim=1)
            terms["action_loss"] = (
                cfg.action_weight,
                F.mse_loss(self.head(head_input, batch), batch[schema.KEY_ACTION]),
            )
        loss = x.new_zeros(())
        for weight, value in terms.values():
            loss = loss + weight * value
        return loss, {name: value.item() for name, (_, value) in terms.items()}

    def mirror_batch(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        """A copy of ``batch`` with a ``hflip_prob`` share of its samples mirrored left to right.

        Args:
            batch: a preprocessed training batch (normalised targets).

        Returns:
            The batch; each chosen sample has its image (all its frames) flipped and its action and
            gate-pose targets mirrored (``schema.MIRROR``).

        Raises:
            ValueError: the policy was built without the dataset's stats, so it cannot mirror targets.
        """
        if self._mirror is None:
            raise ValueError(
                "policy.hflip_prob > 0 mirrors the targets through the dataset's stats, and this policy "
                "was built without them; train it with lerobot-train (which passes them) or set "
                "policy.hflip_prob=0"
            )
        image = batch[schema.KEY_IMAGE]
        flip = torch.rand(image.shape[0], device=image.device) < self.config.hflip_prob
        out = dict(batch)
        out[schema.KEY_IMAGE] = torch.where(flip.view(-1, *[1] * (image.ndim - 1)), image.flip(-1), image)
        for key, (scale, offset) in self._mirror.items():
            if key in batch:
                x = batch[key]
                mirrored = x * scale.to(x) + offset.to(x)
                out[key] = torch.where(flip.view(-1, *[1] * (x.ndim - 1)), mirrored, x)
        return out


def mirror_maps(
    config: StagedPolicyConfig, stats: dict[str, dict[str, Any]]
) -> dict[str, tuple[Tensor, Tensor]]:
    """Per mirrored target, the ``(scale, offset)`` that mirrors it in the normalised units the policy sees.

    ``schema.MIRROR`` gives the map in raw units, ``x' = s·x + c``. Under MIN_MAX,
    ``n = 2 (x − lo) / (hi − lo) − 1``, so ``n' = s·n + (s − 1) + 2 (c + (s − 1) lo) / (hi − lo)``; under
    IDENTITY the raw map applies as is.

    Args:
        config: the policy's config (its features and normalisation modes).
        stats: the dataset's stats (``lerobot-train`` passes ``dataset_meta.stats``).

    Returns:
        The maps of the targets this policy has.

    Raises:
        ValueError: a target without min/max stats, or normalised in a mode other than MIN_MAX or IDENTITY.
    """
    features = {**config.input_features, **config.output_features}
    maps = {}
    for key, components in schema.MIRROR.items():
        if key not in features:
            continue
        dim = int(features[key].shape[0])
        scale, offset = np.ones(dim), np.zeros(dim)
        for i, s, c in components:
            scale[i], offset[i] = s, c
        mode = config.normalization_mapping.get(features[key].type.value, NormalizationMode.IDENTITY)
        if mode is NormalizationMode.MIN_MAX:
            if key not in stats or not {"min", "max"} <= set(stats[key]):
                raise ValueError(f"policy.hflip_prob needs min/max stats of '{key}'; the dataset has none")
            lo = np.asarray(stats[key]["min"], dtype=np.float64).reshape(dim)
            hi = np.asarray(stats[key]["max"], dtype=np.float64).reshape(dim)
            denom = np.where(hi == lo, 1e-8, hi - lo)  # as LeRobot's normaliser
            offset = (scale - 1) + 2 * (offset + (scale - 1) * lo) / denom
        elif mode is not NormalizationMode.IDENTITY:
            raise ValueError(
                f"policy.hflip_prob mirrors MIN_MAX or IDENTITY targets; '{key}' is normalised with "
                f"{mode.value}"
            )
        maps[key] = (torch.tensor(scale, dtype=torch.float32), torch.tensor(offset, dtype=torch.float32))
    return maps


class VAEPolicy(StagedPolicy):
    """Base of the policies whose representation is a VAE: ``encoder`` → (μ, log σ²), ``image_decoder``."""

    config_class = VAEPolicyConfig
    config: VAEPolicyConfig
    image_decoder: nn.Module

    def vae_terms(self, x: Tensor) -> tuple[Tensor, Tensor, LossTerms]:
        """Encode, sample (the mean in eval mode) and reconstruct.

        Args:
            x: the image in [-1, 1].

        Returns:
            μ, the sample z, and the image-reconstruction and KL terms.
        """
        mu, logvar = self.encoder(x)
        z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar) if self.training else mu
        terms: LossTerms = {
            "recon_loss": (self.config.image_weight, F.mse_loss(self.image_decoder(z), x)),
            "kl": (self.config.beta, kl_divergence(mu, logvar).mean()),
        }
        return mu, z, terms


def split_history(batch: dict[str, Tensor], n_past: int) -> tuple[dict[str, Tensor], Tensor]:
    """A training batch with past frames (``observation_delta_indices``) split into now and the past.

    Args:
        batch: observations stacked along dim 1, oldest first, the current frame last.
        n_past: the number of past frames.

    Returns:
        The batch with each observation at the current frame, and the past images (B, n_past, 3, H, W).

    Raises:
        ValueError: the image is not stacked as ``history_steps`` asks.
    """
    images = batch[schema.KEY_IMAGE]
    if images.ndim != 5 or images.shape[1] != n_past + 1:
        raise ValueError(
            f"history_steps asks for {n_past} past frames, so '{schema.KEY_IMAGE}' must be "
            f"(B, {n_past + 1}, 3, H, W), got {tuple(images.shape)}; train through lerobot-train, which "
            "stacks the frames from the config's observation_delta_indices"
        )
    now = {
        k: v[:, -1] if k.startswith("observation.") and not k.endswith("_is_pad") and v.ndim >= 2 else v
        for k, v in batch.items()
    }
    return now, images[:, :-1]


def check_gate_labels(config: ImagePolicyConfig, meta: Any) -> None:
    """Refuse, before any step, a training set without the gate labels ``config`` trains on.

    Args:
        config: the policy config.
        meta: the training set's ``LeRobotDatasetMetadata``.

    Raises:
        ValueError: the dataset has no gate-pose feature, or no labelled frame; or, for a next-gate
            decoder (:func:`check_next_gate_labels`), no next gate's label, or no frame with one.
    """
    check_next_gate_labels(config, meta)
    if not config.needs_gate_labels:
        return
    stage = getattr(config, "train_stage", None)
    fix = (
        "record labelled data (fishbot-record --unlabelled_fraction < 1), train --policy.type=bc_img, "
        "or load a trained representation with --policy.train_stage=control"
    )
    if schema.KEY_GATE_POSE not in meta.features:
        raise ValueError(
            f"{config.type} with train_stage={stage!r} trains the gate decoder, but the dataset "
            f"has no '{schema.KEY_GATE_POSE}' feature; {fix}"
        )
    if no_flagged_frame(meta, schema.KEY_GATE_POSE_VALID):
        raise ValueError(
            f"{config.type} with train_stage={stage!r} trains the gate decoder, but no frame of "
            f"the dataset is labelled ('{schema.KEY_GATE_POSE_VALID}' is 0 everywhere); {fix}"
        )


def check_next_gate_labels(config: ImagePolicyConfig, meta: Any) -> None:
    """Refuse, before any step, a training set without the next gate's label when ``config`` trains it.

    Args:
        config: the policy config (``next_gate_weight > 0`` in the representation or joint stage).
        meta: the training set's ``LeRobotDatasetMetadata``.

    Raises:
        ValueError: the dataset has no ``observation.gate_pose_next`` (or its flag): it was recorded
            before fishbot wrote it; or no frame has a next gate labelled.
    """
    if not config.needs_next_gate_labels:
        return
    weight, stage = getattr(config, "next_gate_weight", None), getattr(config, "train_stage", None)
    what = (
        f"{config.type} with next_gate_weight={weight} and train_stage={stage!r} trains the next-gate decoder"
    )
    fix = (
        "set --policy.next_gate_weight=0, or load a trained representation with --policy.train_stage=control"
    )
    missing = [
        k for k in (schema.KEY_GATE_POSE_NEXT, schema.KEY_GATE_POSE_NEXT_VALID) if k not in meta.features
    ]
    if missing:
        raise ValueError(
            f"{what}, but the dataset has no {' or '.join(repr(k) for k in missing)}: it was recorded "
            f"before fishbot wrote the next gate's label. Record it again with this fishbot, or {fix}"
        )
    if no_flagged_frame(meta, schema.KEY_GATE_POSE_NEXT_VALID):
        raise ValueError(
            f"{what}, but no frame of the dataset has a next gate labelled "
            f"('{schema.KEY_GATE_POSE_NEXT_VALID}' is 0 everywhere: unlabelled frames, or tracks of one "
            f"gate); record labelled data on tracks of two gates or more, or {fix}"
        )


def no_flagged_frame(meta: Any, flag: str) -> bool:
    """Whether the dataset's stats say the label flag ``flag`` is 0 on every frame (False without stats)."""
    valid = (meta.stats or {}).get(flag, {}).get("max")
    return valid is not None and float(np.max(valid)) <= 0
