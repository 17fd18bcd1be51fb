"""The shared simulation behind both env flavours: N fish, one MuJoCo scene, one track.

:class:`FishSchool` composes three parts the dm_control way: the scene's physics accessors
(:class:`~fishbot.sim.physics.FishPhysics`), one motion model for the motion mode
(:mod:`fishbot.sim.motion`) and the gate task (:class:`~fishbot.envs.task.GateTask`). The gymnasium
wrappers in :mod:`fishbot.envs.fish_gates_v0` (one fish as a ``gym.Env``, N fish as a
``gym.vector.VectorEnv``) only translate its per-fish arrays to their APIs.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from fishbot import schema
from fishbot.envs.neighbours import NOISE_STREAM, NeighbourSensor, lane_slots, school_awareness
from fishbot.envs.randomization import Randomization, RandomizationDraw
from fishbot.envs.task import GateTask, GateTracker, TaskParams, default_episode_steps
from fishbot.geometry import gate_pose_label
from fishbot.sim import kinematics
from fishbot.sim import scene as sc
from fishbot.sim.motion import MOTION_MODES, make_motion
from fishbot.sim.physics import FishPhysics
from fishbot.tracks import DEFAULT_TRACK, GateSize, TrackSpec, build_track, get_track_spec, with_gate_size

__all__ = ["MOTION_MODES", "FishSchool", "NeighbourSensor", "Randomization", "SchoolConfig"]

CAMERA_NOISE_STREAM = 0xC4A3
"""Second word of the FPV pixel noise's seed, ``[reset seed, CAMERA_NOISE_STREAM]``
(``SceneConfig.camera_noise``): a stream of its own, so the noise moves no other draw."""


@dataclass(frozen=True)
class SchoolConfig:
    """Every option of a fish-school simulation: the one place an env option is declared.

    :class:`FishSchool`, both gymnasium wrappers (:class:`~fishbot.envs.fish_gates_v0.FishGatesEnv`,
    :class:`~fishbot.envs.fish_gates_v0.FishSchoolVectorEnv`, also through ``gym.make`` keyword
    arguments) and LeRobot's ``--env.type=fishbot`` (:meth:`fishbot.envs.configs.FishbotEnv.school_config`)
    take one of these; a new option is a field here, read by :class:`FishSchool`.
    """

    task: str | TrackSpec = DEFAULT_TRACK
    """Track name (``fishbot.tracks.TRACKS``, ``random:<seed>,...``, ``<file>.json``) or a ``TrackSpec``."""
    n_fish: int = 1
    """Number of fish (>= 1)."""
    motion_mode: str = "kinematic"
    """``"kinematic"`` (the paper's Eq. 1-5) or ``"dynamic"`` (MuJoCo rigid body + motion controller)."""
    fpv_width: int = schema.FPV_WIDTH
    """FPV image width (pixels)."""
    fpv_height: int = schema.FPV_HEIGHT
    """FPV image height (pixels)."""
    observe_fpv: bool = True
    """The observation includes the FPV image (False: a fast state-only env)."""
    observe_gate_pose: bool = False
    """The observation includes the privileged gate-pose label, and the label of the gate after it with
    its flag (``gate_pose_next``, ``gate_pose_next_valid``)."""
    observe_school: bool = True
    """The observation includes ``environment_state``: the fish's lane slot and the range and bearing
    of its nearest neighbour (``neighbour_sensor``)."""
    neighbour_sensor: NeighbourSensor | None = None
    """The neighbour sensor's range and noise (default :class:`NeighbourSensor`)."""
    randomize: bool = False
    """Draw ``randomization`` (water, fog, light, gate colour, start pose) at every reset."""
    randomization: Randomization | None = None
    """The randomisation ranges (default :class:`Randomization`)."""
    gate_width: float | None = None
    """Opening width override (m)."""
    gate_height: float | None = None
    """Opening height override (m)."""
    control_dt: float = 0.1
    """Control period (s), in (0, 1]."""
    substeps: int = 10
    """Physics steps per control step."""
    max_episode_steps: int | None = None
    """Time limit in steps (default: the path length at 0.4 m/s plus 20 s)."""
    task_params: TaskParams | None = None
    """The episode rules (default :class:`TaskParams`)."""
    scene: sc.SceneConfig | None = None
    """Look and sensors (its FPV size and timestep are replaced by the fields above)."""

    def replace(self, **options: Any) -> SchoolConfig:
        """A copy with ``options`` changed.

        Raises:
            TypeError: an option that is not a field (the message lists the fields).
        """
        unknown = sorted(set(options) - {f.name for f in fields(self)})
        if unknown:
            raise TypeError(
                f"unknown env option(s) {unknown}; the options are {[f.name for f in fields(self)]}"
            )
        return dataclasses.replace(self, **options) if options else self


class FishSchool:
    """N fish swimming one track in one shared MuJoCo simulation.

    The wrappers' user documentation is on :class:`fishbot.envs.fish_gates_v0.FishGatesEnv`.

    Args:
        config: every option (:class:`SchoolConfig`); default: its field defaults.
        **options: fields of :class:`SchoolConfig` that replace the config's.
    """

    def __init__(self, config: SchoolConfig | None = None, **options: Any):
        config = (config or SchoolConfig()).replace(**options)
        self.config = config
        task, n_fish, motion_mode = config.task, config.n_fish, config.motion_mode
        gate_width, gate_height = config.gate_width, config.gate_height
        control_dt, substeps, max_episode_steps = config.control_dt, config.substeps, config.max_episode_steps
        observe_fpv, observe_gate_pose = config.observe_fpv, config.observe_gate_pose
        observe_school, neighbour_sensor = config.observe_school, config.neighbour_sensor
        randomize, randomization = config.randomize, config.randomization
        task_params, scene = config.task_params, config.scene
        fpv_width, fpv_height = config.fpv_width, config.fpv_height
        spec = get_track_spec(task) if isinstance(task, str) else task
        if not isinstance(spec, TrackSpec):
            raise TypeError(f"task must be a track name or a TrackSpec, got {type(task).__name__}")
        if gate_width is not None or gate_height is not None:
            spec = with_gate_size(
                spec,
                GateSize(
                    width=spec.gate.width if gate_width is None else gate_width,
                    height=spec.gate.height if gate_height is None else gate_height,
                    bar=spec.gate.bar,
                ),
            )
        if not isinstance(n_fish, int | np.integer) or n_fish < 1:
            raise ValueError(f"n_fish must be an integer >= 1, got {n_fish!r}")
        if motion_mode not in MOTION_MODES:
            raise ValueError(f"motion_mode must be one of {MOTION_MODES}, got {motion_mode!r}")
        if not (math.isfinite(control_dt) and 0 < control_dt <= 1.0):
            raise ValueError(f"control_dt must be in (0, 1] s, got {control_dt!r}")
        if not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
        if neighbour_sensor is not None and not isinstance(neighbour_sensor, NeighbourSensor):
            raise TypeError(
                f"neighbour_sensor must be a NeighbourSensor or None, got {type(neighbour_sensor).__name__}"
            )
        limit = max_episode_steps
        if limit is not None and not (isinstance(limit, int) and limit >= 1):
            raise ValueError(f"max_episode_steps must be an integer >= 1 or None, got {max_episode_steps!r}")
        self.track = build_track(spec)  # validates the spec
        self.n_fish = int(n_fish)
        self.motion_mode = motion_mode
        self.observe_fpv = observe_fpv
        self.observe_gate_pose = observe_gate_pose
        self.observe_school = observe_school
        self.neighbour_sensor = neighbour_sensor or NeighbourSensor()
        self.randomize = randomize
        self.randomization = randomization or Randomization()
        self.control_dt = control_dt
        self.substeps = substeps
        self.scene_config = sc.SceneConfig(
            **{
                **asdict(scene or sc.SceneConfig()),
                "fpv_width": fpv_width,
                "fpv_height": fpv_height,
                "timestep": control_dt / substeps,
            }
        )
        self.lanes = sc.lane_offsets(self.n_fish, spec.gate)
        self.lane_slots = lane_slots(self.lanes, sc.lane_spacing(self.n_fish, spec.gate))
        self.default_start = sc.fish_start_poses(self.track, self.n_fish)
        cfg = self.scene_config
        self.physics = FishPhysics(
            sc.build_mjcf(self.track, self.n_fish, cfg),
            self.n_fish,
            (cfg.fpv_height, cfg.fpv_width),
            (cfg.overview_height, cfg.overview_width),
        )
        self.motion = make_motion(motion_mode, self.default_start, control_dt, substeps)
        self.task = GateTask(
            self.track,
            self.n_fish,
            self.lanes,
            task_params or TaskParams(),
            control_dt,
            max_episode_steps or default_episode_steps(self.track, control_dt),
        )
        self.rng = np.random.default_rng()
        self.sensor_rng = np.random.default_rng()  # the sensor noise's own stream: no other draw moves
        self.camera_rng = np.random.default_rng()  # the FPV pixel noise's own stream, likewise
        self._environment_state: np.ndarray | None = None
        self.randomization_values: dict[str, list[float] | float] = {}
        self._last_fpv: list[np.ndarray | None] = [None] * self.n_fish
        self._fpv_step = [0] * self.n_fish  # the step each cached frame was taken at

    # --- episode ----------------------------------------------------------------------------------
    def reset(self, seed: int | None = None, *, sensor_seed: int | None = None) -> None:
        """Start a new episode.

        Args:
            seed: re-seeds the school's generator (all fish share it); None keeps it going.
            sensor_seed: re-seeds the neighbour sensor's noise as ``[sensor_seed, NOISE_STREAM]`` and
                the FPV pixel noise as ``[sensor_seed, CAMERA_NOISE_STREAM]`` (default: ``seed``; the
                wrappers pass their reset seed here, as their ``np_random`` is the school's
                generator); None for both keeps them going.
        """
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        sensor_seed = seed if sensor_seed is None else sensor_seed
        if sensor_seed is not None:
            self.sensor_rng = np.random.default_rng([sensor_seed, NOISE_STREAM])
            self.camera_rng = np.random.default_rng([sensor_seed, CAMERA_NOISE_STREAM])
        self.task.reset()
        self._last_fpv = [None] * self.n_fish
        start = self.default_start.copy()
        self.physics.set_fish_contacts(slice(None), enabled=True)
        if self.randomize:
            draw = RandomizationDraw.sample(self.randomization, self.n_fish, self.rng)
            values = draw.info()
            if self.randomization.appearance:
                gate_rgb = np.clip(np.asarray(self.scene_config.gate_rgb) + draw.gate_rgb_jitter, 0, 1)
                self.physics.set_appearance(draw.water_rgb, draw.fog_end, draw.light, gate_rgb)
            else:
                values = {k: values[k] for k in ("start_dxy", "start_dyaw")}
            start = draw.start_poses(start)
            self.randomization_values = values
        self.physics.reset(start)
        self.motion.reset(self.physics)
        self._sense()

    def step(self, command: np.ndarray) -> dict[str, np.ndarray]:
        """Advance one control step.

        Args:
            command: (N, 4) float64 ``[u, v, w, r]`` within the bounds, as
                :func:`fishbot.envs.spaces.validate_action` returns it (fish already done ignore it).

        Returns:
            Per-fish arrays ``reward``, ``reward_gate``, ``reward_collision``, ``terminated``,
            ``truncated``, ``active``, ``newly_done`` (see :meth:`GateTask.step`).
        """
        active = ~self.task.done
        if not active.all():
            command = np.where(active[:, None], command, 0.0)
        prev = self.motion.poses
        diverged = self.motion.advance(self.physics, command, active)
        # A blown-up step leaves the poses as they were, so it never counts a gate.
        new = self.motion.poses
        out = self.task.step(prev[:, :3], new[:, :3], self.physics.contact_flags(), active, diverged)
        if out["newly_done"].any():
            # Finished fish stay where they are as ghosts: no contacts, so they never block the others.
            self.physics.set_fish_contacts(out["newly_done"], enabled=False)
        self._sense()
        return out

    def _sense(self) -> None:
        """Read the neighbour sensor from the poses just reached (once per reset and step)."""
        if not self.observe_school:
            return
        if self.n_fish == 1 and self._environment_state is not None:
            return  # a fish alone hears nobody and draws no noise: its reading never changes
        self._environment_state = school_awareness(
            self.motion.poses, self.lane_slots, ~self.task.done, self.neighbour_sensor, self.sensor_rng
        )

    # --- the task's state, read through the school ------------------------------------------------
    @property
    def params(self) -> TaskParams:
        """The episode rules."""
        return self.task.params

    @property
    def max_episode_steps(self) -> int:
        """Time limit in steps."""
        return self.task.max_episode_steps

    @property
    def tracker(self) -> GateTracker:
        """Per-fish gate progress of the current episode."""
        return self.task.tracker

    @property
    def steps(self) -> int:
        """Control steps taken in the current episode."""
        return self.task.steps

    @property
    def done(self) -> np.ndarray:
        """(N,) bool: the fish whose episode has ended."""
        return self.task.done

    @property
    def success(self) -> np.ndarray:
        """(N,) bool: the fish that passed every gate."""
        return self.task.success

    @property
    def reason(self) -> np.ndarray:
        """(N,) object array of termination reasons (``""`` while running)."""
        return self.task.reason

    @property
    def diverged(self) -> np.ndarray:
        """(N,) bool: the fish whose episode ended in a diverged simulation."""
        return self.task.diverged

    # --- observations -----------------------------------------------------------------------------
    def fish_state(self) -> np.ndarray:
        """``observation.state`` (N, 8): [u, v, w, p, q, r, roll, pitch] (schema.STATE_NAMES)."""
        return np.concatenate([self.motion.velocities, self.motion.poses[:, 3:5]], axis=1).astype(np.float32)

    def poses(self) -> np.ndarray:
        """True fish poses (N, 6) [x, y, z, roll, pitch, yaw]."""
        return self.motion.poses.copy()

    def gate_pose(self) -> np.ndarray:
        """Gate-pose label (N, 4) of each fish's target gate (its lane's aim point is not used)."""
        return self._gate_label(self.task.target_gates())

    def gate_pose_next(self, gate_pose: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Gate-pose label of the gate after each fish's target (``schema.KEY_GATE_POSE_NEXT``).

        Args:
            gate_pose: :meth:`gate_pose`, if already computed (it is copied where there is no next gate).

        Returns:
            The label (N, 4), in the convention of :meth:`gate_pose`, and its flag (N, 1) float32: 1 where
            the sequence has a gate after the target (laps wrap: a lap's last gate is followed by the
            next lap's first), else 0, and there the label is a copy of the target's own.
        """
        gates, has_next = self.task.next_gates()
        target = self.gate_pose() if gate_pose is None else gate_pose
        label = np.where(has_next[:, None], self._gate_label(gates), target).astype(np.float32)
        return label, has_next.astype(np.float32)[:, None]

    def _gate_label(self, gates: np.ndarray) -> np.ndarray:
        """Gate-pose label (N, 4) of gate ``gates[i]`` seen from fish ``i``."""
        pose = self.motion.poses
        return gate_pose_label(
            pose[:, :3],
            kinematics.rotation_S(pose[:, 3:]),
            pose[:, 5],
            self.track.gate_pos[gates],
            self.track.gate_yaw[gates],
        )

    def environment_state(self) -> np.ndarray:
        """``observation.environment_state`` (N, 3): [lane, nb_range, nb_bearing] (schema.ENV_STATE_NAMES).

        Read once after each reset and step (:func:`~fishbot.envs.neighbours.school_awareness`): a fish
        whose episode has ended has left the school (a ghost without contacts) and is not heard.

        Raises:
            RuntimeError: the school does not observe it (``observe_school=False``) or was never reset.
        """
        if self._environment_state is None:
            raise RuntimeError("environment_state needs observe_school=True and a reset() first")
        return self._environment_state.copy()

    def fpv(self, i: int) -> np.ndarray:
        """FPV frame of fish ``i``; a finished fish keeps its last frame (nothing to see, no cost).

        The scene's ``camera_blur``, then its ``camera_noise``, are applied to the render; with noise,
        a second call in the same step returns the same frame (one exposure per step).
        """
        last = self._last_fpv[i]
        cfg = self.scene_config
        if last is not None and (
            self.task.done[i] or (cfg.camera_noise > 0 and self._fpv_step[i] == self.task.steps)
        ):
            return last
        img = self.physics.render_fpv(i)
        if cfg.camera_blur > 0:
            import cv2  # only when blurring: importing the env does not load OpenCV

            img = cv2.GaussianBlur(img, (0, 0), sigmaX=float(cfg.camera_blur))
        if cfg.camera_noise > 0:
            noisy = img + self.camera_rng.normal(0.0, float(cfg.camera_noise), img.shape)
            img = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
        self._last_fpv[i] = img
        self._fpv_step[i] = self.task.steps
        return img

    def info(self, fish: int | None = None) -> dict:
        """Per-fish info arrays, or Python scalars of one ``fish`` (the single-fish env's ``info``)."""
        return self.task.info(self.motion.poses, fish)

    def render_chase(self, i: int) -> np.ndarray:
        """Chase-camera frame behind fish ``i`` (fog on, as the fish sees the water)."""
        return self.physics.render_camera(f"{sc.fish_body(i)}_chase", fog=True)

    def render_overview(self) -> np.ndarray:
        """Top-down overview frame (fog off)."""
        return self.physics.render_camera("overview", fog=False)

    def close(self) -> None:
        """Free the renderers."""
        self.physics.close()
