"""Two exact, scoped speed-ups of LeRobot 0.6.1's episode writer for fishbot's 64×64 recordings.

Profiled on 64×64 frames on a 2-core CPU, LeRobot's ``save_episode`` spent ≈0.8 ms per frame
in ``embed_images`` (a row-by-row ``datasets.map``) and ≈0.45 ms in ``get_task_index`` (a pandas
lookup per frame); ``scripts/speed_recording.py`` prints the writing cost with and without them.

* ``embed_images`` only embeds ``datasets.Image`` columns; a dataset whose camera is stored as
  ``video`` has none, so skipping it there returns the identical table.
* A task's index never changes once assigned, so memoising ``get_task_index`` on one dataset's
  metadata gives identical indices.

Both are applied only inside :func:`fast_episode_writes` and only to what they provably leave
unchanged (``tests/recording/test_recorder.py`` compares the written files with and without them).
Remove this module once upstream LeRobot makes the two calls cheap.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator
from typing import Any

import datasets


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
        return original_embed(dataset) if _has_image_columns(dataset) else dataset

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

    dataset_writer.embed_images = embed_images
    meta.get_task_index = get_task_index
    try:
        yield
    finally:
        dataset_writer.embed_images = original_embed
        meta.get_task_index = original_lookup
