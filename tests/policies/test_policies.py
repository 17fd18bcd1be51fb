"""fishbot's learned policy types: architecture, losses, label handling, checkpoints (old ones too),
and the stock CLIs."""

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from lerobot.configs import FeatureType, NormalizationMode, PolicyFeature, PreTrainedConfig
from lerobot.policies.factory import get_policy_class
from safetensors.torch import load_file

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


ENV_EVAL = ["--env.type=fishbot", "--env.task=short", "--eval.n_episodes=1", "--eval.batch_size=1"]
ENV_EVAL += ["--eval.use_async_envs=false", "--env.episode_length=60"]


@pytest.mark.parametrize("policy_type", [t for t in TYPES if t != "cmvae"])  # cmvae: the next test
def test_lerobot_train_baselines(smoke_root, tmp_path, lerobot, policy_type):
    log = lerobot.train(
        smoke_root, tmp_path / "train", f"--policy.type={policy_type}", "--env_eval_freq=2", *ENV_EVAL
    ).log
    assert "Suite overall aggregated" in log  # the in-training env eval (sync envs) ran
    config = tmp_path / "train" / "checkpoints" / "last" / "pretrained_model" / "config.json"
    assert json.loads(config.read_text())["type"] == policy_type


@pytest.mark.parametrize(
    "history",
    [(), ("--policy.history_steps=[2,1]", "--policy.hflip_prob=0.5")],
    ids=["frame", "history_mirrored"],
)
def test_lerobot_train_then_eval_single_and_school(smoke_root, tmp_path, lerobot, history):
    out = tmp_path / "train"
    log = lerobot.train(
        smoke_root,
        out,
        "--policy.type=cmvae",
        "--env_eval_freq=4",
        *ENV_EVAL,
        *history,
        steps=4,
        batch_size=8,
    ).log
    assert "recon_loss" in log and "gate_loss" in log and "action_loss" in log and "End of training" in log
    assert "Suite overall aggregated" in log  # the in-training env eval ran
    ckpt = out / "checkpoints" / "last" / "pretrained_model"
    saved = json.loads((ckpt / "config.json").read_text())
    assert saved["history_steps"] == ([2, 1] if history else [])
    assert saved["hflip_prob"] == (0.5 if history else 0.0)  # lerobot-train handed the policy its stats
    for n_fish in (1, 3):
        eval_dir = tmp_path / f"eval{n_fish}"
        lerobot.run(
            "lerobot-eval",
            f"--policy.path={ckpt}",
            "--env.type=fishbot",
            "--env.task=short",
            f"--env.n_fish={n_fish}",
            "--env.episode_length=80",
            f"--eval.n_episodes={n_fish}",
            "--eval.batch_size=1",
            "--eval.use_async_envs=false",
            f"--output_dir={eval_dir}",
        )
        overall = json.loads((eval_dir / "eval_info.json").read_text())["overall"]
        assert overall["n_episodes"] == n_fish and 0.0 <= overall["avg_sum_reward"] <= 1.0


def test_two_stage_recipe_script(smoke_root, tmp_path):
    """scripts/train_policy.py: representation stage, then the control stage from its checkpoint."""
    script = Path(__file__).resolve().parents[2] / "scripts" / "train_policy.py"
    cmd = [sys.executable, str(script), "--policy_type=cmvae", f"--dataset_root={smoke_root}"]
    cmd += ["--representation_steps=2", "--control_steps=2", "--batch_size=4", f"--output_dir={tmp_path}"]
    cmd += ["--", "--policy.device=cpu", "--num_workers=0", "--env_eval_freq=0", "--log_freq=1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "num_learnable_params=6996" in proc.stdout + proc.stderr  # stage 2 trains the head only
    config = json.loads((tmp_path / "control/checkpoints/last/pretrained_model/config.json").read_text())
    assert config["train_stage"] == "control" and config["pretrained_path"].endswith("pretrained_model")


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


def test_two_process_data_parallel_training(smoke_root, tmp_path, lerobot):
    """The documented scale-out command (torchrun + the stock lerobot-train), with 2 CPU processes.

    ``--standalone`` rendezvouses on a free port (the default, 29500, may be taken by another job on a
    shared host) and gloo talks over loopback (the hostname may resolve to an address the sandbox does
    not route)."""
    proc = lerobot.train(
        smoke_root,
        tmp_path / "ddp",
        "--policy.type=cmvae",
        launcher=("torchrun", "--standalone", "--nproc-per-node=2"),
        env={"GLOO_SOCKET_IFNAME": "lo"},
    )
    assert "Effective batch size: 4 x 2 = 8" in proc.log
    state = json.loads((tmp_path / "ddp/checkpoints/last/training_state/training_step.json").read_text())
    assert state["num_processes"] == 2 and state["step"] == 2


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
        ("cmvae", {"n_z", "constrained", "bc_hidden", "train_stage", "beta", "image_weight", "gate_weight"}),
        ("bc_img", {"n_z", "bc_hidden", "train_stage", "beta", "image_weight"}),
        ("bc_reg", {"bc_hidden", "train_stage", "gate_weight"}),
        ("bc_full", set()),
    ],
)
def test_a_config_holds_only_the_fields_its_type_uses(tmp_path, policy_type, fields):
    common = {"encoder_channels", "optimizer_lr", "normalization_mapping"}
    common |= {"action_weight", "history_steps", "hflip_prob"} if "train_stage" in fields else set()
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
    added = {"history_steps", "hflip_prob"} & settable_fields(type(loaded.config))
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


def test_dagger_rounds_record_aggregate_and_fine_tune(smoke_root, tmp_path):
    """scripts/train_policy.py --dagger_rounds=1: train, roll the checkpoint out with the expert
    labelling, aggregate (with the --dagger_merge data), fine-tune from the checkpoint on the aggregate."""
    script = Path(__file__).resolve().parents[2] / "scripts" / "train_policy.py"
    cmd = [sys.executable, str(script), "--policy_type=bc_full", f"--dataset_root={smoke_root}", "--steps=2"]
    out = tmp_path / "run"
    cmd += ["--batch_size=4", f"--output_dir={out}", "--dagger_rounds=1", "--dagger_steps=2"]
    cmd += ["--dagger_max_steps=15", f"--dagger_merge={smoke_root}", "--"]
    cmd += ["--policy.device=cpu", "--num_workers=0", "--env_eval_freq=0", "--log_freq=1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    round_dir = out / "dagger" / "round-1"
    episodes = json.loads((round_dir / "data" / "meta" / "fishbot.json").read_text())["episodes"]
    assert episodes and all(e["policy_drove"] for e in episodes) and all(e["frames"] <= 15 for e in episodes)
    base = json.loads((smoke_root / "meta" / "info.json").read_text())["total_episodes"]
    merged = json.loads((round_dir / "aggregate" / "meta" / "info.json").read_text())["total_episodes"]
    assert merged == 2 * base + len(episodes)  # the training set, the merged copy of it, the round
    final = round_dir / "train" / "checkpoints" / "last" / "pretrained_model"
    config = json.loads((final / "config.json").read_text())
    assert config["type"] == "bc_full" and proc.stdout.strip().endswith(f"checkpoint: {final}")


def test_dagger_from_a_checkpoint_with_its_own_recipe_and_learning_rate(smoke_root, tmp_path):
    """--dagger_from: the rounds start from a given checkpoint and nothing else trains; round 1 records
    --dagger_recipe at that recipe's own seed, and --dagger_lr sets the fine-tune's learning rate;
    --dagger_keep_stats fine-tunes with the start's normalisation stats, the data's kept beside."""
    from fishbot.cli.record import parse_args as record_args
    from fishbot.policies.reference import save_toy_checkpoint

    script = Path(__file__).resolve().parents[2] / "scripts" / "train_policy.py"
    start = save_toy_checkpoint(tmp_path / "start", "bc_full")
    out = tmp_path / "run"
    cmd = [sys.executable, str(script), "--policy_type=bc_full", f"--dataset_root={smoke_root}"]
    cmd += [
        f"--dagger_from={start}",
        "--dagger_recipe=fishbot_smoke",
        "--dagger_lr=2e-4",
        "--dagger_keep_stats",
    ]
    cmd += ["--batch_size=4", f"--output_dir={out}", "--dagger_steps=2", "--dagger_max_steps=15", "--"]
    cmd += ["--policy.device=cpu", "--num_workers=0", "--env_eval_freq=0", "--log_freq=1"]
    refused = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
    assert refused.returncode == 2 and "give --dagger_rounds >= 1" in refused.stderr and not out.exists()
    bad_merge = [
        *cmd[: cmd.index("--")],
        "--dagger_rounds=1",
        f"--dagger_merge={tmp_path}",
        *cmd[cmd.index("--") :],
    ]
    refused = subprocess.run(bad_merge, capture_output=True, text=True, env=ENV, timeout=600)
    assert refused.returncode == 2 and "is not a LeRobot dataset" in refused.stderr and not out.exists()
    cmd.insert(cmd.index("--"), "--dagger_rounds=1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert not (out / "checkpoints").exists()  # no training of its own
    round_dir = out / "dagger" / "round-1"
    recorded = json.loads((round_dir / "data" / "meta" / "fishbot.json").read_text())["recipe"]
    assert recorded["seed"] == record_args(["--recipe=fishbot_smoke"]).seed
    train_config = round_dir / "train" / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    config = json.loads(train_config.read_text())
    assert config["optimizer"]["lr"] == 2e-4 and config["policy"]["pretrained_path"] == str(start)
    meta = round_dir / "aggregate" / "meta"
    own = json.loads((meta / "stats_data.json").read_text())[schema.KEY_ACTION]
    used = json.loads((meta / "stats.json").read_text())[schema.KEY_ACTION]
    start_stats = load_file(start / "policy_postprocessor_step_0_unnormalizer_processor.safetensors")
    final_stats = load_file(
        train_config.parent / "policy_postprocessor_step_0_unnormalizer_processor.safetensors"
    )
    for stat in ("min", "max"):
        key = f"{schema.KEY_ACTION}.{stat}"
        assert used[stat] == start_stats[key].tolist() != own[stat]  # the data's own range is narrower
        assert torch.equal(final_stats[key], start_stats[key])
