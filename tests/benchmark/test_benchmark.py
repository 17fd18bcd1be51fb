"""fishbot-benchmark: suites, shards, resuming and bad input through its entry point in this process, at toy
size (the console script end to end: ``tests/e2e/test_e2e_benchmark.py``)."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fishbot.benchmark.report import wilson_interval
from fishbot.benchmark.suites import get_suite, suites
from fishbot.cli.record import parse_args
from fishbot.recipes import recipe_names
from fishbot.recording.plan import make_plan


def bench(capsys: pytest.CaptureFixture[str], *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """``fishbot-benchmark --progress=false <args>`` in this process (its console entry point, ``main``);
    the real console script runs in ``tests/e2e/test_e2e_benchmark.py``."""
    from fishbot.cli.benchmark import main

    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:
        main(["--progress=false", *args])
    out = capsys.readouterr()
    code = exit_info.value.code
    assert (code == 0) == check, out.err[-3000:]
    return subprocess.CompletedProcess(["fishbot-benchmark", *args], code, out.out, out.err)


@pytest.fixture(scope="module")
def toy_checkpoint(tmp_path_factory):
    from fishbot.policies.reference import save_toy_checkpoint

    return save_toy_checkpoint(tmp_path_factory.mktemp("ckpt") / "pretrained_model", "bc_full")


def test_every_suite_reads_and_heldout_tracks_are_in_no_recipe():
    names = {"paper", "single", "heldout", "sharp", "val", "test", "circles", "school5", "smoke"}
    assert names <= set(suites())
    paper = get_suite("paper")
    assert paper.conditions[0].task == "noisy_s_curve" and paper.conditions[0].n_fish == 3
    assert sum(c.n_fish * c.trials for c in paper.conditions) * 15 == 450  # Table 1's traversals
    recorded = set()
    for name in recipe_names():
        cfg = parse_args([f"--recipe={name}"])
        recorded |= {(s.track.kind, s.track.seed) for s in make_plan(cfg)}
    heldout = set()
    for c in get_suite("heldout").conditions:
        for k in range(c.trials):
            spec = c.track_spec(k)
            assert spec.kind == "random" and (spec.kind, spec.seed) not in recorded
            heldout.add(spec.seed)
    # The fine-tuning suite's random tracks are new to the recipes and to the held-out suite too.
    sharp = [c.track_spec(k) for c in get_suite("sharp").conditions for k in range(c.trials)]
    sharp_seeds = {s.seed for s in sharp if s.kind == "random"}
    assert len(sharp_seeds) == 10 and not sharp_seeds & heldout
    assert not {("random", seed) for seed in sharp_seeds} & recorded
    # The selection suite repeats the held-out conditions on tracks new to all of those.
    val = get_suite("val")
    held = get_suite("heldout")
    assert [c.name for c in val.conditions] == [c.name for c in held.conditions]
    for v, h in zip(val.conditions, held.conditions, strict=True):
        assert (v.task, v.water, v.n_fish) == (h.task, h.water, h.n_fish)
    val_seeds = {c.track_spec(k).seed for c in val.conditions for k in range(c.trials)}
    assert len(val_seeds) == sum(c.trials for c in val.conditions) and not val_seeds & (heldout | sharp_seeds)
    assert not {("random", seed) for seed in val_seeds} & recorded
    # The sealed test suite: the held-out conditions on tracks new to all of the above, and long tracks.
    test = get_suite("test")
    assert [c.name for c in test.conditions] == [*(c.name for c in held.conditions), "tracks_long"]
    for t, h in zip(test.conditions, held.conditions, strict=False):
        assert (t.task, t.water, t.n_fish, t.trials) == (h.task, h.water, h.n_fish, h.trials)
    long_tracks = [test.conditions[-1].track_spec(k) for k in range(test.conditions[-1].trials)]
    assert all(s.n_gates >= 25 for s in long_tracks)
    test_seeds = {c.track_spec(k).seed for c in test.conditions for k in range(c.trials)}
    assert len(test_seeds) == sum(c.trials for c in test.conditions)
    assert not test_seeds & (heldout | sharp_seeds | val_seeds)
    assert not {("random", seed) for seed in test_seeds} & recorded
    # The circles suite: seeded circles both ways round, on seeds no recipe records (as any track's
    # seed) and no other suite's trial uses.
    circles = get_suite("circles")
    specs = {c.name: [c.track_spec(k) for k in range(c.trials)] for c in circles.conditions}
    assert {name: {(s.kind, s.direction) for s in v} for name, v in specs.items()} == {
        "circles_ccw": {("circle", "ccw")},
        "circles_cw": {("circle", "cw")},
    }
    assert all(c.n_fish == 1 and c.trials == 10 and c.start_jitter for c in circles.conditions)
    circle_seeds = {s.seed for v in specs.values() for s in v}
    assert len(circle_seeds) == circles.n_trials == 20
    assert not circle_seeds & {seed for _, seed in recorded}
    others = {
        seed
        for name, suite in suites().items()
        if name != "circles"
        for c in suite.conditions
        for k in range(c.trials)
        for seed in (c.trial_seed(k), c.track_spec(k).seed)
    }
    assert not circle_seeds & others
    # The school of five: random tracks on seeds no recipe records and no other suite uses.
    school5 = get_suite("school5")
    assert [c.n_fish for c in school5.conditions] == [5]
    five = {c.track_spec(k).seed for c in school5.conditions for k in range(c.trials)}
    assert len(five) == school5.n_trials and not {("random", seed) for seed in five} & recorded
    assert not five & (heldout | sharp_seeds | val_seeds | test_seeds | circle_seeds)


def test_unknown_suite_names_the_valid_ones():
    with pytest.raises(ValueError, match="unknown suite 'nope'; choose one of"):
        get_suite("nope")


def test_the_worst_trial_is_the_failed_one_with_the_lowest_gate_fraction():
    from fishbot.benchmark.report import worst_trial

    suite = get_suite("smoke")

    def trial(condition, k, passed, n, success):
        fish = [{"gates_passed": passed, "n_gates": n, "success": success}]
        return {"strategy": "S", "condition": condition, "trial": k, "fish": fish}

    records = [
        trial("short", 0, 3, 3, True),
        trial("short", 1, 1, 3, False),
        trial("short_random", 0, 0, 3, False),
        trial("short_random", 1, 0, 3, False),
    ]
    assert (worst_trial(suite, "S", records)["condition"], worst_trial(suite, "S", records)["trial"]) == (
        "short_random",
        0,
    )
    assert worst_trial(suite, "S", records[:1]) is None


def test_wilson_interval():
    lo, hi = wilson_interval(445, 450)
    assert lo < 445 / 450 < hi and lo > 0.97 and hi < 1.0
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == pytest.approx(1.0)
    assert wilson_interval(8, 10) == pytest.approx((0.4902, 0.9433), abs=1e-4)  # the textbook example


def test_two_shards_give_the_same_results_as_one_run_and_resume(tmp_path, capsys):
    one, sharded = tmp_path / "one", tmp_path / "sharded"
    bench(capsys, "--suite=smoke", "--expert=true", "--video=false", f"--output_dir={one}")
    proc = bench(
        capsys, "--suite=smoke", "--expert=true", "--video=false", f"--output_dir={sharded}", "--shard=0/2"
    )
    assert "still missing" in proc.stdout and not (sharded / "results.json").exists()
    first = sorted(sharded.rglob("trial-*.json"))
    stamps = [p.stat().st_mtime_ns for p in first]
    bench(capsys, "--suite=smoke", "--expert=true", "--video=false", f"--output_dir={sharded}", "--shard=1/2")
    assert (one / "results.json").read_bytes() == (sharded / "results.json").read_bytes()
    assert (one / "table.md").read_text() == (sharded / "table.md").read_text()
    # A rerun resumes: the finished trials are not run again.
    bench(capsys, "--suite=smoke", "--expert=true", "--video=false", f"--output_dir={sharded}")
    assert [p.stat().st_mtime_ns for p in first] == stamps
    # Trials of another motion mode (or suite definition) are never mixed in.
    proc = bench(
        capsys,
        "--suite=smoke",
        "--expert=true",
        "--video=false",
        "--motion_mode=dynamic",
        f"--output_dir={sharded}",
        check=False,
    )
    assert "another suite definition or motion mode" in proc.stderr
    assert [p.stat().st_mtime_ns for p in first] == stamps


def test_workers_give_the_results_of_one_worker(toy_checkpoint, tmp_path, capsys):
    # 5 chunks (the checkpoint's 2, the expert's 3) in 2 spawned workers, each timed chunk with its
    # env-only copy in a process of its own: the same trial files and report as one worker in line.
    runs = {}
    for workers in (1, 2):
        out = tmp_path / f"w{workers}"
        runs[workers] = out
        bench(
            capsys,
            "--suite=smoke",
            f"--policy.path={toy_checkpoint}",
            "--expert=true",
            "--video=false",
            f"--output_dir={out}",
            f"--workers={workers}",
        )
    one, two = runs[1], runs[2]
    assert (one / "results.json").read_bytes() == (two / "results.json").read_bytes()
    assert (one / "table.md").read_text() == (two / "table.md").read_text()
    files = sorted(p.relative_to(one) for p in one.rglob("trial-*"))
    assert files == sorted(p.relative_to(two) for p in two.rglob("trial-*")) and len(files) == 6 + 4
    for rel in files:
        if rel.suffix == ".npy":
            assert np.array_equal(np.load(one / rel), np.load(two / rel))
        else:  # trajectories included; only the wall-clock timing differs
            a, b = (json.loads((run / rel).read_text()) for run in (one, two))
            assert (a.pop("timing") is None) == (b.pop("timing") is None)
            assert a == b
    timing = json.loads((two / "timing.json").read_text())
    assert len(timing) == 4 and all(t["env_only_steps_per_s"] > 0 and t["ratio"] > 0 for t in timing)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--suite=nope", "--expert=true"], "unknown suite 'nope'"),
        (["--policy.path={tmp}"], "is not a LeRobot checkpoint folder (no config.json)"),
        (["--policy.path={ckpt}", "--fpv_width=32", "--fpv_height=32"], "was trained on 64x64 FPV images"),
        (["--expert=true", "--shard=2/2"], "--shard must be i/N"),
        (["--expert=true", "--workers=0"], "--workers must be a whole number >= 1"),
        (["--expert=true", "--workers=-2"], "--workers must be a whole number >= 1"),
        ([], "nothing to benchmark"),
    ],
)
def test_bad_input_one_sentence_nothing_written(toy_checkpoint, tmp_path, capsys, args, message):
    from fishbot.cli.benchmark import main

    out = tmp_path / "out"
    args = [a.format(tmp=tmp_path, ckpt=toy_checkpoint) for a in args]
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:
        main(["--suite=smoke", *args, f"--output_dir={out}", "--progress=false"])
    text = capsys.readouterr().err
    assert exit_info.value.code == 2
    assert text.startswith("fishbot-benchmark: error: ") and message in text and text.count("\n") == 1
    assert not out.exists()


def test_a_corrupt_checkpoint_is_refused_before_anything_is_written(toy_checkpoint, tmp_path, capsys):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(toy_checkpoint, bad)
    weights = bad / "model.safetensors"
    data = bytearray(weights.read_bytes())
    data[:8] = b"\xff" * 8  # the safetensors header length
    weights.write_bytes(bytes(data))
    out = tmp_path / "out"
    proc = bench(capsys, "--suite=smoke", f"--policy.path={bad}", f"--output_dir={out}", check=False)
    assert "does not load as a LeRobot policy" in proc.stderr and not out.exists()


def test_random_trial_tracks_differ_and_are_deterministic():
    cond = get_suite("heldout").conditions[0]
    a, b = cond.track_spec(0), cond.track_spec(1)
    assert a != b and a == cond.track_spec(0)
    from fishbot.tracks import build_track

    np.testing.assert_array_equal(build_track(a).gate_pos, build_track(cond.track_spec(0)).gate_pos)


def test_a_school_batch_steps_each_school_as_it_would_alone():
    from fishbot.benchmark.batch import SchoolBatch
    from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
    from fishbot.rollout import ExpertActor, rollout

    def school():
        return FishSchoolVectorEnv(n_fish=2, task="short", observe_fpv=True, randomize=True)

    alone = [rollout(e, ExpertActor.for_env(e), seed=s) for e, s in ((school(), 3), (school(), 4))]
    batch = SchoolBatch([school(), school()], seeds=[3, 4])
    # One expert for both: the schools share the track and lanes, so the expert's rows are independent.
    episode = rollout(batch, ExpertActor(_two_school_expert(batch)), seed=None)
    assert batch.num_envs == 4 and batch.call("task") == ("short",) * 4
    for k, ep in enumerate(alone):
        rows = batch.fish(k)
        np.testing.assert_array_equal(episode.final_info["gates_passed"][rows], ep.final_info["gates_passed"])
        np.testing.assert_array_equal(episode.final_info["fish_pose"][rows], ep.final_info["fish_pose"])
        np.testing.assert_array_equal(episode.actions[: len(ep), rows], ep.actions)
    batch.close()


def _two_school_expert(batch):
    """The gate expert of a 4-fish school on the same track, whose lanes are those of two 2-fish schools."""
    from fishbot.expert.gate_expert import GateExpert

    expert = GateExpert.for_env(batch.schools[0])
    expert.lanes = np.concatenate([expert.lanes, expert.lanes])
    expert.previous = np.zeros((4, 4))
    return expert


def test_paper_trials_jitter_the_start_in_the_default_look():
    from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv

    cond = get_suite("paper").conditions[0]
    default = FishSchoolVectorEnv(n_fish=3, task="noisy_s_curve")
    default.reset(seed=0)
    look = default.school.physics.model
    starts = []
    for trial in (0, 1, 0):
        env = FishSchoolVectorEnv(config=cond.trial_config(trial))
        _, info = env.reset(seed=cond.trial_seed(trial))
        starts.append(info["fish_pose"])
        model = env.school.physics.model
        np.testing.assert_array_equal(model.vis.rgba.fog, look.vis.rgba.fog)
        np.testing.assert_array_equal(model.light_diffuse, look.light_diffuse)
        np.testing.assert_array_equal(model.mat_rgba, look.mat_rgba)
    assert not np.allclose(starts[0], starts[1]), "the trials of the paper suite must differ"
    np.testing.assert_array_equal(starts[0], starts[2])


def test_trace_trial_prints_both_commands_and_writes_the_fpv_strip(toy_checkpoint, tmp_path, capsys):
    """experiments/trace_trial/run.py, its ``main`` on the command line's arguments, in this process."""
    import runpy

    script = Path(__file__).parents[2] / "experiments" / "trace_trial" / "run.py"
    trace_main = runpy.run_path(str(script))["main"]
    png = tmp_path / "trace.png"
    args = ["--suite=smoke", "--condition=short_random", "--trial=0"]
    capsys.readouterr()
    trace_main([*args, f"--policy_path={toy_checkpoint}", f"--png={png}", "--every=1"])
    stdout = capsys.readouterr().out
    assert f"{toy_checkpoint}: " in stdout and "gates passed" in stdout
    rows = [line.split("|") for line in stdout.splitlines() if line.count("|") == 2 and "deg" in line]
    assert len(rows) >= 5
    expert = np.array([[float(x) for x in r[2].split()] for r in rows])  # u, w, r of the expert
    assert (np.abs(expert[:, 2]) <= 1.0).all() and (expert[:, 0] > 0).all()  # within bounds, swimming on
    import cv2

    strip = cv2.imread(str(png))
    assert strip.shape == (256, 256 * 6, 3) and strip.std() > 0  # one checkpoint's row of real frames
    with pytest.raises(SystemExit, match="has no condition 'nope'"):
        trace_main([args[0], "--condition=nope", "--trial=0", f"--policy_path={toy_checkpoint}"])
