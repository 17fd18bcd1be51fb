"""Training schedules as ``lerobot-train`` runs, and one resumable run.

``two_stage`` (the paper's and Bonatti's method, the default for the staged types): the
representation run (``--policy.train_stage=representation``) trains the VAE / regressor losses; the
control run starts from its checkpoint (``--policy.path``) with ``--policy.train_stage=control``: the
encoder and decoders are frozen and only the behaviour-cloning head trains on the expert's actions.
``joint`` trains every loss in one run. A type without stages (``bc_full``) trains once, end to end.

Each run is the stock ``lerobot-train`` in a subprocess, in its own output folder, and resumable
(:func:`train_run`): a finished run is skipped, an interrupted one resumes from its last checkpoint
with ``--resume=true``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from fishbot.checks import UsageError

LAST = Path("checkpoints") / "last"
"""A run's last checkpoint, relative to its output folder."""


def last_checkpoint(out: Path) -> Path:
    """The ``pretrained_model`` folder of the last checkpoint of the run in ``out``."""
    return out / LAST / "pretrained_model"


def is_staged(policy_type: str) -> bool:
    """Whether ``policy_type`` trains in stages (its config takes ``train_stage``).

    Args:
        policy_type: a registered ``--policy.type``.

    Returns:
        True for the two-stage types.
    """
    from lerobot.configs import PreTrainedConfig

    import fishbot.policies  # noqa: F401  (registers fishbot's types)

    config_cls = PreTrainedConfig.get_choice_class(policy_type)
    return any(f.name == "train_stage" and f.init for f in dataclasses.fields(config_cls))


def split_passthrough(argv: list[str]) -> tuple[list[str], list[str]]:
    """``argv`` split at its first ``--``: the command's own arguments, and those for ``lerobot-train``.

    Args:
        argv: command-line arguments.

    Returns:
        The arguments before ``--`` and those after it (empty without ``--``).
    """
    if "--" not in argv:
        return argv, []
    i = argv.index("--")
    return argv[:i], argv[i + 1 :]


def dataset_args(repo_id: str, root: Path, batch_size: int, save_freq: int, extra: list[str]) -> list[str]:
    """The ``lerobot-train`` arguments every run of a dataset shares (offline, PyAV, no Hub push).

    Args:
        repo_id: the dataset's repo id.
        root: its root.
        batch_size: the batch size.
        save_freq: the checkpoint interval.
        extra: the pass-through arguments (after ``--``).

    Returns:
        The arguments.
    """
    return [
        f"--dataset.repo_id={repo_id}",
        f"--dataset.root={root}",
        "--dataset.video_backend=pyav",
        "--policy.push_to_hub=false",
        f"--batch_size={batch_size}",
        f"--save_freq={save_freq}",
        *extra,
    ]


@dataclass
class Stage:
    """One planned ``lerobot-train`` run."""

    name: str
    """What it is (``representation``, ``control``, ``joint``, ``train``, ``finetune``, ``round-1``)."""
    out: Path
    """Its output folder."""
    steps: int
    """Its step budget."""
    args: list[str] = field(default_factory=list)
    """Its arguments, without ``--steps`` and ``--output_dir``."""

    @property
    def checkpoint(self) -> Path:
        """The checkpoint it leaves (its last one)."""
        return last_checkpoint(self.out)

    def fresh_argv(self) -> list[str]:
        """``lerobot-train``'s arguments for a new run."""
        return [*self.args, f"--steps={self.steps}", f"--output_dir={self.out}"]

    def resume_argv(self) -> list[str]:
        """``lerobot-train``'s arguments to resume the run from its last checkpoint."""
        config = self.checkpoint / "train_config.json"
        return [f"--config_path={config}", "--resume=true", f"--steps={self.steps}"]


def trained_steps(out: Path) -> int | None:
    """The step of the last checkpoint of the run in ``out`` (None without a complete one)."""
    state = out / LAST / "training_state" / "training_step.json"
    if not (state.is_file() and (last_checkpoint(out) / "train_config.json").is_file()):
        return None
    return int(json.loads(state.read_text()).get("step", -1))


def finished(out: Path, steps: int) -> bool:
    """Whether the ``lerobot-train`` run in ``out`` saved its final step.

    Args:
        out: its output folder.
        steps: its step budget.

    Returns:
        True when ``checkpoints/last`` is the final step.
    """
    return trained_steps(out) == steps


def _killed_before_first_save(out: Path) -> bool:
    """Whether ``out`` holds nothing but a run's unfinished first checkpoint (or nothing at all)."""
    children = list(out.iterdir())
    if not children:
        return True
    if [c.name for c in children] != ["checkpoints"] or not children[0].is_dir():
        return False
    return not (out / LAST).exists()


def stage_state(stage: Stage) -> str:
    """What :func:`train_run` will do with ``stage``: ``done``, ``resume`` or ``fresh``.

    Raises:
        UsageError: the folder holds another run (another dataset or policy type), a run already past
            the step budget, or something that is not a run.
    """
    out = stage.out
    if not out.exists():
        return "fresh"
    if not out.is_dir():
        raise UsageError(f"{out} is a file, not a run folder; delete it, or pass another --output_dir")
    step = trained_steps(out)
    if step is None:
        if _killed_before_first_save(out):
            return "fresh"
        raise UsageError(
            f"{out} exists but holds no checkpoint of a run (another folder?): delete it, or pass "
            "another --output_dir"
        )
    saved = json.loads((last_checkpoint(out) / "train_config.json").read_text())
    wanted = dict(a.removeprefix("--").split("=", 1) for a in stage.args if a.startswith("--") and "=" in a)
    had = {
        "dataset.root": (saved.get("dataset") or {}).get("root"),
        "dataset.repo_id": (saved.get("dataset") or {}).get("repo_id"),
        "policy.type": (saved.get("policy") or {}).get("type"),
    }
    for key, value in had.items():
        want = wanted.get(key)
        if want is None or value is None:
            continue
        same = Path(want).resolve() == Path(value).resolve() if key == "dataset.root" else want == value
        if not same:
            raise UsageError(
                f"{out} holds a run with {key}={value}, not {want}: delete it, or pass another --output_dir"
            )
    if step == stage.steps:
        return "done"
    if step > stage.steps:
        raise UsageError(
            f"{out} already trained {step} steps, more than the {stage.steps} asked for; use its "
            f"checkpoints/{stage.steps:06d} or pass another --output_dir"
        )
    return "resume"


def lerobot_train(args: list[str]) -> None:
    """Run the stock ``lerobot-train`` next to this interpreter (offline unless HF_HUB_OFFLINE says not).

    Args:
        args: its command-line arguments.

    Raises:
        subprocess.CalledProcessError: it failed.
    """
    exe = str(Path(sys.executable).with_name("lerobot-train"))
    print("+ lerobot-train " + " ".join(args), flush=True)
    t0 = time.perf_counter()
    subprocess.run(
        [exe, *args], check=True, env={**os.environ, "HF_HUB_OFFLINE": os.environ.get("HF_HUB_OFFLINE", "1")}
    )
    print(f"= lerobot-train finished in {time.perf_counter() - t0:.0f} s wall time", flush=True)


def train_run(stage: Stage) -> Path:
    """One resumable ``lerobot-train`` run: fresh, resumed from its last checkpoint, or skipped if done.

    Args:
        stage: the run.

    Returns:
        Its final checkpoint.
    """
    state = stage_state(stage)
    if state == "done":
        print(f"= {stage.out} already trained {stage.steps} steps", flush=True)
    elif state == "resume":
        print(f"= {stage.out}: resuming from step {trained_steps(stage.out)}", flush=True)
        lerobot_train(stage.resume_argv())
    else:
        if stage.out.exists():  # a run killed before its first checkpoint was complete: start it again
            print(f"= {stage.out} holds no complete checkpoint: starting it again", flush=True)
            shutil.rmtree(stage.out)
        lerobot_train(stage.fresh_argv())
    return stage.checkpoint


def plan_schedule(
    policy_type: str,
    schedule: str | None,
    out: Path,
    common: list[str],
    *,
    steps: int,
    representation_steps: int,
    control_steps: int,
    start: Path | None = None,
) -> list[Stage]:
    """The ``lerobot-train`` runs of a schedule, in order (each later one starts from the one before).

    Args:
        policy_type: the policy type.
        schedule: ``two_stage``, ``joint``, or None (``two_stage`` for a new staged policy, one run
            otherwise).
        out: the run folder.
        common: the arguments every run shares (:func:`dataset_args`).
        steps: the steps of a single run.
        representation_steps: the steps of the representation run.
        control_steps: the steps of the control run.
        start: a checkpoint to fine-tune (``--policy.path``) instead of a new policy.

    Returns:
        The runs.
    """
    init = [f"--policy.path={start}"] if start is not None else [f"--policy.type={policy_type}"]
    staged = is_staged(policy_type)
    if schedule is None:
        schedule = "two_stage" if staged and start is None else "single"
    if not staged or schedule == "single":
        name = "finetune" if start is not None else "train"
        return [Stage(name, out, steps, [*init, *common])]
    if schedule == "joint":
        return [Stage("joint", out, steps, [*init, "--policy.train_stage=joint", *common])]
    representation = Stage(
        "representation",
        out / "representation",
        representation_steps,
        [*init, "--policy.train_stage=representation", *common],
    )
    control = Stage(
        "control",
        out / "control",
        control_steps,
        [f"--policy.path={representation.checkpoint}", "--policy.train_stage=control", *common],
    )
    return [representation, control]
