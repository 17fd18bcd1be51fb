"""One episode loop for every caller that drives a fishbot env.

The demo, the recorder, the expert report, a benchmark and DAgger collection all call :func:`rollout`.

Who acts is an :class:`Actor`:

* :class:`ExpertActor`: the privileged :class:`~fishbot.expert.gate_expert.GateExpert`; it applies its
  command plus optional DART noise and keeps the clean command as the label;
* :class:`PolicyActor`: a LeRobot checkpoint, loaded and stepped exactly as ``lerobot-eval`` does
  (``make_policy`` / ``make_pre_post_processors`` / the env config's processors; per step
  ``preprocess_observation`` → task → env preprocessor → preprocessor → ``select_action`` →
  postprocessor → env postprocessor);
* :class:`MixedActor`: DAgger-style, a policy acts for each fish with probability ``beta`` (drawn per
  episode or per step) while the expert's clean command is always computed and kept as the label.

What is kept is up to the caller: :func:`rollout` always returns the small per-step arrays (applied
actions, labels, rewards) in an :class:`Episode`, keeps observations and infos only when asked
(``keep``), and hands every :class:`Step` to ``on_step`` so that a long recording or a video streams
instead of sitting in memory.

Example::

    env = FishSchoolVectorEnv(n_fish=3, task="short", observe_fpv=False)
    episode = rollout(env, ExpertActor.for_env(env), seed=0)
    episode.final_info["gates_passed"], episode.actions.shape  # (3,), (T, 3, 4)
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, Protocol

import numpy as np

from fishbot.expert.gate_expert import ExpertParams, GateExpert

if TYPE_CHECKING:
    import gymnasium as gym
    from lerobot.envs.configs import EnvConfig
    from lerobot.policies.pretrained import PreTrainedPolicy
    from lerobot.processor import PolicyProcessorPipeline

KEEP = ("observations", "infos")
"""What :func:`rollout` can keep per step besides the actions, labels and rewards it always keeps."""


class Command(NamedTuple):
    """An actor's decision for every fish at one step."""

    action: np.ndarray
    """(N, 4) float32 command [u, v, w, r] applied to the env."""
    label: np.ndarray | None
    """(N, 4) float32 clean expert command (the imitation target), or None where no expert ran."""


class Actor(Protocol):
    """What drives a school: one batched command (N, 4) for all fish each step."""

    name: str
    """Short description for summaries (e.g. ``gate_expert`` or a checkpoint path)."""
    reset_options: dict[str, Any] | None
    """``options`` for the env's ``reset`` at every episode start (None: no options)."""

    def reset(self, env: gym.vector.VectorEnv) -> None:
        """Forget any state and bind to ``env``; called before every episode's env reset.

        Args:
            env: the vector env the next episode runs on.
        """
        ...

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> Command:
        """The command for the vector env's current observation and info.

        Args:
            obs: the observation of the current step (batched over fish).
            info: the info of the current step (batched over fish).

        Returns:
            The applied action and, where an expert ran, its clean command.
        """
        ...


class ExpertActor:
    """The privileged gate expert (true gate poses from ``info``) as an :class:`Actor`.

    The applied action is the expert's clean command plus its configured DART noise (none by
    default); the label is always the clean command.

    Args:
        expert: the expert built for the env (:meth:`GateExpert.for_env`).
    """

    name = "gate_expert"
    reset_options: dict[str, Any] | None = None

    def __init__(self, expert: GateExpert):
        self.expert = expert

    @classmethod
    def for_env(
        cls,
        env: object,
        *,
        params: ExpertParams | None = None,
        noise_std: tuple[float, float, float, float] | float = 0.0,
        rng: np.random.Generator | None = None,
    ) -> ExpertActor:
        """The expert actor for ``env``'s track and lanes.

        Args:
            env: a ``FishSchoolVectorEnv`` or ``FishGatesEnv`` (or a wrapper of one).
            params: the expert's gains and limits (default: :class:`ExpertParams`).
            noise_std: std of the DART noise on [u, v, w, r] (0: none).
            rng: generator of the noise.

        Returns:
            The actor.
        """
        return cls(GateExpert.for_env(env, params=params, noise_std=noise_std, rng=rng))

    def reset(self, env: gym.vector.VectorEnv) -> None:
        """Forget the previous command (the expert's rate limiter).

        Args:
            env: unused; the expert was built for this env's track.
        """
        self.expert.reset()

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> Command:
        """Expert command from ``info['fish_pose']`` and ``info['target_gate']``.

        Args:
            obs: unused (the expert is privileged).
            info: the env's info of the current step.

        Returns:
            The noisy command applied and the clean one as the label.
        """
        clean = self.expert.act(info["fish_pose"], info["target_gate"])
        return Command(self.expert.noisy(clean), clean)


class PolicyActor:
    """A LeRobot policy with its processors, stepped as ``lerobot-eval``'s ``rollout()`` steps it.

    Build it from a checkpoint folder with :meth:`from_pretrained` (as ``lerobot-eval
    --policy.path=...`` loads one) or from objects already in memory.

    Args:
        policy: the policy (in eval mode).
        preprocessor: the checkpoint's observation pipeline.
        postprocessor: the checkpoint's action pipeline.
        env_preprocessor: the env config's observation pipeline (default: identity).
        env_postprocessor: the env config's action pipeline (default: identity).
        name: description for summaries; default: the policy type.
    """

    def __init__(
        self,
        policy: PreTrainedPolicy,
        preprocessor: PolicyProcessorPipeline,
        postprocessor: PolicyProcessorPipeline,
        *,
        env_preprocessor: PolicyProcessorPipeline | None = None,
        env_postprocessor: PolicyProcessorPipeline | None = None,
        name: str | None = None,
    ):
        from lerobot.envs.utils import NEW_ROLLOUT_OPTION, preprocess_observation
        from lerobot.processor import PolicyProcessorPipeline
        from lerobot.utils.constants import ACTION

        self.policy = policy
        self.preprocessor = preprocessor
        self.postprocessor = postprocessor
        self.env_preprocessor = env_preprocessor or PolicyProcessorPipeline(steps=[])
        self.env_postprocessor = env_postprocessor or PolicyProcessorPipeline(steps=[])
        self.name = name or policy.name
        # lerobot-eval marks each rollout's reset so LeRobot's FreezeAfterEpisodeEnd wrapper thaws.
        self.reset_options: dict[str, Any] | None = {NEW_ROLLOUT_OPTION: True}
        self._preprocess_observation = preprocess_observation
        self._action_key = ACTION
        self._env: gym.vector.VectorEnv | None = None

    @classmethod
    def from_pretrained(
        cls, path: str | Path, env_cfg: EnvConfig | None = None, *, device: str | None = None
    ) -> PolicyActor:
        """Load a checkpoint folder (``.../pretrained_model``) the way ``lerobot-eval`` loads it.

        Before anything loads, the folder is checked (:func:`fishbot.policies.checkpoint.check_checkpoint`):
        a zoo entry's folder, however its path is spelled, must match the registry's hashes, and every
        weight must be readable and finite.

        Args:
            path: the checkpoint folder (``config.json``, weights, processor files).
            env_cfg: the env config the policy runs in (features, env processors); default:
                ``--env.type=fishbot`` with its defaults.
            device: inference device; default: the one the checkpoint's config selects.

        Returns:
            The actor.

        Raises:
            ValueError: the folder is refused, in one sentence (a changed zoo entry, an incomplete
                folder, truncated or non-finite weights).
        """
        from lerobot.configs import PreTrainedConfig
        from lerobot.envs.factory import make_env_pre_post_processors
        from lerobot.policies import make_policy, make_pre_post_processors

        from fishbot.policies.checkpoint import check_checkpoint

        check_checkpoint(path)  # a corrupt zoo folder or NaN weights never reach make_policy
        if env_cfg is None:
            from fishbot.envs.configs import FishbotEnv

            env_cfg = FishbotEnv()
        policy_cfg = PreTrainedConfig.from_pretrained(path)
        # The CLI sets this; without it the processors would be built fresh, without the stats.
        policy_cfg.pretrained_path = Path(path)
        if device is not None:
            policy_cfg.device = device
        policy = make_policy(cfg=policy_cfg, env_cfg=env_cfg)
        policy.eval()
        preprocessor, postprocessor = make_pre_post_processors(
            policy_cfg=policy_cfg,
            pretrained_path=policy_cfg.pretrained_path,
            preprocessor_overrides={
                "device_processor": {"device": str(policy.config.device)},
                "rename_observations_processor": {"rename_map": {}},
            },
        )
        env_preprocessor, env_postprocessor = make_env_pre_post_processors(
            env_cfg=env_cfg, policy_cfg=policy_cfg
        )
        return cls(
            policy,
            preprocessor,
            postprocessor,
            env_preprocessor=env_preprocessor,
            env_postprocessor=env_postprocessor,
            name=str(path),
        )

    def reset(self, env: gym.vector.VectorEnv) -> None:
        """Reset the policy (action queues, history) and read the task from ``env`` from now on.

        Args:
            env: the vector env the next episode runs on.
        """
        self.policy.reset()
        self._env = env

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> Command:
        """The policy's action for ``obs``, through the same steps as ``lerobot-eval``.

        Args:
            obs: the vector env's observation.
            info: unused (a policy sees observations only).

        Returns:
            The action (no label).
        """
        import torch

        batch = self._preprocess_observation(obs)
        batch["task"] = self._task()
        batch = self.env_preprocessor(batch)
        batch = self.preprocessor(batch)
        with torch.inference_mode():
            action = self.policy.select_action(batch)
        action = self.postprocessor(action)
        action = self.env_postprocessor({self._action_key: action})[self._action_key]
        action_numpy = action.to("cpu").numpy()
        if action_numpy.ndim != 2:
            raise ValueError(f"the policy's action must be (batch, action_dim), got {action_numpy.shape}")
        return Command(action_numpy, None)

    def _task(self) -> list[str]:
        """Per-fish task strings, looked up as ``lerobot-eval`` looks them up."""
        env = self._env
        if env is None:
            raise RuntimeError("PolicyActor.act before reset(env)")
        for attr in ("task_description", "task"):
            try:
                return list(env.call(attr))  # type: ignore[attr-defined]  # SyncVectorEnv and the school have it
            except (AttributeError, NotImplementedError):
                continue
        return [""] * env.num_envs


_POLICY_ACTORS: dict[tuple[str, str, str, int, int], PolicyActor] = {}
"""Checkpoints loaded in this process, by folder, weights fingerprint, device and image size."""


def load_policy_actor(
    path: str | Path, *, fpv_width: int = 64, fpv_height: int = 64, device: str | None = "cpu"
) -> PolicyActor:
    """A checkpoint as an actor for ``--env.type=fishbot`` images of that size, loaded once per process.

    The one way fishbot's tools (benchmark, recorder, demo, studies) turn a checkpoint into an actor:
    :meth:`PolicyActor.from_pretrained` (the ``lerobot-eval`` load, after the checkpoint checks) the
    first time, the same actor after that for the same folder, weights, device and image size. The
    actor's policy is reset at every episode, so sharing it between episodes in turn is safe.

    Raises:
        ValueError: the folder is refused (see :meth:`PolicyActor.from_pretrained`).
    """
    from fishbot.envs.configs import FishbotEnv
    from fishbot.policies.checkpoint import checkpoint_fingerprint

    try:
        fingerprint = checkpoint_fingerprint(path)
    except OSError:
        fingerprint = ""  # an incomplete folder: from_pretrained's checks say what is missing
    key = (str(Path(path).resolve()), fingerprint, str(device), fpv_width, fpv_height)
    # from_pretrained runs the checkpoint checks (hashes, finite weights) once, on the first load;
    # changed bytes give a new fingerprint, so a changed folder is loaded and checked again.
    if key not in _POLICY_ACTORS:
        env_cfg = FishbotEnv(fpv_width=fpv_width, fpv_height=fpv_height)
        _POLICY_ACTORS[key] = PolicyActor.from_pretrained(path, env_cfg, device=device)
    return _POLICY_ACTORS[key]


class MixedActor:
    """DAgger-style mixing: per fish, the policy acts with probability ``beta``, else the expert.

    ``beta`` is the policy's share (Ross et al.'s DAgger writes β for the expert's share, 1 - beta here).

    The expert runs every step, so its clean command is always the label and its rate limiter
    follows its own commands as in a pure expert rollout. The policy runs every step once
    ``beta > 0`` (a policy with an action queue or history must see every observation); with
    ``beta == 0`` it never runs and the rollout equals the expert's.

    Args:
        expert: the expert actor (its DART noise applies where it acts).
        policy: the policy actor.
        beta: probability in [0, 1] that the policy drives a fish.
        per: ``episode`` (one draw per fish at reset) or ``step`` (a fresh draw per fish each step).
        rng: generator of the draws (independent of the expert's noise).
    """

    def __init__(
        self,
        expert: ExpertActor,
        policy: Actor,
        *,
        beta: float,
        per: Literal["episode", "step"] = "episode",
        rng: np.random.Generator | None = None,
    ):
        if not 0.0 <= beta <= 1.0:
            raise ValueError(f"beta must be in [0, 1], got {beta!r}")
        if per not in ("episode", "step"):
            raise ValueError(f"per must be 'episode' or 'step', got {per!r}")
        self.expert = expert
        self.policy = policy
        self.beta = float(beta)
        self.per = per
        self.rng = rng or np.random.default_rng(0)
        self.name = f"mixed(beta={self.beta:g}, per={per}, policy={policy.name})"
        self.reset_options = policy.reset_options
        self.policy_acts: np.ndarray | None = None
        """(N,) bool: which fish the policy drove at the last step."""

    def reset(self, env: gym.vector.VectorEnv) -> None:
        """Reset both actors; with ``per='episode'`` draw which fish the policy drives.

        Args:
            env: the vector env the next episode runs on.
        """
        self.expert.reset(env)
        self.policy.reset(env)
        self.policy_acts = self.rng.random(env.num_envs) < self.beta if self.per == "episode" else None

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> Command:
        """The mixed command; the label is the expert's clean command.

        Args:
            obs: the vector env's observation.
            info: the env's info of the current step.

        Returns:
            The applied action (policy rows where it acts) and the expert's label.
        """
        expert = self.expert.act(obs, info)
        n = len(expert.action)
        if self.per == "step":
            self.policy_acts = self.rng.random(n) < self.beta
        assert self.policy_acts is not None, "MixedActor.act before reset(env)"
        if self.beta == 0.0:
            return expert
        policy = self.policy.act(obs, info)
        action = np.where(self.policy_acts[:, None], policy.action, expert.action).astype(np.float32)
        return Command(action, expert.label)


@dataclass
class Step:
    """One control step as :func:`rollout` ran it (what ``on_step`` receives)."""

    t: int
    """Index of the step (0 for the first action after the reset)."""
    obs: dict[str, Any]
    """Observation the actor acted on."""
    info: dict[str, Any]
    """Info the actor acted on."""
    command: Command
    """What the actor decided (applied action and label)."""
    reward: np.ndarray
    """(N,) rewards of the step."""
    terminated: np.ndarray
    """(N,) bool."""
    truncated: np.ndarray
    """(N,) bool."""
    next_obs: dict[str, Any]
    """Observation after the step."""
    next_info: dict[str, Any]
    """Info after the step."""
    active: np.ndarray
    """(N,) bool: fish that were not yet done when the action was applied."""
    done: np.ndarray
    """(N,) bool: fish done after this step (once done, a fish stays done)."""


@dataclass
class Episode:
    """What :func:`rollout` returns: per-step arrays for all fish (rows after a fish is done included)."""

    seed: int | None
    """Seed of the env reset."""
    actions: np.ndarray
    """(T, N, 4) float32 actions applied."""
    labels: np.ndarray | None
    """(T, N, 4) float32 clean expert commands, or None where the actor gave none."""
    rewards: np.ndarray
    """(T, N) rewards."""
    done: np.ndarray
    """(N,) bool: fish that ended (terminated or truncated) before the loop stopped."""
    done_step: np.ndarray
    """(N,) int: steps until each fish was done (T for a fish still going when the loop stopped)."""
    reset_info: dict[str, Any]
    """Info of the reset (e.g. ``randomization``)."""
    final_info: dict[str, Any]
    """Info after the last step."""
    observations: list[dict[str, Any]] | None = None
    """With ``"observations"`` in ``keep``: the T + 1 observations (reset's first)."""
    infos: list[dict[str, Any]] | None = None
    """With ``"infos"`` in ``keep``: the T + 1 infos (reset's first)."""

    def __len__(self) -> int:
        return len(self.actions)


def rollout(
    env: gym.vector.VectorEnv,
    actor: Actor,
    *,
    seed: int | None,
    max_steps: int | None = None,
    keep: Collection[str] = (),
    on_reset: Callable[[dict[str, Any], dict[str, Any]], None] | None = None,
    on_step: Callable[[Step], None] | None = None,
) -> Episode:
    """Run one episode of ``env`` (a batch of fish) driven by ``actor`` until every fish is done.

    The loop: ``actor.reset(env)``, ``env.reset(seed=seed, options=actor.reset_options)``, then
    ``actor.act`` → ``env.step`` until all fish are done or ``max_steps`` steps ran. Fish that finish
    early keep being stepped with the actor's command (the env freezes them), as in ``lerobot-eval``.

    Args:
        env: a vector env: ``FishSchoolVectorEnv`` or a LeRobot-made vector env.
        actor: who acts (:class:`ExpertActor`, :class:`PolicyActor`, :class:`MixedActor`).
        seed: seed of the env reset.
        max_steps: stop after this many steps; None: only the env ends the episode (its time limit).
        keep: any of :data:`KEEP`: also store every observation / info in the :class:`Episode`.
        on_reset: called with ``(obs, info)`` of the reset.
        on_step: called with every :class:`Step` (stream frames from here to bound memory).

    Returns:
        The episode.
    """
    unknown = set(keep) - set(KEEP)
    if unknown:
        raise ValueError(f"keep may hold {KEEP}, got {sorted(unknown)}")
    actor.reset(env)
    obs, info = env.reset(seed=seed, options=actor.reset_options)
    reset_info = info
    if on_reset is not None:
        on_reset(obs, info)
    observations = [obs] if "observations" in keep else None
    infos = [info] if "infos" in keep else None
    n = env.num_envs
    done = np.zeros(n, dtype=bool)
    done_step = np.zeros(n, dtype=int)
    actions: list[np.ndarray] = []
    labels: list[np.ndarray] = []
    rewards: list[np.ndarray] = []
    t = 0
    while not done.all() and (max_steps is None or t < max_steps):
        command = actor.act(obs, info)
        next_obs, reward, terminated, truncated, next_info = env.step(command.action)
        active = ~done
        newly = (terminated | truncated) & active
        done = done | newly
        t += 1
        done_step[newly] = t
        actions.append(command.action)
        if command.label is not None:
            labels.append(command.label)
        rewards.append(reward)
        if on_step is not None:
            on_step(
                Step(
                    t=t - 1,
                    obs=obs,
                    info=info,
                    command=command,
                    reward=reward,
                    terminated=terminated,
                    truncated=truncated,
                    next_obs=next_obs,
                    next_info=next_info,
                    active=active,
                    done=done,
                )
            )
        obs, info = next_obs, next_info
        if observations is not None:
            observations.append(obs)
        if infos is not None:
            infos.append(info)
    done_step[~done] = t
    return Episode(
        seed=seed,
        actions=np.array(actions, dtype=np.float32) if t else np.zeros((0, n, 4), dtype=np.float32),
        labels=np.array(labels, dtype=np.float32) if labels and len(labels) == t else None,
        rewards=np.array(rewards).reshape(t, n),
        done=done,
        done_step=done_step,
        reset_info=reset_info,
        final_info=info,
        observations=observations,
        infos=infos,
    )
