"""The stock ``lerobot-train`` and ``lerobot-eval`` on fishbot data and ``--env.type=fishbot``, end to end:
every learned type trains with the in-training env eval, the main type's checkpoint is evaluated alone
and as a school, and the documented data-parallel command runs (torchrun, 2 CPU processes).

Train and eval run their console entry point in this process (see ``tests/conftest.py``); the torchrun
run here and ``test_e2e_lerobot_eval.py`` are the real console scripts."""

import json

import pytest

from fishbot.policies import LEARNED_POLICY_TYPES as TYPES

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
    [
        pytest.param((), id="frame", marks=pytest.mark.toy_e2e),  # `make test-fast`'s end-to-end test
        pytest.param(("--policy.history_steps=[2,1]", "--policy.hflip_prob=0.5"), id="history_mirrored"),
    ],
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
