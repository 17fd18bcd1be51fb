"""The privileged expert passes >= 99.5 % of gates on every paper track, mode and school size."""

import numpy as np
import pytest

from fishbot import schema
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.expert.gate_expert import GateExpert
from fishbot.rollout import ExpertActor, rollout
from fishbot.tracks import PAPER_TRACKS

SEEDS = range(20)


# Every paper track, mode and school size: 20 episodes each, up to ~40 s on 2 busy cores, so all but the
# first (the straight track, kinematic, one fish: a few seconds) are ``slow`` (left out by `make test-fast`).
CASES = [(t, m, n) for t in PAPER_TRACKS for m in ("kinematic", "dynamic") for n in (1, 3)]


@pytest.mark.parametrize(
    ("track", "mode", "n_fish"),
    [
        pytest.param(*c, id="-".join(map(str, c)), marks=[pytest.mark.slow] * (k > 0))
        for k, c in enumerate(CASES)
    ],
)
def test_expert_gate_rate(track, mode, n_fish):
    env = FishSchoolVectorEnv(n_fish=n_fish, task=track, motion_mode=mode, observe_fpv=False, randomize=True)
    actor = ExpertActor.for_env(env)
    expert = actor.expert
    passed = total = 0
    for seed in SEEDS:
        episode = rollout(env, actor, seed=seed)
        info, commands = episode.final_info, episode.actions
        passed += int(info["gates_passed"].sum())
        total += int(info["n_gates"].sum())
        # Smooth and within bounds.
        assert (commands >= schema.ACTION_LOW).all() and (commands <= schema.ACTION_HIGH).all()
        jumps = np.abs(np.diff(commands, axis=0)).max(axis=(0, 1))  # per [u, v, w, r]
        assert (jumps <= np.asarray(expert.params.max_delta) + 1e-6).all()
    rate = passed / total
    print(f"{track} {mode} n_fish={n_fish}: {passed}/{total} = {rate:.4f}")
    assert rate >= 0.995


def test_noise_injection_is_seeded_and_bounded():
    env = FishSchoolVectorEnv(n_fish=1, task="short", observe_fpv=False)
    _, info = env.reset(seed=0)
    a = GateExpert.for_env(env, noise_std=0.2, rng=np.random.default_rng(1))
    b = GateExpert.for_env(env, noise_std=0.2, rng=np.random.default_rng(1))
    clean = a.act(info["fish_pose"], info["target_gate"])
    na, nb = a.noisy(clean), b.noisy(clean)
    np.testing.assert_array_equal(na, nb)
    assert not np.array_equal(na, clean)
    assert (na >= schema.ACTION_LOW).all() and (na <= schema.ACTION_HIGH).all()
    with pytest.raises(ValueError, match="noise_std"):
        GateExpert.for_env(env, noise_std=-1.0)
