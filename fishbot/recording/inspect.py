"""Looking at recorded data: a contact sheet of frames with their gate labels drawn on, an episode mp4.

The label is drawn where it says the gate is: the gate centre ``[r, θ, ψ]`` projected through the
FPV camera (pinhole, the scene's ``fpv_fovy``), so a glance shows whether labels and pixels agree.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from fishbot import schema
from fishbot.geometry import gate_point_from_label
from fishbot.sim.scene import SceneConfig

SCALE = 4
"""Upscaling of the 64×64 frames in the sheet and the video."""


def load_dataset(repo_id: str, root: str | Path, episodes: list[int] | None = None):  # noqa: ANN201
    """A recorded dataset, read with the pyav video backend (works without system FFmpeg)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(repo_id, root=root, episodes=episodes, video_backend="pyav")


def _to_uint8_hwc(image: object) -> np.ndarray:
    arr = np.asarray(image)
    if arr.ndim == 3 and arr.shape[0] == 3:
        arr = arr.transpose(1, 2, 0)
    if arr.dtype != np.uint8:
        arr = np.clip(arr * 255.0 + 0.5, 0, 255).astype(np.uint8)
    return np.ascontiguousarray(arr)


def project_label(label: np.ndarray, height: int, width: int, fovy_deg: float) -> tuple[float, float] | None:
    """Pixel (u, v) of the gate centre described by ``[r, θ, ψ, φ_rel]``; None if behind the camera."""
    x, y, z = gate_point_from_label(np.asarray(label, dtype=np.float64)).tolist()
    if x <= 0.05:
        return None
    f = (height / 2) / math.tan(math.radians(fovy_deg) / 2)
    return width / 2 - f * y / x, height / 2 - f * z / x


def annotate(image: np.ndarray, label: np.ndarray | None, lines: list[str], fovy_deg: float) -> np.ndarray:
    """Upscale one FPV frame, mark the labelled gate centre and print ``lines`` under it."""
    h, w = image.shape[:2]
    big = cv2.resize(image, (w * SCALE, h * SCALE), interpolation=cv2.INTER_NEAREST)
    if label is not None:
        uv = project_label(label, h, w, fovy_deg)
        if uv is not None:
            u, v = int(uv[0] * SCALE), int(uv[1] * SCALE)
            cv2.drawMarker(big, (u, v), (255, 255, 0), cv2.MARKER_CROSS, 18, 2)
    strip = np.full((14 * len(lines) + 6, big.shape[1], 3), 20, dtype=np.uint8)
    for k, text in enumerate(lines):
        cv2.putText(
            strip, text, (4, 14 * (k + 1)), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (235, 235, 235), 1, cv2.LINE_AA
        )
    return np.vstack([big, strip])


def _frame_panel(item: dict, fovy_deg: float) -> np.ndarray:
    label = np.asarray(item[schema.KEY_GATE_POSE], dtype=np.float64)
    labelled = float(np.asarray(item[schema.KEY_GATE_POSE_VALID]).reshape(-1)[0]) > 0.5
    a = np.asarray(item[schema.KEY_ACTION])
    lines = [
        f"ep {int(item['episode_index'])} frame {int(item['frame_index'])}",
        (
            f"r {label[0]:.1f} th {label[1]:+.2f} psi {label[2]:.2f} phi {label[3]:+.2f}"
            if labelled
            else "unlabelled"
        ),
        f"u {a[0]:+.2f} v {a[1]:+.2f} w {a[2]:+.2f} r {a[3]:+.2f}",
    ]
    if schema.KEY_ENV_STATE in item:  # recordings made before it was recorded lack it
        lane, nb_range, nb_bearing = np.asarray(item[schema.KEY_ENV_STATE], dtype=np.float64).tolist()
        lines.append(f"lane {lane:+.1f} nb {nb_range:.2f} at {nb_bearing:+.2f}")
    return annotate(_to_uint8_hwc(item[schema.KEY_IMAGE]), label if labelled else None, lines, fovy_deg)


def contact_sheet(dataset: object, path: str | Path, n: int = 16, columns: int = 4, seed: int = 0) -> Path:
    """Save a PNG grid of ``n`` frames sampled across the dataset, labels drawn on.

    Args:
        dataset: a ``LeRobotDataset``.
        path: output PNG.
        n: frames to show.
        columns: grid width.
        seed: which frames (evenly spread, jittered by this seed).
    """
    total = len(dataset)  # type: ignore[arg-type]
    rng = np.random.default_rng(seed)
    idx = np.clip(
        (np.linspace(0, total, n, endpoint=False) + rng.uniform(0, total / n, n)).astype(int), 0, total - 1
    )
    fovy = SceneConfig().fpv_fovy
    panels = [_frame_panel(dataset[int(i)], fovy) for i in idx]  # type: ignore[index]
    rows = []
    for start in range(0, len(panels), columns):
        row = panels[start : start + columns]
        row += [np.zeros_like(panels[0])] * (columns - len(row))
        rows.append(np.hstack(row))
    sheet = np.vstack(rows)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR))
    return path


def episode_video(dataset: object, episode: int, path: str | Path, fps: int | None = None) -> Path:
    """Write one episode's FPV frames (upscaled, label and action printed) as an H.264 mp4."""
    from fishbot.viz import write_video

    meta = dataset.meta  # type: ignore[attr-defined]
    ep = meta.episodes[episode]
    start, stop = int(ep["dataset_from_index"]), int(ep["dataset_to_index"])
    fovy = SceneConfig().fpv_fovy
    frames = (_frame_panel(dataset[i], fovy) for i in range(start, stop))  # type: ignore[index]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_video(frames, path, fps or meta.fps)
    return path
