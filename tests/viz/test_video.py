"""The mp4 writer and the frame composer (``fishbot.viz``)."""

import av
import numpy as np
import pytest

from fishbot import viz


def test_write_video_pads_odd_sizes_and_refuses_nothing(tmp_path):
    frames = [np.full((31, 45, 3), i * 20, dtype=np.uint8) for i in range(5)]
    path = viz.write_video(frames, tmp_path / "v.mp4", fps=10)
    with av.open(str(path)) as container:
        decoded = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    assert len(decoded) == 5 and decoded[0].shape == (32, 46, 3)
    with pytest.raises(ValueError, match="at least one frame"):
        viz.write_video([], tmp_path / "empty.mp4", fps=10)
    assert not (tmp_path / "empty.mp4").exists()
    with viz.VideoWriter(tmp_path / "w.mp4", fps=10) as writer:
        writer.write(frames[0])
        with pytest.raises(ValueError, match="differs"):
            writer.write(np.zeros((64, 64, 3), dtype=np.uint8))


def test_compose_frame_layout():
    fpvs = np.zeros((4, 64, 64, 3), dtype=np.uint8)
    frame = viz.compose_frame(np.zeros((240, 320, 3), dtype=np.uint8), fpvs, header="t", tile=160)
    # 3 rows x 2 columns of 160 px tiles, the panel scaled to 480 px high, one 28 px header line.
    assert frame.shape == (480 + 28, 640 + 2 * 160, 3)
    assert viz.fish_color_rgb255(0) != viz.fish_color_rgb255(1)
