"""Checks of a zoo entry: hashes, finite weights, strict load, reference-frame actions, a smoke flight.

The strict load runs under the current code; the smoke flight is one episode of one fish.

Hashes are checked before any byte is loaded, so a corrupt or swapped file never reaches torch.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from fishbot import schema
from fishbot.policies.checkpoint import check_weights
from fishbot.policies.reference import STORED_TOL

if TYPE_CHECKING:
    from fishbot.rollout import PolicyActor
from fishbot.zoo.registry import REFERENCE_FRAMES_FILE, ZooEntry, ZooError, check_files

SMOKE_TASK = "short"
"""The smoke flight's track: a short straight of 3 gates, one fish."""
REFERENCE_STATE = (1.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0)
"""``observation.state`` beside each reference frame, for checkpoints whose head reads the fish's motion
(``state_inputs``): cruising at 1 m/s, turning left at 0.2 rad/s on even frames and right on odd ones."""
REFERENCE_ENV_STATE = (1.0, 0.5, 0.25)
"""``observation.environment_state`` beside each reference frame, for checkpoints whose head reads the
school (``state_inputs`` with ``lane``): the left lane, a neighbour at half the sensing range 45° to the
left on even frames; the right lane, the neighbour to the right on odd ones."""


def load_reference_frames(zoo_dir: Path) -> np.ndarray:
    """The zoo's reference frames, ``(N, H, W, 3)`` uint8 RGB, cut from ``reference_frames.png``.

    Raises:
        ZooError: the file is missing or not a strip of square frames.
    """
    path = zoo_dir / REFERENCE_FRAMES_FILE
    strip = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if strip is None:
        raise ZooError(f"cannot read the reference frames {path}; restore it with git checkout")
    h, w = strip.shape[:2]
    if w % h:
        raise ZooError(f"{path} is {w}x{h}; it must be square frames side by side")
    rgb = cv2.cvtColor(strip, cv2.COLOR_BGR2RGB)
    return np.stack([rgb[:, i * h : (i + 1) * h] for i in range(w // h)])


def load_strict(entry: ZooEntry, folder: Path) -> Any:
    """Load the entry's policy class from ``folder`` with ``strict=True`` (every weight name must match).

    Raises:
        ZooError: the current code cannot load it (a renamed field or weight without a migration).
    """
    from lerobot.policies.factory import get_policy_class

    import fishbot.policies  # noqa: F401  (registers the types)

    try:
        return get_policy_class(entry.policy_type).from_pretrained(folder, strict=True).eval()
    except Exception as e:  # draccus, safetensors and torch each raise their own types
        raise ZooError(
            f"{entry.ref} does not load strictly under this fishbot ({type(e).__name__}: {e}); its "
            "config or weights no longer match the code: add a migration, or use the fishbot "
            "version it was made with"
        ) from None


def load_actor(folder: Path) -> PolicyActor:
    """The checkpoint as ``lerobot-eval`` loads it (LeRobot's factory, its own processors), on the CPU."""
    from fishbot.rollout import PolicyActor

    return PolicyActor.from_pretrained(folder, device="cpu")


def reference_actions(actor: PolicyActor, frames: np.ndarray) -> np.ndarray:
    """The checkpoint's actions on ``frames``, through its own pre- and post-processors.

    Args:
        actor: the loaded checkpoint (:func:`load_actor`).
        frames: ``(N, H, W, 3)`` uint8 RGB.

    Returns:
        ``(N, 4)`` float actions in env units.
    """
    import torch

    actor.policy.reset()
    image = torch.from_numpy(frames).permute(0, 3, 1, 2).float() / 255.0  # as preprocess_observation
    observation: dict[str, Any] = {schema.KEY_IMAGE: image, "task": [""] * len(frames)}
    if schema.KEY_STATE in actor.policy.config.input_features:
        state = torch.tensor(REFERENCE_STATE).repeat(len(frames), 1)
        state[1::2, schema.STATE_NAMES.index("r")] *= -1
        observation[schema.KEY_STATE] = state
    if schema.KEY_ENV_STATE in actor.policy.config.input_features:
        env_state = torch.tensor(REFERENCE_ENV_STATE).repeat(len(frames), 1)
        env_state[
            1::2, [schema.ENV_STATE_NAMES.index("lane"), schema.ENV_STATE_NAMES.index("nb_bearing")]
        ] *= -1
        observation[schema.KEY_ENV_STATE] = env_state
    batch = actor.preprocessor(observation)
    with torch.inference_mode():
        action = actor.policy.select_action(batch)
    return actor.postprocessor(action).cpu().numpy()


def smoke_flight(actor: PolicyActor) -> dict[str, Any]:
    """One episode of one fish on the short track, driven as ``lerobot-eval`` drives a policy.

    Raises:
        ZooError: an action was not finite.
    """
    from contextlib import closing

    from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
    from fishbot.rollout import rollout

    t0 = time.perf_counter()
    with closing(FishSchoolVectorEnv(n_fish=1, task=SMOKE_TASK, observe_fpv=True)) as env:
        episode = rollout(env, actor, seed=0)
        n_gates = int(env.school.track.n_targets)
    if not np.isfinite(episode.actions).all():
        raise ZooError(f"{actor.name}: the smoke flight produced non-finite actions")
    gates = int(np.asarray(episode.final_info["gates_passed"])[0])
    return {
        "task": SMOKE_TASK,
        "gates_passed": gates,
        "n_gates": n_gates,
        "steps": len(episode),
        "wall_s": round(time.perf_counter() - t0, 2),
    }


@dataclass
class Verified:
    """What :func:`verify_entry` checked."""

    entry: ZooEntry
    folder: Path
    max_action_error: float
    """Largest absolute difference of the reference actions from the registry's."""
    smoke: dict[str, Any] | None


def verify_entry(entry: ZooEntry, folder: Path, zoo_dir: Path, *, smoke: bool = True) -> Verified:
    """Hashes, finite weights, strict load, reference actions, and (``smoke``) a flight, in that order.

    Raises:
        ZooError: the first check that fails, in one sentence.
    """
    check_files(entry, folder)
    try:
        check_weights(folder)  # every tensor, not only those the reference actions exercise
    except ValueError as e:
        raise ZooError(f"{entry.ref}: {e}") from None
    load_strict(entry, folder)
    if not entry.reference_actions:
        raise ZooError(f"{entry.ref} has no reference actions in the registry; run fishbot-zoo update")
    expected = np.asarray(entry.reference_actions, dtype=np.float64)
    actor = load_actor(folder)
    got = reference_actions(actor, load_reference_frames(zoo_dir)).astype(np.float64)
    if got.shape != expected.shape:
        raise ZooError(
            f"{entry.ref}: actions of shape {got.shape} on the reference frames, "
            f"the registry has {expected.shape}"
        )
    err = np.abs(got - expected)
    if (err > STORED_TOL["atol"] + STORED_TOL["rtol"] * np.abs(expected)).any():
        raise ZooError(
            f"{entry.ref} loads but acts differently on the reference frames (max error {err.max():.2e}); "
            "the code changed what these weights compute"
        )
    return Verified(entry, folder, float(err.max()), smoke_flight(actor) if smoke else None)
