"""The schematic top view of a track for video frames (cv2): gates, trails, fish and a zoom inset."""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from fishbot.geometry import gate_frames, track_polyline
from fishbot.tracks import Track
from fishbot.viz.style import fish_color_rgb255, put_text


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
        # Per gate, world xy of its two ends and its centre (K, 2): the static half of every frame.
        half = track.spec.gate.width / 2
        centres = track.gate_pos[:, :2]
        self._gate_ends = np.stack([centres - self.lefts * half, centres + self.lefts * half], axis=1)
        self._gate_centres = centres
        # The full map with its gates drawn, per set of dimmed gates (it changes once per gate passed).
        self._gate_layers: dict[frozenset[int], np.ndarray] = {}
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

    def _upcoming(self, targets: np.ndarray | None) -> frozenset[int]:
        """The gates still ahead of some fish (drawn bright): all when ``targets`` is None."""
        t = self.track
        if targets is None:
            return frozenset(range(len(t.gate_pos)))
        return frozenset(int(g) for g in t.sequence[int(np.min(targets)) :])

    def _draw_gates(
        self,
        img: np.ndarray,
        centre: np.ndarray,
        scale: float,
        centre_px: tuple[float, float],
        upcoming: frozenset[int],
    ) -> None:
        """Draw every gate (opening and a normal tick) onto ``img`` in place."""
        k = len(self._gate_centres)
        ends = self._px(self._gate_ends.reshape(-1, 2), centre, scale, centre_px).reshape(k, 2, 2)
        tips = self._px(self._gate_centres + self.normals * max(0.6, 6 / scale), centre, scale, centre_px)
        # Rounded once for all gates (the same numbers the per-gate rounding gave).
        ends_i = ends.round().astype(int).tolist()
        mids_i = ends.mean(axis=1).round().astype(int).tolist()
        tips_i = tips.round().astype(int).tolist()
        for g, ((a, b), mid, tip) in enumerate(zip(ends_i, mids_i, tips_i, strict=True)):
            colour = self.GATE if g in upcoming else self.GATE_DIM
            cv2.line(img, tuple(a), tuple(b), colour, 2, cv2.LINE_AA)
            cv2.line(img, tuple(mid), tuple(tip), colour, 1, cv2.LINE_AA)

    def _draw_fish(
        self,
        img: np.ndarray,
        centre: np.ndarray,
        scale: float,
        centre_px: tuple[float, float],
        poses: np.ndarray,
        trails: Sequence[np.ndarray],
        fish_r: int,
    ) -> None:
        """Draw trails, then fish (a disc and a heading tick) onto ``img`` in place."""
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

    def _gate_layer(self, upcoming: frozenset[int]) -> np.ndarray:
        """The background with the full map's gates drawn (cached per set of bright gates)."""
        layer = self._gate_layers.get(upcoming)
        if layer is None:
            layer = self.background.copy()
            self._draw_gates(layer, self.centre, self.scale, self.centre_px, upcoming)
            self._gate_layers[upcoming] = layer
        return layer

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
        upcoming = self._upcoming(targets)
        img = self._gate_layer(upcoming).copy()
        self._draw_fish(img, self.centre, self.scale, self.centre_px, poses, trails, 3)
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
            mid, zscale = (lo + hi) / 2, z / window
            self._draw_gates(inset, mid, zscale, (z / 2, z / 2), upcoming)
            self._draw_fish(inset, mid, zscale, (z / 2, z / 2), poses, recent, 3)
            cv2.rectangle(inset, (0, 0), (z - 1, z - 1), (200, 210, 215), 1)
            put_text(inset, f"zoom {window:.0f} m", (6, 16), scale=0.4, color=(200, 210, 215))
            x0, y0 = self.zoom_corner
            img[y0 : y0 + z, x0 : x0 + z] = inset
        return img
