"""The look shared by plots, maps and video frames: per-fish colours and outlined text."""

from __future__ import annotations

import cv2
import matplotlib
import numpy as np

GATE_COLOR = "tab:red"
FISH_COLORS: tuple[tuple[float, float, float], ...] = matplotlib.colormaps["tab10"].colors  # type: ignore[attr-defined]
"""Per-fish colours, shared by the plot lines and the video tile borders."""


def fish_color(i: int) -> tuple[float, float, float]:
    """Matplotlib RGB colour (0..1) of fish ``i``, skipping red (the gates' colour)."""
    palette = [c for j, c in enumerate(FISH_COLORS) if j != 3]  # tab10[3] is red
    return tuple(palette[i % len(palette)])  # type: ignore[return-value]


def fish_color_rgb255(i: int) -> tuple[int, int, int]:
    """RGB colour (0..255) of fish ``i`` for drawing on uint8 frames."""
    r, g, b = fish_color(i)
    return int(255 * r), int(255 * g), int(255 * b)


def put_text(
    img: np.ndarray,
    text: str,
    org: tuple[int, int],
    scale: float = 0.5,
    color: tuple[int, int, int] = (255, 255, 255),
    thickness: int = 1,
) -> None:
    """Draw ``text`` in place on an RGB uint8 image with a dark outline (readable on any background)."""
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(img, text, org, font, scale, (0, 0, 0), thickness + 2, cv2.LINE_AA)
    cv2.putText(img, text, org, font, scale, color, thickness, cv2.LINE_AA)
