"""Nothing silently wrong: a zoo folder given by path is hash-checked like ``NAME@VERSION``; non-finite
or truncated weights are refused; registry names cannot lead outside the zoo or the cache; a malformed
registry is one sentence and exit status 2; an incomplete or padded entry folder says so.

Every case works on copies under ``tmp_path`` (the committed zoo is never touched): a copied zoo with
its registry (``FISHBOT_ZOO_DIR``) is a zoo, so its folders are registry entries; a checkpoint copied
anywhere else is not, but its weights are still checked.
"""

import dataclasses
import hashlib
import re
import shutil
from pathlib import Path

import pytest
import yaml
from safetensors.torch import load_file, save_file

from fishbot.cli import zoo as zoo_cli
from fishbot.policies.checkpoint import checkpoint_kind
from fishbot.rollout import PolicyActor
from fishbot.zoo.hub import install, pull
from fishbot.zoo.registry import REFERENCE_FRAMES_FILE, REGISTRY_FILE, Registry, ZooEntry, ZooError

REPO = Path(__file__).resolve().parents[2]
NAME, VERSION = "cmvae", "0.4.0"
REF = f"{NAME}@{VERSION}"
SOURCE = REPO / "policies" / NAME / VERSION
ESCAPE = "../escape_target/cmvae"


@pytest.fixture
def zoo(tmp_path, monkeypatch):
    """A copied zoo (registry, reference frames, cmvae@0.4.0) that the loaders use, and an empty cache."""
    root = tmp_path / "zoo"
    root.mkdir()
    for name in (REGISTRY_FILE, REFERENCE_FRAMES_FILE):
        shutil.copy(REPO / "policies" / name, root / name)
    shutil.copytree(SOURCE, root / NAME / VERSION)
    monkeypatch.setenv("FISHBOT_ZOO_DIR", str(root))
    monkeypatch.setenv("FISHBOT_ZOO_CACHE", str(tmp_path / "cache"))
    return root


def flip_a_byte(folder: Path) -> None:
    """One flipped bit in the middle of the weights' data: safetensors still reads the file."""
    weights = folder / "model.safetensors"
    data = bytearray(weights.read_bytes())
    data[len(data) // 2] ^= 0x01
    weights.write_bytes(bytes(data))


def tree(root: Path) -> dict[str, str]:
    """Every file under ``root`` with the sha256 of its bytes."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def run_zoo_cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    """``fishbot-zoo ARGS`` in-process: (exit status, stdout, stderr)."""
    with pytest.raises(SystemExit) as exit_info:
        zoo_cli.main(list(args))
    out, err = capsys.readouterr()
    code = exit_info.value.code
    return (0 if code is None else code if isinstance(code, int) else 1), out, err


def edit_registry(root: Path, edit) -> None:
    raw = yaml.safe_load((root / REGISTRY_FILE).read_text())
    raw = edit(raw) or raw
    (root / REGISTRY_FILE).write_text(yaml.safe_dump(raw, sort_keys=False))


def entry_of(raw: dict, ref: str = REF) -> dict:
    return next(e for e in raw["entries"] if f"{e['name']}@{e['version']}" == ref)


# --- 1. a zoo folder given by path is checked; weights must be readable and finite ---------------


def test_a_zoo_folder_given_by_path_is_hash_checked_before_it_loads(zoo, monkeypatch):
    folder = zoo / NAME / VERSION
    actor = PolicyActor.from_pretrained(folder, device="cpu")  # the intact copy loads
    assert actor.policy is not None
    flip_a_byte(folder)
    # However the path is spelled: the folder is resolved before it is matched to the registry.
    link = zoo.parent / "link_to_entry"
    link.symlink_to(folder, target_is_directory=True)
    monkeypatch.chdir(zoo.parent)
    for spelled in (folder, zoo / NAME / ".." / NAME / VERSION, Path("zoo", NAME, VERSION), link):
        with pytest.raises(ZooError, match=r"model\.safetensors in .* has sha256 .*restore it"):
            PolicyActor.from_pretrained(spelled, device="cpu")
    with pytest.raises(ZooError, match="model.safetensors"):
        checkpoint_kind(folder)  # what the CLIs call while they check their arguments


def test_a_pulled_folder_given_by_path_is_hash_checked_too(zoo, tmp_path):
    e = Registry.load(zoo).resolve(REF)
    cached = install(e, zoo / NAME / VERSION, tmp_path / "cache")
    assert checkpoint_kind(cached)[0] == "cmvae"
    flip_a_byte(cached)
    with pytest.raises(ZooError, match=r"model\.safetensors in .* has sha256"):
        checkpoint_kind(cached)


def test_the_benchmark_and_the_demo_refuse_a_corrupt_zoo_folder_and_write_nothing(zoo, tmp_path, capsys):
    from fishbot.cli import benchmark
    from fishbot.cli.demo import DemoConfig, run_demo

    folder = zoo / NAME / VERSION
    flip_a_byte(folder)
    out = tmp_path / "bench"
    args = ["--suite=smoke", f"--policy.path={folder}", f"--output_dir={out}", "--video=false"]
    with pytest.raises(SystemExit) as exit_info:
        benchmark.main([*args, "--time_env=false", "--progress=false"])
    code = exit_info.value.code
    assert code not in (None, 0)
    # The one sentence is the exit message or the one line on stderr, as the CLI reports errors.
    message = code if isinstance(code, str) else capsys.readouterr().err.strip()
    assert message.startswith("fishbot-benchmark: ") and "has sha256" in message and "\n" not in message
    assert not out.exists()
    demo_out = tmp_path / "demo"
    with pytest.raises(ValueError, match="has sha256"):
        run_demo(DemoConfig(policy=str(folder), output_dir=str(demo_out), video=False, max_steps=5))
    assert not demo_out.exists()


def _copy_outside_the_zoo(tmp_path: Path) -> Path:
    """The entry copied to a folder that is no zoo's ``<name>/<version>``: not a registry entry."""
    folder = tmp_path / "elsewhere" / "pretrained_model"
    shutil.copytree(SOURCE, folder)
    return folder


@pytest.mark.parametrize(
    ("file", "key", "value"),
    [
        # The image decoder only shapes the latent in training; no action depends on it.
        ("model.safetensors", "image_decoder.net.0.weight", float("nan")),
        # The statistics of a dataset column the policy never sees.
        ("policy_preprocessor_step_3_normalizer_processor.safetensors", "episode_index.max", float("inf")),
    ],
)
def test_a_non_finite_unused_tensor_is_refused_outside_the_zoo(tmp_path, file, key, value):
    folder = _copy_outside_the_zoo(tmp_path)
    tensors = load_file(folder / file)
    tensors[key].view(-1)[0] = value
    save_file(tensors, folder / file)
    for load in (lambda: PolicyActor.from_pretrained(folder, device="cpu"), lambda: checkpoint_kind(folder)):
        with pytest.raises(
            ValueError, match=rf"{file} holds non-finite values \(NaN or inf\) in {re.escape(key)}"
        ) as e:
            load()
        assert "\n" not in str(e.value)


def test_truncated_weights_are_one_sentence_not_a_traceback(tmp_path):
    folder = _copy_outside_the_zoo(tmp_path)
    weights = folder / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[: weights.stat().st_size // 2])
    with pytest.raises(
        ValueError,
        match="does not load as a LeRobot policy: its model.safetensors cannot be read as safetensors",
    ) as e:
        PolicyActor.from_pretrained(folder, device="cpu")
    assert "\n" not in str(e.value)


# --- 2. names cannot lead outside the zoo or the cache --------------------------------------------


def _escaping_registry(zoo: Path) -> Path:
    """The copied registry with cmvae@0.4.0 renamed ../escape_target/cmvae, and that folder made."""
    edit_registry(zoo, lambda raw: entry_of(raw).update(name=ESCAPE))
    outside = zoo.parent / "escape_target" / NAME / VERSION  # where zoo/<name>/<version> leads
    shutil.copytree(SOURCE, outside)
    return outside


def test_an_escaping_name_is_refused_by_path_verify_and_pull(zoo, tmp_path, capsys):
    outside = _escaping_registry(zoo)
    before = tree(outside.parent.parent)
    cache = tmp_path / "cache"
    for args in (["path"], ["verify", "--no_smoke"], ["pull"]):
        code, out, err = run_zoo_cli(
            capsys, "--zoo_dir", str(zoo), "--cache_dir", str(cache), *args, f"{ESCAPE}@{VERSION}"
        )
        assert code == 2 and out == "" and err.count("\n") == 1, (args, out, err)
        assert f"name '{ESCAPE}' is not a zoo name" in err
    assert tree(outside.parent.parent) == before and not cache.exists()


def test_install_refuses_an_escaping_name_and_touches_nothing_outside(zoo, tmp_path):
    target = zoo.parent / "escape_target" / NAME / VERSION
    target.mkdir(parents=True)
    (target / "keep.txt").write_text("not the cache's\n")
    before = tree(zoo.parent / "escape_target")
    cache = tmp_path / "cache"
    cache.mkdir()  # cache/../escape_target/cmvae/0.4.0 is the folder above, once cache exists
    good = Registry.load(zoo).resolve(REF)
    with pytest.raises(ZooError, match="is not a zoo name"):  # a directly built entry is checked
        install(dataclasses.replace(good, name=ESCAPE), zoo / NAME / VERSION, cache)
    bad = dataclasses.replace(good)
    object.__setattr__(bad, "name", ESCAPE)  # even an entry changed after its checks
    for call in (lambda: install(bad, zoo / NAME / VERSION, cache), lambda: pull(bad, cache)):
        with pytest.raises(ZooError, match="is not a zoo name"):
            call()
    assert tree(zoo.parent / "escape_target") == before
    assert tree(cache) == {}


def test_a_linked_cache_folder_that_leads_outside_is_refused(zoo, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    (elsewhere / VERSION).mkdir(parents=True)
    (elsewhere / VERSION / "keep.txt").write_text("not the cache's\n")
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / NAME).symlink_to(elsewhere, target_is_directory=True)
    e = Registry.load(zoo).resolve(REF)
    with pytest.raises(ZooError, match="outside the zoo cache"):
        install(e, zoo / NAME / VERSION, cache)
    assert tree(elsewhere) == {f"{VERSION}/keep.txt": hashlib.sha256(b"not the cache's\n").hexdigest()}


# --- 3. a malformed registry is one sentence and exit status 2 ------------------------------------


def _yaml_syntax(root: Path) -> None:
    text = (root / REGISTRY_FILE).read_text()
    (root / REGISTRY_FILE).write_text(text.replace("  policy_type: cmvae\n", "  policy_type: [cmvae\n", 1))


def _set_score(key: str, value: object):
    return lambda raw: entry_of(raw)["scores"][0].__setitem__(key, value)


MALFORMED = {
    "yaml syntax error": (_yaml_syntax, "is not valid YAML ("),
    "an entry that is a string": (
        lambda root: edit_registry(root, lambda raw: raw["entries"].insert(1, "cmvae@0.5.0")),
        "entry #2 is 'cmvae@0.5.0' (str), not a mapping of fields",
    ),
    "an unknown key in scores": (
        lambda root: edit_registry(root, _set_score("speed", 3)),
        f"entry {REF}: scores[0] has unknown fields ['speed']; remove them",
    ),
    "text where a number belongs": (
        lambda root: edit_registry(root, _set_score("rate", "high")),
        f"entry {REF}: scores[0]: rate must be a number, not 'high' (str)",
    ),
    "a bool where a count belongs": (
        lambda root: edit_registry(root, _set_score("fish", True)),
        f"entry {REF}: scores[0]: fish must be an integer, not True (bool)",
    ),
    "text in the dataset's frames": (
        lambda root: edit_registry(root, lambda raw: entry_of(raw)["dataset"].update(frames="many")),
        f"entry {REF}: dataset.frames must be an integer, not 'many' (str)",
    ),
    "a top level that is a list": (
        lambda root: edit_registry(root, lambda raw: raw["entries"]),
        "the top level is a list, not a mapping",
    ),
    "entries that are not a list": (
        lambda root: edit_registry(root, lambda raw: {"entries": {"cmvae": "0.4.0"}}),
        "entries must be a list, not {'cmvae': '0.4.0'}",
    ),
    "version 0.1": (
        lambda root: edit_registry(root, lambda raw: entry_of(raw).update(version=0.1)),
        "entry cmvae@0.1: version '0.1' is not MAJOR.MINOR.PATCH",
    ),
    "version ../../etc": (
        lambda root: edit_registry(root, lambda raw: entry_of(raw).update(version="../../etc")),
        "version '../../etc' is not MAJOR.MINOR.PATCH",
    ),
    "a file name with a separator": (
        lambda root: edit_registry(
            root, lambda raw: entry_of(raw)["files"].update({"../model.safetensors": "0" * 64})
        ),
        f"entry {REF}: files has '../model.safetensors', not a plain file name",
    ),
    "a hub_repo without an owner": (
        lambda root: edit_registry(root, lambda raw: entry_of(raw).update(hub_repo="fishbot-cmvae")),
        f"entry {REF}: hub_repo 'fishbot-cmvae' is not a Hub repo id; write it as owner/name",
    ),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_a_malformed_registry_is_one_sentence_and_exit_2(zoo, capsys, case):
    damage, message = MALFORMED[case]
    damage(zoo)
    for args in (["list"], ["path", REF]):
        code, out, err = run_zoo_cli(capsys, "--zoo_dir", str(zoo), *args)
        assert code == 2 and out == "" and err.count("\n") == 1, (args, out, err)
        assert err.startswith(f"fishbot-zoo: error: {zoo / REGISTRY_FILE}") and message in err, err


def test_the_demo_says_a_malformed_registry_in_one_sentence(zoo):
    from fishbot.cli.demo import resolve_pilot

    _yaml_syntax(zoo)
    with pytest.raises(ZooError, match="is not valid YAML") as e:
        resolve_pilot(NAME)
    assert "\n" not in str(e.value)


def test_a_directly_built_entry_is_checked():
    e = Registry.load(REPO / "policies").resolve(REF)
    fields = {f.name: getattr(e, f.name) for f in dataclasses.fields(ZooEntry)}
    with pytest.raises(ZooError, match=f"entry {ESCAPE}@{VERSION}: name"):
        ZooEntry(**{**fields, "name": ESCAPE})
    with pytest.raises(ZooError, match="limits must be a list"):
        ZooEntry(**{**fields, "limits": "none"})


# --- 4. an incomplete or padded entry folder says so; argparse errors are status 2 ----------------


def test_an_entry_without_config_json_is_incomplete_not_missing(zoo, capsys):
    (zoo / NAME / VERSION / "config.json").unlink()
    code, out, err = run_zoo_cli(capsys, "--zoo_dir", str(zoo), "path", REF)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"the entry folder {zoo / NAME / VERSION} is incomplete (no config.json); restore it" in err
    assert "not on this machine" not in err


def test_a_subfolder_in_an_entry_folder_is_refused(zoo, capsys):
    extra = zoo / NAME / VERSION / "checkpoints"
    extra.mkdir()
    shutil.copy(SOURCE / "model.safetensors", extra / "model.safetensors")
    code, out, err = run_zoo_cli(capsys, "--zoo_dir", str(zoo), "path", REF)
    assert code == 2 and out == "" and "has subfolders the registry does not list: checkpoints" in err
    with pytest.raises(ZooError, match="has subfolders"):
        checkpoint_kind(zoo / NAME / VERSION)  # by path too


def test_an_unknown_verb_is_an_argparse_error_with_status_2(capsys):
    code, out, err = run_zoo_cli(capsys, "frobnicate")
    assert code == 2 and out == "" and "invalid choice: 'frobnicate'" in err


def test_the_committed_zoo_passes_and_a_copy_elsewhere_is_no_entry(tmp_path):
    """The schema accepts every committed entry, each folder passes the by-path check as that entry,
    and a checkpoint copied outside any zoo is checked for its weights only."""
    from fishbot.policies.checkpoint import check_checkpoint

    registry = Registry.load(REPO / "policies")
    for e in registry.entries:
        assert check_checkpoint(registry.folder(e)) == e
    assert check_checkpoint(_copy_outside_the_zoo(tmp_path)) is None
