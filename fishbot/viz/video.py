"""Video frames and H.264 mp4 writing.

* :func:`compose_frame`: one video frame, a main panel next to every fish's FPV image.
* :class:`VideoWriter` / :func:`write_video`: H.264 (``libx264``, ``yuv420p``) mp4 through PyAV,
  streamed frame by frame so long episodes never sit in memory, encoded on a background thread.
"""

from __future__ import annotations

import math
import queue
import threading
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
    oh, ow = overview.shape[:2]
    height = max(rows * tile, oh)
    width = round(ow * height / oh / 2) * 2
    lines = header.splitlines()
    bar_h = header_px * len(lines)
    # One buffer, every part drawn in place: no concatenations or pads of full frames.
    frame = np.zeros((bar_h + height, width + cols * tile, 3), dtype=np.uint8)
    ov = np.asarray(overview, dtype=np.uint8)
    panel = frame[bar_h:, :width]
    if (width, height) == (ow, oh):
        panel[:] = ov  # what a same-size bilinear resize gives, without the pass
    else:
        cv2.resize(ov, (width, height), dst=panel, interpolation=cv2.INTER_LINEAR)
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
        y0, x0 = bar_h + r * tile, width + c * tile
        frame[y0 : y0 + tile, x0 : x0 + tile] = t
    if lines:
        bar = frame[:bar_h]
        for k, line in enumerate(lines):
            put_text(bar, line, (8, header_px * (k + 1) - 9), scale=0.55)
    return frame


def pad_even(frame: np.ndarray) -> np.ndarray:
    """Pad an (H, W, 3) frame with black at the bottom/right so both sizes are even (yuv420p needs it)."""
    h, w = frame.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return frame
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)))


class VideoWriter:
    """Stream RGB uint8 frames into an H.264 mp4 (PyAV, ``libx264``, ``yuv420p``).

    The size is fixed by the first frame (padded to even sizes); later frames must match it.
    Encoding runs on a background thread (PyAV releases the GIL while x264 works), so a caller's
    next frame is simulated while the last one is encoded; an encoder error is raised by the next
    :meth:`write` or by :meth:`close`. Use as a context manager, or call :meth:`close`.

    Args:
        path: output ``.mp4`` path (parent folders are created).
        fps: frames per second of playback.
        crf: x264 constant rate factor (lower is better quality; 18-28 is sensible).
        preset: x264 speed preset; ``veryfast`` encodes about twice as fast as the default
            ``medium`` with no larger files for these flat-coloured frames.
    """

    QUEUE_FRAMES = 8
    """Frames waiting for the encoder at most (a caller faster than x264 waits for it)."""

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
        self._queue: queue.Queue[np.ndarray | None] = queue.Queue(maxsize=self.QUEUE_FRAMES)
        self._worker: threading.Thread | None = None
        self._error: BaseException | None = None

    def write(self, frame: np.ndarray) -> None:
        """Append one (H, W, 3) uint8 RGB frame (the writer keeps no reference to it)."""
        self._raise_encoder_error()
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
            self._worker = threading.Thread(target=self._encode_loop, name="VideoWriter", daemon=True)
            self._worker.start()
        elif (frame.shape[1], frame.shape[0]) != (self._stream.width, self._stream.height):
            raise ValueError(
                f"frame size {frame.shape[1]}x{frame.shape[0]} differs from the video's "
                f"{self._stream.width}x{self._stream.height}"
            )
        # cv2's SIMD RGB -> I420 (BT.601, limited range, as swscale's default) costs a quarter of
        # what handing rgb24 frames to the encoder's swscale does; it is also the writer's own copy.
        self._queue.put(cv2.cvtColor(frame, cv2.COLOR_RGB2YUV_I420))
        self.n_frames += 1

    def _encode_loop(self) -> None:
        """The encoder thread: I420 frames from the queue into the stream, until a None."""
        stream, container = self._stream, self._container
        assert stream is not None
        while (yuv := self._queue.get()) is not None:
            if self._error is not None:
                continue  # keep draining, so a writer never blocks on a full queue
            try:
                for packet in stream.encode(av.VideoFrame.from_ndarray(yuv, format="yuv420p")):
                    container.mux(packet)
            except BaseException as e:  # raised in the caller's thread by write/close
                self._error = e

    def _raise_encoder_error(self) -> None:
        if self._error is not None:
            raise RuntimeError(f"encoding {self.path} failed: {self._error}") from self._error

    def close(self) -> None:
        """Flush the encoder and close the file (a video without frames is deleted).

        Raises:
            RuntimeError: the encoder failed on some frame (the file is closed anyway).
        """
        if self._container is None:
            return
        try:
            if self._worker is not None:
                self._queue.put(None)
                self._worker.join()
            if self._stream is not None and self._error is None:
                for packet in self._stream.encode():
                    self._container.mux(packet)
        finally:
            self._container.close()
            self._container = None  # type: ignore[assignment]
            if self._stream is None:
                self.path.unlink(missing_ok=True)  # no frames: leave no unplayable file behind
        self._raise_encoder_error()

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
