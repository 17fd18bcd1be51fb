"""Visualisation helpers: trajectory plots over a gate track, video frames and H.264 mp4 writing.

* :func:`plot_trajectories`: top view (x-y) of the gates and the fish paths, plus the height profile.
* :func:`compose_frame`: one video frame, the overview camera next to every fish's FPV image.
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
import matplotlib
import numpy as np

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from fishbot.geometry import gate_frames, track_polyline, track_progress
from fishbot.tracks import Track

GATE_COLOR = "tab:red"
FISH_COLORS = plt.get_cmap("tab10").colors
"""Per-fish colours, shared by the plot lines and the video tile borders."""


def fish_color(i: int) -> tuple[float, float, float]:
    """Matplotlib RGB colour (0..1) of fish ``i``, skipping red (the gates' colour)."""
    palette = [c for j, c in enumerate(FISH_COLORS) if j != 3]  # tab10[3] is red
    return tuple(palette[i % len(palette)])  # type: ignore[return-value]


def fish_color_rgb255(i: int) -> tuple[int, int, int]:
    """RGB colour (0..255) of fish ``i`` for drawing on uint8 frames."""
    r, g, b = fish_color(i)
    return int(255 * r), int(255 * g), int(255 * b)


# --- trajectory plot ---------------------------------------------------------------------------------
def plot_trajectories(
    track: Track,
    trajectories: Sequence[np.ndarray | Sequence[Sequence[float]]],
    path: str | Path,
    title: str | None = None,
    labels: Sequence[str] | None = None,
    show_heights: bool = True,
    dpi: int = 130,
) -> Path:
    """Save a PNG with the gates and the fish trajectories seen from above (x-y).

    Each gate is a red segment across its opening (``track.spec.gate.width``), perpendicular to
    its passage direction ``gate_yaw``, with an arrow along that direction and its index. Each fish
    is a coloured line with a circle at its start and a cross at its end. With ``show_heights`` a
    second panel shows each fish's height z against its progress along the track, and the gate
    openings (centre ± half the height) as red bars.

    Args:
        track: the track whose gates are drawn.
        trajectories: one (T, 3) array of [x, y, z] positions per fish (lists work too).
        path: output PNG path (parent folders are created).
        title: figure title; default: the track name.
        labels: legend label per fish; default ``fish i``.
        show_heights: add the z-profile panel.
        dpi: resolution of the saved figure.

    Returns:
        The path written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    trajs = [np.asarray(tr, dtype=np.float64).reshape(-1, 3) for tr in trajectories]
    labels = list(labels) if labels is not None else [f"fish {i}" for i in range(len(trajs))]
    gate = track.spec.gate
    gp, gy = np.asarray(track.gate_pos), np.asarray(track.gate_yaw)

    # Size the top view to the data's aspect so that equal axes leave little empty space.
    pts = np.vstack([gp[:, :2], track.start_pos[None, :2], *[tr[:, :2] for tr in trajs if len(tr)]])
    span = np.maximum(pts.max(axis=0) - pts.min(axis=0), 1.0) + 2 * gate.width
    width_in = 11.0
    top_in = float(np.clip(width_in * span[1] / span[0] + 1.0, 3.2, 8.0))
    z_in = 2.6
    if show_heights:
        fig, (ax, axz) = plt.subplots(
            2,
            1,
            figsize=(width_in, top_in + z_in),
            gridspec_kw={"height_ratios": [top_in, z_in]},
            constrained_layout=True,
        )
    else:
        fig, ax = plt.subplots(figsize=(width_in, top_in), constrained_layout=True)
        axz = None

    # Gates: opening segment, passage arrow, index.
    arrow_len = max(0.6 * gate.width, 0.02 * float(span.max()))
    for g, (p, yaw) in enumerate(zip(gp, gy, strict=True)):
        normal = np.array([math.cos(yaw), math.sin(yaw)])
        left = np.array([-math.sin(yaw), math.cos(yaw)])
        ends = np.stack([p[:2] - left * gate.width / 2, p[:2] + left * gate.width / 2])
        ax.plot(
            ends[:, 0],
            ends[:, 1],
            color=GATE_COLOR,
            lw=3,
            solid_capstyle="butt",
            zorder=3,
            label="gate" if g == 0 else None,
        )
        ax.annotate(
            "",
            xy=tuple(p[:2] + normal * arrow_len),
            xytext=tuple(p[:2]),
            arrowprops={"arrowstyle": "->", "color": GATE_COLOR, "lw": 1.2},
            zorder=3,
        )
        txt = p[:2] + left * (gate.width / 2 + 0.9)
        ax.text(txt[0], txt[1], str(g), color=GATE_COLOR, fontsize=8, ha="center", va="center", zorder=4)

    for i, (tr, label) in enumerate(zip(trajs, labels, strict=True)):
        if len(tr) == 0:
            continue
        c = fish_color(i)
        ax.plot(tr[:, 0], tr[:, 1], color=c, lw=1.3, label=label, zorder=2)
        ax.plot(tr[0, 0], tr[0, 1], "o", color=c, ms=6, mec="k", mew=0.6, zorder=5)
        ax.plot(tr[-1, 0], tr[-1, 1], "x", color=c, ms=7, mew=1.8, zorder=5)
    sx, sy = track.start_pos[:2]
    ax.plot(sx, sy, "k*", ms=10, label="start", zorder=6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or f"{track.spec.name}: {len(gp)} gates, {track.n_targets} passages")

    if axz is not None:
        pts, arc = track_polyline(track)
        for i, (tr, label) in enumerate(zip(trajs, labels, strict=True)):
            if len(tr) == 0:
                continue
            axz.plot(track_progress(track, tr), tr[:, 2], color=fish_color(i), lw=1.2, label=label)
        zc, s_gate = pts[1:, 2], arc[1:]
        axz.errorbar(
            s_gate,
            zc,
            yerr=gate.height / 2,
            fmt="_",
            color=GATE_COLOR,
            ms=10,
            capsize=3,
            lw=1.5,
            label="gate opening",
        )
        axz.set_xlabel("progress along the track (m)")
        axz.set_ylabel("z (m)")
        axz.grid(True, alpha=0.3)
        axz.legend(loc="best", fontsize=7, ncol=min(len(trajs) + 1, 5))
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


# --- video frames ------------------------------------------------------------------------------------
class TrackMap:
    """Schematic top view of a track for video frames (cv2): gates, trails, fish and a zoom inset.

    Drawn in vector style rather than rendered, so gates stay visible on long tracks (a 1.6 m gate
    is a few pixels in a 320 x 240 render of a 140 m track). The static part (gates, grid) is drawn
    once. The panel is ``height`` pixels tall and as wide as the track's aspect asks, between 4:3
    and ``max_aspect``; a zoom window following the school sits in the emptiest corner.

    Args:
        track: the track.
        height: panel height in pixels.
        max_aspect: widest panel (width / height).
        zoom_m: side of the zoom window (m); 0 disables the inset.
        zoom_px: side of the zoom inset (pixels).
    """

    BG = (18, 38, 48)
    GRID = (34, 60, 72)
    GATE = (235, 50, 40)
    GATE_DIM = (140, 50, 48)

    def __init__(
        self,
        track: Track,
        height: int = 480,
        max_aspect: float = 2.5,
        zoom_m: float = 10.0,
        zoom_px: int = 200,
    ):
        self.track = track
        lo, hi = track.bounds(margin=3.0)
        lo, hi = lo[:2], hi[:2]
        extent = np.maximum(hi - lo, 1.0)
        self.height = int(height)
        self.zoom_m = zoom_m
        self.zoom_px = int(zoom_px) if zoom_m > 0 else 0
        pad, margin = 14, 6
        natural = (self.height - 2 * pad) * extent[0] / extent[1] + 2 * pad  # width at full height
        side = self.zoom_px + 2 * margin if self.zoom_px else 0
        if natural + side <= max_aspect * self.height:
            # Room for a side column: the inset goes there, next to the track (square-ish tracks).
            self.width = int(round(max(4 / 3 * self.height, natural + side) / 2) * 2)
            map_w = self.width - side
            self.zoom_corner: tuple[int, int] = (self.width - self.zoom_px - margin, margin)
        else:
            self.width = int(round(max_aspect * self.height / 2) * 2)
            map_w = self.width
        self.scale = min((map_w - 2 * pad) / extent[0], (self.height - 2 * pad) / extent[1])
        self.centre = (lo + hi) / 2
        self.centre_px = (map_w / 2, self.height / 2)
        if self.zoom_px and map_w == self.width:
            self.zoom_corner = self._emptiest_corner()
        elif not self.zoom_px:
            self.zoom_corner = (0, 0)
        normals, lefts = gate_frames(track)
        self.normals, self.lefts = normals[:, :2], lefts[:, :2]
        self.background = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.background[:] = self.BG
        step = 10.0 if max(extent) > 40 else 5.0
        for gx in np.arange(math.floor(lo[0] / step) * step, hi[0] + step, step):
            x = self._px(np.array([[gx, 0.0]]), self.centre, self.scale, self.centre_px)[0, 0]
            cv2.line(self.background, (int(x), 0), (int(x), self.height - 1), self.GRID, 1)
        for gy in np.arange(math.floor(lo[1] / step) * step, hi[1] + step, step):
            y = self._px(np.array([[0.0, gy]]), self.centre, self.scale, self.centre_px)[0, 1]
            cv2.line(self.background, (0, int(y)), (self.width - 1, int(y)), self.GRID, 1)
        put_text(self.background, f"grid {step:g} m", (8, self.height - 10), scale=0.4, color=(150, 170, 180))

    @staticmethod
    def _px(xy: np.ndarray, centre: np.ndarray, scale: float, centre_px: tuple[float, float]) -> np.ndarray:
        """World xy (K, 2) to pixel coordinates (K, 2) float: ``centre`` lands on ``centre_px``, y up."""
        out = np.empty((len(xy), 2))
        out[:, 0] = centre_px[0] + (xy[:, 0] - centre[0]) * scale
        out[:, 1] = centre_px[1] - (xy[:, 1] - centre[1]) * scale
        return out

    def _emptiest_corner(self) -> tuple[int, int]:
        """Top-left pixel of the zoom inset: the corner that covers the least of the track's polyline."""
        if not self.zoom_px:
            return 0, 0
        line, _ = track_polyline(self.track)
        dense = [line[:1, :2]]
        for a, b in zip(line[:-1, :2], line[1:, :2], strict=True):
            k = max(2, int(np.linalg.norm(b - a) / 0.5))
            dense.append(a + np.linspace(0.0, 1.0, k)[:, None] * (b - a))
        pts = self._px(np.vstack(dense), self.centre, self.scale, self.centre_px)
        z, m = self.zoom_px, 6
        corners = [
            (m, m),
            (self.width - z - m, m),
            (m, self.height - z - m),
            (self.width - z - m, self.height - z - m),
        ]
        counts = []
        for x0, y0 in corners:
            inside = (
                (pts[:, 0] > x0 - 10)
                & (pts[:, 0] < x0 + z + 10)
                & (pts[:, 1] > y0 - 10)
                & (pts[:, 1] < y0 + z + 10)
            )
            counts.append(int(inside.sum()))
        return corners[int(np.argmin(counts))]

    def _draw(
        self,
        img: np.ndarray,
        centre: np.ndarray,
        scale: float,
        centre_px: tuple[float, float],
        poses: np.ndarray,
        trails: Sequence[np.ndarray],
        fish_r: int,
        targets: np.ndarray | None = None,
    ) -> None:
        """Draw gates, trails and fish onto ``img`` (in place): world ``centre`` at pixel ``centre_px``."""
        t = self.track
        half = t.spec.gate.width / 2
        if targets is None:
            upcoming = set(range(len(t.gate_pos)))
        else:
            first = int(np.min(targets))
            upcoming = {int(g) for g in t.sequence[first:]}
        for g, p3 in enumerate(t.gate_pos):
            p = p3[:2]
            ends = self._px(
                np.stack([p - self.lefts[g] * half, p + self.lefts[g] * half]), centre, scale, centre_px
            )
            tip = self._px((p + self.normals[g] * max(0.6, 6 / scale))[None], centre, scale, centre_px)[0]
            colour = self.GATE if g in upcoming else self.GATE_DIM
            a, b = ends.round().astype(int)
            cv2.line(img, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), colour, 2, cv2.LINE_AA)
            mid = ends.mean(axis=0).round().astype(int)
            tip_i = tip.round().astype(int)
            cv2.line(img, (int(mid[0]), int(mid[1])), (int(tip_i[0]), int(tip_i[1])), colour, 1, cv2.LINE_AA)
        for i, tr in enumerate(trails):
            if len(tr) > 1:
                pts = self._px(np.asarray(tr)[:, :2], centre, scale, centre_px).round().astype(np.int32)
                cv2.polylines(img, [pts.reshape(-1, 1, 2)], False, fish_color_rgb255(i), 1, cv2.LINE_AA)
        for i, pose in enumerate(poses):
            colour = fish_color_rgb255(i)
            p = self._px(pose[None, :2], centre, scale, centre_px)[0]
            head = p + np.array([math.cos(pose[5]), -math.sin(pose[5])]) * fish_r * 2.5
            pi, hi = p.round().astype(int), head.round().astype(int)
            cv2.circle(img, (int(pi[0]), int(pi[1])), fish_r, colour, -1, cv2.LINE_AA)
            cv2.line(img, (int(pi[0]), int(pi[1])), (int(hi[0]), int(hi[1])), colour, 2, cv2.LINE_AA)

    def render(
        self,
        poses: np.ndarray,
        trails: Sequence[np.ndarray] | None = None,
        targets: np.ndarray | None = None,
        follow: np.ndarray | None = None,
    ) -> np.ndarray:
        """The map panel for fish poses (N, 6) [x, y, z, roll, pitch, yaw].

        Args:
            poses: current fish poses.
            trails: per fish, (T, >=2) past positions (drawn as coloured lines).
            targets: per fish, index into ``track.sequence`` of its next gate; gates that every
                fish has passed for good are dimmed. None: all bright.
            follow: (N,) bool, the fish the zoom window follows (e.g. those still swimming);
                None or none set: all. The window widens (up to 4x) to keep them in view.

        Returns:
            (height, width, 3) uint8 RGB panel.
        """
        poses = np.asarray(poses, dtype=np.float64).reshape(-1, 6)
        trails = trails if trails is not None else []
        img = self.background.copy()
        self._draw(img, self.centre, self.scale, self.centre_px, poses, trails, 3, targets)
        if self.zoom_px:
            z = self.zoom_px
            inset = np.empty((z, z, 3), dtype=np.uint8)
            inset[:] = self.BG
            sel = (
                np.ones(len(poses), dtype=bool)
                if follow is None or not np.any(follow)
                else np.asarray(follow)
            )
            xy = poses[sel, :2]
            lo, hi = xy.min(axis=0), xy.max(axis=0)
            window = float(np.clip((hi - lo).max() + 4.0, self.zoom_m, 4 * self.zoom_m))
            recent = [np.asarray(tr)[-int(20 * window) :] for tr in trails]
            self._draw(inset, (lo + hi) / 2, z / window, (z / 2, z / 2), poses, recent, 3, targets)
            cv2.rectangle(inset, (0, 0), (z - 1, z - 1), (200, 210, 215), 1)
            put_text(inset, f"zoom {window:.0f} m", (6, 16), scale=0.4, color=(200, 210, 215))
            x0, y0 = self.zoom_corner
            img[y0 : y0 + z, x0 : x0 + z] = inset
        return img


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


def compose_frame(
    overview: np.ndarray,
    fpvs: Sequence[np.ndarray] | np.ndarray,
    header: str = "",
    tile_labels: Sequence[str] | None = None,
    dimmed: Sequence[bool] | None = None,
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
    grid = np.zeros((rows * tile, cols * tile, 3), dtype=np.uint8)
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


# --- mp4 -------------------------------------------------------------------------------------------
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
