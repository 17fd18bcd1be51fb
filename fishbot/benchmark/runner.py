"""Strategies, trials, shards and resuming of ``fishbot-benchmark``.

Every (strategy, condition, trial) is one :class:`TrialKey`; a run enumerates them in a fixed order,
keeps those of its shard (``index % N == i``) and writes one JSON file per finished trial, atomically,
under ``<output_dir>/trials/``. A rerun skips the trials already on disk, so a killed run resumes and
array jobs of a cluster can share one output folder. A policy is loaded once per strategy and driven
through :func:`fishbot.rollout.rollout` by a :class:`~fishbot.rollout.PolicyActor`, exactly as
``lerobot-eval`` drives it; every count comes from the env's ``info``. With ``workers`` > 1 the chunks
run in that many spawned processes at once (:func:`run_trials`); a chunk's result does not depend on
which process runs it.
"""

from __future__ import annotations

import json
import os
import time
from contextlib import ExitStack, closing
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import fishbot.policies  # noqa: F401  (registers the policy types LeRobot loads)
from fishbot import schema, viz
from fishbot.benchmark.suites import Condition, Suite
from fishbot.benchmark.trial import EpisodeRecorder, fish_results
from fishbot.benchmark.twin import EnvBuild, EnvOnlyTwin, TwinProcess, build_env, trial_env
from fishbot.checkpoint_registry import ZooError
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.policies.checkpoint import CheckpointError, checkpoint_fingerprint, checkpoint_kind
from fishbot.policies.strategy import EXPERT, strategy_name
from fishbot.rollout import Actor, Command, ExpertActor, Step, load_policy_actor, rollout

TRAJECTORY_STRIDE = 2
"""Trial files keep every 2nd position of each fish path (plots only need the shape)."""


@dataclass(frozen=True)
class Strategy:
    """Who drives the fish in a benchmark: a checkpoint folder or the privileged expert."""

    name: str
    """Unique label (a table row, a folder)."""
    kind: str
    """Policy kind: ``cmvae``, ``bc_con``, ``bc_reg``, ... or ``expert``."""
    path: str | None
    """The ``pretrained_model`` folder; None for the expert."""
    fingerprint: str
    """sha256 of the checkpoint's config and weights (``expert`` for the expert): a resumed run only
    reuses trials of the same checkpoint."""

    @property
    def needs_pixels(self) -> bool:
        """Whether the actor reads the FPV image."""
        return self.path is not None


def make_strategies(
    paths: list[str], labels: list[str], expert: bool, fpv_width: int, fpv_height: int
) -> list[Strategy]:
    """Check the checkpoints (folder, config, image size) and name one strategy per path, then the expert.

    Args:
        paths: checkpoint folders.
        labels: one label per path, or none (then the paper's name of each kind, numbered if repeated).
        expert: add the privileged expert.
        fpv_width: FPV width the benchmark renders.
        fpv_height: FPV height the benchmark renders.

    Returns:
        The strategies in order.
    """
    if labels and len(labels) != len(paths):
        raise ValueError(
            f"--labels needs one label per --policy.path: {len(labels)} labels, {len(paths)} paths"
        )
    out: list[Strategy] = []
    for i, raw in enumerate(paths):
        path = Path(raw)
        kind, config = checkpoint_kind(path)
        image = config.get("input_features", {}).get(schema.KEY_IMAGE)
        if image is not None and tuple(image["shape"][-2:]) != (fpv_height, fpv_width):
            h, w = image["shape"][-2:]
            raise ValueError(
                f"{path} was trained on {w}x{h} FPV images but the benchmark renders "
                f"{fpv_width}x{fpv_height}; pass --fpv_width={w} --fpv_height={h}"
            )
        name = labels[i] if labels else strategy_name(kind)
        out.append(Strategy(name, kind, str(path), checkpoint_fingerprint(path)))
    if expert:
        out.append(Strategy(strategy_name(EXPERT), EXPERT, None, EXPERT))
    if not labels:  # number repeated kinds: BC_unc, BC_unc#2
        seen: dict[str, int] = {}
        for i, s in enumerate(out):
            seen[s.name] = seen.get(s.name, 0) + 1
            if seen[s.name] > 1:
                out[i] = replace(s, name=f"{s.name}#{seen[s.name]}")
    names = [s.name for s in out]
    if len(set(names)) != len(names):
        raise ValueError(f"strategy labels must be unique, got {names}")
    if not out:
        raise ValueError(
            "nothing to benchmark: pass --policy.path=<checkpoint> (several allowed) or --expert=true"
        )
    return out


@dataclass(frozen=True)
class TrialKey:
    """One trial of a run: a strategy on a condition, trial number ``trial``."""

    strategy: str
    """Strategy name."""
    condition: str
    """Condition name."""
    trial: int
    """Trial number within the condition."""

    def path(self, output_dir: Path) -> Path:
        """Where the finished trial's JSON lives."""
        return output_dir / "trials" / slug(self.strategy) / self.condition / f"trial-{self.trial:03d}.json"


def slug(name: str) -> str:
    """``name`` as a file-name part (strategy folders, plots, videos)."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def trial_keys(suite: Suite, strategies: list[Strategy]) -> list[TrialKey]:
    """Every trial of a run, in its fixed order (strategy, condition, trial).

    Args:
        suite: the suite.
        strategies: the strategies.

    Returns:
        The trials.
    """
    return [
        TrialKey(s.name, c.name, k) for s in strategies for c in suite.conditions for k in range(c.trials)
    ]


@dataclass(frozen=True)
class Chunk:
    """Trials of one strategy and condition that run together, their schools stepped in lockstep."""

    strategy: str
    """Strategy name."""
    condition: str
    """Condition name."""
    trials: tuple[int, ...]
    """Trial numbers."""

    def members(self) -> list[TrialKey]:
        """The chunk's trials."""
        return [TrialKey(self.strategy, self.condition, k) for k in self.trials]


def trial_chunks(
    suite: Suite, strategies: list[Strategy], batch_trials: int, shard: tuple[int, int] = (0, 1)
) -> list[Chunk]:
    """The run's chunks in their fixed order, this shard's share only.

    A checkpoint's trials run ``batch_trials`` at a time (one policy call per step for all their
    fish); the expert's run one at a time. The chunks do not depend on the shard, so a trial's
    result is the same whichever shard runs it.

    Args:
        suite: the suite.
        strategies: the strategies.
        batch_trials: trials per chunk for a checkpoint (>= 1).
        shard: ``(i, N)``: keep every N-th chunk starting at i.

    Returns:
        The chunks of this shard.
    """
    chunks = []
    for s in strategies:
        size = batch_trials if s.needs_pixels else 1
        for c in suite.conditions:
            for first in range(0, c.trials, size):
                chunks.append(Chunk(s.name, c.name, tuple(range(first, min(first + size, c.trials)))))
    i, n = shard
    return chunks[i::n]


def _atomic_write(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)


def trial_scene(condition: Condition, motion_mode: str) -> dict[str, Any]:
    """What a trial file must have been run on: the condition's definition and the motion mode."""
    spec = asdict(condition)
    if spec["look"] is None:
        # A condition in the default look reads as before looks existed, so its old trial files stay valid.
        del spec["look"]
    return {"condition_spec": json.loads(json.dumps(spec)), "motion_mode": motion_mode}


def load_trial(path: Path, strategy: Strategy, scene: dict[str, Any]) -> dict[str, Any] | None:
    """A finished trial file of ``strategy`` on ``scene``, or None when there is none.

    Args:
        path: the trial file.
        strategy: the strategy it must belong to.
        scene: :func:`trial_scene` of the trial it must be (a changed suite or mode is refused).

    Returns:
        The trial's record.
    """
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
    except json.JSONDecodeError:
        return None  # a torn file from a killed run on a filesystem without atomic rename: redo it
    if record.get("fingerprint") != strategy.fingerprint:
        raise ValueError(
            f"{path} holds a trial of another checkpoint than {strategy.path or strategy.name}; "
            "use a new --output_dir (or delete that folder) to benchmark a different checkpoint"
        )
    if {k: record.get(k) for k in scene} != scene:
        raise ValueError(
            f"{path} holds a trial of another suite definition or motion mode than this run's; "
            "use a new --output_dir (or delete that folder) after changing either"
        )
    return record


class TrialRunner:
    """Builds each trial's env, drives it with the strategy's actor and writes the trial's record.

    Args:
        motion_mode: ``kinematic`` or ``dynamic``.
        fpv_width: FPV width (pixels).
        fpv_height: FPV height (pixels).
        device: inference device of the checkpoints (None: their config's).
        time_env: time trial 0 of each condition against an env-only copy stepped beside it.
        twin_process: step that copy in a process of its own, on another core (else in line).
    """

    def __init__(
        self,
        *,
        motion_mode: str,
        fpv_width: int,
        fpv_height: int,
        device: str | None,
        time_env: bool = True,
        twin_process: bool = False,
    ):
        self.motion_mode = motion_mode
        self.fpv_width = fpv_width
        self.fpv_height = fpv_height
        self.device = device
        self.time_env = time_env
        self.twin_process = twin_process

    def build(self, *, pixels: bool, gate_pose: bool = False) -> EnvBuild:
        """How this runner builds a trial's env (see :class:`~fishbot.benchmark.twin.EnvBuild`)."""
        return EnvBuild(self.motion_mode, self.fpv_width, self.fpv_height, pixels, gate_pose)

    def env(
        self, condition: Condition, trial: int, *, pixels: bool, gate_pose: bool = False
    ) -> FishSchoolVectorEnv:
        """The env of one trial.

        Args:
            condition: the condition.
            trial: the trial number.
            pixels: render the FPV images (vision policies, videos).
            gate_pose: also observe the gate-pose label (diagnostics; no policy reads it).

        Returns:
            The school env.
        """
        return trial_env(condition, trial, self.build(pixels=pixels, gate_pose=gate_pose))

    def actor(self, strategy: Strategy, env: FishSchoolVectorEnv) -> Actor:
        """The strategy's actor for ``env`` (a checkpoint is loaded once and reused).

        Args:
            strategy: the strategy.
            env: the trial's env (the expert is built for its track).

        Returns:
            The actor.
        """
        actor = self.load(strategy)
        return ExpertActor.for_env(env) if actor is None else actor

    def load(self, strategy: Strategy) -> Actor | None:
        """Load a checkpoint strategy's actor once (None for the expert, which is built per track).

        Args:
            strategy: the strategy.

        Returns:
            The actor.
        """
        if strategy.path is None:
            return None
        try:
            return load_policy_actor(
                strategy.path, fpv_width=self.fpv_width, fpv_height=self.fpv_height, device=self.device
            )
        except (CheckpointError, ZooError):
            raise  # a refused checkpoint: already one sentence
        except Exception as e:  # any failure to load is the checkpoint's: say which and why
            raise ValueError(f"{strategy.path} does not load as a LeRobot policy: {e}") from e

    def run(
        self,
        strategy: Strategy,
        condition: Condition,
        trials: tuple[int, ...],
        *,
        max_steps: int | None = None,
    ) -> list[dict[str, Any]]:
        """Run the trials of one chunk together and return one record per trial.

        Args:
            strategy: who drives.
            condition: the scene family.
            trials: the trial numbers (their schools step in lockstep).
            max_steps: stop after this many steps (speed measurements; a benchmark runs every step).

        Returns:
            The records (per-fish results, paths, the actions of trial 0, timing on trial 0's chunk).
        """
        build = self.build(pixels=strategy.needs_pixels)
        env, schools, seeds = build_env(condition, trials, build)
        with ExitStack() as open_envs:
            open_envs.enter_context(closing(env))
            actor = self.actor(strategy, schools[0])
            limit = max(int(s._max_episode_steps) for s in schools)
            if max_steps is not None:
                limit = min(limit, max_steps)
            rec = EpisodeRecorder(env, limit, "overview", None)  # type: ignore[arg-type]
            twin: EnvOnlyTwin | TwinProcess | None = None
            if self.time_env and trials[0] == 0:
                if self.twin_process:
                    twin = TwinProcess(condition, trials, build, actor.reset_options)
                    open_envs.callback(twin.kill)
                else:
                    twin_env, _, _ = build_env(condition, trials, build)
                    twin = EnvOnlyTwin(
                        open_envs.enter_context(closing(twin_env)), seeds[0], actor.reset_options
                    )

            def on_reset(obs: dict[str, Any], info: dict[str, Any]) -> None:
                rec.on_reset(obs, info)
                if twin is not None:
                    twin.on_reset(obs, info)

            def on_step(step: Step) -> None:
                rec.on_step(step)
                if twin is not None:
                    twin.step(step.command.action)

            t0 = time.perf_counter()
            episode = rollout(env, actor, seed=seeds[0], max_steps=limit, on_reset=on_reset, on_step=on_step)
            wall = time.perf_counter() - t0
            fish = fish_results(episode, schools[0].school.control_dt)
            timing = None
            if twin is not None:
                env_seconds = twin.finish()
                # in line, the copy's steps ran inside the loop; in a process, beside it
                policy_wall = wall - env_seconds if twin.in_line else wall
                timing = {
                    "steps": len(episode),
                    "fish": env.num_envs,
                    "policy_steps_per_s": round(len(episode) / policy_wall, 1),
                    "env_only_steps_per_s": round(len(episode) / env_seconds, 1),
                    "ratio": round(env_seconds / policy_wall, 3),
                }
        records = []
        offsets = np.cumsum([0, *(s.num_envs for s in schools)])
        for j, (k, school) in enumerate(zip(trials, schools, strict=True)):
            rows = range(int(offsets[j]), int(offsets[j + 1]))
            steps = int(max(episode.done_step[i] for i in rows))
            records.append(
                {
                    "strategy": strategy.name,
                    "kind": strategy.kind,
                    "path": strategy.path,
                    "fingerprint": strategy.fingerprint,
                    "condition": condition.name,
                    "trial": k,
                    "seed": seeds[j],
                    "task": school.school.track.spec.name,
                    **trial_scene(condition, self.motion_mode),
                    "n_fish": school.num_envs,
                    "batch_trials": len(trials),
                    "steps": steps,
                    "control_dt": school.school.control_dt,
                    "fish": [asdict(fish[i]) for i in rows],
                    "timing": timing if j == 0 else None,
                    "trajectories": [
                        np.round(rec.trajectory(i)[::TRAJECTORY_STRIDE], 3).tolist() for i in rows
                    ],
                    "actions": episode.actions[:steps, rows.start : rows.stop] if k == 0 else None,
                }
            )
        return records

    def video(self, record: dict[str, Any], actions: np.ndarray, condition: Condition, path: Path) -> Path:
        """Replay a finished trial's actions (the env is deterministic) into its map + FPV video.

        Args:
            record: the trial's record.
            actions: (T, N, 4) the actions it applied.
            condition: its condition.
            path: the mp4 to write.

        Returns:
            The path written.
        """
        with (
            closing(self.env(condition, record["trial"], pixels=True)) as env,
            viz.VideoWriter(path, float(env.metadata["render_fps"])) as writer,
        ):
            rec = EpisodeRecorder(env, len(actions), "map", writer)
            rollout(
                env,
                ReplayActor(actions),
                seed=record["seed"],
                max_steps=len(actions),
                on_reset=rec.on_reset,
                on_step=rec.on_step,
            )
        return path


class ReplayActor:
    """Applies recorded actions, step by step: the videos of finished trials.

    Args:
        actions: (T, N, 4) the actions.
        reset_options: the reset options of the run it replays.
    """

    name = "replay"

    def __init__(self, actions: np.ndarray, reset_options: dict[str, Any] | None = None):
        self.actions = np.asarray(actions, dtype=np.float32)
        self.reset_options = reset_options
        self._t = 0

    def reset(self, env: gym.vector.VectorEnv) -> None:
        """Start from the first action.

        Args:
            env: unused.
        """
        self._t = 0

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> Command:
        """The next recorded action.

        Args:
            obs: unused.
            info: unused.

        Returns:
            The action (no label).
        """
        action = self.actions[min(self._t, len(self.actions) - 1)]
        self._t += 1
        return Command(action, None)


def actions_path(key: TrialKey, output_dir: Path) -> Path:
    """Where trial 0's applied actions are kept (for its video)."""
    return key.path(output_dir).with_suffix(".actions.npy")


def chunk_pending(chunk: Chunk, output_dir: Path, strategy: Strategy, scene: dict[str, Any]) -> bool:
    """Whether any trial of ``chunk`` has no file yet (a resumed run reruns the whole chunk)."""
    return any(load_trial(key.path(output_dir), strategy, scene) is None for key in chunk.members())


def parse_workers(workers: int | None) -> int:
    """The ``--workers`` value checked: None means every core this process may use.

    Args:
        workers: processes that run chunks at once (>= 1), or None.

    Returns:
        The worker count.
    """
    if workers is None:
        return max(
            1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
        )
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(
            f"--workers must be a whole number >= 1 (processes running trials at once), got {workers!r}"
        )
    return workers


_WORKER_RUNNER: TrialRunner | None = None
"""A worker process's runner (its checkpoints are loaded once, on the first chunk that needs them)."""


def _init_worker(runner: TrialRunner, torch_threads: int) -> None:
    """Set up a worker process: torch's thread count and a copy of the parent's runner."""
    import torch

    global _WORKER_RUNNER
    torch.set_num_threads(torch_threads)
    _WORKER_RUNNER = runner


def _run_chunk(strategy: Strategy, condition: Condition, trials: tuple[int, ...]) -> list[dict[str, Any]]:
    """Run one chunk in a worker process (see :func:`run_trials`)."""
    assert _WORKER_RUNNER is not None, "_run_chunk outside a worker"
    return _WORKER_RUNNER.run(strategy, condition, trials)


def run_trials(
    suite: Suite,
    strategies: list[Strategy],
    output_dir: Path,
    runner: TrialRunner,
    shard: tuple[int, int] = (0, 1),
    batch_trials: int = 10,
    progress: bool = True,
    workers: int = 1,
    torch_threads: int = 1,
) -> int:
    """Run this shard's unfinished chunks, writing one file per trial; returns how many trials ran.

    With ``workers`` > 1 the chunks run in that many processes at once (spawned; each loads the
    checkpoints once and runs torch with ``torch_threads``), and this process writes their trial
    files as they finish. A chunk is the same whichever process runs it, so the files, and the
    report built from them, are those of a one-worker run.

    Args:
        suite: the suite.
        strategies: the strategies.
        output_dir: the run's folder.
        runner: the trial runner (its settings are copied into the workers).
        shard: ``(i, N)``.
        batch_trials: trials per chunk for a checkpoint.
        progress: show a tqdm bar.
        workers: processes running chunks at once (>= 1); a single pending chunk runs in this process.
        torch_threads: torch's threads in each worker process.

    Returns:
        Number of trials run now.
    """
    from tqdm import tqdm

    workers = parse_workers(workers)
    by_name = {s.name: s for s in strategies}
    conditions = {c.name: c for c in suite.conditions}
    chunks = trial_chunks(suite, strategies, batch_trials, shard)
    pending = [
        c
        for c in chunks
        if chunk_pending(
            c, output_dir, by_name[c.strategy], trial_scene(conditions[c.condition], runner.motion_mode)
        )
    ]
    total = sum(len(c.trials) for c in pending)

    def save(chunk: Chunk, records: list[dict[str, Any]], bar: Any) -> None:
        for key, record in zip(chunk.members(), records, strict=True):
            actions = record.pop("actions")
            if actions is not None:
                actions_path(key, output_dir).parent.mkdir(parents=True, exist_ok=True)
                np.save(actions_path(key, output_dir), actions)
            _atomic_write(key.path(output_dir), record)
        passed = sum(f["gates_passed"] for r in records for f in r["fish"])
        gates = sum(f["n_gates"] for r in records for f in r["fish"])
        bar.set_postfix_str(f"{chunk.strategy} {chunk.condition}: {passed}/{gates}")
        bar.update(len(records))

    with tqdm(total=total, desc=suite.name, unit="trial", disable=not progress) as bar:
        if workers == 1 or len(pending) <= 1:
            for chunk in pending:
                save(
                    chunk, runner.run(by_name[chunk.strategy], conditions[chunk.condition], chunk.trials), bar
                )
            return total
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        # spawn, not fork: this process may hold GL contexts (videos) and torch's threads
        with ProcessPoolExecutor(
            max_workers=min(workers, len(pending)),
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
            initargs=(runner, torch_threads),  # settings only (fishbot.rollout caches the policies)
        ) as pool:
            futures = {
                pool.submit(_run_chunk, by_name[c.strategy], conditions[c.condition], c.trials): c
                for c in pending
            }
            try:
                for future in as_completed(futures):
                    save(futures[future], future.result(), bar)
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)  # the first failure ends the run
                raise
    return total
