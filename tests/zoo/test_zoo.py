"""The model zoo: every committed entry verifies (hashes, strict load, reference actions); bad
entries, names and versions give one sentence and load nothing; cards are what the registry
generates; pulls install only verified folders; a zoo entry fine-tunes with the stock lerobot-train."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from safetensors.torch import load_file

from fishbot.zoo.cards import model_card, zoo_index
from fishbot.zoo.hub import install, pull, push
from fishbot.zoo.registry import CARD_FILE, REFERENCE_FRAMES_FILE, REGISTRY_FILE, Registry, ZooError
from fishbot.zoo.verify import load_reference_frames, verify_entry

REPO = Path(__file__).resolve().parents[2]
REGISTRY = Registry.load(REPO / "policies")
ENTRIES = {e.ref: e for e in REGISTRY.entries}
ZOO = str(Path(sys.executable).with_name("fishbot-zoo"))
SMALL = "bc_full@0.1.0"  # 1.4 MB: the entry the corruption tests copy


def zoo(*args, check=None, env=None):
    proc = subprocess.run([ZOO, *args], capture_output=True, text=True, env=env, timeout=600)
    if check is not None:
        assert proc.returncode == check, proc.stdout + proc.stderr[-3000:]
    return proc


@pytest.fixture
def small_zoo(tmp_path):
    """A zoo folder holding the registry, the reference frames and one entry's folder (copies)."""
    root = tmp_path / "zoo"
    root.mkdir()
    for name in (REGISTRY_FILE, REFERENCE_FRAMES_FILE):
        shutil.copy(REPO / "policies" / name, root / name)
    e = ENTRIES[SMALL]
    shutil.copytree(REGISTRY.folder(e), root / e.name / e.version)
    return root


def test_the_registry_lists_the_five_strategies_within_the_size_budget():
    assert {"BC_unc", "BC_con", "BC_reg", "BC_img", "BC_full"} <= {e.strategy for e in REGISTRY.entries}
    total = 0
    for e in REGISTRY.entries:
        folder = REGISTRY.folder(e)
        assert {"config.json", "model.safetensors", CARD_FILE} <= set(e.files)
        assert any(n.endswith("normalizer_processor.safetensors") for n in e.files)
        size = sum((folder / n).stat().st_size for n in e.files)
        assert size <= 15e6, f"{e.ref} is {size / 1e6:.1f} MB"
        total += size
        assert e.dataset["recipe_sha256"] and len(e.reference_actions) == len(
            load_reference_frames(REGISTRY.zoo_dir)
        )
    assert total <= 100e6


@pytest.mark.parametrize("ref", sorted(ENTRIES))
def test_every_entry_loads_strictly_and_acts_as_registered(ref):
    """Hashes, a strict load under this code, and the actions on the reference frames (no flight)."""
    e = ENTRIES[ref]
    v = verify_entry(e, REGISTRY.folder(e), REGISTRY.zoo_dir, smoke=False)
    assert v.max_action_error < 1e-3
    assert np.abs(np.asarray(e.reference_actions)).max() > 1e-3  # real actions, not zeros


@pytest.mark.parametrize("ref", sorted(ENTRIES))
def test_cards_and_scores_are_what_the_registry_and_the_benchmark_say(ref):
    e = ENTRIES[ref]
    card = (REGISTRY.folder(e) / CARD_FILE).read_text()
    assert card == model_card(e)  # regenerate: fishbot-zoo update
    head = yaml.safe_load(card.split("---\n")[1])
    assert (
        head["library_name"] == "lerobot" and head["license"] and head["datasets"] == [e.dataset["repo_id"]]
    )
    metrics = head["model-index"][0]["results"]
    assert len(metrics) == len(e.scores) >= 1
    for s in e.scores:
        results = json.loads((REPO / s.source).read_text())
        assert (results["suite"], results["motion_mode"]) == (s.suite, s.motion_mode)
        mine = [
            x
            for x in results["strategies"]
            if x["path"] and Path(x["path"]).parts[-2:] == (e.name, e.version)
        ]
        assert mine, f"{s.source} has no run of {e.ref}"
        m = results["summary"][mine[0]["name"]]["all"]
        assert (m["gates_passed"], m["gates_total"], list(m["ci95"])) == (
            s.gates_passed,
            s.gates_total,
            list(s.ci95),
        )
        assert f"{s.gates_passed}/{s.gates_total}" in card


def test_the_zoo_index_is_generated_from_the_registry():
    assert (REPO / "policies" / "README.md").read_text() == zoo_index(REGISTRY)


def test_cli_verify_passes_for_every_entry_with_a_smoke_flight():
    proc = zoo("verify", check=0)
    lines = [line for line in proc.stdout.splitlines() if line.startswith(("ok", "FAIL"))]
    assert len(lines) == len(ENTRIES) and all(line.startswith("ok") for line in lines)
    assert all("smoke flight" in line for line in lines)
    assert f"{len(ENTRIES)}/{len(ENTRIES)} entries verified" in proc.stdout


def test_cli_list_show_and_path():
    listing = zoo("list", check=0).stdout
    assert all(ref in listing for ref in ENTRIES)
    shown = zoo("show", "cmvae", check=0).stdout
    newest = REGISTRY.versions("cmvae")[-1]
    assert shown.startswith(f"cmvae@{newest}") and "paper (kinematic)" in shown
    path = zoo("path", SMALL, check=0).stdout.strip()
    assert Path(path) == REGISTRY.folder(ENTRIES[SMALL])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["show", "nope"], "no zoo entry named 'nope'; known: "),
        (["path", "cmvae@9.9.9"], "cmvae has no version 9.9.9; versions: "),
        (["verify", "nope@0.1.0"], "no zoo entry named 'nope'"),
    ],
)
def test_unknown_names_and_versions_give_one_sentence(args, message):
    proc = zoo(*args, check=2)
    assert proc.stdout == "" and proc.stderr.count("\n") == 1 and message in proc.stderr


def _damage(folder: Path, how: str, registry_file: Path) -> str:
    if how == "flipped byte":
        weights = folder / "model.safetensors"
        data = bytearray(weights.read_bytes())
        data[len(data) // 2] ^= 0xFF
        weights.write_bytes(bytes(data))
        return "model.safetensors in"
    if how == "missing file":
        (folder / "policy_preprocessor_step_3_normalizer_processor.safetensors").unlink()
        return "lacks policy_preprocessor_step_3_normalizer_processor.safetensors"
    raw = yaml.safe_load(registry_file.read_text())
    entry = next(x for x in raw["entries"] if f"{x['name']}@{x['version']}" == SMALL)
    if how == "other actions":  # what the code computes from these weights changed
        entry["reference_actions"][0][3] += 0.01
        registry_file.write_text(yaml.safe_dump(raw, sort_keys=False))
        return "acts differently on the reference frames"
    entry["files"]["config.json"] = "0" * 64  # a wrong hash in the registry
    registry_file.write_text(yaml.safe_dump(raw, sort_keys=False))
    return "config.json in"


@pytest.mark.parametrize("how", ["flipped byte", "missing file", "wrong hash"])
def test_a_damaged_entry_is_refused_before_anything_loads(small_zoo, how):
    e = ENTRIES[SMALL]
    expected = _damage(small_zoo / e.name / e.version, how, small_zoo / REGISTRY_FILE)
    proc = zoo("--zoo_dir", str(small_zoo), "verify", SMALL, check=1)
    fail = [line for line in proc.stdout.splitlines() if line.startswith("FAIL")]
    assert len(fail) == 1 and expected in fail[0] and "Loading weights" not in proc.stdout + proc.stderr
    assert "0/1 entries verified" in proc.stdout
    path = zoo("--zoo_dir", str(small_zoo), "path", SMALL, check=2)  # no folder handed out either
    assert path.stdout == "" and expected in path.stderr


def test_weights_that_compute_other_actions_fail_verification(small_zoo):
    expected = _damage(small_zoo, "other actions", small_zoo / REGISTRY_FILE)
    proc = zoo("--zoo_dir", str(small_zoo), "verify", SMALL, check=1)
    fail = [line for line in proc.stdout.splitlines() if line.startswith("FAIL")]
    assert len(fail) == 1 and expected in fail[0] and "max error 1.00e-02" in fail[0]


def test_a_pull_installs_only_a_verified_copy(small_zoo, tmp_path):
    registry = Registry.load(small_zoo)
    e = registry.resolve(SMALL)
    source = registry.folder(e)
    cache = tmp_path / "cache"
    bad = tmp_path / "download"
    shutil.copytree(source, bad)
    (bad / "model.safetensors").write_bytes(b"not weights")
    with pytest.raises(ZooError, match="model.safetensors"):
        install(e, bad, cache)
    assert not cache.exists()  # checked before anything was created
    (bad / "model.safetensors").write_bytes((source / "model.safetensors").read_bytes())
    (bad / "extra_from_another_version.json").write_text("{}")  # a Hub repo keeps older files
    installed = install(e, bad, cache)
    assert sorted(p.name for p in installed.iterdir()) == sorted(e.files)
    assert pull(e, cache) == installed  # a verified cached copy needs no network
    shutil.rmtree(source)  # outside a clone: the cache serves path and the benchmark's --policy.path
    out = zoo("--zoo_dir", str(small_zoo), "--cache_dir", str(cache), "path", SMALL, check=0).stdout
    assert Path(out.strip()) == installed


def test_offline_pull_and_push_say_so_and_write_nothing(tmp_path):
    cache = tmp_path / "cache"
    proc = zoo("--cache_dir", str(cache), "pull", "cmvae@0.2.0", check=2)
    assert "HF_HUB_OFFLINE is set" in proc.stderr and proc.stderr.count("\n") == 1
    assert not cache.exists() or not any(cache.rglob("*.safetensors"))
    e = ENTRIES[SMALL]
    with pytest.raises(ZooError, match="HF_HUB_OFFLINE is set"):
        push(e, REGISTRY.folder(e))


def test_a_zoo_entry_fine_tunes_with_the_stock_lerobot_train(smoke_root, tmp_path, lerobot):
    """``lerobot-train --policy.path=<entry>``: starts from its weights, takes the new data's stats."""
    e = ENTRIES[SMALL]
    folder = REGISTRY.folder(e)
    lerobot.train(smoke_root, tmp_path / "ft", f"--policy.path={folder}", "--policy.optimizer_lr=1e-6")
    out = tmp_path / "ft" / "checkpoints" / "last" / "pretrained_model"
    stats_file = "policy_preprocessor_step_3_normalizer_processor.safetensors"
    new, old = load_file(out / stats_file), load_file(folder / stats_file)
    data_stats = json.loads((smoke_root / "meta" / "stats.json").read_text())["action"]
    np.testing.assert_allclose(new["action.mean"].numpy(), data_stats["mean"], rtol=1e-5)
    assert not np.allclose(new["action.mean"].numpy(), old["action.mean"].numpy())
    w_new, w_old = load_file(out / "model.safetensors"), load_file(folder / "model.safetensors")
    assert set(w_new) == set(w_old)
    params = [k for k in w_old if "running_" not in k and "num_batches" not in k]  # not BatchNorm's stats
    assert max(float((w_new[k] - w_old[k]).abs().max()) for k in params) < 1e-3  # started from the entry


def test_a_zoo_folder_is_a_policy_path_for_lerobot_eval_and_the_benchmark(tmp_path, lerobot):
    folder = REGISTRY.folder(ENTRIES[SMALL])
    lerobot.run(
        "lerobot-eval",
        f"--policy.path={folder}",
        "--policy.device=cpu",
        "--env.type=fishbot",
        "--env.task=short",
        "--env.n_fish=1",
        "--eval.n_episodes=1",
        "--eval.batch_size=1",
        "--eval.use_async_envs=false",
        f"--output_dir={tmp_path / 'eval'}",
    )
    overall = json.loads((tmp_path / "eval" / "eval_info.json").read_text())["overall"]
    assert overall["n_episodes"] == 1 and overall["avg_sum_reward"] >= 2 / 3  # it flies the short track
    lerobot.run(
        "fishbot-benchmark",
        "--suite=smoke",
        f"--policy.path={folder}",
        "--video=false",
        "--time_env=false",
        f"--output_dir={tmp_path / 'bench'}",
    )
    results = json.loads((tmp_path / "bench" / "results.json").read_text())
    assert results["strategies"][0]["path"] == str(folder)
    assert results["summary"]["BC_full"]["all"]["rate"] > 0.5
