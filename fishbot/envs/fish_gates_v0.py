"""``fishbot/FishGates-v0``: robotic fish swimming through gate frames, single- and multi-fish.

A behaviour change of this env makes a ``v1`` file next to this one; this one is not edited.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from fishbot.envs.school import FishSchool, SchoolConfig
from fishbot.envs.spaces import build_observation, single_spaces, validate_action

ENV_ID = "fishbot/FishGates-v0"
RENDER_CAMERAS = ("chase", "overview")
DEFAULT_SCHOOL_SIZE = 3
"""Fish in a school when neither ``n_fish`` nor ``num_envs`` is given (the paper's multi-fish runs)."""


def _school_config(config: SchoolConfig | None, options: dict[str, Any]) -> SchoolConfig:
    """The wrapper's :class:`SchoolConfig`: ``config`` (default: the field defaults) with ``options``."""
    return (config or SchoolConfig()).replace(**options)


def _check_render_args(render_mode: str | None, render_camera: str) -> None:
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
    if render_camera not in RENDER_CAMERAS:
        raise ValueError(f"render_camera must be one of {RENDER_CAMERAS}, got {render_camera!r}")


class FishGatesEnv(gym.Env):
    """One robotic boxfish swims through red rectangular gates, seeing only its first-person camera.

    The fish is a boxfish-like rigid body (0.32 m hull, tail and pectoral fins, keel) in an underwater
    MuJoCo scene (blue-green fog, haze, sandy seabed). Tracks are the paper's (§3.2): ``straight``
    (8 gates, 50 m), ``s_curve`` (10 gates, 90 m), ``circle`` (r = 16 m, 14 gates, start at the centre,
    3 laps = 42 passages), ``noisy_s_curve`` (15 gates, 140 m, random heights), plus ``short``
    (3 gates) and any :class:`~fishbot.tracks.TrackSpec` (e.g. :func:`~fishbot.tracks.random_track_spec`).

    ## Action space
    ``Box(low=[-0.5, -0.5, -0.5, -1.0], high=[1.5, 0.5, 0.5, 1.0], float32)``: the body-frame
    velocity command ``[u, v, w, r]`` — surge, sway, heave (m/s) and yaw rate (rad/s). Out-of-bound
    values are clipped to these bounds; a wrong shape or a NaN/inf raises ``ValueError``. Roll and
    pitch are self-stabilised. ``motion_mode="kinematic"`` integrates the command through the paper's
    kinematic model (Eq. 1-5); ``"dynamic"`` feeds it to the motion controller of a MuJoCo rigid body
    with the ellipsoid fluid model (added mass, drag), neutral buoyancy and thrust/torque servos.

    ## Observation space
    ``Dict`` with ``pixels: {fpv: uint8 (H, W, 3)}`` (when ``observe_fpv``), ``agent_pos: float32 (8,)``
    = ``[u, v, w, p, q, r, roll, pitch]``, when ``observe_school`` (default) ``environment_state:
    float32 (3,)`` in ``Box(-1, 1)`` = ``[lane, nb_range, nb_bearing]`` (what a fish knows of its school:
    its lane slot, + left, over the lane spacing, and its nearest neighbour's noisy range over the
    sensing range and bearing in its heading frame over π; a lone fish reads ``[0, 1, 0]``; see
    :func:`fishbot.envs.neighbours.school_awareness`) and, when ``observe_gate_pose``, ``gate_pose:
    float32 (4,)`` = ``[r, θ, ψ, φ_rel]`` of the next gate in the body frame (Bonatti's convention, see
    :func:`fishbot.geometry.gate_pose_label`), ``gate_pose_next: float32 (4,)``, the same label of the
    gate after it in the track's sequence (laps wrap), and ``gate_pose_next_valid: float32 (1,)``, 1
    where there is such a gate and 0 at the run's last gate (the label then copies ``gate_pose``).
    LeRobot maps them to ``observation.images.fpv``, ``observation.state``,
    ``observation.environment_state``, ``observation.gate_pose``, ``observation.gate_pose_next`` and
    ``observation.gate_pose_next_valid``.

    ## Rewards
    ``reward = reward_gate + reward_collision`` with ``reward_gate = 1 / n_gates`` per gate passed
    (``n_gates`` counts passages: laps × gates), so an episode's summed reward is the fraction of
    gates passed; ``reward_collision = -collision_penalty`` per new contact with a frame or a fish
    (default 0). Both terms are in ``info``.

    A gate counts only when the fish centre crosses the gate plane forwards inside the opening.
    A forward crossing outside the opening but within ``miss_window`` (3 m) of the centre skips it
    (``gates_missed``); backward crossings count for nothing. Contact onsets with a frame are
    ``gate_collisions``, with another fish ``fish_collisions``.

    ## Episode end
    Terminated when every gate has been passed (``is_success``) or the track's last gate was
    handled with misses (``track_end``), the fish leaves the arena (track box + 15 m,
    ``out_of_arena``), makes no progress towards its gate for ``stuck_time`` s (``stuck``), or the
    simulation diverges (NaN state, ``diverged``: the episode ends instead of the process).
    Truncated at ``max_episode_steps`` (default: the path length at 0.4 m/s plus 20 s).

    ## Info
    Every step: ``is_success``, ``gates_passed``, ``gates_missed``, ``n_gates``, ``collisions``,
    ``gate_collisions``, ``fish_collisions``, ``seabed_contacts``, ``fish_pose`` ``[x, y, z, roll,
    pitch, yaw]``, ``target_gate``, ``diverged``, ``termination``, ``reward_gate``,
    ``reward_collision``; at reset also ``randomization`` (the drawn values) when enabled.

    ## Arguments
    All keyword-only: ``config``, a :class:`~fishbot.envs.school.SchoolConfig` (default: its field
    defaults), and any of its fields as keyword arguments, which replace the config's (so
    ``gym.make("fishbot/FishGates-v0", task="circle")`` works); plus the wrapper's own
    ``render_mode`` and ``render_camera``. The fields:

    * ``task``: track name (``fishbot.tracks.TRACKS``) or a ``TrackSpec``. Default ``noisy_s_curve``.
    * ``motion_mode``: ``"kinematic"`` (default) or ``"dynamic"``.
    * ``fpv_width``, ``fpv_height``: FPV resolution (default 64 × 64).
    * ``observe_fpv``: include the image (default True; False is a fast state-only env).
    * ``observe_gate_pose``: include the privileged gate-pose label, and the next gate's with its flag
      (default False).
    * ``observe_school``: include ``environment_state``, the lane slot and the nearest neighbour's
      range and bearing (default True).
    * ``neighbour_sensor``: the range-and-bearing sensor, a
      :class:`~fishbot.envs.neighbours.NeighbourSensor` (default: 3 m range, 0.05 m and 0.05 rad noise;
      the noise is seeded by ``reset(seed=...)`` on a stream of its own).
    * ``randomize``: draw water colour, fog density, light, gate colour and start pose at each reset
      (default False).
    * ``randomization``: the ranges drawn from, a :class:`~fishbot.envs.randomization.Randomization`
      (default: its field defaults).
    * ``gate_width``, ``gate_height``: override the opening size (m).
    * ``control_dt`` (0.1 s), ``substeps`` (10): control period and physics substeps per step.
    * ``max_episode_steps``: time limit in steps.
    * ``task_params``: :class:`~fishbot.envs.task.TaskParams` (``stuck_time``, ``collision_penalty``...).
    * ``scene``: :class:`~fishbot.sim.scene.SceneConfig`, the look (water, fog, light, gate colour,
      distractor objects, camera noise and blur, camera sizes); its FPV size and timestep are replaced by
      ``fpv_width``/``fpv_height`` and ``control_dt / substeps``.
    * ``render_mode``: ``"rgb_array"`` or None (default).
    * ``render_camera``: ``"chase"`` (default) or ``"overview"``.
    * ``n_fish``: must be 1; :class:`FishSchoolVectorEnv` (``gym.make_vec``) swims more.

    ## Version History
    * v0: initial version. ``environment_state`` (``observe_school``, on by default) was added later
      without changing any other observation, reward, info or random draw for a seed; so were
      ``gate_pose_next`` and ``gate_pose_next_valid`` (with ``observe_gate_pose``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}  # noqa: RUF012  (gymnasium's contract)

    def __init__(
        self,
        *,
        config: SchoolConfig | None = None,
        render_mode: str | None = None,
        render_camera: str = "chase",
        **options: Any,
    ):
        # Every argument, for pickling: GL contexts cannot be pickled, so a copy is rebuilt from them.
        self._init_kwargs: dict[str, Any] = {
            "config": config,
            "render_mode": render_mode,
            "render_camera": render_camera,
        }
        self._init_kwargs |= options
        _check_render_args(render_mode, render_camera)
        school_config = _school_config(config, options)
        if school_config.n_fish != 1:
            raise ValueError(
                "FishGatesEnv is single-fish; use FishSchoolVectorEnv (gym.make_vec) for n_fish > 1"
            )
        self.school = FishSchool(school_config)
        self.render_mode = render_mode
        self.render_camera = render_camera
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.school.control_dt)}
        self.observation_space, self.action_space = single_spaces(self.school)
        self._max_episode_steps = self.school.max_episode_steps
        self.task = self.school.track.spec.name
        self.task_description = f"swim through the gates of the {self.task} track"

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        """Start an episode; ``seed`` makes it reproducible (gymnasium semantics)."""
        super().reset(seed=seed)
        s = self.school
        # All randomness comes from the env's np_random (seeded by gymnasium's reset); the neighbour
        # sensor's noise has its own stream, seeded from the same seed.
        s.rng = self.np_random
        s.reset(sensor_seed=seed)
        info = s.info(fish=0)
        if s.randomize:
            info["randomization"] = s.randomization_values
        return build_observation(s, 0), info

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
        """Apply one command ``[u, v, w, r]`` for one control step."""
        s = self.school
        if s.done[0]:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        out = s.step(validate_action(action, None))
        info = s.info(fish=0)
        info["reward_gate"] = float(out["reward_gate"][0])
        info["reward_collision"] = float(out["reward_collision"][0])
        return (
            build_observation(s, 0),
            float(out["reward"][0]),
            bool(out["terminated"][0]),
            bool(out["truncated"][0]),
            info,
        )

    def render(self) -> np.ndarray | None:
        """The ``render_camera`` view (rgb_array), or None without a render mode."""
        if self.render_mode is None:
            return None
        return self.school.render_chase(0) if self.render_camera == "chase" else self.school.render_overview()

    def close(self) -> None:
        """Free the renderers and the simulation."""
        self.school.close()

    def __getstate__(self) -> dict:
        # GL contexts cannot be pickled: carry the constructor arguments and rebuild.
        return {"init_kwargs": self._init_kwargs}

    def __setstate__(self, state: dict) -> None:
        type(self).__init__(self, **state["init_kwargs"])


class FishSchoolVectorEnv(VectorEnv):
    """N fish in one shared simulation, as a ``VectorEnv`` with ``num_envs = n_fish``.

    Each sub-env is one fish's view of the same scene (its own FPV camera), so a batch policy drives
    all fish and every fish counts as one episode in ``lerobot-eval``. Spaces, rewards, ``info``
    keys and episode ends are per fish and as documented on :class:`FishGatesEnv`; fish-fish
    contacts count as ``fish_collisions``. A fish that finishes is frozen in place as a ghost (no
    contacts, zero reward, ``terminated``/``truncated`` reported once); there is no autoreset: the
    episode of the whole school ends when every fish is done, and ``reset()`` restarts all of them.
    ``reset(seed=[...])`` seeds the scene from the first seed.

    ## Arguments
    All keyword-only, as on :class:`FishGatesEnv` (``config`` and its fields as keyword arguments,
    ``render_mode``, ``render_camera``), plus:

    * ``n_fish``: number of fish, the ``num_envs`` of this vector env (default: the config's when a
      ``config`` is given, else ``num_envs`` when given, else 3).
    * ``num_envs``: the fish count when ``n_fish`` is not given, so ``gym.make_vec(..., num_envs=N)``
      swims N fish.

    The other fields are those of :class:`~fishbot.envs.school.SchoolConfig`, documented there and on
    :class:`FishGatesEnv`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10, "autoreset_mode": AutoresetMode.DISABLED}  # noqa: RUF012

    def __init__(
        self,
        *,
        config: SchoolConfig | None = None,
        render_mode: str | None = None,
        render_camera: str = "chase",
        num_envs: int | None = None,
        **options: Any,
    ):
        # Every argument, for pickling: GL contexts cannot be pickled, so a copy is rebuilt from them.
        self._init_kwargs: dict[str, Any] = {
            "config": config,
            "render_mode": render_mode,
            "render_camera": render_camera,
        }
        self._init_kwargs |= {"num_envs": num_envs, **options}
        _check_render_args(render_mode, render_camera)
        if options.get("n_fish") is None:
            options.pop("n_fish", None)
            if config is None:
                options["n_fish"] = num_envs if num_envs is not None else DEFAULT_SCHOOL_SIZE
        self.school = FishSchool(_school_config(config, options))
        self.num_envs = self.school.n_fish
        self.render_mode = render_mode
        self.render_camera = render_camera
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.school.control_dt)}
        self.single_observation_space, self.single_action_space = single_spaces(self.school)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._max_episode_steps = self.school.max_episode_steps
        self.task = self.school.track.spec.name
        self.task_description = f"swim through the gates of the {self.task} track"
        self._np_random = None
        self._all_fish = np.ones(self.num_envs, dtype=bool)

    def _info(self, extra: dict | None = None) -> dict:
        info = self.school.info()
        if extra:
            info.update(extra)
        # gymnasium's vector-info masks: every fish has every key, every step (one shared array).
        info.update({f"_{k}": self._all_fish for k in list(info)})
        return info

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None) -> tuple[dict, dict]:
        """Start an episode for every fish; a list of seeds uses its first entry (one shared scene)."""
        if isinstance(seed, list | tuple):
            seed = seed[0] if len(seed) else None
        if seed is not None or self._np_random is None:
            self._np_random, _ = gym.utils.seeding.np_random(seed)
        s = self.school
        s.rng = self._np_random
        s.reset(sensor_seed=seed)
        info = self._info()
        if s.randomize:
            info["randomization"] = s.randomization_values
        return build_observation(s), info

    def step(self, actions: np.ndarray) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Apply one command (N, 4) for every fish; finished fish ignore theirs."""
        s = self.school
        out = s.step(validate_action(actions, s.n_fish))
        info = self._info({"reward_gate": out["reward_gate"], "reward_collision": out["reward_collision"]})
        return build_observation(s), out["reward"], out["terminated"], out["truncated"], info

    def render(self) -> tuple[np.ndarray, ...] | None:
        """Per-fish chase frames (or the overview frame once per fish)."""
        if self.render_mode is None:
            return None
        s = self.school
        if self.render_camera == "overview":
            frame = s.render_overview()
            return tuple(frame for _ in range(s.n_fish))
        return tuple(s.render_chase(i) for i in range(s.n_fish))

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Per-fish values of an attribute or method (what SyncVectorEnv.call gives LeRobot)."""
        if name == "render":
            frames = self.render()
            return frames if frames is not None else (None,) * self.num_envs
        value = getattr(self, name)
        if callable(value):
            value = value(*args, **kwargs)
        return tuple(value for _ in range(self.num_envs))

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """The attribute ``name`` once per fish (all fish share one env)."""
        return self.call(name)

    def close_extras(self, **kwargs: Any) -> None:
        """Free the renderers and the simulation."""
        self.school.close()

    def __getstate__(self) -> dict:
        return {"init_kwargs": self._init_kwargs}

    def __setstate__(self, state: dict) -> None:
        type(self).__init__(self, **state["init_kwargs"])
