"""Memory in the image policies: the fish's own motion (``state_inputs``) and past frames
(``history_steps``) reach the head at inference exactly as training reads them, ``reset()`` forgets, and a
checkpoint without the motion branch warm-starts from its own actions."""

import pytest
import torch
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.policies.factory import get_policy_class

from fishbot import schema
from fishbot.policies.common.policy import mirror_maps
from fishbot.policies.reference import build_policy

MOTION = ("u", "v", "w", "r")


def frames(n=6, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {
        schema.KEY_IMAGE: torch.rand(n, 3, 64, 64, generator=g),
        schema.KEY_STATE: torch.rand(n, len(schema.STATE_NAMES), generator=g) * 2 - 1,
        schema.KEY_GATE_POSE: torch.zeros(n, 4),
        schema.KEY_GATE_POSE_VALID: torch.ones(n),
    }


def with_random_branch(policy):
    torch.nn.init.normal_(policy.state_proj.weight, std=0.5)
    return policy


@pytest.mark.parametrize("policy_type", ["cmvae", "bc_img", "bc_reg"])
def test_the_motion_inference_reads_is_the_one_training_reads(policy_type):
    torch.manual_seed(0)
    p = with_random_branch(build_policy(policy_type, state_inputs=MOTION)).eval()
    b = frames()
    actions = p.select_action(b)
    with torch.no_grad():
        _, logs = p.forward({**b, schema.KEY_ACTION: actions})
    assert logs["action_loss"] < 1e-10
    # The head reads the named components, and only those.
    other = dict(b)
    other[schema.KEY_STATE] = b[schema.KEY_STATE].clone()
    other[schema.KEY_STATE][:, schema.STATE_NAMES.index("roll")] += 0.5  # not a state input
    torch.testing.assert_close(p.select_action(other), actions, rtol=0, atol=0)
    other[schema.KEY_STATE][:, schema.STATE_NAMES.index("r")] *= -1
    assert (p.select_action(other) - actions).abs().max() > 1e-3


def test_the_motion_and_the_past_frames_together_and_reset_forgets():
    torch.manual_seed(0)
    p = with_random_branch(build_policy("cmvae", history_steps=(2,), state_inputs=MOTION)).eval()
    episode = frames(5, seed=1)
    step = [{k: v[t : t + 1] for k, v in episode.items()} for t in range(5)]
    p.reset()
    actions = torch.cat([p.select_action(s) for s in step])
    # The training sample of step t stacks frame t - 2 (clamped at 0) and t, and the motion at t.
    stacks = torch.stack([episode[schema.KEY_IMAGE][[max(t - 2, 0), t]] for t in range(5)])
    train = {
        schema.KEY_IMAGE: stacks,
        schema.KEY_STATE: torch.stack([episode[schema.KEY_STATE][[max(t - 2, 0), t]] for t in range(5)]),
        schema.KEY_GATE_POSE: torch.zeros(5, 2, 4),
        schema.KEY_ACTION: actions,
    }
    with torch.no_grad():
        _, logs = p.forward(train)
    assert logs["action_loss"] < 1e-10
    # reset() forgets: a new episode acts as a fresh policy does, whatever came before.
    other = [{k: v[t : t + 1] for k, v in frames(3, seed=2).items()} for t in range(3)]
    p.reset()
    again = torch.cat([p.select_action(s) for s in other])
    fresh = build_policy("cmvae", history_steps=(2,), state_inputs=MOTION).eval()
    fresh.load_state_dict(p.state_dict())
    fresh.reset()
    torch.testing.assert_close(again, torch.cat([fresh.select_action(s) for s in other]), rtol=0, atol=0)
    p.reset()
    p.select_action(step[0])  # without reset, the remembered frame is the last episode's
    assert (p.select_action(other[0]) - again[:1]).abs().max() > 0


def test_a_checkpoint_without_the_motion_branch_warm_starts_from_its_own_actions(tmp_path):
    torch.manual_seed(0)
    old = build_policy("cmvae").eval()
    old.save_pretrained(tmp_path / "old")
    config = build_policy("cmvae", state_inputs=MOTION).config
    warm = get_policy_class("cmvae").from_pretrained(tmp_path / "old", config=config).eval()
    b = frames()
    torch.testing.assert_close(warm.select_action(b), old.select_action(b), rtol=0, atol=0)
    assert warm.state_proj is not None and not warm.state_proj.weight.any()
    # Once trained, the branch is saved and loads back strictly.
    with_random_branch(warm).save_pretrained(tmp_path / "new")
    again = get_policy_class("cmvae").from_pretrained(tmp_path / "new", strict=True).eval()
    assert again.config.state_inputs == MOTION
    torch.testing.assert_close(again.select_action(b), warm.select_action(b), rtol=0, atol=0)
    # Any other mismatch is refused, not loaded half-way (LeRobot's default load is not strict).
    with pytest.raises(ValueError, match=r"missing \[\].*unexpected \['state_proj.weight'\]"):
        get_policy_class("cmvae").from_pretrained(tmp_path / "new", config=build_policy("cmvae").config)


def test_state_inputs_are_checked():
    with pytest.raises(ValueError, match="distinct names of observation.state components"):
        build_policy("cmvae", state_inputs=("u", "speed"))
    with pytest.raises(ValueError, match="distinct names"):
        build_policy("cmvae", state_inputs=("r", "r"))
    config = build_policy("cmvae", state_inputs=("r",)).config
    config.input_features.pop(schema.KEY_STATE)
    with pytest.raises(ValueError, match="reads 'observation.state', which the dataset or env lacks"):
        get_policy_class("cmvae")(config)


def test_mirroring_flips_the_lateral_motion():
    p = build_policy("cmvae", state_inputs=MOTION, hflip_prob=1.0)
    lo, hi = [-0.5, -0.5, -0.5, -1, -1, -1, -0.3, -0.3], [1.5, 0.5, 0.5, 1, 1, 1, 0.3, 0.3]
    stats = {
        schema.KEY_STATE: {"min": lo, "max": hi},
        schema.KEY_ACTION: {"min": schema.ACTION_LOW.tolist(), "max": schema.ACTION_HIGH.tolist()},
        schema.KEY_GATE_POSE: {"min": [0, -3, 0, -3.2], "max": [20, 3, 3, 0]},
    }
    p._mirror = mirror_maps(p.config, stats)
    raw = torch.tensor([[1.0, 0.2, -0.1, 0.3, 0.1, -0.4, 0.05, 0.02]])
    lo_t, hi_t = torch.tensor(lo), torch.tensor(hi)
    norm = 2 * (raw - lo_t) / (hi_t - lo_t) - 1
    b = {**frames(1), schema.KEY_STATE: norm, schema.KEY_ACTION: torch.zeros(1, 4)}
    mirrored = p.mirror_batch(b)[schema.KEY_STATE]
    back = (mirrored + 1) / 2 * (hi_t - lo_t) + lo_t
    expected = raw * torch.tensor([1, -1, 1, -1, 1, -1, -1, 1])  # sway, roll rate, yaw rate, roll
    torch.testing.assert_close(back, expected, rtol=0, atol=1e-6)


SCHOOL = ("u", "v", "w", "r", "lane")


def school_frames(n=6, seed=0):
    g = torch.Generator().manual_seed(seed + 100)
    env_state = torch.rand(n, len(schema.ENV_STATE_NAMES), generator=g) * 2 - 1
    return {**frames(n, seed), schema.KEY_ENV_STATE: env_state}


def test_the_lane_inference_reads_is_the_one_training_reads():
    torch.manual_seed(0)
    p = with_random_branch(build_policy("cmvae", state_inputs=SCHOOL)).eval()
    assert p.config.input_features[schema.KEY_ENV_STATE].shape == (len(schema.ENV_STATE_NAMES),)
    b = school_frames()
    actions = p.select_action(b)
    with torch.no_grad():
        _, logs = p.forward({**b, schema.KEY_ACTION: actions})
    assert logs["action_loss"] < 1e-10
    other = {**b, schema.KEY_ENV_STATE: b[schema.KEY_ENV_STATE].clone()}
    other[schema.KEY_ENV_STATE][:, schema.ENV_STATE_NAMES.index("nb_range")] += 0.5  # not an input
    torch.testing.assert_close(p.select_action(other), actions, rtol=0, atol=0)
    other[schema.KEY_ENV_STATE][:, schema.ENV_STATE_NAMES.index("lane")] *= -1
    assert (p.select_action(other) - actions).abs().max() > 1e-3
    # An input of the env state alone: the motion's slots stay empty, whatever observation.state holds.
    lane_only = with_random_branch(build_policy("cmvae", state_inputs=("lane",))).eval()
    moved = {**b, schema.KEY_STATE: -b[schema.KEY_STATE]}
    torch.testing.assert_close(lane_only.select_action(moved), lane_only.select_action(b), rtol=0, atol=0)


def test_a_checkpoint_without_the_school_input_fine_tunes_from_its_own_actions(tmp_path):
    torch.manual_seed(0)
    old = build_policy("cmvae").eval()
    old.config.input_features[schema.KEY_STATE] = PolicyFeature(FeatureType.STATE, (len(schema.STATE_NAMES),))
    assert schema.KEY_ENV_STATE not in old.config.input_features
    old.save_pretrained(tmp_path / "old")
    config = get_policy_class("cmvae").from_pretrained(tmp_path / "old").config
    config.state_inputs = SCHOOL
    warm = get_policy_class("cmvae").from_pretrained(tmp_path / "old", config=config).eval()
    # The older checkpoint lists no env state; the fine-tune declares it (dimensionless, no stats).
    assert warm.config.input_features[schema.KEY_ENV_STATE].type.value == "ENV"
    b = school_frames()
    torch.testing.assert_close(warm.select_action(b), old.select_action(b), rtol=0, atol=0)


def test_a_batch_without_the_school_input_is_refused():
    policy = with_random_branch(build_policy("cmvae", state_inputs=SCHOOL)).eval()
    with pytest.raises(ValueError, match="reads 'observation.environment_state', which this batch lacks"):
        policy.select_action(frames())
    with pytest.raises(ValueError, match="environment_state components"):
        build_policy("cmvae", state_inputs=("u", "lane_slot"))


def test_mirroring_swaps_the_lanes_and_the_neighbour_side():
    p = build_policy("cmvae", state_inputs=SCHOOL, hflip_prob=1.0)
    stats = {
        schema.KEY_STATE: {"min": [-1.0] * 8, "max": [1.0] * 8},
        schema.KEY_ACTION: {"min": schema.ACTION_LOW.tolist(), "max": schema.ACTION_HIGH.tolist()},
        schema.KEY_GATE_POSE: {"min": [0, -3, 0, -3.2], "max": [20, 3, 3, 0]},
    }
    p._mirror = mirror_maps(p.config, stats)
    raw = torch.tensor([[1.0, 0.4, 0.25]])  # left lane, a neighbour 45 degrees to the left
    b = {**frames(1), schema.KEY_ENV_STATE: raw, schema.KEY_ACTION: torch.zeros(1, 4)}
    torch.testing.assert_close(
        p.mirror_batch(b)[schema.KEY_ENV_STATE], torch.tensor([[-1.0, 0.4, -0.25]]), rtol=0, atol=0
    )
