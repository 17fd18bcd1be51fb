"""What both ``FishGates-v0`` wrappers share: one fish's spaces, the observation builder, the action check.

Observation keys come from :mod:`fishbot.schema` (``ENV_KEY_PIXELS``/``ENV_CAMERA``,
``ENV_KEY_STATE``, ``ENV_KEY_ENV_STATE``, ``ENV_KEY_GATE_POSE``, ``ENV_KEY_GATE_POSE_NEXT`` and its
flag); LeRobot's ``features_map`` maps them to the dataset keys.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from gymnasium import spaces

from fishbot import schema

if TYPE_CHECKING:
    from fishbot.envs.school import FishSchool


_LOW = schema.ACTION_LOW.astype(np.float64)
_HIGH = schema.ACTION_HIGH.astype(np.float64)


def single_spaces(school: FishSchool) -> tuple[spaces.Dict, spaces.Box]:
    """One fish's observation and action spaces.

    Args:
        school: the simulation (its FPV size and observation switches).

    Returns:
        ``(observation_space, action_space)``.
    """
    obs: dict[str, spaces.Space] = {}
    if school.observe_fpv:
        h, w = school.scene_config.fpv_height, school.scene_config.fpv_width
        obs[schema.ENV_KEY_PIXELS] = spaces.Dict(
            {schema.ENV_CAMERA: spaces.Box(0, 255, (h, w, 3), dtype=np.uint8)}
        )
    obs[schema.ENV_KEY_STATE] = spaces.Box(-np.inf, np.inf, (len(schema.STATE_NAMES),), dtype=np.float32)
    if school.observe_school:
        obs[schema.ENV_KEY_ENV_STATE] = spaces.Box(
            -1.0, 1.0, (len(schema.ENV_STATE_NAMES),), dtype=np.float32
        )
    if school.observe_gate_pose:
        for key in (schema.ENV_KEY_GATE_POSE, schema.ENV_KEY_GATE_POSE_NEXT):
            obs[key] = spaces.Box(-np.inf, np.inf, (len(schema.GATE_POSE_NAMES),), dtype=np.float32)
        obs[schema.ENV_KEY_GATE_POSE_NEXT_VALID] = spaces.Box(0.0, 1.0, (1,), dtype=np.float32)
    return spaces.Dict(obs), spaces.Box(schema.ACTION_LOW, schema.ACTION_HIGH, dtype=np.float32)


def build_observation(school: FishSchool, fish: int | None = None) -> dict:
    """The observation dict of one ``fish``, or of every fish batched along a first axis.

    Args:
        school: the simulation.
        fish: a fish index (``FishGatesEnv``), or None for all fish (``FishSchoolVectorEnv``).

    Returns:
        ``{pixels: {fpv: uint8 (…, H, W, 3)}}`` when the school observes FPV, ``agent_pos``
        float32 (…, 8), when it observes its school ``environment_state`` float32 (…, 3) and, when it
        observes the gate pose, ``gate_pose`` float32 (…, 4), the next gate's ``gate_pose_next`` float32
        (…, 4) and its flag ``gate_pose_next_valid`` float32 (…, 1).
    """
    obs: dict = {}
    if school.observe_fpv:
        img = np.stack([school.fpv(i) for i in range(school.n_fish)]) if fish is None else school.fpv(fish)
        obs[schema.ENV_KEY_PIXELS] = {schema.ENV_CAMERA: img}
    state = school.fish_state()
    obs[schema.ENV_KEY_STATE] = state if fish is None else state[fish]
    if school.observe_school:
        env_state = school.environment_state()
        obs[schema.ENV_KEY_ENV_STATE] = env_state if fish is None else env_state[fish]
    if school.observe_gate_pose:
        gate = school.gate_pose()
        gate_next, next_valid = school.gate_pose_next(gate)
        for key, value in (
            (schema.ENV_KEY_GATE_POSE, gate),
            (schema.ENV_KEY_GATE_POSE_NEXT, gate_next),
            (schema.ENV_KEY_GATE_POSE_NEXT_VALID, next_valid),
        ):
            obs[key] = value if fish is None else value[fish]
    return obs


def validate_action(action: np.ndarray, n_fish: int | None) -> np.ndarray:
    """The one action check of both envs: shape, finiteness, then clipping to the bounds.

    Args:
        action: one fish's ``[u, v, w, r]`` (4,) when ``n_fish`` is None, else (n_fish, 4).
        n_fish: the batch size the action must have, or None for a single fish's action.

    Returns:
        The (N, 4) float64 command clipped to ``schema.ACTION_LOW``/``ACTION_HIGH`` (N = 1 for a
        single fish).

    Raises:
        ValueError: on a wrong shape or a NaN/inf component (out-of-bound values are clipped).
    """
    a = np.asarray(action, dtype=np.float64)
    if n_fish is None:
        if a.shape != (4,):
            raise ValueError(f"action must have shape (4,) = [u, v, w, r], got {a.shape}")
        a = a[None]
    elif a.shape != (n_fish, 4):
        raise ValueError(f"action must have shape ({n_fish}, 4) = (n_fish, [u, v, w, r]), got {a.shape}")
    if not np.isfinite(a).all():
        bad = sorted({int(i) for i in np.argwhere(~np.isfinite(a))[:, 0]})
        raise ValueError(
            f"action for fish {bad} contains NaN or inf: {a[bad].tolist()}; every component must be a "
            f"finite number (bounds low={schema.ACTION_LOW.tolist()}, high={schema.ACTION_HIGH.tolist()})"
        )
    # np.clip's bounds as two ufuncs: the same numbers for finite input, without clip's Python wrapper.
    return np.minimum(np.maximum(a, _LOW), _HIGH)
