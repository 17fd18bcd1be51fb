"""Trajectory plots (matplotlib): the gates seen from above with the fish paths, plus the height profile."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from fishbot.geometry import track_polyline, track_progress
from fishbot.tracks import Track
from fishbot.viz.style import GATE_COLOR, fish_color


def plot_trajectories(
    track: Track,
    trajectories: Sequence[np.ndarray | Sequence[Sequence[float]]],
    path: str | Path,
    title: str | None = None,
    labels: Sequence[str] | None = None,
    show_heights: bool = True,
    dpi: int = 130,
    failed: Sequence[bool] | None = None,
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
        failed: per fish, whether its run failed: its end gets a large black-edged red cross. With more
            than 8 fish the legend lists only the gates, start and failures.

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

    failed = list(failed) if failed is not None else [False] * len(trajs)
    many = len(trajs) > 8
    first_failure = True
    for i, (tr, label) in enumerate(zip(trajs, labels, strict=True)):
        if len(tr) == 0:
            continue
        c = fish_color(i)
        ax.plot(tr[:, 0], tr[:, 1], color=c, lw=1.0 if many else 1.3, label=None if many else label, zorder=2)
        ax.plot(tr[0, 0], tr[0, 1], "o", color=c, ms=6, mec="k", mew=0.6, zorder=5)
        ax.plot(tr[-1, 0], tr[-1, 1], "x", color=c, ms=7, mew=1.8, zorder=5)
        if failed[i]:
            ax.plot(
                tr[-1, 0],
                tr[-1, 1],
                "X",
                color=GATE_COLOR,
                ms=12,
                mec="k",
                mew=1.0,
                zorder=6,
                label="failed run" if first_failure else None,
            )
            first_failure = False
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
            axz.plot(
                track_progress(track, tr),
                tr[:, 2],
                color=fish_color(i),
                lw=1.2,
                label=None if many else label,
            )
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
        axz.legend(loc="best", fontsize=7, ncol=1 if many else min(len(trajs) + 1, 5))
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
