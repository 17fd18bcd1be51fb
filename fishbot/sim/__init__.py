"""MuJoCo side of fishbot: the kinematic model, the scene, physics accessors, motion models.

Importing this package sets two process-wide environment variables, each only when it is unset,
because MuJoCo and Mesa read them once, when they load (see :func:`set_render_env_defaults`).
"""

from __future__ import annotations

import os

RENDER_ENV_DEFAULTS = {"MUJOCO_GL": "egl", "LP_NUM_THREADS": "0"}
"""Environment defaults applied at import (a value the user already set is kept)."""


def set_render_env_defaults() -> None:
    """Default ``MUJOCO_GL=egl`` and ``LP_NUM_THREADS=0`` in ``os.environ`` unless already set.

    ``MUJOCO_GL`` picks MuJoCo's GL backend when ``mujoco`` is first imported, so it must be set
    before that: ``egl`` renders headless (``glfw`` needs a display). Forkserver workers (LeRobot's
    async eval) inherit it. ``LP_NUM_THREADS=0`` makes Mesa's software rasteriser (llvmpipe, the
    fallback without a GPU) render in the calling thread: for 64×64 frames that is 1.3-1.5× faster
    than with worker threads, which also take the Python thread's core on small machines
    (``scripts/speed_env.py``). GPU drivers ignore it.
    """
    for name, value in RENDER_ENV_DEFAULTS.items():
        os.environ.setdefault(name, value)


set_render_env_defaults()
