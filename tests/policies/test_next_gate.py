"""A memory of what the fish saw: the CM-VAE's decoder of the gate after the target (``next_gate_weight``).

Its loss is masked by the next label's flag and trains only where the representation trains; actions
never read it; a checkpoint without it warm-starts from its own actions; mirroring mirrors the label; a
dataset without the label is refused before any step; the stock ``lerobot-train`` trains it."""

import json

import numpy as np
import pytest
import torch
from lerobot.policies.factory import get_policy_class
from safetensors.torch import load_file, save_file

from fishbot import schema
from fishbot.policies.cmvae.configuration_cmvae import CMVAEConfig
from fishbot.policies.cmvae.modeling_cmvae import CMVAEPolicy
from fishbot.policies.common.policy import check_gate_labels
from fishbot.policies.reference import build_policy

NEXT, FLAG = schema.KEY_GATE_POSE_NEXT, schema.KEY_GATE_POSE_NEXT_VALID


def frames(n=8, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {
        schema.KEY_IMAGE: torch.rand(n, 3, 64, 64, generator=g),
        schema.KEY_GATE_POSE: torch.randn(n, 4, generator=g),
        schema.KEY_GATE_POSE_VALID: torch.ones(n),
        NEXT: torch.randn(n, 4, generator=g),
        FLAG: torch.tensor([[1.0], [1], [0], [1], [0], [1], [1], [0]])[:n],
        schema.KEY_ACTION: torch.randn(n, 4, generator=g),
    }


def test_off_by_default_no_module_no_term():
    p = build_policy("cmvae").eval()
    assert CMVAEConfig().next_gate_weight == 0.0
    assert not hasattr(p, "next_gate_decoder") and not any(k.startswith("next_gate") for k in p.state_dict())
    assert "next_gate_loss" not in p.forward(frames())[1]
    on = build_policy("cmvae", next_gate_weight=0.5)
    assert sum(x.numel() for x in on.next_gate_decoder.parameters()) == 4 * (on.config.n_z + 1)
    assert on.config.input_features[NEXT].shape == (4,)  # a STATE feature, normalised as the gate pose
    assert FLAG not in on.config.input_features  # read raw, as the gate pose's flag is
    with pytest.raises(ValueError, match="next_gate_weight must be >= 0"):
        CMVAEConfig(next_gate_weight=-1.0)


def test_the_term_is_masked_by_the_next_flag():
    torch.manual_seed(0)
    p = build_policy("cmvae", next_gate_weight=2.0).eval()  # eval: z = μ, deterministic
    b = frames()
    loss, logs = p.forward(b)
    # The term by hand: the decoder on the latent mean, against the label of the flagged frames only.
    with torch.no_grad():
        mu, _ = p.encoder(b[schema.KEY_IMAGE] * 2 - 1)
        keep = b[FLAG][:, 0] > 0
        want = ((p.next_gate_decoder(mu) - b[NEXT]) ** 2).mean(dim=1)[keep].mean()
    assert logs["next_gate_loss"] == pytest.approx(want.item(), rel=1e-6)
    other = {**b, NEXT: b[NEXT].clone()}
    other[NEXT][~keep] = 1e6  # whatever an unflagged frame holds changes nothing
    loss2, logs2 = p.forward(other)
    assert logs2 == logs and loss2.item() == loss.item()
    other[NEXT][1] += 1.0  # a flagged frame's label moves the term, and the loss by the weight
    loss3, logs3 = p.forward(other)
    assert logs3["next_gate_loss"] != logs["next_gate_loss"]
    delta = logs3["next_gate_loss"] - logs["next_gate_loss"]
    assert loss3.item() - loss.item() == pytest.approx(2.0 * delta, rel=1e-4)
    # The target's gate loss does not read the next label's flag, nor this term the target's flag.
    assert logs3["gate_loss"] == logs["gate_loss"]
    unlabelled = {**b, schema.KEY_GATE_POSE_VALID: torch.zeros(8)}
    assert p.forward(unlabelled)[1]["next_gate_loss"] == logs["next_gate_loss"]
    with pytest.raises(
        ValueError, match=r"trains the next-gate decoder .* has no \['observation.gate_pose_next_valid'\]"
    ):
        p.forward({k: v for k, v in b.items() if k != FLAG})


@pytest.mark.parametrize("stage", ["representation", "control", "joint"])
def test_it_trains_in_the_representation_and_joint_stages_only(stage):
    torch.manual_seed(0)
    p = build_policy("cmvae", next_gate_weight=1.0, train_stage=stage)
    trains = stage != "control"
    loss, logs = p.forward(frames())
    assert ("next_gate_loss" in logs) is trains
    assert all(x.requires_grad is trains for x in p.next_gate_decoder.parameters())
    assert any(x is y for x in p.next_gate_decoder.parameters() for y in p.get_optim_params()) is trains
    loss.backward()
    grads = [x.grad for x in p.next_gate_decoder.parameters()]
    if trains:
        assert all(g is not None and g.abs().sum() > 0 for g in grads)
        # Through the shared latent it shapes the encoder too: the encoder's gradient differs without it.
        q = build_policy("cmvae", next_gate_weight=1.0, train_stage=stage)
        q.load_state_dict(p.state_dict())
        q.config.next_gate_weight = 1e-9  # the same modules, the term all but off
        torch.manual_seed(1)
        p.zero_grad()
        p.forward(frames())[0].backward()
        torch.manual_seed(1)
        q.forward(frames())[0].backward()
        head = p.encoder.head[-1].weight
        assert (head.grad - q.encoder.head[-1].weight.grad).abs().max() > 1e-6
    else:
        assert all(g is None for g in grads)


def test_select_action_never_reads_the_next_label():
    torch.manual_seed(0)
    p = build_policy("cmvae", next_gate_weight=1.0, history_steps=(2,)).eval()
    b = frames(4)
    episodes = {
        "absent": {schema.KEY_IMAGE: b[schema.KEY_IMAGE]},
        "present": b,
        "random": {**b, NEXT: torch.randn(4, 4) * 100, FLAG: torch.rand(4, 1)},
    }
    actions = {}
    for name, batch in episodes.items():
        p.reset()
        actions[name] = torch.cat(
            [p.select_action({k: v[t : t + 1] for k, v in batch.items()}) for t in range(4)]
        )
    torch.testing.assert_close(actions["present"], actions["absent"], rtol=0, atol=0)
    torch.testing.assert_close(actions["random"], actions["absent"], rtol=0, atol=0)
    # And they are the actions of the same weights without the decoder.
    plain = build_policy("cmvae", history_steps=(2,)).eval()
    plain.load_state_dict({k: v for k, v in p.state_dict().items() if not k.startswith("next_gate_decoder.")})
    plain.reset()
    same = torch.cat(
        [plain.select_action({schema.KEY_IMAGE: b[schema.KEY_IMAGE][t : t + 1]}) for t in range(4)]
    )
    torch.testing.assert_close(same, actions["absent"], rtol=0, atol=0)


def test_a_checkpoint_without_the_decoder_warm_starts_from_its_own_actions(tmp_path, capsys):
    torch.manual_seed(0)
    old = build_policy("cmvae").eval()  # as a checkpoint trained before the label existed
    old.save_pretrained(tmp_path / "old")
    assert NEXT not in json.loads((tmp_path / "old" / "config.json").read_text())["input_features"]
    cls = get_policy_class("cmvae")
    config = cls.from_pretrained(tmp_path / "old").config
    config.next_gate_weight = 1.0  # --policy.path=<old> --policy.next_gate_weight=1
    capsys.readouterr()
    torch.manual_seed(7)
    warm = cls.from_pretrained(tmp_path / "old", config=config).eval()
    assert capsys.readouterr().out.count("cmvae: the checkpoint has no next-gate decoder") == 1
    b = frames()
    torch.testing.assert_close(warm.select_action(b), old.select_action(b), rtol=0, atol=0)
    # The decoder keeps the fresh initialisation the model was built with.
    torch.manual_seed(7)
    fresh = cls(config)
    for name, value in fresh.next_gate_decoder.state_dict().items():
        torch.testing.assert_close(warm.next_gate_decoder.state_dict()[name], value, rtol=0, atol=0)
    # The fine-tune declares the label the old checkpoint never listed (normalised by the new stats).
    assert warm.config.input_features[NEXT].type.value == "STATE"
    # Once trained it is saved and loads back strictly; with the motion branch too, both groups warm.
    warm.save_pretrained(tmp_path / "new")
    again = cls.from_pretrained(tmp_path / "new", strict=True).eval()
    torch.testing.assert_close(again.next_gate_decoder.linear.weight, warm.next_gate_decoder.linear.weight)
    motion = build_policy("cmvae", state_inputs=("u", "v", "w", "r"), next_gate_weight=1.0).config
    capsys.readouterr()
    both = cls.from_pretrained(tmp_path / "old", config=motion).eval()
    out = capsys.readouterr().out
    assert "no state_inputs branch" in out and "no next-gate decoder" in out
    state = {schema.KEY_STATE: torch.rand(8, len(schema.STATE_NAMES)) * 2 - 1}
    torch.testing.assert_close(both.select_action(b | state), old.select_action(b), rtol=0, atol=0)


def test_any_other_mismatch_is_refused(tmp_path):
    cls = get_policy_class("cmvae")
    with_decoder = build_policy("cmvae", next_gate_weight=1.0)
    with_decoder.save_pretrained(tmp_path / "with")
    # A decoder the config does not build is unexpected.
    with pytest.raises(ValueError, match=r"missing \[\], unexpected \['next_gate_decoder.linear.bias', "):
        cls.from_pretrained(tmp_path / "with", config=build_policy("cmvae").config)
    # A group missing in part is no warm start.
    weights = tmp_path / "with" / "model.safetensors"
    tensors = load_file(weights)
    del tensors["next_gate_decoder.linear.bias"]
    save_file(tensors, weights)
    with pytest.raises(ValueError, match=r"missing \['next_gate_decoder.linear.bias'\], unexpected \[\]"):
        cls.from_pretrained(tmp_path / "with")
    # Besides a whole optional group, a missing weight is refused as before.
    del tensors["next_gate_decoder.linear.weight"], tensors["gate_decoder.linear.bias"]
    save_file(tensors, weights)
    with pytest.raises(ValueError, match=r"missing \['gate_decoder.linear.bias', 'next_gate_decoder.linear"):
        cls.from_pretrained(tmp_path / "with")


def test_mirroring_mirrors_the_next_label_through_the_dataset_stats():
    """The next label mirrors as the gate pose does (``schema.MIRROR``), in normalised units: equal to
    normalising the mirrored raw sample with LeRobot's processor. Asymmetric ranges, as real data has."""
    from fishbot.policies.cmvae.processor_cmvae import make_cmvae_pre_post_processors

    assert schema.MIRROR[NEXT] == schema.MIRROR[schema.KEY_GATE_POSE]
    stats = {
        schema.KEY_ACTION: {
            "min": torch.tensor([-0.4, -0.3, -0.5, -0.9]),
            "max": torch.tensor([1.5, 0.5, 0.4, 1.0]),
        },
        schema.KEY_GATE_POSE: {
            "min": torch.tensor([0.0, -1.9, 0.2, -3.2]),
            "max": torch.tensor([16.0, 2.0, 3.0, 0.4]),
        },
        NEXT: {"min": torch.tensor([2.0, -2.6, 0.1, -3.1]), "max": torch.tensor([22.0, 2.2, 3.0, 0.2])},
    }
    base = build_policy("cmvae", next_gate_weight=1.0, hflip_prob=1.0)
    p = CMVAEPolicy(base.config, dataset_stats=stats)
    pre = make_cmvae_pre_post_processors(p.config, stats)[0]
    raw = {k: v for k, v in frames(4).items() if k not in (schema.KEY_GATE_POSE_VALID,)}
    flip = torch.tensor([1.0, -1, 1, -1])
    mirrored_raw = {
        **raw,
        schema.KEY_IMAGE: raw[schema.KEY_IMAGE].flip(-1),
        schema.KEY_ACTION: raw[schema.KEY_ACTION] * flip,
        schema.KEY_GATE_POSE: raw[schema.KEY_GATE_POSE] * flip - torch.tensor([0, 0, 0, torch.pi]),
        NEXT: raw[NEXT] * flip - torch.tensor([0, 0, 0, torch.pi]),
    }
    got, want = p.mirror_batch(pre(dict(raw))), pre(mirrored_raw)
    torch.testing.assert_close(got[NEXT], want[NEXT], rtol=0, atol=1e-5)
    assert (got[NEXT] - pre(dict(raw))[NEXT]).abs().max() > 0.1  # it did move
    torch.testing.assert_close(got[FLAG], raw[FLAG], rtol=0, atol=0)  # the flag is read raw, unmirrored


@pytest.fixture(scope="module")
def without_next_label(smoke_root, tmp_path_factory):
    """The smoke dataset as recorded before the next gate's label existed (LeRobot's own dataset tools)."""
    from lerobot.datasets.dataset_tools import remove_feature
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    out = tmp_path_factory.mktemp("derived_next") / "no_next"
    src = LeRobotDataset("fishbot/smoke", root=smoke_root, video_backend="pyav")
    remove_feature(src, [NEXT, FLAG], output_dir=out, repo_id="fishbot/smoke")
    return out


def test_a_dataset_without_the_next_label_is_refused_before_any_step(without_next_label, tmp_path, lerobot):
    log = lerobot.train(
        without_next_label, tmp_path / "a", "--policy.type=cmvae", "--policy.next_gate_weight=1", check=False
    ).log
    assert "recorded before fishbot wrote the next gate's label" in log
    assert "--policy.next_gate_weight=0" in log
    assert not (tmp_path / "a" / "checkpoints").exists()  # refused before any step


def test_a_dataset_with_no_next_gate_labelled_is_refused(smoke_root):
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata

    meta = LeRobotDatasetMetadata("fishbot/smoke", root=smoke_root)
    config = build_policy("cmvae", next_gate_weight=1.0).config
    check_gate_labels(config, meta)  # the smoke set has next gates labelled
    meta.stats[FLAG]["max"] = np.zeros(1)  # as a set of unlabelled frames or one-gate tracks
    with pytest.raises(ValueError, match="no frame of the dataset has a next gate labelled"):
        check_gate_labels(config, meta)
    control = build_policy("cmvae", next_gate_weight=1.0, train_stage="control").config
    check_gate_labels(control, meta)  # a frozen decoder needs no label


def test_lerobot_train_trains_it_with_the_memory_of_past_frames(smoke_root, tmp_path, lerobot):
    args = ["--policy.type=cmvae", "--policy.next_gate_weight=1", "--policy.history_steps=[5]"]
    log = lerobot.train(smoke_root, tmp_path / "t", *args, steps=3).log
    assert "next_gate_loss" in log and "gate_loss" in log and "End of training" in log
    ckpt = tmp_path / "t" / "checkpoints" / "last" / "pretrained_model"
    saved = json.loads((ckpt / "config.json").read_text())
    assert saved["next_gate_weight"] == 1.0 and saved["history_steps"] == [5]
    assert NEXT in saved["input_features"] and FLAG not in saved["input_features"]
    assert any(k.startswith("next_gate_decoder.") for k in load_file(ckpt / "model.safetensors"))
    # The saved processor normalises the label with the dataset's stats.
    from lerobot.processor import PolicyProcessorPipeline

    pre = PolicyProcessorPipeline.from_pretrained(ckpt, config_filename="policy_preprocessor.json")
    normaliser = next(step for step in pre.steps if hasattr(step, "stats"))
    stats = json.loads((smoke_root / "meta" / "stats.json").read_text())[NEXT]
    np.testing.assert_allclose(np.asarray(normaliser.stats[NEXT]["min"]).reshape(-1), stats["min"], rtol=1e-6)
