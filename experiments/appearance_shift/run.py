"""Appearance-shift study: the paper's strategies trained on one narrow look, flown in shifted ones.

    python experiments/appearance_shift/run.py

Every strategy (BC_unc, BC_con, BC_reg, BC_img, BC_full) trains jointly on the same narrow-appearance
recording (``fishbot_shift_train``: default water, fog and light, red gates) for the same steps and
batch, with several training seeds; BC_unc and BC_reg also train with 10 % and 1 % of the scenes
labelled (the same recording made with ``--unlabelled_fraction=0.9`` and ``0.99``). Each checkpoint
flies the ``shift`` suite once (``fishbot-benchmark``). The stages:

1. ``record``: the recordings a run needs, each made once (a partial one resumes);
2. one ``run`` per (strategy, label budget, seed): train (``fishbot.training``, resumes), benchmark
   (resumes), and write its summary to ``--results/<run>.json``. A run whose summary is there with the
   same definition is not redone, so the summaries (small, committed) carry the study across machines
   and sessions; checkpoints and datasets stay under ``outputs/``;
3. ``report``: the table (``shift.md``), the plots (``shift.png``, ``budget.png``) and the verdicts, from
   the summaries alone (``--report_only`` runs just this stage).

Runs go in this order: seed 0 of every strategy, then the other seeds, then the label budgets (seed 0
of each budget first), so that a stopped study has reported the most useful runs first. Extra arguments
after ``--`` go to every ``lerobot-train`` call.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import yaml

from fishbot.benchmark.report import wilson_interval
from fishbot.benchmark.suites import Condition, get_suite
from fishbot.recipes import recipe_path
from fishbot.sim.scene import SceneConfig
from fishbot.training import TrainConfig, split_passthrough, train
from fishbot.training.configuration import DatasetArgs, PolicyArgs

HERE = Path(__file__).resolve().parent
STRATEGIES: dict[str, tuple[str, list[str]]] = {
    "BC_unc": ("cmvae", []),
    "BC_con": ("cmvae", ["--policy.constrained=true"]),
    "BC_reg": ("bc_reg", []),
    "BC_img": ("bc_img", []),
    "BC_full": ("bc_full", []),
}
"""The paper's strategy → its ``--policy.type`` and options."""
BUDGETS: dict[int, float] = {100: 0.0, 10: 0.9, 1: 0.99}
"""Nominal labelled share of the scenes (%) → the recorder's ``--unlabelled_fraction``."""
BUDGET_STRATEGIES = ("BC_unc", "BC_reg")
"""The strategies trained at every label budget (the others need all labels or none)."""
REFERENCE = "BC_full"
"""The label-free reference of the verdicts."""


@dataclass(frozen=True)
class Run:
    """One training run and its benchmark."""

    strategy: str
    labelled: int
    seed: int

    @property
    def name(self) -> str:
        """Folder and file name, e.g. ``BC_unc-100-s0``."""
        return f"{self.strategy}-{self.labelled}-s{self.seed}"


def plan_runs(strategies: list[str], budgets: list[int], seeds: list[int]) -> list[Run]:
    """Every run, most useful first: seed 0 of each strategy, the other seeds, then the label budgets.

    Within the budgets, seed 0 of every budget comes before the other seeds, so that a stopped study
    has a row for each budget.
    """
    full = [Run(s, 100, seed) for seed in seeds for s in strategies]
    low = [
        Run(s, b, seed)
        for seed in seeds
        for b in budgets
        if b != 100
        for s in strategies
        if s in BUDGET_STRATEGIES
    ]
    return full + low


def dataset_root(out: Path, recipe: str, labelled: int) -> Path:
    """The recording of ``recipe`` at a label budget."""
    return out / "datasets" / f"{Path(recipe).stem}_{labelled}"


def record(out: Path, recipe: str, labelled: int, extra: list[str]) -> Path:
    """Make (or finish) the recording of ``recipe`` with ``labelled`` % of its scenes labelled."""
    root = dataset_root(out, recipe, labelled)
    if root.is_dir():  # the recorder renames a recording into place only once it is whole
        return root
    parts = root.with_name(root.name + ".parts")
    cmd = [str(Path(sys.executable).with_name("fishbot-record")), f"--recipe={recipe}", f"--root={root}"]
    cmd += [f"--repo_id=fishbot/{root.name}", f"--unlabelled_fraction={BUDGETS[labelled]}", *extra]
    if parts.exists():
        cmd.append("--resume=true")
    print("+ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})
    return root


def definition(run: Run, a: argparse.Namespace, extra: list[str]) -> dict[str, Any]:
    """Everything that makes a run's result what it is; its hash names the summary's definition."""
    recipe = yaml.safe_load(Path(recipe_path(a.recipe)).read_text())  # its values: comments change nothing
    suite = get_suite(a.suite)
    return {
        **asdict(run),
        "policy": STRATEGIES[run.strategy],
        "steps": a.steps,
        "batch_size": a.batch_size,
        "recipe": recipe,
        "record_extra": a.record_extra,
        "unlabelled_fraction": BUDGETS[run.labelled],
        "suite": json.loads(json.dumps([asdict(c) for c in suite.conditions])),
        "train_extra": extra,
    }


def fingerprint(d: dict[str, Any]) -> str:
    """sha256 of a definition."""
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()


def load_summary(path: Path, expected: str) -> dict[str, Any] | None:
    """The run's summary if it is there and of this definition; a summary of another one is refused."""
    if not path.is_file():
        return None
    summary = json.loads(path.read_text())
    if summary.get("fingerprint") != expected:
        raise SystemExit(
            f"{path} is the result of another definition of run {path.stem} (recipe, steps, suite or "
            "options changed); delete it to redo the run with this one, or restore the old options"
        )
    return summary


def labelled_share(root: Path) -> float:
    """Share of the recording's frames that carry a gate label."""
    info = json.loads((root / "meta" / "fishbot.json").read_text())
    frames = [(int(e["frames"]), bool(e["labelled"])) for e in info["episodes"]]
    return sum(n for n, lab in frames if lab) / sum(n for n, _ in frames)


def do_run(run: Run, a: argparse.Namespace, out: Path, extra: list[str]) -> dict[str, Any]:
    """Train, benchmark and summarise one run (each step resumes); returns its summary."""
    d = definition(run, a, extra)
    path = Path(a.results) / f"{run.name}.json"
    done = load_summary(path, fingerprint(d))
    if done is not None:
        print(f"{run.name}: summary present, skipped", flush=True)
        return done
    t0 = time.perf_counter()
    root = record(out, a.recipe, run.labelled, a.record_extra)
    t1 = time.perf_counter()
    policy_type, options = STRATEGIES[run.strategy]
    train_dir = out / "train" / run.name
    config = TrainConfig(
        policy=PolicyArgs(type=policy_type),
        dataset=DatasetArgs(root=str(root)),
        schedule="joint",
        steps=a.steps,
        save_freq=a.steps,
        batch_size=a.batch_size,
        output_dir=str(train_dir),
    )
    checkpoint = train(config, [*options, f"--seed={run.seed}", *extra])
    t2 = time.perf_counter()
    bench_dir = out / "bench" / run.name
    bench = [str(Path(sys.executable).with_name("fishbot-benchmark")), f"--suite={a.suite}"]
    bench += [f"--policy.path={checkpoint}", f"--labels=[{run.name}]", "--video=false", "--time_env=false"]
    bench += [f"--output_dir={bench_dir}"]
    print("+ " + " ".join(bench), flush=True)
    subprocess.run(bench, check=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})
    t3 = time.perf_counter()
    results = json.loads((bench_dir / "results.json").read_text())
    conditions = {}
    for name in results["summary"][run.name]["conditions"]:
        trials = [t for t in results["trials"] if t["condition"] == name]
        conditions[name] = {
            "gates_passed": sum(f["gates_passed"] for t in trials for f in t["fish"]),
            "gates_total": sum(f["n_gates"] for t in trials for f in t["fish"]),
            "trial_gates": [sum(f["gates_passed"] for f in t["fish"]) for t in trials],
        }
    summary = {
        "run": asdict(run),
        "fingerprint": fingerprint(d),
        "labelled_frames": round(labelled_share(root), 4),
        "checkpoint": str(checkpoint),
        "wall_s": {"record": round(t1 - t0, 1), "train": round(t2 - t1, 1), "benchmark": round(t3 - t2, 1)},
        "conditions": conditions,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)
    print(f"{run.name}: {summary['wall_s']}", flush=True)
    return summary


# --- report ---------------------------------------------------------------------------------------
def family_steps(conditions: list[str]) -> dict[str, list[str]]:
    """Shift family → its conditions in step order; ``none`` (step 0) opens every family."""
    fams: dict[str, list[str]] = {}
    for c in conditions:
        if c != "none":
            fams.setdefault(c.rsplit("_", 1)[0], []).append(c)
    return {f: ["none", *sorted(cs, key=lambda c: int(c.rsplit("_", 1)[1]))] for f, cs in fams.items()}


def look_text(look: dict[str, Any] | None) -> str:
    """A condition's look in a table cell: ``fog_end 7``, ``water_rgb 0.05/0.21/0.38``."""

    def value(v: Any) -> str:
        return "/".join(f"{x:g}" for x in v) if isinstance(v, list | tuple) else f"{v:g}"

    return ", ".join(f"{k} {value(v)}" for k, v in look.items()) if look else "training look"


def shift_ticks(conditions: tuple[Condition, ...], fams: dict[str, list[str]]) -> dict[str, list[str]]:
    """Per family, the shifted value at each step where it is one number (step 0: the scene's default)."""
    look = {c.name: c.look or {} for c in conditions}
    out = {}
    for fam, conds in fams.items():
        (field,) = look[conds[1]]
        default = getattr(SceneConfig(), field)
        values = [0.55 if default is None else default, *(look[c][field] for c in conds[1:])]  # sun 0.55
        if all(isinstance(v, int | float) for v in values):
            out[fam] = [f"{v:g}" for v in values]
    return out


def cell(summaries: list[dict[str, Any]], condition: str) -> dict[str, Any]:
    """Mean over seeds of the gate rate, its seed-to-seed spread and the pooled trials' Wilson interval."""
    rates = [
        s["conditions"][condition]["gates_passed"] / s["conditions"][condition]["gates_total"]
        for s in summaries
    ]
    passed = sum(s["conditions"][condition]["gates_passed"] for s in summaries)
    total = sum(s["conditions"][condition]["gates_total"] for s in summaries)
    lo, hi = wilson_interval(passed, total)
    mean = sum(rates) / len(rates)
    return {
        "mean": mean,
        "spread": max(rates) - min(rates),
        "seed_range": (min(rates), max(rates)),
        "ci95": (lo, hi),
        "seeds": len(rates),
        "passed": passed,
        "total": total,
    }


def group(summaries: list[dict[str, Any]]) -> dict[tuple[str, int], list[dict[str, Any]]]:
    """Summaries by (strategy, labelled %), seeds in order."""
    out: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for s in sorted(summaries, key=lambda s: s["run"]["seed"]):
        out.setdefault((s["run"]["strategy"], s["run"]["labelled"]), []).append(s)
    return out


def fmt(c: dict[str, Any]) -> str:
    """``mean % (spread; interval)`` of a cell."""
    lo, hi = c["ci95"]
    return f"{100 * c['mean']:.0f} (±{100 * c['spread'] / 2:.0f}; {100 * lo:.0f}–{100 * hi:.0f})"


def beats(a: dict[str, Any], b: dict[str, Any], spread_a: float, spread_b: float) -> bool:
    """``a`` above ``b`` by more than both zero-shift seed spreads, with the intervals apart."""
    return a["mean"] - b["mean"] > max(spread_a, spread_b) and a["ci95"][0] > b["ci95"][1]


def apart_from(
    row: dict[str, dict[str, Any]], ref: dict[str, dict[str, Any]], fams: dict[str, list[str]]
) -> tuple[list[str], list[str]]:
    """The conditions where ``row`` is above ``ref``, and those where it is below, by :func:`beats`."""
    spread_a, spread_b = row["none"]["spread"], ref["none"]["spread"]
    conds = list(dict.fromkeys(c for f in fams.values() for c in f))
    above = [c for c in conds if beats(row[c], ref[c], spread_a, spread_b)]
    below = [c for c in conds if beats(ref[c], row[c], spread_b, spread_a)]
    return above, below


def seed_ranges(c: str, a: dict[str, dict[str, Any]], b: dict[str, dict[str, Any]]) -> str:
    """Both rows' seed ranges at ``c``, and whether every seed of one is past every seed of the other.

    The zero-shift spread is 0 where every seed saturates, and says little of the spread under a shift.
    """
    (a_lo, a_hi), (b_lo, b_hi) = a[c]["seed_range"], b[c]["seed_range"]
    apart = "apart" if a_lo > b_hi or b_lo > a_hi else "overlap"
    return f"{c} (seeds {100 * a_lo:.0f}–{100 * a_hi:.0f} vs {100 * b_lo:.0f}–{100 * b_hi:.0f}: {apart})"


def verdicts(
    cells: dict[tuple[str, int], dict[str, dict[str, Any]]], fams: dict[str, list[str]]
) -> list[str]:
    """Where each strategy beats the reference, or falls below it, by more than the spread and intervals."""
    ref = (REFERENCE, 100)
    if ref not in cells:
        return [f"No {REFERENCE} run yet: no verdict."]
    lines = []
    for key, row in cells.items():
        if key == ref:
            continue
        name = key[0] if key[1] == 100 else f"{key[0]} at {key[1]} % labels"
        spread_a, spread_b = row["none"]["spread"], cells[ref]["none"]["spread"]
        above, below = apart_from(row, cells[ref], fams)
        up = ", ".join(seed_ranges(c, row, cells[ref]) for c in above) or "no condition"
        down = ", ".join(seed_ranges(c, row, cells[ref]) for c in below) or "no condition"
        lines.append(
            f"- **{name}** vs {REFERENCE}: above it on {up}; below it on {down}. Zero-shift seed "
            f"spreads {100 * spread_a:.0f} and {100 * spread_b:.0f} points, {row['none']['seeds']} and "
            f"{cells[ref]['none']['seeds']} seeds."
        )
    return lines


def budget_verdicts(
    cells: dict[tuple[str, int], dict[str, dict[str, Any]]], fams: dict[str, list[str]]
) -> list[str]:
    """Per labelled strategy, the label budget at which it first falls below the reference."""
    ref = (REFERENCE, 100)
    n_conds = len({c for f in fams.values() for c in f})
    lines = []
    for strategy in BUDGET_STRATEGIES:
        budgets = [b for b in BUDGETS if (strategy, b) in cells]  # 100, 10, 1: fewer labels each step
        if ref not in cells or not budgets:
            continue
        counts, first = [], None
        for b in budgets:
            row = cells[(strategy, b)]
            _, below = apart_from(row, cells[ref], fams)
            counts.append(f"{len(below)} at {b} %")
            if first is None and "none" in below:
                first = (b, row["none"]["mean"], cells[ref]["none"]["mean"])
        where = (
            f"first at {first[0]} % labels ({100 * first[1]:.0f} % against {100 * first[2]:.0f} %)"
            if first
            else f"at none of the budgets measured ({', '.join(f'{b} %' for b in budgets)})"
        )
        lines.append(
            f"- **{strategy}** falls below {REFERENCE} at zero shift {where}; conditions (of "
            f"{n_conds}) where it is below {REFERENCE}: {', '.join(counts)}."
        )
    return lines


def plot(
    cells: dict[tuple[str, int], dict[str, dict[str, Any]]],
    fams: dict[str, list[str]],
    keys: list,
    path: Path,
    ticks: dict[str, list[str]] | None = None,
) -> None:
    """Gate rate against shift step, one panel per family, one line per strategy (bars: seed spread)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = 4
    rows = (len(fams) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), sharey=True, squeeze=False)
    for ax, (fam, conds) in zip(axes.flat, fams.items(), strict=False):
        for i, key in enumerate(keys):
            c = [cells[key][name] for name in conds]
            x = [k + (i - len(keys) / 2) * 0.05 for k in range(len(conds))]
            y = [100 * v["mean"] for v in c]
            ax.errorbar(x, y, yerr=[50 * v["spread"] for v in c], marker="o", ms=3, capsize=2,
                        label=key[0] if key[1] == 100 else f"{key[0]} {key[1]} %")  # fmt: skip
            ax.fill_between(
                range(len(conds)),
                [100 * v["ci95"][0] for v in c],
                [100 * v["ci95"][1] for v in c],
                alpha=0.08,
            )
        ax.set_title(fam.replace("_", " "), fontsize=9)
        ax.set_xticks(range(len(conds)), (ticks or {}).get(fam) or [str(k) for k in range(len(conds))])
        ax.set_ylim(0, 102)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(fams) :]:
        ax.axis("off")
    for ax in axes[:, 0]:
        ax.set_ylabel("gates passed (%)")
    for ax in axes[-1]:
        ax.set_xlabel("shift step (value)")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower right", fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(results: Path, out: Path, suite_name: str) -> str:
    """The table, the plots and the verdicts of every summary under ``results``; returns the markdown."""
    summaries = [json.loads(p.read_text()) for p in sorted(results.glob("*.json"))]
    if not summaries:
        return "No run has finished yet."
    conditions = [c.name for c in get_suite(suite_name).conditions]
    fams = family_steps(conditions)
    groups = group(summaries)
    cells = {k: {c: cell(v, c) for c in conditions} for k, v in groups.items()}
    order = [(s, b) for b in BUDGETS for s in STRATEGIES if (s, b) in cells]
    full = [k for k in order if k[1] == 100]
    looks = {c.name: look_text(c.look) for c in get_suite(suite_name).conditions}

    def table(keys: list[tuple[str, int]], header: list[str]) -> list[str]:
        rows = ["| shift | step | look | " + " | ".join(header) + " |", "|---|---:|---|" + "---|" * len(keys)]
        for fam, conds in [("none", ["none"]), *[(f, c[1:]) for f, c in fams.items()]]:
            for c in conds:
                step = 0 if c == "none" else int(c.rsplit("_", 1)[1])
                cells_ = " | ".join(fmt(cells[k][c]) for k in keys)
                rows.append(f"| {fam.replace('_', ' ')} | {step} | {looks[c]} | {cells_} |")
        return rows

    lines = [
        f"Gates passed (%) on the `{suite_name}` suite: the mean over training seeds "
        "(± half the seed-to-seed range; the 95 % Wilson interval of the pooled trials). "
        "Step 0 is the training look.",
        "",
        *table(full, [f"{s} ({len(groups[(s, b)])} seeds)" for s, b in full]),
    ]
    budget = [k for k in order if k[0] in BUDGET_STRATEGIES] + [k for k in full if k[0] == REFERENCE]
    if any(k[1] != 100 for k in budget):
        header = [
            f"{s} {b} % ({100 * groups[(s, b)][0]['labelled_frames']:.1f} %)" if s != REFERENCE else s
            for s, b in budget
        ]
        lines += ["", "Label budget (labelled share of the frames in brackets), same cells:", ""]
        lines += table(budget, header)
    spreads = ", ".join(
        f"{key[0] if key[1] == 100 else f'{key[0]} {key[1]} %'} {100 * cells[key]['none']['spread']:.0f} "
        f"({len(groups[key])} seeds)"
        for key in order
    )
    lines += ["", f"Seed-to-seed range at zero shift (max − min, points): {spreads}.", ""]
    lines += [
        "Verdicts (a difference counts where it exceeds both zero-shift seed ranges and the intervals; "
        "the brackets give both seed ranges at that condition, and whether they are apart):",
        "",
    ]
    lines += verdicts({k: cells[k] for k in order}, fams)
    if any(k[1] != 100 for k in budget):
        lines += ["", "Label budget (a step is ten times fewer labels):", ""]
        lines += budget_verdicts(cells, fams)
    wall = {k: sum(s["wall_s"][k] for s in summaries) / 60 for k in ("record", "train", "benchmark")}
    minutes = ", ".join(f"{k} {v:.0f}" for k, v in wall.items())
    lines += ["", f"Wall time of the {len(summaries)} runs (this machine, min): {minutes}."]
    out.mkdir(parents=True, exist_ok=True)
    ticks = shift_ticks(get_suite(suite_name).conditions, fams)
    plot(cells, fams, full, out / "shift.png", ticks)
    if any(k[1] != 100 for k in budget):
        plot(cells, fams, budget, out / "budget.png", ticks)
    text = "\n".join(lines) + "\n"
    (out / "shift.md").write_text(text)
    return text


def main(argv: list[str] | None = None) -> None:
    """Record, train and benchmark every pending run, then report."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--recipe", default="fishbot_shift_train")
    p.add_argument(
        "--record_extra", nargs="*", default=[], help="extra fishbot-record flags (tests: a tiny plan)"
    )
    p.add_argument("--suite", default="shift")
    p.add_argument("--strategies", nargs="+", default=list(STRATEGIES), choices=list(STRATEGIES))
    p.add_argument("--budgets", type=int, nargs="+", default=list(BUDGETS), choices=list(BUDGETS))
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--batch_size", type=int, default=64)
    p.add_argument("--max_runs", type=int, default=None, help="stop after this many new runs")
    p.add_argument(
        "--out", default="outputs/appearance_shift", help="datasets, checkpoints, benchmark trials"
    )
    p.add_argument("--results", default=str(HERE / "results"), help="one small summary per finished run")
    p.add_argument("--report", default="docs/results/shift-kinematic-appearance", help="table and plots")
    p.add_argument("--report_only", action="store_true")
    argv, extra = split_passthrough(sys.argv[1:] if argv is None else argv)
    a = p.parse_args(argv)
    out = Path(a.out)
    text = None
    if not a.report_only:
        new = 0
        for run in plan_runs(a.strategies, a.budgets, a.seeds):
            if a.max_runs is not None and new >= a.max_runs:
                break
            fresh = not (Path(a.results) / f"{run.name}.json").is_file()
            do_run(run, a, out, extra)
            if fresh:  # every run lands in the report at once
                new += 1
                text = report(Path(a.results), Path(a.report), a.suite)
    print(report(Path(a.results), Path(a.report), a.suite) if text is None else text)


if __name__ == "__main__":
    main()
