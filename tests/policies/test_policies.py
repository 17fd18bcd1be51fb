"""fishbot's learned policy types: architecture, losses, label handling, checkpoints (old ones too),
and the stock CLIs."""

import dataclasses
import json
import os
import shutil
from pathlib import Path

import pytest
import torch
from lerobot.configs import FeatureType, NormalizationMode, PolicyFeature, PreTrainedConfig
from lerobot.policies.factory import get_policy_class

from fishbot import schema
from fishbot.policies import LEARNED_POLICY_TYPES as TYPES
from fishbot.policies.cmvae.configuration_cmvae import CMVAEConfig
from fishbot.policies.cmvae.modeling_cmvae import CMVAEPolicy
from fishbot.policies.common.modules import kl_divergence
from fishbot.policies.reference import STORED_TOL, build_policy, reference_batch

ENV = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl"}


def batch(n=8, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {
        schema.KEY_IMAGE: torch.rand(n, 3, 64, 64, generator=g),
        schema.KEY_GATE_POSE: torch.randn(n, 4, generator=g),
        schema.KEY_GATE_POSE_VALID: torch.ones(n),
        schema.KEY_ACTION: torch.randn(n, 4, generator=g),
    }


def test_encoder_matches_bonatti_size():
    p = build_policy()
    trainable = sum(x.numel() for x in p.encoder.parameters())
    bn_stats = sum(b.numel() for name, b in p.encoder.named_buffers() if "running" in name)
    assert trainable + bn_stats == 346_260  # Keras counts BatchNorm's moving mean/variance too
    assert p.config.n_z == 10 and p.bc_head[0].out_features == 256 and p.bc_head[2].out_features == 16


def test_kl_is_a_correct_beta_vae_term():
    mu, logvar = torch.randn(5, 10), torch.randn(5, 10)
    ref = torch.distributions.kl_divergence(
        torch.distributions.Normal(mu, (0.5 * logvar).exp()), torch.distributions.Normal(0.0, 1.0)
    ).sum(1)
    torch.testing.assert_close(kl_divergence(mu, logvar), ref)
    # Its minimum is σ = 1, not σ → 0 (the reference code's bug).
    logvar = torch.full((1, 10), -3.0, requires_grad=True)
    opt = torch.optim.SGD([logvar], lr=0.5)
    for _ in range(200):
        opt.zero_grad()
        kl_divergence(torch.zeros(1, 10), logvar).sum().backward()
        opt.step()
    assert logvar.abs().max() < 1e-3


@pytest.mark.parametrize("policy_type", sorted(TYPES))
def test_select_action_never_reads_the_label(policy_type):
    p = build_policy(policy_type).eval()
    b = batch()
    a = p.select_action({schema.KEY_IMAGE: b[schema.KEY_IMAGE]})
    torch.testing.assert_close(a, p.select_action(b), rtol=0, atol=0)
    b[schema.KEY_GATE_POSE] = torch.randn(8, 4) * 100
    torch.testing.assert_close(a, p.select_action(b), rtol=0, atol=0)


def test_unlabelled_frames_train_only_image_and_kl():
    p = build_policy().eval()  # eval: z = μ, deterministic
    b = batch()
    b[schema.KEY_GATE_POSE_VALID] = torch.tensor([1.0, 1, 1, 1, 0, 0, 0, 0])
    b2 = {**b, schema.KEY_GATE_POSE: b[schema.KEY_GATE_POSE].clone()}
    b2[schema.KEY_GATE_POSE][4:] = 1e6  # garbage where unlabelled
    _, logs = p.forward(b)
    _, logs2 = p.forward(b2)
    assert logs["gate_loss"] == pytest.approx(logs2["gate_loss"])
    half = {k: v[:4] for k, v in b.items()}
    assert p.forward(half)[1]["gate_loss"] == pytest.approx(logs["gate_loss"], rel=1e-5)


def test_stages_and_label_errors():
    p = build_policy(train_stage="control")
    trainable = {n.split(".")[0] for n, x in p.named_parameters() if x.requires_grad}
    assert trainable == {"bc_head"}
    b = batch()
    del b[schema.KEY_GATE_POSE]
    loss, logs = p.forward(b)  # control needs no labels
    assert set(logs) == {"action_loss"} and loss.requires_grad
    with pytest.raises(ValueError, match="no 'observation.gate_pose'"):
        build_policy(train_stage="representation").forward(b)
    with pytest.raises(ValueError, match="train_stage must be one of"):
        CMVAEConfig(train_stage="warmup")
    cfg = CMVAEConfig(device="cpu")
    cfg.input_features = {schema.KEY_STATE: PolicyFeature(FeatureType.STATE, (8,))}
    cfg.output_features = {schema.KEY_ACTION: PolicyFeature(FeatureType.ACTION, (4,))}
    with pytest.raises(ValueError, match="needs the camera feature 'observation.images.fpv'"):
        CMVAEPolicy(cfg)


@pytest.mark.parametrize(
    ("policy_type", "kwargs"),
    [
        ("cmvae", {"beta": 0.01}),
        ("cmvae", {"beta": 0.01, "constrained": True}),
        ("bc_img", {"beta": 0.01}),
        ("bc_reg", {}),  # no KL term, so no β
        ("bc_full", {}),
    ],
)
def test_overfits_a_tiny_batch(policy_type, kwargs):
    torch.manual_seed(0)
    torch.set_num_threads(1)  # two test workers share two cores
    p = build_policy(policy_type, **kwargs)
    b = batch(8)
    opt = torch.optim.Adam(p.get_optim_params(), lr=1e-3)
    first = None
    for _ in range(100):
        loss, _ = p.forward(b)
        first = first if first is not None else loss.item()
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert loss.item() < 0.3 * first


@pytest.mark.parametrize("policy_type", sorted(TYPES))
def test_save_load_round_trip_strict(tmp_path, policy_type):
    p = build_policy(policy_type, **({"constrained": True} if policy_type == "cmvae" else {})).eval()
    p.save_pretrained(tmp_path)
    q = get_policy_class(policy_type).from_pretrained(tmp_path, strict=True).eval()
    b = batch()
    torch.testing.assert_close(p.select_action(b), q.select_action(b), rtol=0, atol=0)
    assert json.loads((tmp_path / "config.json").read_text())["type"] == policy_type
    if policy_type != "cmvae":  # a checkpoint of another type is refused
        with pytest.raises(ValueError, match=f"got a '{policy_type}' config"):
            CMVAEPolicy.from_pretrained(tmp_path, strict=True)


def test_history_at_inference_is_the_stack_training_reads():
    """``select_action`` step by step reads the frames LeRobot stacks for training (clamped at the start)."""
    torch.manual_seed(0)
    p = build_policy("cmvae", history_steps=(3, 1)).eval()
    assert p.config.observation_delta_indices == [-3, -1, 0] and p.bc_head[0].in_features == 30
    frames = torch.rand(7, 2, 3, 64, 64, generator=torch.Generator().manual_seed(1))
    p.reset()
    actions = torch.stack([p.select_action({schema.KEY_IMAGE: f}) for f in frames])
    stacks = [frames[[max(t - 3, 0), max(t - 1, 0), t]].transpose(0, 1) for t in range(len(frames))]
    train_batch = {
        schema.KEY_IMAGE: torch.cat(stacks),
        schema.KEY_GATE_POSE: torch.zeros(14, 3, 4),
        schema.KEY_ACTION: actions.reshape(14, 4),
    }
    with torch.no_grad():
        _, logs = p.forward(train_batch)
    assert logs["action_loss"] < 1e-10
    p.reset()  # a new episode forgets the last one: its first frame stands in for the past
    with torch.no_grad():
        first = p.bc_head(torch.cat([p.encoder(frames[3] * 2 - 1)[0]] * 3, dim=1))
    torch.testing.assert_close(p.select_action({schema.KEY_IMAGE: frames[3]}), first, rtol=0, atol=1e-6)


def test_history_errors():
    with pytest.raises(ValueError, match="distinct whole numbers"):
        build_policy("cmvae", history_steps=(5, 5))
    with pytest.raises(ValueError, match="distinct whole numbers"):
        build_policy("cmvae", history_steps=(0,))
    p = build_policy("bc_img", history_steps=(2,))
    with pytest.raises(ValueError, match=r"must be \(B, 2, 3, H, W\)"):
        p.forward(batch(4))
    p.eval()
    p.select_action({schema.KEY_IMAGE: torch.rand(2, 3, 64, 64)})
    with pytest.raises(ValueError, match="call policy.reset"):
        p.select_action({schema.KEY_IMAGE: torch.rand(3, 3, 64, 64)})
    p.reset()
    assert p.select_action({schema.KEY_IMAGE: torch.rand(3, 3, 64, 64)}).shape == (3, 4)


def test_checkpoint_of_another_shape_is_refused(tmp_path):
    build_policy(n_z=12).save_pretrained(tmp_path)
    cfg = json.loads((tmp_path / "config.json").read_text())
    cfg["n_z"] = 10  # the config says 10, the weights are for 12
    (tmp_path / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(RuntimeError, match="size mismatch"):
        CMVAEPolicy.from_pretrained(tmp_path, strict=True)


def test_baseline_structures_and_labels():
    assert not hasattr(build_policy("bc_img"), "gate_decoder")
    b = batch()
    del b[schema.KEY_GATE_POSE]
    _, logs = build_policy("bc_img").forward(b)  # an image-only VAE needs no labels
    assert {"recon_loss", "kl", "action_loss"} == set(logs)
    _, logs = build_policy("bc_full").forward(b)
    assert set(logs) == {"action_loss"}
    with pytest.raises(ValueError, match="no 'observation.gate_pose'"):
        build_policy("bc_reg").forward(b)
    reg = build_policy("bc_reg", train_stage="control")
    assert {n.split(".")[0] for n, x in reg.named_parameters() if x.requires_grad} == {"bc_head"}


@pytest.mark.parametrize("policy_type", sorted(TYPES))
def test_regression_artifacts(policy_type):
    """Fixed seed → the committed losses and actions (regenerate: scripts/regenerate_policy_artifacts.py)."""
    from safetensors.torch import load_file

    from fishbot.policies.reference import reference_outputs

    expected = load_file(Path(__file__).parent / "artifacts" / f"{policy_type}.safetensors")
    got = reference_outputs(policy_type)
    assert set(got) == set(expected)
    for key, value in expected.items():
        torch.testing.assert_close(got[key], value, **STORED_TOL)


def test_new_dataset_stats_cannot_unsettle_a_frozen_encoder():
    """``lerobot-train --policy.path`` (no ``--resume``) replaces the normaliser stats with the new
    dataset's. Images bypass dataset stats, so the frozen encoder sees the same input whatever the new
    dataset's image stats are."""
    from fishbot.policies.cmvae.processor_cmvae import make_cmvae_pre_post_processors

    p = build_policy(train_stage="control")

    def stats(scale):
        return {
            schema.KEY_IMAGE: {"mean": torch.ones(3, 1, 1) * 0.3 * scale, "std": torch.ones(3, 1, 1) * scale},
            schema.KEY_GATE_POSE: {"min": -torch.ones(4) * scale, "max": torch.ones(4) * scale},
            schema.KEY_ACTION: {"min": -torch.ones(4) * scale, "max": torch.ones(4) * scale},
        }

    b = batch()
    outs = [make_cmvae_pre_post_processors(p.config, stats(s))[0](dict(b)) for s in (1.0, 3.0)]
    torch.testing.assert_close(outs[0][schema.KEY_IMAGE], b[schema.KEY_IMAGE], rtol=0, atol=0)
    torch.testing.assert_close(outs[1][schema.KEY_IMAGE], b[schema.KEY_IMAGE], rtol=0, atol=0)
    # The head's targets do move with the stats (it is trained on the new dataset).
    assert not torch.equal(outs[0][schema.KEY_ACTION], outs[1][schema.KEY_ACTION])


def test_mirroring_matches_mirrored_raw_data_through_lerobots_normaliser():
    """``hflip_prob`` mirrors in normalised units; that must equal normalising the mirrored raw sample.
    The ranges are asymmetric (as a real dataset's are), so a plain sign flip would fail here."""
    from fishbot.policies.cmvae.processor_cmvae import make_cmvae_pre_post_processors

    stats = {
        schema.KEY_ACTION: {
            "min": torch.tensor([-0.4, -0.3, -0.5, -0.9]),
            "max": torch.tensor([1.5, 0.5, 0.4, 1.0]),
        },
        schema.KEY_GATE_POSE: {
            "min": torch.tensor([0.0, -1.9, 0.2, -3.2]),
            "max": torch.tensor([16.0, 2.0, 3.0, 0.4]),
        },
    }
    base = build_policy(hflip_prob=1.0)
    p = CMVAEPolicy(base.config, dataset_stats=stats)
    pre = make_cmvae_pre_post_processors(p.config, stats)[0]
    raw = {k: v for k, v in batch(4).items() if k != schema.KEY_GATE_POSE_VALID}
    mirrored_raw = {
        schema.KEY_IMAGE: raw[schema.KEY_IMAGE].flip(-1),
        schema.KEY_ACTION: raw[schema.KEY_ACTION] * torch.tensor([1.0, -1, 1, -1]),
        schema.KEY_GATE_POSE: raw[schema.KEY_GATE_POSE] * torch.tensor([1.0, -1, 1, -1])
        - torch.tensor([0, 0, 0, torch.pi]),
    }
    got, want = p.mirror_batch(pre(dict(raw))), pre(mirrored_raw)
    for key in mirrored_raw:
        torch.testing.assert_close(got[key], want[key], rtol=0, atol=1e-5)
    # Mirroring twice gives the sample back; in eval mode forward never mirrors.
    twice, once = p.mirror_batch(p.mirror_batch(pre(dict(raw)))), pre(dict(raw))
    torch.testing.assert_close(twice[schema.KEY_ACTION], once[schema.KEY_ACTION], rtol=0, atol=1e-5)
    for key in mirrored_raw:
        torch.testing.assert_close(twice[key], once[key], rtol=0, atol=1e-5)
    p.eval()
    b = pre(dict(raw)) | {schema.KEY_GATE_POSE_VALID: torch.ones(4)}
    p.config.hflip_prob = 0.0
    off = p.forward(b)[1]
    p.config.hflip_prob = 1.0
    assert p.forward(b)[1] == off  # eval mode: forward is deterministic and unmirrored


def test_mirroring_errors():
    with pytest.raises(ValueError, match="hflip_prob must be in"):
        CMVAEConfig(hflip_prob=1.5)
    p = build_policy(hflip_prob=0.5)  # built without the dataset's stats
    with pytest.raises(ValueError, match="built without them"):
        p.forward(batch())
    from fishbot.policies.common.policy import mirror_maps

    cfg = build_policy().config
    with pytest.raises(ValueError, match="needs min/max stats of 'action'"):
        mirror_maps(cfg, {})
    cfg.normalization_mapping = {**cfg.normalization_mapping, "ACTION": NormalizationMode.MEAN_STD}
    with pytest.raises(ValueError, match="'action' is normalised with MEAN_STD"):
        mirror_maps(cfg, {schema.KEY_ACTION: {"mean": torch.zeros(4), "std": torch.ones(4)}})


def test_every_learned_type_has_its_artifact():
    artifacts = Path(__file__).parent / "artifacts"
    assert {p.stem for p in artifacts.glob("*.safetensors")} == set(TYPES)


BASE_FIELDS = {f.name for f in dataclasses.fields(PreTrainedConfig)}


def settable_fields(config_cls):
    """What the command line and ``config.json`` can set (legacy fields are ``init=False``)."""
    return {f.name for f in dataclasses.fields(config_cls) if f.init}


@pytest.mark.parametrize(
    ("policy_type", "fields"),
    [
        (
            "cmvae",
            {"n_z", "constrained", "bc_hidden", "train_stage", "beta", "image_weight", "gate_weight"}
            | {"next_gate_weight"},
        ),
        ("bc_img", {"n_z", "bc_hidden", "train_stage", "beta", "image_weight"}),
        ("bc_reg", {"bc_hidden", "train_stage", "gate_weight"}),
        ("bc_full", set()),
    ],
)
def test_a_config_holds_only_the_fields_its_type_uses(tmp_path, policy_type, fields):
    common = {"encoder_channels", "optimizer_lr", "normalization_mapping"}
    common |= (
        {"action_weight", "history_steps", "hflip_prob", "state_inputs"} if "train_stage" in fields else set()
    )
    config_cls = PreTrainedConfig.get_choice_class(policy_type)
    assert settable_fields(config_cls) - BASE_FIELDS == common | fields
    build_policy(policy_type).config._save_pretrained(tmp_path)
    saved = json.loads((tmp_path / "config.json").read_text())
    assert set(saved) - BASE_FIELDS - {"type"} == common | fields


LEGACY = Path(__file__).parent / "legacy_4a50b89"
"""``config.json``, state-dict names and shapes, and seeded actions of policies saved by the code at
commit 4a50b89, when one config class held every type's fields."""
LEGACY_CASES = {
    "cmvae": {},
    "cmvae_constrained": {"constrained": True},
    "bc_img": {},
    "bc_reg": {},
    "bc_full": {},
}


@pytest.mark.parametrize("case", sorted(LEGACY_CASES))
def test_an_old_checkpoint_loads_strictly_and_acts_the_same(tmp_path, case):
    """An old ``config.json`` (with fields its type never read) and the old weight names load strict.

    The weights are drawn with the seed the old code used (the regression artifacts show both codes
    draw the same ones); the actions must be the old code's."""
    from safetensors.torch import load_file

    old_config = json.loads((LEGACY / case / "config.json").read_text())
    policy_type = old_config["type"]
    torch.manual_seed(0)
    new = build_policy(policy_type, **LEGACY_CASES[case]).eval()
    old_shapes = json.loads((LEGACY / case / "state_dict.json").read_text())
    assert {k: list(v.shape) for k, v in new.state_dict().items()} == old_shapes
    new.save_pretrained(tmp_path)
    shutil.copy(LEGACY / case / "config.json", tmp_path / "config.json")
    loaded = get_policy_class(policy_type).from_pretrained(tmp_path, strict=True)
    dropped = set(old_config) - settable_fields(type(loaded.config)) - {"type"}
    assert dropped == set(type(loaded.config).legacy_fields)
    assert all(getattr(loaded.config, name) is None for name in dropped)  # accepted, not kept
    loaded.config._save_pretrained(tmp_path)  # and not written again; fields added since get their defaults
    added = {"history_steps", "hflip_prob", "state_inputs", "next_gate_weight"} & settable_fields(
        type(loaded.config)
    )
    assert set(json.loads((tmp_path / "config.json").read_text())) == set(old_config) - dropped | added
    assert all(not getattr(loaded.config, name) for name in added)  # defaults: no memory, no mirroring
    image = {schema.KEY_IMAGE: reference_batch()[schema.KEY_IMAGE]}
    torch.testing.assert_close(loaded.select_action(image), new.select_action(image), rtol=0, atol=0)
    expected = load_file(LEGACY / "actions.safetensors")[case]
    torch.testing.assert_close(loaded.select_action(image), expected, **STORED_TOL)
    if "train_stage" in settable_fields(type(loaded.config)):
        # lerobot-train --policy.path=<old> --policy.train_stage=control decodes the same way.
        cfg = PreTrainedConfig.from_pretrained(tmp_path, cli_overrides=["--train_stage=control"])
        assert cfg.train_stage == "control"


def test_old_config_migration_stays_strict_about_unknown_fields(tmp_path):
    from draccus.utils import DecodingError

    (tmp_path / "config.json").write_text(
        json.dumps({**json.loads((LEGACY / "bc_full" / "config.json").read_text()), "n_zz": 3})
    )
    with pytest.raises(DecodingError, match="n_zz"):
        PreTrainedConfig.from_pretrained(tmp_path)


def test_the_inference_max_pool_is_the_max_pool_bit_for_bit():
    """``DroNetEncoder`` pools with ``max_pool_2x2`` under no_grad: exactly ``nn.MaxPool2d(2)``."""
    from fishbot.policies.common.modules import DroNetEncoder, max_pool_2x2

    gen = torch.Generator().manual_seed(0)
    x = torch.randn(5, 7, 33, 18, generator=gen)  # an odd row count: the last row is dropped
    x[0, 0, 0, 0] = float("nan")
    ref = torch.nn.MaxPool2d(2)(x)
    assert max_pool_2x2(x).shape == ref.shape == (5, 7, 16, 9)
    assert torch.equal(torch.nan_to_num(max_pool_2x2(x), nan=7.0), torch.nan_to_num(ref, nan=7.0))
    assert torch.isnan(max_pool_2x2(x)[0, 0, 0, 0])
    enc = DroNetEncoder(10, (32, 64, 128), (64, 64)).eval()
    image = torch.rand(30, 3, 64, 64, generator=gen) * 2 - 1
    with torch.no_grad():
        fast = enc(image)
    stock = enc.head(enc.blocks(enc.stem(image)))  # grad enabled: nn.MaxPool2d
    assert torch.equal(fast[0], stock[:, :10].detach()) and torch.equal(fast[1], stock[:, 10:].detach())
