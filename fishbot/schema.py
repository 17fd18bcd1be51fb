"""The one home of fishbot's action/state schema and LeRobot feature keys.

The env's spaces, the expert, the recorder and the policies all read these; nothing else
restates them.
"""

from __future__ import annotations

import numpy as np

ACTION_NAMES = ("u", "v", "w", "r")
"""Action: body-frame velocity command — surge u, sway v, heave w (m/s) and yaw rate r (rad/s)."""
ACTION_LOW = np.array([-0.5, -0.5, -0.5, -1.0], dtype=np.float32)
"""Lower bounds of the action (out-of-bound actions are clipped to these)."""
ACTION_HIGH = np.array([1.5, 0.5, 0.5, 1.0], dtype=np.float32)
"""Upper bounds of the action."""

STATE_NAMES = ("u", "v", "w", "p", "q", "r", "roll", "pitch")
"""``observation.state``: body velocities [u, v, w] (m/s), [p, q, r] (rad/s), roll and pitch (rad).

Position and yaw are left out on purpose: a vision policy must not read where the gates are.
"""

ENV_STATE_NAMES = ("lane", "nb_range", "nb_bearing")
"""``observation.environment_state``: what a fish knows of its school, all dimensionless in [-1, 1].

``lane`` is its lane slot in the formation (the lateral offset of its lane in the gate opening divided
by the lane spacing, + left: -1, 0, +1 for three fish; 0 for a fish alone); ``nb_range`` the range of
its nearest neighbour divided by the sensing range (1: none within range); ``nb_bearing`` that
neighbour's bearing in the fish's heading frame divided by π (+ left; 0 when none). The physical
sensor (range, noise) is documented in docs/simulator.md.
"""

GATE_POSE_NAMES = ("r", "theta", "psi", "phi_rel")
"""Gate-pose label [r, θ, ψ, φ_rel] of the next gate in the fish body frame (Bonatti et al. 2020)."""
GATE_POSE_RANGES = np.array(
    [[0.1, 20.0], [-0.668, 0.668], [np.pi / 2 - 0.668, np.pi / 2 + 0.668], [-np.pi, 0.0]], dtype=np.float32
)
"""Bonatti's ranges of the label components (used to map them to [-1, 1] where a policy wants it)."""

# LeRobot keys (dataset and policy side) and the env-side names lerobot-eval maps to them.
KEY_IMAGE = "observation.images.fpv"
KEY_STATE = "observation.state"
KEY_GATE_POSE = "observation.gate_pose"
KEY_ENV_STATE = "observation.environment_state"
KEY_ACTION = "action"
ENV_KEY_PIXELS = "pixels"
"""Env observation key of the camera dict (gymnasium pixel-observation convention)."""
ENV_CAMERA = "fpv"
"""Name of the first-person camera inside ``obs[ENV_KEY_PIXELS]``."""
ENV_KEY_IMAGE = f"{ENV_KEY_PIXELS}/{ENV_CAMERA}"
"""The env-side image key as LeRobot's ``features_map`` spells it (nested dict path)."""
ENV_KEY_STATE = "agent_pos"
ENV_KEY_GATE_POSE = "gate_pose"
ENV_KEY_ENV_STATE = "environment_state"
"""Env observation key of :data:`ENV_STATE_NAMES` (LeRobot maps it to ``observation.environment_state``)."""
KEY_GATE_POSE_VALID = "observation.gate_pose_valid"
"""1.0 where ``observation.gate_pose`` is a real label, 0.0 on frames recorded without labels."""
KEY_GATE_POSE_NEXT = "observation.gate_pose_next"
"""Gate-pose label (:data:`GATE_POSE_NAMES`, same body-frame convention) of the gate after each fish's
target gate in the track's sequence (laps wrap: a circle's last gate of a lap is followed by its gate 0
of the next lap). Training only, like ``observation.gate_pose``."""
KEY_GATE_POSE_NEXT_VALID = "observation.gate_pose_next_valid"
"""1.0 where the sequence has a gate after the target and the frame is labelled; 0.0 otherwise (the last
gate of the run, a finished fish, an unlabelled frame), and then ``observation.gate_pose_next`` is a copy
of the target's own label as recorded (zeros on an unlabelled frame)."""
ENV_KEY_GATE_POSE_NEXT = "gate_pose_next"
"""Env observation key of the next gate's label (LeRobot maps it to ``observation.gate_pose_next``)."""
ENV_KEY_GATE_POSE_NEXT_VALID = "gate_pose_next_valid"
"""Env observation key of its flag (LeRobot maps it to ``observation.gate_pose_next_valid``)."""
LABEL_FLAGS = {KEY_GATE_POSE: KEY_GATE_POSE_VALID, KEY_GATE_POSE_NEXT: KEY_GATE_POSE_NEXT_VALID}
"""Each gate label and the flag that says on which frames it is real (its stats cover those only)."""
_GATE_POSE_MIRROR = ((1, -1.0, 0.0), (3, -1.0, -np.pi))
MIRROR: dict[str, tuple[tuple[int, float, float], ...]] = {
    KEY_ACTION: ((1, -1.0, 0.0), (3, -1.0, 0.0)),
    KEY_GATE_POSE: _GATE_POSE_MIRROR,
    KEY_GATE_POSE_NEXT: _GATE_POSE_MIRROR,
    KEY_STATE: ((1, -1.0, 0.0), (3, -1.0, 0.0), (5, -1.0, 0.0), (6, -1.0, 0.0)),
    KEY_ENV_STATE: ((0, -1.0, 0.0), (2, -1.0, 0.0)),
}
"""What mirroring the camera image left to right does to the targets, as ``(index, scale, offset)``
in raw units: sway ``v`` and yaw rate ``r`` change sign; the gate's azimuth ``θ`` changes sign and its
relative yaw maps ``φ_rel → −φ_rel − π`` (a squarely faced gate, −π/2, stays), in the target gate's
label and the next gate's alike; in the state, sway, roll rate, yaw rate and roll change sign; the lane
slot and the neighbour's bearing change sign. Surge, heave, pitch and the polar angle are unchanged.
The world is mirrored about the fish's x–z plane, so the expert's command for the mirrored scene is the
mirrored command."""
KEY_REWARD = "next.reward"
KEY_DONE = "next.done"


FPV_HEIGHT = 64
"""Default FPV image height (pixels): Bonatti et al.'s CM-VAE input size."""
FPV_WIDTH = 64
"""Default FPV image width (pixels)."""


def dataset_features(
    fpv_height: int = FPV_HEIGHT, fpv_width: int = FPV_WIDTH, image_dtype: str = "video"
) -> dict[str, dict]:
    """The LeRobot feature schema of every fishbot dataset (the recorder writes exactly this).

    ``observation.environment_state`` and then ``observation.gate_pose_next`` (with its flag) were
    added after the first recordings; a recording made before lacks them (it still loads, and trains
    every policy that does not read them), and the recorder never merges a part without them into one
    with them.

    Args:
        fpv_height: FPV image height (pixels).
        fpv_width: FPV image width (pixels).
        image_dtype: ``"video"`` (encoded mp4) or ``"image"`` (lossless PNG inside the parquet).
    """
    if image_dtype not in ("video", "image"):
        raise ValueError(f"image_dtype must be 'video' or 'image', got {image_dtype!r}")
    return {
        KEY_IMAGE: {
            "dtype": image_dtype,
            "shape": (fpv_height, fpv_width, 3),
            "names": ["height", "width", "channels"],
        },
        KEY_STATE: {"dtype": "float32", "shape": (len(STATE_NAMES),), "names": list(STATE_NAMES)},
        KEY_ENV_STATE: {"dtype": "float32", "shape": (len(ENV_STATE_NAMES),), "names": list(ENV_STATE_NAMES)},
        KEY_GATE_POSE: {"dtype": "float32", "shape": (len(GATE_POSE_NAMES),), "names": list(GATE_POSE_NAMES)},
        KEY_GATE_POSE_VALID: {"dtype": "float32", "shape": (1,), "names": ["labelled"]},
        KEY_GATE_POSE_NEXT: {
            "dtype": "float32",
            "shape": (len(GATE_POSE_NAMES),),
            "names": list(GATE_POSE_NAMES),
        },
        KEY_GATE_POSE_NEXT_VALID: {"dtype": "float32", "shape": (1,), "names": ["next_labelled"]},
        KEY_ACTION: {"dtype": "float32", "shape": (len(ACTION_NAMES),), "names": list(ACTION_NAMES)},
        KEY_REWARD: {"dtype": "float32", "shape": (1,), "names": None},
        KEY_DONE: {"dtype": "bool", "shape": (1,), "names": None},
    }
