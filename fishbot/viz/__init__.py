"""Visualisation: trajectory plots over a gate track, the track map and video frames, mp4 writing.

* :mod:`fishbot.viz.plots`: :func:`plot_trajectories` (matplotlib), top view (x-y) of the gates
  and the fish paths, plus the height profile.
* :mod:`fishbot.viz.track_map`: :class:`TrackMap` (cv2), the schematic top view of a video frame.
* :mod:`fishbot.viz.video`: :func:`compose_frame` (a main panel next to every fish's FPV),
  :class:`VideoWriter` / :func:`write_video` (H.264 mp4 through PyAV, streamed frame by frame).
* :mod:`fishbot.viz.style`: per-fish colours and outlined text shared by all of them.
"""

from fishbot.viz.plots import plot_trajectories
from fishbot.viz.style import FISH_COLORS, GATE_COLOR, fish_color, fish_color_rgb255, put_text
from fishbot.viz.track_map import TrackMap
from fishbot.viz.video import VideoWriter, compose_frame, pad_even, write_video

__all__ = [
    "FISH_COLORS",
    "GATE_COLOR",
    "TrackMap",
    "VideoWriter",
    "compose_frame",
    "fish_color",
    "fish_color_rgb255",
    "pad_even",
    "plot_trajectories",
    "put_text",
    "write_video",
]
