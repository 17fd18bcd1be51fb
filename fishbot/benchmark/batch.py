"""Several schools stepped in lockstep as one vector env, so that one policy call serves all their fish.

A small CNN's CPU cost per call is mostly fixed overhead, so a policy deciding for 10 trials × 3 fish
at once costs a fraction of 10 separate calls, as ``lerobot-eval --eval.batch_size`` batches envs.
Each school keeps its own track, seed and episode; the batch ends when every fish of every school is
done (a finished school stays frozen, as a finished fish does).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv


def _concat(parts: list[Any]) -> Any:
    """Concatenate per-school values: arrays along the fish axis, dicts key by key, others as a list."""
    first = parts[0]
    if isinstance(first, dict):
        keys = [k for k in first if all(k in p for p in parts)]
        return {k: _concat([p[k] for p in parts]) for k in keys}
    if isinstance(first, np.ndarray) and first.ndim >= 1:
        return np.concatenate(parts, axis=0)
    return list(parts)


class SchoolBatch(gym.vector.VectorEnv):
    """``FishSchoolVectorEnv`` schools concatenated along the fish axis (one seed each).

    Args:
        schools: the schools (their fish counts add up to ``num_envs``).
        seeds: the reset seed of each school (a batch reset ignores its ``seed`` argument).
    """

    def __init__(self, schools: list[FishSchoolVectorEnv], seeds: list[int]):
        if not schools or len(schools) != len(seeds):
            raise ValueError(f"need one seed per school, got {len(schools)} schools and {len(seeds)} seeds")
        self.schools = schools
        self.seeds = list(seeds)
        self.sizes = [s.num_envs for s in schools]
        self.offsets = np.cumsum([0, *self.sizes])
        self.num_envs = int(self.offsets[-1])
        self.single_observation_space = schools[0].single_observation_space
        self.single_action_space = schools[0].single_action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.metadata = schools[0].metadata

    def fish(self, k: int) -> slice:
        """The fish rows of school ``k``."""
        return slice(int(self.offsets[k]), int(self.offsets[k + 1]))

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None) -> tuple[dict, dict]:
        """Reset every school with its own seed.

        Args:
            seed: ignored (the batch's seeds are fixed at construction).
            options: passed to every school.

        Returns:
            The concatenated observation and info.
        """
        outs = [s.reset(seed=sd, options=options) for s, sd in zip(self.schools, self.seeds, strict=True)]
        return _concat([o for o, _ in outs]), _concat([i for _, i in outs])

    def step(self, actions: np.ndarray) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Step every school with its rows of ``actions`` (num_envs, 4).

        Args:
            actions: the actions of all fish.

        Returns:
            Concatenated observation, rewards, terminated, truncated and info.
        """
        outs = [s.step(actions[self.fish(k)]) for k, s in enumerate(self.schools)]
        obs, rew, term, trunc, info = zip(*outs, strict=True)
        return (
            _concat(list(obs)),
            np.concatenate(rew),
            np.concatenate(term),
            np.concatenate(trunc),
            _concat(list(info)),
        )

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Call (or read) ``name`` on every school; one result per fish, in fish order."""
        out: list[Any] = []
        for s in self.schools:
            out.extend(s.call(name, *args, **kwargs))
        return tuple(out)

    def close(self, **kwargs: Any) -> None:
        """Close every school."""
        for s in self.schools:
            s.close()
