"""Bad input, command by command: one line on stderr, a non-zero exit, and not one file changed.

Each row is run in-process against a scratch folder holding inputs a user might point at by mistake
(a thesis folder, a file where a folder belongs, an empty folder, a broken track file, a checkpoint
with truncated weights). The whole folder is snapshotted (every path and every file's bytes) before
and after, so a command that creates an output folder before it refuses fails the row. A few rows run
the installed console scripts, to show that the entry points exit the same way.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fishbot.cli import benchmark, demo, record, train, zoo
from fishbot.cli import inspect as inspect_cli

CLIS = {
    "fishbot-record": record.main,
    "fishbot-benchmark": benchmark.main,
    "fishbot-demo": demo.main,
    "fishbot-inspect": inspect_cli.main,
    "fishbot-zoo": zoo.main,
    "fishbot-train": train.main,
}


@pytest.fixture(scope="module")
def toy_ckpt(tmp_path_factory) -> Path:
    """An untrained cmvae checkpoint folder, as lerobot-train saves one (not a zoo entry)."""
    from fishbot.policies.reference import save_toy_checkpoint

    return save_toy_checkpoint(tmp_path_factory.mktemp("toy") / "pretrained_model", "cmvae")


SHARDED = ["--recipe=fishbot_smoke", "--max_steps=5"]
"""fishbot-record's flags of ``toy_shards`` (the smoke recipe's two scenes, 5 steps each)."""


@pytest.fixture(scope="module")
def toy_shards(tmp_path_factory) -> Path:
    """``ds.shard-0-of-2`` and ``ds.shard-1-of-2``, recorded with :data:`SHARDED` (one scene each)."""
    folder = tmp_path_factory.mktemp("shards")
    for i in range(2):
        assert record.main([*SHARDED, f"--root={folder / 'ds'}", f"--shard={i}/2"]) == 0
    return folder


def damaged_shards(root: Path, shards: Path) -> None:
    """``shards_<how>/``: copies of ``toy_shards`` whose scene-00001 is damaged: a deleted table
    (``deleted``), a video or a table cut in half (``cut_video``, ``cut_data``)."""
    part, data = "ds.shard-1-of-2/scene-00001", "data/chunk-000/file-000.parquet"
    for how in ("deleted", "cut_video", "cut_data"):
        for shard in ("ds.shard-0-of-2", "ds.shard-1-of-2"):
            shutil.copytree(shards / shard, root / f"shards_{how}" / shard)
    (root / "shards_deleted" / part / data).unlink()
    video = "videos/observation.images.fpv/chunk-000/file-000.mp4"
    for how, rel in (("cut_video", video), ("cut_data", data)):
        path = root / f"shards_{how}" / part / rel
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def older_shards(root: Path, shards: Path) -> None:
    """``shards_older/``: a copy of ``toy_shards`` whose scene-00001 is as fishbot recorded it before
    ``observation.environment_state`` (no column, stats or feature entry; no sensor in its scene.json)."""
    import pandas as pd

    key = "observation.environment_state"
    for shard in ("ds.shard-0-of-2", "ds.shard-1-of-2"):
        shutil.copytree(shards / shard, root / "shards_older" / shard)
    part = root / "shards_older" / "ds.shard-1-of-2" / "scene-00001"
    for path in sorted(part.glob("data/*/*.parquet")) + sorted(part.glob("meta/episodes/*/*.parquet")):
        df = pd.read_parquet(path)
        df.drop(columns=[c for c in df.columns if c == key or c.startswith(f"stats/{key}/")]).to_parquet(
            path, index=False
        )
    for rel, entry in (("meta/info.json", "features"), ("meta/stats.json", None), ("scene.json", None)):
        data = json.loads((part / rel).read_text())
        del (data[entry] if entry else data)[key if rel != "scene.json" else "neighbour_sensor"]
        (part / rel).write_text(json.dumps(data, indent=4))


def bad_reports(root: Path, ckpt: Path) -> None:
    """``report_zoo``: one entry (the toy checkpoint) whose report ``report/results.json`` is broken
    another way under each ``reports_<how>`` folder (``fishbot-zoo update --repo=reports_<how>``)."""
    import yaml

    from fishbot.benchmark.report import metrics
    from fishbot.benchmark.suites import get_suite
    from fishbot.policies.checkpoint import checkpoint_fingerprint

    policies = Path(__file__).resolve().parents[2] / "policies"
    raw = yaml.safe_load((policies / "registry.yaml").read_text())
    entry = next(e for e in raw["entries"] if (e["name"], e["version"]) == ("bc_full", "0.1.0"))
    folder = root / "report_zoo" / "bc_full" / "0.1.0"
    folder.mkdir(parents=True)
    for name in ("config.json", "model.safetensors"):
        shutil.copy(ckpt / name, folder / name)
    shutil.copy(policies / "reference_frames.png", root / "report_zoo" / "reference_frames.png")
    registry = {"entries": [{**entry, "reports": ["report"]}]}
    (root / "report_zoo" / "registry.yaml").write_text(yaml.safe_dump(registry))
    fish = {"gates_passed": 2, "n_gates": 3, "success": False, "time_s": 9.0}
    fish |= {"collisions": 1, "fish_collisions": 1}
    trials = [
        {"strategy": "toy", "condition": c.name, "seed": c.trial_seed(k), "fish": [fish] * c.n_fish}
        for c in get_suite("smoke").conditions
        for k in range(c.trials)
    ]
    summary = {"all": metrics(trials), "conditions": {}}
    report = {
        "suite": "smoke",
        "motion_mode": "kinematic",
        "strategies": [{"name": "toy", "fingerprint": checkpoint_fingerprint(folder)}],
        "summary": {"toy": summary},
        "trials": trials,
    }
    broken = {
        "truncated": None,
        "no_summary": {k: v for k, v in report.items() if k != "summary"},
        "no_suite": {k: v for k, v in report.items() if k != "suite"},
        "no_strategy": report | {"summary": {}},
        "edited": report | {"summary": {"toy": summary | {"all": summary["all"] | {"gates_passed": 359}}}},
    }
    for how, results in broken.items():
        (root / f"reports_{how}" / "report").mkdir(parents=True)
        text = "{\n" if results is None else json.dumps(results, indent=1)  # truncated: cut after "{"
        (root / f"reports_{how}" / "report" / "results.json").write_text(text)


def train_runs(root: Path) -> None:
    """Output folders ``fishbot-train`` must not delete or take for its own: ``user_run`` (a user's
    ``checkpoints/my_model.pt``), ``link_out`` (a link to ``empty``), and runs trained 2 steps on
    ``fake_ds`` (batch 4, lr 0.001) as lerobot-train leaves them: ``bc_run`` (bc_full), ``two_run``
    (cmvae, both stages)."""
    (root / "user_run" / "checkpoints").mkdir(parents=True)
    (root / "user_run" / "checkpoints" / "my_model.pt").write_text("a user's weights\n")
    (root / "link_out").symlink_to("empty")
    rep = "two_run/representation/checkpoints/last/pretrained_model"
    for out, policy in {
        "bc_run": {"type": "bc_full", "pretrained_path": None},
        "two_run/representation": {"type": "cmvae", "train_stage": "representation", "pretrained_path": None},
        "two_run/control": {"type": "cmvae", "train_stage": "control", "pretrained_path": rep},
    }.items():
        step = root / out / "checkpoints" / "000002"
        (step / "training_state").mkdir(parents=True)
        (step / "training_state" / "training_step.json").write_text('{"step": 2}')
        (step / "pretrained_model").mkdir()
        saved = {"dataset": {"root": "fake_ds", "repo_id": "me/fish"}, "policy": policy, "output_dir": out}
        saved |= {"batch_size": 4, "save_freq": 2, "optimizer": {"type": "adam", "lr": 0.001}}
        (step / "pretrained_model" / "train_config.json").write_text(json.dumps(saved))
        (step.parent / "last").symlink_to(step.name)


@pytest.fixture
def scratch(tmp_path, toy_ckpt, toy_shards, monkeypatch) -> Path:
    """A working folder with the mistaken inputs; the commands run with it as their cwd."""
    (tmp_path / "thesis").mkdir()
    (tmp_path / "thesis" / "thesis.txt").write_text("three years of work\n")
    (tmp_path / "empty").mkdir()
    (tmp_path / "a_file").write_text("not a folder\n")
    for name, fields in {
        "length_text": {"kind": "straight", "n_gates": 5, "length": "40"},
        "laps_text": {"kind": "circle", "n_gates": 6, "laps": "x"},
        "gate_number": {"kind": "straight", "n_gates": 5, "gate": 3},
    }.items():
        (tmp_path / f"{name}.json").write_text(json.dumps(fields))
    (tmp_path / "broken.json").write_text("{not json")
    truncated = tmp_path / "half_weights"
    shutil.copytree(toy_ckpt, truncated)
    weights = truncated / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[: weights.stat().st_size // 2])
    (tmp_path / "list_zoo").mkdir()
    (tmp_path / "list_zoo" / "registry.yaml").write_text("- name: cmvae\n")
    fake_ds = tmp_path / "fake_ds"
    (fake_ds / "meta").mkdir(parents=True)
    (fake_ds / "meta" / "info.json").write_text("{}")
    bad_reports(tmp_path, toy_ckpt)
    damaged_shards(tmp_path, toy_shards)
    older_shards(tmp_path, toy_shards)
    train_runs(tmp_path)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def snapshot(root: Path) -> dict[str, str]:
    """Every path under ``root``: a file's sha256, or ``dir`` for a folder."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for d in dirnames:
            out[str(Path(dirpath, d).relative_to(root))] = "dir"
        for f in filenames:
            p = Path(dirpath, f)
            out[str(p.relative_to(root))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


TRAIN_BC = ["--policy.type=bc_full", "--dataset.root=fake_ds", "--dataset.repo_id=me/fish"]
TRAIN_CMVAE = ["--policy.type=cmvae", "--dataset.root=fake_ds", "--dataset.repo_id=me/fish"]

ROWS = [
    # fishbot-record
    ("fishbot-record", ["--workers=two"], "--workers: Couldn't parse 'two' into an int"),
    ("fishbot-record", ["--nope=1"], "unrecognized arguments: --nope=1"),
    ("fishbot-record", ["--n_fish=[1"], "not valid YAML"),
    ("fishbot-record", ["--n_fish=0"], "--n_fish must be an integer >= 1"),
    ("fishbot-record", ["--tracks=[nope]"], "unknown track(s) ['nope']"),
    ("fishbot-record", ["--recipe=no_such_recipe"], "no recipe 'no_such_recipe'"),
    ("fishbot-record", ["--max_steps=-3"], "--max_steps must be >= 1"),
    ("fishbot-record", ["--motion_mode=fast"], "--motion_mode must be one of"),
    ("fishbot-record", ["--dart_noise=[1,2]"], "--dart_noise"),
    ("fishbot-record", ["--repo_id=noslash"], "--repo_id must look like '<user>/<name>'"),
    ("fishbot-record", ["--root=a_file"], "already exists"),
    ("fishbot-record", ["--root=thesis"], "already exists"),
    ("fishbot-record", ["--recipe=fishbot_smoke", "--root=a_file/ds"], "not writable"),
    ("fishbot-record", ["--policy_path=empty"], "not a LeRobot checkpoint folder"),
    ("fishbot-record", ["--unlabelled_fraction=2"], "--unlabelled_fraction must be in [0, 1]"),
    ("fishbot-record", ["--shard=2/2"], "--shard must be i/N"),
    ("fishbot-record", ["--merge=true", "--shard=0/2"], "leave out --shard=0/2"),
    ("fishbot-record", ["--merge=true"], "found no shard folders"),
    ("fishbot-record", ["--shard=0/1000000000000"], "splits the plan for 1000000000000 machines"),
    ("fishbot-record", ["--merge=true", "--merge_from=[thesis,./thesis]"], "twice (as thesis and ./thesis)"),
    ("fishbot-record", ["--merge=true", "--root=thesis"], "pass --resume=true to merge the shards into it"),
    (
        "fishbot-record",
        [*SHARDED, "--root=shards_deleted/ds", "--merge=true"],
        "has a damaged scene-00001 (data/chunk-000/file-000.parquet is missing)",
    ),
    (
        "fishbot-record",
        [*SHARDED, "--root=shards_cut_video/ds", "--merge=true"],
        "has a damaged scene-00001 (videos/observation.images.fpv/chunk-000/file-000.mp4 ",
    ),
    (
        "fishbot-record",
        [*SHARDED, "--root=shards_cut_data/ds", "--merge=true"],
        "has a damaged scene-00001 (data/chunk-000/file-000.parquet cannot be read",
    ),
    (
        "fishbot-record",
        [*SHARDED, "--root=shards_older/ds", "--merge=true"],
        "has scene-00001 recorded by an older fishbot, without observation.environment_state; parts with "
        "and without it cannot be merged, so re-record the older one: move ",
    ),
    (
        "fishbot-record",
        ["--recipe=fishbot_smoke", "--root=thesis", "--resume=true"],
        "is not a fishbot recording (it holds thesis.txt",
    ),
    # fishbot-benchmark
    ("fishbot-benchmark", ["--batch_trials=abc"], "--batch_trials: Couldn't parse 'abc' into an int"),
    ("fishbot-benchmark", ["--batch_trials=0", "--expert=true"], "--batch_trials must be an integer >= 1"),
    ("fishbot-benchmark", ["--suite=nope", "--expert=true"], "unknown suite 'nope'"),
    ("fishbot-benchmark", ["--expert=true", "--shard=2/2"], "--shard must be i/N"),
    ("fishbot-benchmark", ["--expert=true", "--output_dir=a_file"], "is an existing file, not a folder"),
    ("fishbot-benchmark", ["--expert=true", "--output_dir=a_file/run"], "lies under the file"),
    ("fishbot-benchmark", ["--policy.path=empty"], "not a LeRobot checkpoint folder (no config.json)"),
    ("fishbot-benchmark", ["--policy.path=half_weights"], "cannot be read as safetensors"),
    ("fishbot-benchmark", ["--expert=true", "--torch_threads=0"], "--torch_threads must be"),
    ("fishbot-benchmark", ["--expert=true", "--fpv_width=-1"], "--fpv_width must be"),
    ("fishbot-benchmark", ["--expert=true", "--report_only=true"], "holds no trials/ yet"),
    ("fishbot-benchmark", ["--labels=[a]", "--expert=true"], "--labels needs one label per --policy.path"),
    ("fishbot-benchmark", ["--expert=maybe"], "--expert"),
    ("fishbot-benchmark", [], "nothing to benchmark"),
    # fishbot-demo
    ("fishbot-demo", ["--torch_threads=0"], "--torch_threads must be an integer >= 1, got 0"),
    ("fishbot-demo", ["--max_steps=-3"], "--max_steps must be an integer >= 1, got -3"),
    ("fishbot-demo", ["--policy=empty"], "not a LeRobot checkpoint folder (no config.json)"),
    ("fishbot-demo", ["--policy=./no_such_folder"], "not a LeRobot checkpoint folder"),
    ("fishbot-demo", ["--policy=half_weights"], "cannot be read as safetensors"),
    ("fishbot-demo", ["--policy=nope"], "no zoo entry named 'nope'"),
    ("fishbot-demo", ["--task=nope"], "unknown track 'nope'"),
    ("fishbot-demo", ["--task=length_text.json"], "length must be a number, got '40'"),
    ("fishbot-demo", ["--task=laps_text.json"], "laps must be an integer, got 'x'"),
    ("fishbot-demo", ["--task=gate_number.json"], "gate must be an object of GateSize fields"),
    ("fishbot-demo", ["--task=broken.json"], "is not valid JSON"),
    ("fishbot-demo", ["--n_fish=0"], "--n_fish must be an integer >= 1"),
    ("fishbot-demo", ["--n_fish=x"], "--n_fish: Couldn't parse 'x' into an int"),
    ("fishbot-demo", ["--view=side"], "--view must be one of"),
    ("fishbot-demo", ["--motion_mode=x"], "--motion_mode must be one of"),
    ("fishbot-demo", ["--fps=0"], "--fps must be an integer >= 1"),
    ("fishbot-demo", ["--output_dir=a_file"], "is an existing file, not a folder"),
    ("fishbot-demo", ["--bogus=1"], "unrecognized arguments: --bogus=1"),
    # fishbot-inspect
    ("fishbot-inspect", [], "Missing required field(s) `root`"),
    ("fishbot-inspect", ["--root=empty"], "is not a LeRobot dataset (no meta/info.json)"),
    ("fishbot-inspect", ["--root=fake_ds"], "cannot be read as a fishbot recording"),
    ("fishbot-inspect", ["--root=fake_ds", "--frames=0"], "--frames must be an integer >= 1"),
    ("fishbot-inspect", ["--root=fake_ds", "--output_dir=a_file"], "is an existing file, not a folder"),
    # fishbot-zoo (the registry's own schema errors: tests/zoo/test_zoo_safety.py)
    ("fishbot-zoo", ["bogus"], "invalid choice: 'bogus'"),
    ("fishbot-zoo", ["show"], "the following arguments are required: ref"),
    ("fishbot-zoo", ["path", "nope"], "no zoo entry named 'nope'"),
    ("fishbot-zoo", ["show", "cmvae@9.9.9"], "cmvae has no version 9.9.9"),
    ("fishbot-zoo", ["--zoo_dir=empty", "list"], "no zoo registry at empty/registry.yaml"),
    ("fishbot-zoo", ["--zoo_dir=list_zoo", "list"], "the top level is a list, not a mapping"),
    ("fishbot-zoo", ["--cache_dir=empty", "pull", "cmvae@0.4.0"], "HF_HUB_OFFLINE is set"),
    ("fishbot-zoo", ["reproduce", "--suites", "papr"], "--suites: unknown suite 'papr'; choose from paper,"),
    ("fishbot-zoo", ["reproduce", "--suites"], "--suites needs at least one suite; choose from paper,"),
    ("fishbot-zoo", ["reproduce", "--motion_mode=dynamc"], "--motion_mode must be one of kinematic, dynamic"),
    ("fishbot-zoo", ["reproduce", "--entries"], "--entries needs at least one NAME@VERSION"),
    ("fishbot-zoo", ["reproduce", "--suites", "smoke"], "no entry asked for has a kinematic score on"),
    (
        "fishbot-zoo",
        ["--zoo_dir=report_zoo", "update", "--no_results_page", "--repo=reports_truncated"],
        "report/results.json is not valid JSON",
    ),
    (
        "fishbot-zoo",
        ["--zoo_dir=report_zoo", "update", "--no_results_page", "--repo=reports_no_summary"],
        "report/results.json lacks summary",
    ),
    (
        "fishbot-zoo",
        ["--zoo_dir=report_zoo", "update", "--no_results_page", "--repo=reports_no_suite"],
        "report/results.json lacks suite",
    ),
    (
        "fishbot-zoo",
        ["--zoo_dir=report_zoo", "update", "--no_results_page", "--repo=reports_no_strategy"],
        "report/results.json: summary has no 'toy'",
    ),
    (
        "fishbot-zoo",
        ["--zoo_dir=report_zoo", "update", "--no_results_page", "--repo=reports_edited"],
        "report/results.json: summary['toy'].all.gates_passed is 359, but its trials give 10",
    ),
    # fishbot-train (its planning errors in detail: tests/training/test_training.py)
    ("fishbot-train", [], "--dataset.root is required"),
    ("fishbot-train", ["--policy.type=cmvae", "--dataset.root=empty"], "is not a LeRobot dataset"),
    ("fishbot-train", ["--dataset.root=fake_ds", "--steps=abc"], "--steps: Could not decode"),
    (
        "fishbot-train",
        ["--dataset.root=fake_ds", "--policy.path=half_weights"],
        "cannot be read as safetensors",
    ),
    ("fishbot-train", ["--dataset.root=fake_ds", "--dagger_from=nope@1.0.0", "--dagger_rounds=1"], "nope"),
    ("fishbot-train", ["--bogus=1"], "unrecognized arguments"),
    (
        "fishbot-train",
        [*TRAIN_BC, "--steps=2", "--save_freq=2", "--output_dir=user_run"],
        "user_run/checkpoints/my_model.pt is not this run's unfinished one",
    ),
    ("fishbot-train", [*TRAIN_CMVAE, "--output_dir=thesis"], "holds thesis.txt and no run of fishbot-train"),
    ("fishbot-train", [*TRAIN_BC, "--output_dir=link_out"], "link_out is a symbolic link (to empty)"),
    (
        "fishbot-train",
        [
            *TRAIN_BC,
            "--steps=4",
            "--batch_size=8",
            "--save_freq=2",
            "--output_dir=bc_run",
            "--",
            "--optimizer.lr=0.5",
        ],
        "bc_run holds a run with batch_size=4, not 8, optimizer.lr=0.001, not 0.5",
    ),
    (
        "fishbot-train",
        [
            *TRAIN_CMVAE,
            "--representation_steps=4",
            "--control_steps=2",
            "--batch_size=4",
            "--output_dir=two_run",
        ],
        "two_run/control was made from the 2-step checkpoint of two_run/representation",
    ),
    ("fishbot-train", [*TRAIN_BC, "--", "--optimizer.lr=0.5"], "-- --optimizer.lr=0.5 would be ignored"),
]


def run_in_process(prog: str, args: list[str]) -> int:
    """The command's exit status (its ``main`` returns it or raises SystemExit)."""
    try:
        code = CLIS[prog](args)
    except SystemExit as e:
        code = e.code
    return code if isinstance(code, int) else 1


@pytest.mark.parametrize(("prog", "args", "message"), ROWS, ids=[f"{r[0]} {' '.join(r[1])}" for r in ROWS])
def test_bad_input_is_one_sentence_and_changes_nothing(scratch, capfd, prog, args, message):
    before = snapshot(scratch)
    capfd.readouterr()
    code = run_in_process(prog, args)
    err = capfd.readouterr().err
    assert code == 2, (code, err)
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: "), err
    assert message in lines[0], lines[0]
    assert snapshot(scratch) == before


@pytest.mark.parametrize(
    ("prog", "args", "message"),
    [
        ("fishbot-record", ["--workers=two"], "Couldn't parse 'two'"),
        ("fishbot-benchmark", ["--batch_trials=abc"], "Couldn't parse 'abc'"),
        ("fishbot-demo", ["--max_steps=-3"], "--max_steps must be"),
    ],
)
def test_console_scripts_exit_2_with_one_line(scratch, prog, args, message):
    before = snapshot(scratch)
    exe = Path(sys.executable).parent / prog
    proc = subprocess.run([str(exe), *args], capture_output=True, text=True, cwd=scratch, timeout=300)
    assert proc.returncode == 2, proc.stderr[-2000:]
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: ") and message in lines[0], proc.stderr
    assert snapshot(scratch) == before


# A bad fishbot environment variable: refused as bad input is, before anything is written.
ENV_ROWS = [
    # the video cache's budget, read by the plugin in the lerobot-train runs that fishbot-train starts
    (
        "fishbot-train",
        ["--policy.type=cmvae", "--dataset.root=fake_ds"],
        {"FISHBOT_VIDEO_CACHE_MB": "abc"},
        "FISHBOT_VIDEO_CACHE_MB must be a whole number of MiB >= 0 (e.g. 2048",
    ),
]


@pytest.mark.parametrize(
    ("prog", "args", "env", "message"), ENV_ROWS, ids=[f"{r[2]} {r[0]} {' '.join(r[1])}" for r in ENV_ROWS]
)
def test_a_bad_environment_variable_is_one_sentence(scratch, capfd, monkeypatch, prog, args, env, message):
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    before = snapshot(scratch)
    capfd.readouterr()
    code = run_in_process(prog, args)
    err = capfd.readouterr().err
    assert code == 2, (code, err)
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: ") and message in lines[0], err
    assert snapshot(scratch) == before
