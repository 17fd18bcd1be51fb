"""One mapping from a policy type (and its options) to the paper's strategy name."""

import json

import pytest

from fishbot.policies import LEARNED_POLICY_TYPES
from fishbot.policies.strategy import EXPERT, STRATEGY_NAMES, policy_kind, strategy_name
from fishbot.zoo.registry import Registry

REGISTRY = Registry.load()


def test_every_learned_type_and_the_expert_have_a_paper_name():
    for kind in (*LEARNED_POLICY_TYPES, "bc_con", EXPERT):
        assert kind in STRATEGY_NAMES
    assert strategy_name("cmvae") == "BC_unc" and strategy_name("unknown_type") == "unknown_type"


def test_a_constrained_cmvae_is_bc_con():
    assert policy_kind({"type": "cmvae", "constrained": True}) == "bc_con"
    assert policy_kind({"type": "cmvae", "constrained": False}) == "cmvae"
    assert policy_kind({"type": "bc_img"}) == "bc_img"
    with pytest.raises(KeyError):
        policy_kind({})


@pytest.mark.parametrize("entry", REGISTRY.sorted_entries(), ids=lambda e: e.ref)
def test_the_registry_names_each_entry_by_the_mapping(entry):
    config = json.loads((REGISTRY.folder(entry) / "config.json").read_text())
    assert entry.policy_type == config["type"]
    assert entry.strategy == strategy_name(policy_kind(config))
