"""experiments/appearance_shift/run.py at toy size: its stages land, resume, refuse a changed run, report."""

import json
import runpy
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "experiments" / "appearance_shift" / "run.py"
STUDY = runpy.run_path(str(SCRIPT))


def summary(strategy: str, seed: int, rates: dict[str, tuple[int, int]], labelled: int = 100) -> dict:
    """A run summary as the study writes it, with the given gates (passed, total) per condition."""
    return {
        "run": {"strategy": strategy, "labelled": labelled, "seed": seed},
        "labelled_frames": labelled / 100,
        "wall_s": {"record": 0.0, "train": 60.0, "benchmark": 30.0},
        "conditions": {
            c: {"gates_passed": p, "gates_total": n, "trial_gates": [p]} for c, (p, n) in rates.items()
        },
    }


def test_runs_come_most_useful_first():
    runs = STUDY["plan_runs"](["BC_unc", "BC_full", "BC_reg"], [100, 10, 1], [0, 1])
    names = [r.name for r in runs]
    assert names[:3] == ["BC_unc-100-s0", "BC_full-100-s0", "BC_reg-100-s0"]
    assert names[3:6] == ["BC_unc-100-s1", "BC_full-100-s1", "BC_reg-100-s1"]
    # Only the labelled strategies get the label budgets (BC_full needs no labels), every budget's
    # seed 0 before the other seeds.
    assert names[6:] == [
        *["BC_unc-10-s0", "BC_reg-10-s0", "BC_unc-1-s0", "BC_reg-1-s0"],
        *["BC_unc-10-s1", "BC_reg-10-s1", "BC_unc-1-s1", "BC_reg-1-s1"],
    ]


def test_a_difference_counts_only_beyond_the_seed_spread_and_the_intervals(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    # BC_unc: 60, 62 % at none; 58, 60 % on camera_noise_1. BC_full: 60, 61 % and 20, 22 %.
    runs = [
        summary("BC_unc", 0, {"none": (60, 100), "camera_noise_1": (58, 100)}),
        summary("BC_unc", 1, {"none": (62, 100), "camera_noise_1": (60, 100)}),
        summary("BC_full", 0, {"none": (60, 100), "camera_noise_1": (20, 100)}),
        summary("BC_full", 1, {"none": (61, 100), "camera_noise_1": (22, 100)}),
    ]
    for r in runs:
        name = f"{r['run']['strategy']}-100-s{r['run']['seed']}"
        (results / f"{name}.json").write_text(json.dumps(r))
    text = STUDY["report"](results, tmp_path / "report", "shift_smoke")
    assert (
        "| none | 0 | training look | 61 (±1; 54–67) | 60 (±1; 54–67) |" in text
    )  # mean, half range, pooled Wilson
    assert (
        "**BC_unc** vs BC_full: above it on camera_noise_1 (seeds 58–60 vs 20–22: apart); "
        "below it on no condition" in text
    )
    assert (tmp_path / "report" / "shift.png").stat().st_size > 10_000
    # Within the spread: the same numbers with a seed far off no longer count.
    runs[1]["conditions"]["none"]["gates_passed"] = 100
    runs[1]["conditions"]["camera_noise_1"]["gates_passed"] = 20
    (results / "BC_unc-100-s1.json").write_text(json.dumps(runs[1]))
    text = STUDY["report"](results, tmp_path / "report", "shift_smoke")
    assert "**BC_unc** vs BC_full: above it on no condition" in text
    # Seed ranges that share a point overlap; only one strictly past the other is apart.
    seed_ranges = STUDY["seed_ranges"]
    a, b = {"x": {"seed_range": (0.5, 0.78)}}, {"x": {"seed_range": (0.78, 0.9)}}
    assert seed_ranges("x", a, b) == "x (seeds 50–78 vs 78–90: overlap)"
    assert seed_ranges("x", b, {"x": {"seed_range": (0.2, 0.77)}}).endswith("apart)")


def test_the_budget_step_is_where_labels_run_short(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    # BC_full 80, 81 %; BC_unc level with it at 100 % and 10 % labels, 30 % at 1 %; BC_reg never below.
    rows = {("BC_full", 100): (80, 81), ("BC_unc", 100): (80, 82), ("BC_unc", 10): (79, 81)}
    rows |= {("BC_unc", 1): (30, 31), ("BC_reg", 100): (81, 81), ("BC_reg", 1): (80, 82)}
    for (strategy, labelled), passed in rows.items():
        for seed, p in enumerate(passed):
            r = summary(strategy, seed, {"none": (p, 100), "camera_noise_1": (p, 100)}, labelled)
            (results / f"{strategy}-{labelled}-s{seed}.json").write_text(json.dumps(r))
    text = STUDY["report"](results, tmp_path / "report", "shift_smoke")
    assert (
        "**BC_unc** falls below BC_full at zero shift first at 1 % labels (30 % against 80 %); "
        "conditions (of 2) where it is below BC_full: 0 at 100 %, 0 at 10 %, 2 at 1 %." in text
    )
    assert "**BC_reg** falls below BC_full at zero shift at none of the budgets measured (100 %, 1 %)" in text
    assert (tmp_path / "report" / "budget.png").stat().st_size > 10_000


def test_the_stages_land_and_resume(tmp_path, capsys):
    """Record, train (2 steps), benchmark and summarise one run; a second call redoes nothing."""
    args = [
        "--recipe=fishbot_smoke",
        "--suite=shift_smoke",
        "--strategies",
        "BC_full",
        "--budgets",
        "100",
        "--seeds",
        "0",
        "--steps=2",
        f"--out={tmp_path / 'out'}",
        f"--results={tmp_path / 'results'}",
        f"--report={tmp_path / 'report'}",
        "--",
        "--policy.device=cpu",
        "--num_workers=0",
        "--log_freq=1",
    ]
    STUDY["main"](args)
    path = tmp_path / "results" / "BC_full-100-s0.json"
    done = json.loads(path.read_text())
    assert set(done["conditions"]) == {"none", "camera_noise_1"}
    for c in done["conditions"].values():
        assert c["gates_total"] == 3 and 0 <= c["gates_passed"] <= 3 and len(c["trial_gates"]) == 1
    assert done["labelled_frames"] == 1.0  # the 100 % budget records every label
    assert "| none | 0 | training look |" in (tmp_path / "report" / "shift.md").read_text()
    checkpoint = Path(done["checkpoint"]) / "model.safetensors"
    stamp = checkpoint.stat().st_mtime_ns
    capsys.readouterr()
    STUDY["main"](args)
    assert "BC_full-100-s0: summary present, skipped" in capsys.readouterr().out
    assert checkpoint.stat().st_mtime_ns == stamp and json.loads(path.read_text()) == done
    # A changed definition of a finished run is refused, not mixed into the table.
    with pytest.raises(SystemExit, match="is the result of another definition of run BC_full-100-s0"):
        STUDY["main"]([a.replace("--steps=2", "--steps=3") for a in args])
