"""Strategies, trials, shards and resuming of ``fishbot-benchmark``.

Every (strategy, condition, trial) is one :class:`TrialKey`; a run enumerates them in a fixed order,
keeps those of its shard (``index % N == i``) and writes one JSON file per finished trial, atomically,
under ``<output_dir>/trials/``. A rerun skips the trials already on disk, so a killed run resumes and
array jobs of a cluster can share one output folder. A policy is loaded once per strategy and driven
through :func:`fishbot.rollout.rollout` by a :class:`~fishbot.rollout.PolicyActor`, exactly as
``lerobot-eval`` drives it; every count comes from the env's ``info``.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Iterator
from contextlib import closing
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

import fishbot.policies  # noqa: F401  (registers the policy types LeRobot loads)
from fishbot import schema, viz
from fishbot.benchmark.suites import Condition, Suite
from fishbot.benchmark.trial import EpisodeRecorder, fish_results
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
from fishbot.rollout import Actor, ExpertActor, PolicyActor, rollout

EXPERT = "expert"
"""Strategy name of the privileged gate expert."""

DISPLAY_NAMES = {
    "cmvae": "BC_unc",
    "bc_con": "BC_con",
    "bc_reg": "BC_reg",
    "bc_img": "BC_img",
    "bc_full": "BC_full",
    "act": "ACT",
    "diffusion": "Diffusion",
    EXPERT: "Expert",
}
"""The paper's names of the policy types (``cmvae`` with ``constrained=true`` is BC_con)."""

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


def checkpoint_kind(path: Path) -> tuple[str, dict[str, Any]]:
    """The policy kind of a checkpoint folder and its parsed ``config.json``.

    Args:
        path: a LeRobot ``pretrained_model`` folder.

    Returns:
        ``(kind, config)``; kind is the policy type, ``bc_con`` for a constrained ``cmvae``.
    """
    config_file = path / "config.json"
    if not path.is_dir() or not config_file.is_file():
        raise ValueError(
            f"{path} is not a LeRobot checkpoint folder (no config.json); pass a pretrained_model folder, "
            "e.g. outputs/train/cmvae/checkpoints/last/pretrained_model"
        )
    if not (path / "model.safetensors").is_file():
        raise ValueError(f"{path} has no model.safetensors; pass a complete pretrained_model folder")
    try:
        config = json.loads(config_file.read_text())
        kind = str(config["type"])
    except (json.JSONDecodeError, KeyError) as e:
        raise ValueError(f"{config_file} is not a LeRobot policy config ({e})") from None
    if kind == "cmvae" and config.get("constrained"):
        kind = "bc_con"
    return kind, config


def _fingerprint(path: Path) -> str:
    h = hashlib.sha256()
    for name in ("config.json", "model.safetensors"):
        h.update((path / name).read_bytes())
    return h.hexdigest()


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
        name = labels[i] if labels else DISPLAY_NAMES.get(kind, kind)
        out.append(Strategy(name, kind, str(path), _fingerprint(path)))
    if expert:
        out.append(Strategy(DISPLAY_NAMES[EXPERT], EXPERT, None, EXPERT))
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
        return output_dir / "trials" / _slug(self.strategy) / self.condition / f"trial-{self.trial:03d}.json"


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def parse_shard(shard: str) -> tuple[int, int]:
    """``"i/N"`` → ``(i, N)`` with ``0 <= i < N``.

    Args:
        shard: the ``--shard`` value.

    Returns:
        Shard index and count.
    """
    index, sep, count = shard.partition("/")
    try:
        i, n = int(index), int(count)
    except ValueError:
        i, n = -1, 0
    if not sep or n < 1 or not 0 <= i < n:
        raise ValueError(f"--shard must be i/N with 0 <= i < N (e.g. 0/4), got {shard!r}")
    return i, n


def trial_keys(suite: Suite, strategies: list[Strategy], shard: tuple[int, int] = (0, 1)) -> list[TrialKey]:
    """The run's trials in their fixed order, the shard's share only.

    Args:
        suite: the suite.
        strategies: the strategies.
        shard: ``(i, N)``: keep every N-th trial starting at i.

    Returns:
        The trials of this shard.
    """
    keys = [
        TrialKey(s.name, c.name, k) for s in strategies for c in suite.conditions for k in range(c.trials)
    ]
    i, n = shard
    return keys[i::n]


def _atomic_write(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)


def load_trial(path: Path, strategy: Strategy) -> dict[str, Any] | None:
    """A finished trial file of ``strategy``, or None when there is none.

    Args:
        path: the trial file.
        strategy: the strategy it must belong to.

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
    return record


class TrialRunner:
    """Builds each trial's env, drives it with the strategy's actor and writes the trial's record.

    Args:
        motion_mode: ``kinematic`` or ``dynamic``.
        fpv_width: FPV width (pixels).
        fpv_height: FPV height (pixels).
        device: inference device of the checkpoints (None: their config's).
        time_env: time trial 0 of each condition against an env-only replay of its actions.
    """

    def __init__(
        self,
        *,
        motion_mode: str,
        fpv_width: int,
        fpv_height: int,
        device: str | None,
        time_env: bool = True,
    ):
        self.motion_mode = motion_mode
        self.fpv_width = fpv_width
        self.fpv_height = fpv_height
        self.device = device
        self.time_env = time_env
        self._actors: dict[str, Actor] = {}

    def env(self, condition: Condition, trial: int, *, pixels: bool) -> FishSchoolVectorEnv:
        """The env of one trial.

        Args:
            condition: the condition.
            trial: the trial number.
            pixels: render the FPV images (vision policies, videos).

        Returns:
            The school env.
        """
        return FishSchoolVectorEnv(
            **condition.trial_env_kwargs(trial),
            motion_mode=self.motion_mode,
            fpv_width=self.fpv_width,
            fpv_height=self.fpv_height,
            observe_fpv=pixels,
        )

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
        if strategy.name not in self._actors:
            from fishbot.envs.configs import FishbotEnv

            env_cfg = FishbotEnv(fpv_width=self.fpv_width, fpv_height=self.fpv_height)
            try:
                actor = PolicyActor.from_pretrained(strategy.path, env_cfg, device=self.device)
            except Exception as e:  # any failure to load is the checkpoint's: say which and why
                raise ValueError(f"{strategy.path} does not load as a LeRobot policy: {e}") from e
            self._actors[strategy.name] = actor
        return self._actors[strategy.name]

    def run(self, strategy: Strategy, condition: Condition, trial: int) -> dict[str, Any]:
        """Run one trial and return its record (per-fish results, paths, timing).

        Args:
            strategy: who drives.
            condition: the scene family.
            trial: the trial number.

        Returns:
            The record written to the trial file.
        """
        seed = condition.trial_seed(trial)
        with closing(self.env(condition, trial, pixels=strategy.needs_pixels)) as env:
            actor = self.actor(strategy, env)
            max_steps = int(env._max_episode_steps)
            rec = EpisodeRecorder(env, max_steps, "map", None)
            t0 = time.perf_counter()
            episode = rollout(env, actor, seed=seed, on_reset=rec.on_reset, on_step=rec.on_step)
            wall = time.perf_counter() - t0
            fish = fish_results(episode, env.school.control_dt)
            timing = None
            if self.time_env and trial == 0:
                env_wall = replay(env, episode.actions, seed=seed, options=actor.reset_options)
                steps = len(episode)
                timing = {
                    "steps": steps,
                    "policy_steps_per_s": round(steps / wall, 1),
                    "env_only_steps_per_s": round(steps / env_wall, 1),
                    "ratio": round(env_wall / wall, 3),
                }
            paths = [
                np.round(rec.trajectory(i)[::TRAJECTORY_STRIDE], 3).tolist() for i in range(env.num_envs)
            ]
            return {
                "strategy": strategy.name,
                "kind": strategy.kind,
                "path": strategy.path,
                "fingerprint": strategy.fingerprint,
                "condition": condition.name,
                "trial": trial,
                "seed": seed,
                "task": env.school.track.spec.name,
                "motion_mode": self.motion_mode,
                "n_fish": env.num_envs,
                "steps": len(episode),
                "control_dt": env.school.control_dt,
                "fish": [asdict(f) for f in fish],
                "timing": timing,
                "trajectories": paths,
            }

    def video(self, record: dict[str, Any], condition: Condition, path: Path) -> Path:
        """Re-run a finished trial's actions (the env is deterministic) and write its map + FPV video.

        Args:
            record: the trial's record (its seed; actions are recomputed by the strategy's actor).
            condition: its condition.
            path: the mp4 to write.

        Returns:
            The path written.
        """
        strategy_path = record["path"]
        strategy = Strategy(record["strategy"], record["kind"], strategy_path, record["fingerprint"])
        with (
            closing(self.env(condition, record["trial"], pixels=True)) as env,
            viz.VideoWriter(path, float(env.metadata["render_fps"])) as writer,
        ):
            actor = self.actor(strategy, env)
            rec = EpisodeRecorder(env, int(env._max_episode_steps), "map", writer)
            rollout(env, actor, seed=record["seed"], on_reset=rec.on_reset, on_step=rec.on_step)
        return path


def replay(env: FishSchoolVectorEnv, actions: np.ndarray, *, seed: int, options: dict | None) -> float:
    """Step ``env`` through ``actions`` from the same reset, with no actor: the env-only time (s).

    Args:
        env: the env (its observations are rendered as in the timed run).
        actions: (T, N, 4) actions of the timed run.
        seed: its reset seed.
        options: its reset options.

    Returns:
        Wall time of the T steps.
    """
    env.reset(seed=seed, options=options)
    t0 = time.perf_counter()
    for action in actions:
        env.step(action)
    return time.perf_counter() - t0


def iter_pending(
    keys: list[TrialKey], output_dir: Path, strategies: dict[str, Strategy]
) -> Iterator[TrialKey]:
    """The keys whose trial file is missing (a resumed run skips the rest).

    Args:
        keys: this shard's trials.
        output_dir: the run's folder.
        strategies: strategies by name.

    Yields:
        The trials still to run.
    """
    for key in keys:
        if load_trial(key.path(output_dir), strategies[key.strategy]) is None:
            yield key


def run_trials(
    suite: Suite,
    strategies: list[Strategy],
    output_dir: Path,
    runner: TrialRunner,
    shard: tuple[int, int] = (0, 1),
    progress: bool = True,
) -> int:
    """Run this shard's missing trials, writing one file each; returns how many ran.

    Args:
        suite: the suite.
        strategies: the strategies.
        output_dir: the run's folder.
        runner: the trial runner.
        shard: ``(i, N)``.
        progress: show a tqdm bar.

    Returns:
        Number of trials run now.
    """
    from tqdm import tqdm

    by_name = {s.name: s for s in strategies}
    conditions = {c.name: c for c in suite.conditions}
    pending = list(iter_pending(trial_keys(suite, strategies, shard), output_dir, by_name))
    with tqdm(total=len(pending), desc=suite.name, unit="trial", disable=not progress) as bar:
        for key in pending:
            record = runner.run(by_name[key.strategy], conditions[key.condition], key.trial)
            _atomic_write(key.path(output_dir), record)
            passed = sum(f["gates_passed"] for f in record["fish"])
            total = sum(f["n_gates"] for f in record["fish"])
            bar.set_postfix_str(f"{key.strategy} {key.condition}#{key.trial}: {passed}/{total}")
            bar.update(1)
    return len(pending)
