"""The shared simulation behind both env flavours: N fish, one MuJoCo scene, one track.

:class:`FishSchool` owns the physics, motion modes, gate trackers and randomisation. The gymnasium
wrappers in :mod:`fishbot.envs.fish_gates_v0` (one fish as a ``gym.Env``, N fish as a
``gym.vector.VectorEnv``) only translate its per-fish arrays to their APIs.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from fishbot import schema
from fishbot.envs.task import GateTracker, TaskParams
from fishbot.geometry import gate_pose_label, path_length
from fishbot.sim import kinematics
from fishbot.sim import scene as sc
from fishbot.sim.controller import MotionController
from fishbot.sim.physics import FishPhysics
from fishbot.tracks import GateSize, TrackSpec, build_track, get_track_spec, with_gate_size

MOTION_MODES = ("kinematic", "dynamic")
ATTITUDE_GAIN_KINEMATIC = 2.0
"""Kinematic mode's roll/pitch self-stabilisation: p = -k φ, q = -k θ (1/s)."""
MIN_MEAN_SPEED = 0.4
"""Time limit: the path length at this speed (m/s), plus 20 s."""
_DIVERGENCE_WARNINGS = [
    int(w)
    for w in (
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADQVEL,
        mujoco.mjtWarning.mjWARN_BADQPOS,
    )
]


@dataclass(frozen=True)
class Randomization:
    """Domain-randomisation ranges, drawn at every reset when enabled (values land in ``info``)."""

    water_rgb_low: tuple[float, float, float] = (0.0, 0.15, 0.2)
    """Lower corner of the water (fog) colour box."""
    water_rgb_high: tuple[float, float, float] = (0.15, 0.45, 0.5)
    """Upper corner of the water (fog) colour box."""
    fog_end: tuple[float, float] = (14.0, 40.0)
    """Range of the distance where fog becomes opaque (m); lower is murkier."""
    light: tuple[float, float] = (0.3, 0.8)
    """Range of the sun's diffuse intensity."""
    gate_rgb_jitter: float = 0.12
    """Max per-channel jitter of the gate colour."""
    start_xy: float = 0.12
    """Half-range of the start-position jitter (m); below half the lane gap, so fish never overlap."""
    start_yaw: float = 0.15
    """Half-range of the start-heading jitter (rad)."""


class FishSchool:
    """N fish swimming one track in one shared MuJoCo simulation.

    Args are documented on :class:`fishbot.envs.fish_gates_v0.FishGatesEnv`.
    """

    def __init__(
        self,
        task: str | TrackSpec = "noisy_s_curve",
        n_fish: int = 1,
        motion_mode: str = "kinematic",
        fpv_width: int = 64,
        fpv_height: int = 64,
        observe_fpv: bool = True,
        observe_gate_pose: bool = False,
        randomize: bool = False,
        randomization: Randomization | None = None,
        gate_width: float | None = None,
        gate_height: float | None = None,
        control_dt: float = 0.1,
        substeps: int = 10,
        max_episode_steps: int | None = None,
        task_params: TaskParams | None = None,
        scene: sc.SceneConfig | None = None,
    ):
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
        limit = max_episode_steps
        if limit is not None and not (isinstance(limit, int) and limit >= 1):
            raise ValueError(f"max_episode_steps must be an integer >= 1 or None, got {max_episode_steps!r}")
        self.track = build_track(spec)  # validates the spec
        self.n_fish = int(n_fish)
        self.motion_mode = motion_mode
        self.observe_fpv = observe_fpv
        self.observe_gate_pose = observe_gate_pose
        self.randomize = randomize
        self.randomization = randomization or Randomization()
        self.control_dt = control_dt
        self.substeps = substeps
        self.params = task_params or TaskParams()
        base_scene = scene or sc.SceneConfig()
        self.scene_config = sc.SceneConfig(
            **{
                **asdict(base_scene),
                "fpv_width": fpv_width,
                "fpv_height": fpv_height,
                "timestep": control_dt / substeps,
            }
        )
        self.lanes = sc.lane_offsets(self.n_fish, spec.gate)
        self.default_start = sc.fish_start_poses(self.track, self.n_fish)
        xml = sc.build_mjcf(self.track, self.n_fish, self.scene_config)
        self.physics = FishPhysics(
            xml,
            self.n_fish,
            (self.scene_config.fpv_height, self.scene_config.fpv_width),
            (self.scene_config.overview_height, self.scene_config.overview_width),
        )
        m = self.physics.model
        self._hull_geoms = np.array([m.geom(f"{sc.fish_body(i)}_hull").id for i in range(self.n_fish)])
        self._gate_mat = m.material("gate_mat").id
        self._sun = m.light("sun").id
        self.max_episode_steps = max_episode_steps or math.ceil(
            (path_length(self.track) / MIN_MEAN_SPEED + 20.0) / control_dt
        )
        self.controller = MotionController(self.n_fish, control_dt)
        self.rng = np.random.default_rng()
        self.tracker: GateTracker
        self.randomization_values: dict[str, list[float] | float] = {}
        self._reset_state()

    # --- episode ----------------------------------------------------------------------------------
    def _reset_state(self) -> None:
        n = self.n_fish
        self.steps = 0
        self.done = np.zeros(n, dtype=bool)
        self.success = np.zeros(n, dtype=bool)
        self.reason = np.array([""] * n, dtype=object)
        self.diverged = np.zeros(n, dtype=bool)
        # The true state after the last step, read once per step (both modes): pose η, body velocity ν.
        self._pose = self.default_start.copy()
        self._vel = np.zeros((n, 6))
        self._last_fpv: list[np.ndarray | None] = [None] * n
        self.tracker = GateTracker(self.track, n, self.params, self.control_dt, self.lanes)
        self._warnings = 0

    def reset(self, seed: int | None = None) -> None:
        """Start a new episode; ``seed`` re-seeds the school's generator (all fish share it)."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self._reset_state()
        start = self.default_start.copy()
        m = self.physics.model
        m.geom_contype[self._hull_geoms] = 1
        m.geom_conaffinity[self._hull_geoms] = 1
        if self.randomize:
            start = self._apply_randomization(start)
        self.physics.reset(start)
        self._pose = self.physics.poses()
        self._vel = np.zeros((self.n_fish, 6))
        self.controller.reset()

    def _apply_randomization(self, start: np.ndarray) -> np.ndarray:
        r, rng, m = self.randomization, self.rng, self.physics.model
        water = rng.uniform(r.water_rgb_low, r.water_rgb_high)
        fog_end = rng.uniform(*r.fog_end)
        light = rng.uniform(*r.light)
        jitter = rng.uniform(-r.gate_rgb_jitter, r.gate_rgb_jitter, size=3)
        m.vis.rgba.fog[:3] = water
        m.vis.rgba.haze[:3] = np.minimum(water + 0.15, 1.0)
        m.vis.map.fogend = fog_end
        m.light_diffuse[self._sun] = light
        # The gates take their colour from their material (geom rgba must stay MuJoCo's default).
        m.mat_rgba[self._gate_mat, :3] = np.clip(np.asarray(self.scene_config.gate_rgb) + jitter, 0, 1)
        d_xy = rng.uniform(-r.start_xy, r.start_xy, size=(self.n_fish, 2))
        d_yaw = rng.uniform(-r.start_yaw, r.start_yaw, size=self.n_fish)
        start = start.copy()
        start[:, :2] += d_xy
        start[:, 5] = kinematics.wrap_angle(start[:, 5] + d_yaw)
        self.randomization_values = {
            "water_rgb": water.tolist(),
            "fog_end": float(fog_end),
            "light": float(light),
            "gate_rgb_jitter": jitter.tolist(),
            "start_dxy": d_xy.tolist(),
            "start_dyaw": d_yaw.tolist(),
        }
        return start

    # --- stepping ---------------------------------------------------------------------------------
    def validate_action(self, action: np.ndarray) -> np.ndarray:
        """Check shape and finiteness, then clip to the documented bounds."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (self.n_fish, 4):
            raise ValueError(
                f"action must have shape ({self.n_fish}, 4) = (n_fish, [u, v, w, r]), got {a.shape}"
            )
        if not np.isfinite(a).all():
            bad = sorted({int(i) for i in np.argwhere(~np.isfinite(a))[:, 0]})
            raise ValueError(
                f"action for fish {bad} contains NaN or inf: {a[bad].tolist()}; every component must be a "
                f"finite number (bounds low={schema.ACTION_LOW.tolist()}, high={schema.ACTION_HIGH.tolist()})"
            )
        return np.clip(a, schema.ACTION_LOW, schema.ACTION_HIGH)

    def step(self, action: np.ndarray) -> dict[str, np.ndarray]:
        """Advance one control step. Returns per-fish arrays (see the env docstrings)."""
        cmd = self.validate_action(action)
        active = ~self.done
        all_active = bool(active.all())
        if not all_active:
            cmd[~active] = 0.0
        ph = self.physics
        pose = self._pose
        diverged_now = False
        if self.motion_mode == "kinematic":
            nu = np.zeros((self.n_fish, 6))
            nu[:, :3] = cmd[:, :3]
            nu[:, 5] = cmd[:, 3]
            nu[:, 3] = -ATTITUDE_GAIN_KINEMATIC * pose[:, 3]
            nu[:, 4] = -ATTITUDE_GAIN_KINEMATIC * pose[:, 4]
            if not all_active:
                nu[~active] = 0.0
            try:
                new_pose = kinematics.integrate(pose, nu, self.control_dt)
            except kinematics.KinematicSingularityError:
                new_pose, diverged_now = pose, True
            if not np.isfinite(new_pose).all():
                new_pose, diverged_now = pose, True
            # qvel only informs MuJoCo-side readers (mj_fwdPosition ignores it): zero keeps it cheap.
            ph.set_poses(new_pose)
            ph.forward_kinematics()
            new_vel = nu
        else:
            ph.set_servo_targets(self.controller.servo_targets(cmd, self._vel))
            ph.step(self.substeps)
            warnings = int(ph.data.warning.number[_DIVERGENCE_WARNINGS].sum())
            if warnings > self._warnings or not ph.is_finite():
                diverged_now = True
            self._warnings = warnings
            new_pose, new_vel = (pose, self._vel) if diverged_now else (ph.poses(), ph.body_velocities())
        self.steps += 1
        # A blown-up state never counts a gate: the fish stays where it was.
        events = self.tracker.update(pose[:, :3], new_pose[:, :3], ph.contact_flags(), active)
        self._pose, self._vel = new_pose, new_vel
        if not (events["eventful"] or diverged_now or self.steps >= self.max_episode_steps):
            # The common step: nothing passed, hit or ended (skips a dozen small-array operations).
            zeros, no = np.zeros(self.n_fish), np.zeros(self.n_fish, dtype=bool)
            return {
                "reward": zeros,
                "reward_gate": zeros,
                "reward_collision": zeros.copy(),
                "terminated": no,
                "truncated": no.copy(),
                "active": active,
            }
        n_targets = self.tracker.n_targets
        r_gate = events["passed_now"] / n_targets
        r_coll = -self.params.collision_penalty * events["new_collisions"]
        reward = r_gate + r_coll
        finished = self.tracker.finished() & active
        all_passed = self.tracker.passed >= n_targets
        terminated = active & (finished | events["out_of_arena"] | events["stuck"] | diverged_now)
        truncated = active & ~terminated & (self.steps >= self.max_episode_steps)
        self.success |= all_passed & active
        for i in np.flatnonzero(terminated | truncated):
            if diverged_now:
                self.reason[i] = "diverged"
            elif finished[i]:
                self.reason[i] = "success" if all_passed[i] else "track_end"
            elif events["out_of_arena"][i]:
                self.reason[i] = "out_of_arena"
            elif events["stuck"][i]:
                self.reason[i] = "stuck"
            else:
                self.reason[i] = "time_limit"
        if diverged_now:
            self.diverged |= active
        newly_done = terminated | truncated
        if newly_done.any():
            self.done |= newly_done
            # Finished fish stay where they are as ghosts: no contacts, so they never block the others.
            ph.model.geom_contype[self._hull_geoms[newly_done]] = 0
            ph.model.geom_conaffinity[self._hull_geoms[newly_done]] = 0
        return {
            "reward": reward,
            "reward_gate": r_gate,
            "reward_collision": r_coll,
            "terminated": terminated,
            "truncated": truncated,
            "active": active,
        }

    # --- observations -----------------------------------------------------------------------------
    def fish_state(self) -> np.ndarray:
        """``observation.state`` (N, 8): [u, v, w, p, q, r, roll, pitch] (schema.STATE_NAMES)."""
        return np.concatenate([self._vel, self._pose[:, 3:5]], axis=1).astype(np.float32)

    def poses(self) -> np.ndarray:
        """True fish poses (N, 6) [x, y, z, roll, pitch, yaw]."""
        return self._pose.copy()

    def gate_pose(self) -> np.ndarray:
        """Gate-pose label (N, 4) of each fish's target gate (its lane's aim point is not used)."""
        pose = self._pose
        g = self.tracker.target_gates()
        return gate_pose_label(
            pose[:, :3],
            kinematics.rotation_S(pose[:, 3:]),
            pose[:, 5],
            self.track.gate_pos[g],
            self.track.gate_yaw[g],
        )

    def fpv(self, i: int) -> np.ndarray:
        """FPV frame of fish ``i``; a finished fish keeps its last frame (nothing to see, no cost)."""
        if self.done[i] and self._last_fpv[i] is not None:
            return self._last_fpv[i]
        img = self.physics.render_fpv(i)
        self._last_fpv[i] = img
        return img

    def observation(self, i: int) -> dict:
        """The observation dict of fish ``i`` (keys as documented on the env)."""
        obs: dict = {}
        if self.observe_fpv:
            obs["pixels"] = {"fpv": self.fpv(i)}
        obs["agent_pos"] = self.fish_state()[i]
        if self.observe_gate_pose:
            obs["gate_pose"] = self.gate_pose()[i]
        return obs

    def info(self, fish: int | None = None) -> dict:
        """Per-fish info arrays, or Python scalars of one ``fish`` (the single-fish env's ``info``)."""
        t = self.tracker
        if fish is not None:
            i = fish
            return {
                "is_success": bool(self.success[i]),
                "gates_passed": int(t.passed[i]),
                "gates_missed": int(t.missed[i]),
                "n_gates": t.n_targets,
                "collisions": int(t.gate_collisions[i] + t.fish_collisions[i]),
                "gate_collisions": int(t.gate_collisions[i]),
                "fish_collisions": int(t.fish_collisions[i]),
                "seabed_contacts": int(t.seabed_contacts[i]),
                "fish_pose": self._pose[i].copy(),
                "target_gate": int(t.target[i]),
                "diverged": bool(self.diverged[i]),
                "termination": str(self.reason[i]),
            }
        return {
            "is_success": self.success.copy(),
            "gates_passed": t.passed.copy(),
            "gates_missed": t.missed.copy(),
            "n_gates": np.full(self.n_fish, t.n_targets),
            "collisions": t.gate_collisions + t.fish_collisions,
            "gate_collisions": t.gate_collisions.copy(),
            "fish_collisions": t.fish_collisions.copy(),
            "seabed_contacts": t.seabed_contacts.copy(),
            "fish_pose": self.poses(),
            "target_gate": t.target.copy(),
            "diverged": self.diverged.copy(),
            "termination": self.reason.copy(),
        }

    def render_chase(self, i: int) -> np.ndarray:
        """Chase-camera frame behind fish ``i`` (fog on, as the fish sees the water)."""
        return self.physics.render_camera(f"{sc.fish_body(i)}_chase", fog=True)

    def render_overview(self) -> np.ndarray:
        """Top-down overview frame (fog off)."""
        return self.physics.render_camera("overview", fog=False)

    def close(self) -> None:
        """Free the renderers."""
        self.physics.close()
