"""Three exact, scoped speed-ups of LeRobot 0.6.1's episode writer for fishbot's 64×64 recordings.

Profiled on 64×64 frames on a 2-core CPU, LeRobot's ``save_episode`` spent ≈0.8 ms per frame
in ``embed_images`` (a row-by-row ``datasets.map``) and ≈0.45 ms in ``get_task_index`` (a pandas
lookup per frame); ``scripts/speed_recording.py`` prints the writing cost with and without them.

* ``embed_images`` only embeds ``datasets.Image`` columns; a dataset whose camera is stored as
  ``video`` has none, so skipping it there returns the identical table. With image columns it runs
  ``datasets``' ``embed_table_storage`` one row at a time through ``Dataset.map`` (≈1 ms a row, mostly
  schema conversions); here it runs once over the episode's whole table, which embeds the same bytes.
* A task's index never changes once assigned, so memoising ``get_task_index`` on one dataset's
  metadata gives identical indices.

* With ``streaming_encoding`` (frames go straight to the encoder, no PNG round trip), LeRobot's encoder
  thread tracks the video's stats over every frame with histogram quantiles (≈1.4 ms per frame). The
  stats LeRobot computes without streaming come from a fixed sample of the episode's frames; the
  tracker swapped in here keeps the frames and computes exactly those stats from exactly that sample,
  so a streamed recording's stats equal an unstreamed one's. Streaming also appends the video's stats
  after the other features' (LeRobot adds them once the encoder is done), which reorders the columns
  of ``meta/episodes``; they are put back in feature order, as LeRobot writes them without streaming.

All are applied only inside :func:`fast_episode_writes` and only to what they provably leave
unchanged (``tests/recording/test_recorder.py`` compares the written files with and without them).
Remove this module once upstream LeRobot makes the two calls cheap.
"""

from __future__ import annotations

import contextlib
import functools
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np

import datasets


class SampledImageStats:
    """Stand-in for ``RunningQuantileStats`` in LeRobot's streaming encoder thread.

    The thread feeds it each frame as ``(H*W, C)`` pixels; it keeps them and, at the end, computes the
    stats LeRobot's ``compute_episode_stats`` computes for an image feature: ``get_feature_stats`` over
    the frames ``sample_indices`` picks, as ``(N, C, H, W)`` ``uint8``. Built for one camera shape.
    """

    def __init__(self, shape: tuple[int, int, int]):
        from lerobot.datasets.compute_stats import auto_downsample_height_width

        # (C, H, W) of a frame as the thread hands it over: already downsampled as sample_images does
        self.shape = auto_downsample_height_width(np.empty(shape, dtype=np.uint8)).shape
        self.frames: list[np.ndarray] = []

    def update(self, batch: np.ndarray) -> None:
        """Keep one frame (its pixels as the encoder thread hands them over)."""
        c, h, w = self.shape
        self.frames.append(batch.reshape(h, w, c).transpose(2, 0, 1))

    def get_statistics(self) -> dict[str, np.ndarray]:
        """The stats of the sampled frames, as ``compute_episode_stats`` computes them."""
        from lerobot.datasets.compute_stats import DEFAULT_QUANTILES, get_feature_stats, sample_indices

        images = np.stack([self.frames[i] for i in sample_indices(len(self.frames))]).astype(np.uint8)
        return get_feature_stats(images, axis=(0, 2, 3), keepdims=True, quantile_list=DEFAULT_QUANTILES)


def _has_image_columns(dataset: datasets.Dataset) -> bool:
    return any(isinstance(f, datasets.features.Image) for f in dataset.features.values())


@contextlib.contextmanager
def fast_episode_writes(lerobot_dataset: Any) -> Iterator[None]:
    """Make ``lerobot_dataset.save_episode`` faster within the block, with identical output.

    It skips the no-op image embedding and looks task indices up once per task.
    """
    from lerobot.datasets import dataset_writer

    original_embed = dataset_writer.embed_images

    def embed_images(dataset: datasets.Dataset) -> datasets.Dataset:
        if not _has_image_columns(dataset):
            return dataset
        from datasets.table import embed_table_storage

        table = embed_table_storage(dataset.with_format("arrow")[:])
        embedded = datasets.Dataset(table, info=dataset.info.copy(), split=dataset.split)
        return embedded.with_format(**dataset.format)

    meta = lerobot_dataset.meta
    original_lookup = meta.get_task_index
    cache: dict[str, int] = {}

    @functools.wraps(original_lookup)
    def get_task_index(task: str) -> int | None:
        if task not in cache:
            index = original_lookup(task)
            if index is None:  # unknown tasks are not cached: they may be added later
                return None
            cache[task] = index
        return cache[task]

    from lerobot.datasets import compute_stats, video_utils

    original_tracker = compute_stats.RunningQuantileStats
    cameras = [k for k, f in meta.features.items() if f["dtype"] == "video"]
    if len(cameras) > 1:
        raise NotImplementedError("fast_episode_writes: the sampled stats tracker serves one camera")
    if cameras:
        h, w, c = meta.features[cameras[0]]["shape"]

        def tracker(*args: Any, **kwargs: Any) -> Any:
            # Only the encoder thread's own tracker: get_feature_stats uses the class too
            if sys._getframe(1).f_code is video_utils._CameraEncoderThread.run.__code__:
                return SampledImageStats((c, h, w))
            return original_tracker(*args, **kwargs)

        compute_stats.RunningQuantileStats = tracker

    original_save = meta.save_episode

    @functools.wraps(original_save)
    def save_episode(
        episode_index: int, episode_length: int, episode_tasks: list[str], episode_stats: dict, *args: Any
    ) -> Any:
        order = {k: i for i, k in enumerate(meta.features)}
        stats = {k: episode_stats[k] for k in sorted(episode_stats, key=lambda k: order.get(k, len(order)))}
        return original_save(episode_index, episode_length, episode_tasks, stats, *args)

    dataset_writer.embed_images = embed_images
    meta.get_task_index = get_task_index
    meta.save_episode = save_episode
    try:
        yield
    finally:
        dataset_writer.embed_images = original_embed
        meta.get_task_index = original_lookup
        meta.save_episode = original_save
        compute_stats.RunningQuantileStats = original_tracker
