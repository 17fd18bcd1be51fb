"""Video frames and H.264 mp4 writing.

* :func:`compose_frame`: one video frame, a main panel next to every fish's FPV image.
* :class:`VideoWriter` / :func:`write_video`: H.264 (``libx264``, ``yuv420p``) mp4 through PyAV,
  streamed frame by frame so long episodes never sit in memory.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from fractions import Fraction
from pathlib import Path
from types import TracebackType

import av
import cv2
import numpy as np

from fishbot.viz.style import fish_color_rgb255, put_text


def compose_frame(
    overview: np.ndarray,
    fpvs: Sequence[np.ndarray] | np.ndarray,
    header: str = "",
    tile_labels: Sequence[str] | None = None,
    dimmed: Sequence[bool] | np.ndarray | None = None,
    tile: int = 160,
    max_rows: int = 3,
    header_px: int = 28,
) -> np.ndarray:
    """One video frame: a main panel on the left, the FPV images as a tile grid on the right.

    FPV images are upscaled with nearest-neighbour (the policy sees their pixels) to ``tile`` ×
    ``tile``, stacked in columns of at most ``max_rows``, and framed in the fish's plot colour.
    The main panel (the overview camera, a :class:`TrackMap`, a chase view) is scaled (bilinear) to
    the grid's height and keeps its aspect ratio. The header goes in a black bar above both.

    Args:
        overview: (H, W, 3) uint8 main panel (e.g. the env's overview frame or a TrackMap render).
        fpvs: N (h, w, 3) uint8 FPV frames.
        header: text of the bar above the frame, one bar line per text line (e.g. time and gates).
        tile_labels: per-fish text drawn at the bottom of its tile (e.g. ``"fish 0  3/15"``; may
            hold several lines).
        dimmed: per-fish flag: darken the tile (a fish that is done).
        tile: FPV tile size in pixels.
        max_rows: tiles per column.
        header_px: height of one header line (pixels; keep it even).

    Returns:
        (H', W', 3) uint8 frame (even dimensions when ``tile`` is even).
    """
    n = len(fpvs)
    rows = max(1, min(n, max_rows))
    cols = max(1, math.ceil(n / rows))
    grid: np.ndarray = np.zeros((rows * tile, cols * tile, 3), dtype=np.uint8)
    border = max(2, tile // 40)
    for i, img in enumerate(fpvs):
        r, c = i % rows, i // rows
        t = cv2.resize(np.asarray(img, dtype=np.uint8), (tile, tile), interpolation=cv2.INTER_NEAREST)
        if dimmed is not None and dimmed[i]:
            t = (t.astype(np.uint16) * 2 // 5).astype(np.uint8)
        cv2.rectangle(t, (0, 0), (tile - 1, tile - 1), fish_color_rgb255(i), border)
        if tile_labels is not None:
            for k, line in enumerate(reversed(tile_labels[i].splitlines())):
                put_text(t, line, (6, tile - 8 - 16 * k), scale=0.42, color=fish_color_rgb255(i))
        grid[r * tile : (r + 1) * tile, c * tile : (c + 1) * tile] = t
    oh, ow = overview.shape[:2]
    height = max(grid.shape[0], oh)
    width = round(ow * height / oh / 2) * 2
    ov = cv2.resize(np.asarray(overview, dtype=np.uint8), (width, height), interpolation=cv2.INTER_LINEAR)
    if grid.shape[0] < height:
        grid = np.pad(grid, ((0, height - grid.shape[0]), (0, 0), (0, 0)))
    frame = np.concatenate([ov, grid], axis=1)
    lines = header.splitlines()
    if lines:
        bar = np.zeros((header_px * len(lines), frame.shape[1], 3), dtype=np.uint8)
        for k, line in enumerate(lines):
            put_text(bar, line, (8, header_px * (k + 1) - 9), scale=0.55)
        frame = np.concatenate([bar, frame], axis=0)
    return np.ascontiguousarray(frame)


def pad_even(frame: np.ndarray) -> np.ndarray:
    """Pad an (H, W, 3) frame with black at the bottom/right so both sizes are even (yuv420p needs it)."""
    h, w = frame.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return frame
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)))


class VideoWriter:
    """Stream RGB uint8 frames into an H.264 mp4 (PyAV, ``libx264``, ``yuv420p``).

    The size is fixed by the first frame (padded to even sizes); later frames must match it.
    Use as a context manager, or call :meth:`close`.

    Args:
        path: output ``.mp4`` path (parent folders are created).
        fps: frames per second of playback.
        crf: x264 constant rate factor (lower is better quality; 18-28 is sensible).
        preset: x264 speed preset; ``veryfast`` encodes about twice as fast as the default
            ``medium`` with no larger files for these flat-coloured frames.
    """

    def __init__(self, path: str | Path, fps: float, crf: int = 23, preset: str = "veryfast"):
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be a positive number, got {fps!r}")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fps = fps
        self.crf = crf
        self.preset = preset
        self.n_frames = 0
        self._container = av.open(str(self.path), mode="w")
        self._stream: av.VideoStream | None = None

    def write(self, frame: np.ndarray) -> None:
        """Append one (H, W, 3) uint8 RGB frame."""
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3:
            raise ValueError(f"frame must be (H, W, 3) RGB, got shape {frame.shape}")
        frame = pad_even(np.ascontiguousarray(frame, dtype=np.uint8))
        if self._stream is None:
            rate = Fraction(self.fps).limit_denominator(1001)
            stream = self._container.add_stream("libx264", rate=rate)
            stream.width, stream.height = frame.shape[1], frame.shape[0]
            stream.pix_fmt = "yuv420p"
            stream.options = {"crf": str(self.crf), "preset": self.preset}
            self._stream = stream
        elif (frame.shape[1], frame.shape[0]) != (self._stream.width, self._stream.height):
            raise ValueError(
                f"frame size {frame.shape[1]}x{frame.shape[0]} differs from the video's "
                f"{self._stream.width}x{self._stream.height}"
            )
        vf = av.VideoFrame.from_ndarray(frame, format="rgb24")
        for packet in self._stream.encode(vf):
            self._container.mux(packet)
        self.n_frames += 1

    def close(self) -> None:
        """Flush the encoder and close the file (a video without frames is deleted)."""
        if self._container is None:
            return
        if self._stream is not None:
            for packet in self._stream.encode():
                self._container.mux(packet)
        self._container.close()
        self._container = None  # type: ignore[assignment]
        if self._stream is None:
            self.path.unlink(missing_ok=True)  # no frames: leave no unplayable file behind

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def write_video(
    frames: Iterable[np.ndarray], path: str | Path, fps: float, crf: int = 23, preset: str = "veryfast"
) -> Path:
    """Write RGB uint8 frames (an iterable, consumed once) to an H.264 mp4.

    Args:
        frames: (H, W, 3) uint8 frames, all the same size (odd sizes are padded to even).
        path: output ``.mp4`` path.
        fps: playback frames per second.
        crf: x264 constant rate factor.
        preset: x264 speed preset.

    Returns:
        The path written.

    Raises:
        ValueError: no frames, or frames of different sizes.
    """
    with VideoWriter(path, fps, crf=crf, preset=preset) as writer:
        for frame in frames:
            writer.write(frame)
        if writer.n_frames == 0:
            raise ValueError("write_video needs at least one frame")
    return writer.path
