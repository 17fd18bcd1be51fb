"""Physics accessors over one compiled scene.

dm_control's split: named views here; the motion models live in :mod:`fishbot.sim.motion`, task
logic in :mod:`fishbot.envs.task`.

``FishPhysics`` owns the ``MjModel``/``MjData`` of a scene with N fish and the gates, and exposes:
fish poses and body velocities (vectorised over fish), pose writes for the kinematic mode, raw
actuator writes for the dynamic mode, per-fish contact classification, the divergence warning
count, the few appearance and contact switches the env flips, and cached renderers for the FPV and
overview cameras. Nothing in here knows about gates being *passed* or rewards.
"""

from __future__ import annotations

import mujoco
import numpy as np

from fishbot.sim import scene as sc
from fishbot.sim.kinematics import body_velocity, wrap_angle

OWNER_SEABED = -2
OWNER_GATE = -1
DIVERGENCE_WARNINGS = [
    int(w)
    for w in (
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADQVEL,
        mujoco.mjtWarning.mjWARN_BADQPOS,
    )
]
"""MuJoCo warnings that mean the simulation blew up (bad accelerations, velocities or positions)."""


class FishPhysics:
    """A compiled fish-and-gates scene with vectorised accessors.

    Args:
        xml: MJCF text from :func:`fishbot.sim.scene.build_mjcf`.
        n_fish: number of fish in the scene.
        fpv_size: (height, width) of the FPV renders.
        overview_size: (height, width) of the overview/chase renders.
    """

    def __init__(self, xml: str, n_fish: int, fpv_size: tuple[int, int], overview_size: tuple[int, int]):
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.n_fish = n_fish
        m = self.model
        self.body_ids = np.array([m.body(sc.fish_body(i)).id for i in range(n_fish)])
        # qpos/qvel indices (N, 6) in the pose order [x, y, z, roll, pitch, yaw].
        order = ("x", "y", "z", "roll", "pitch", "yaw")
        self._qpos_idx = np.array(
            [[m.joint(sc.fish_joint(i, a)).qposadr[0] for a in order] for i in range(n_fish)]
        )
        self._qvel_idx = np.array(
            [[m.joint(sc.fish_joint(i, a)).dofadr[0] for a in order] for i in range(n_fish)]
        )
        # Views into MjData's fixed buffers, fetched once (each attribute access builds a new view).
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._warning_number = self.data.warning.number
        self._divergence_warnings = np.array(DIVERGENCE_WARNINGS)
        self.actuator_ids = np.array(
            [[m.actuator(f"{sc.fish_body(i)}_{a}").id for a in sc.ACTUATED_AXES] for i in range(n_fish)]
        )
        self.fpv_camera_ids = [m.camera(sc.fish_camera(i)).id for i in range(n_fish)]
        # Geom owner: fish index (>= 0), a gate (-1) or the seabed (-2).
        owner = np.full(m.ngeom, OWNER_GATE, dtype=np.int64)
        geom_body = m.geom_bodyid
        for i in range(n_fish):
            owner[geom_body == self.body_ids[i]] = i
            owner[geom_body == m.body(f"{sc.fish_body(i)}_keel").id] = i
        owner[m.geom("seabed").id] = OWNER_SEABED
        self.geom_owner = owner
        self._hull_geoms = np.array([m.geom(f"{sc.fish_body(i)}_hull").id for i in range(n_fish)])
        self._gate_mat = m.material("gate_mat").id
        self._sun = m.light("sun").id
        self._fpv_size = fpv_size
        self._overview_size = overview_size
        self._fpv_renderer: mujoco.Renderer | None = None
        self._overview_renderer: mujoco.Renderer | None = None

    # --- state ----------------------------------------------------------------------------------
    def reset(self, poses: np.ndarray) -> None:
        """``mj_resetData`` and place the fish at ``poses`` (N, 6), at rest."""
        mujoco.mj_resetData(self.model, self.data)
        self.set_poses(poses)
        mujoco.mj_forward(self.model, self.data)

    def set_poses(self, poses: np.ndarray, rates: np.ndarray | None = None) -> None:
        """Write fish poses ``η`` (N, 6) into qpos and their rates ``η̇`` (N, 6) into qvel (0 if None).

        The fish's joints are the pose coordinates themselves (``fishbot.sim.scene``), so this is a copy.
        """
        self._qpos[self._qpos_idx] = poses
        self._qvel[self._qvel_idx] = 0.0 if rates is None else rates

    def rotations(self) -> np.ndarray:
        """Body→world rotation matrices (N, 3, 3) (the paper's S)."""
        return self.data.xmat[self.body_ids].reshape(-1, 3, 3)

    def poses(self) -> np.ndarray:
        """Fish poses (N, 6) ``[x, y, z, roll, pitch, yaw]`` (the paper's η), yaw wrapped."""
        pose = self._qpos[self._qpos_idx]
        pose[:, 5] = wrap_angle(pose[:, 5])
        return pose

    def body_velocities(self) -> np.ndarray:
        """Body-frame velocities (N, 6) ``[u, v, w, p, q, r]`` (the paper's ν): Eq. 4 inverted."""
        return body_velocity(self._qpos[self._qpos_idx], self._qvel[self._qvel_idx])

    def is_finite(self) -> bool:
        """False once the simulation state holds a NaN or inf (a diverged simulation)."""
        return bool(np.isfinite(self._qpos).all() and np.isfinite(self._qvel).all())

    def divergence_warnings(self) -> int:
        """How often MuJoCo has flagged bad accelerations, velocities or positions since the reset."""
        return int(self._warning_number[self._divergence_warnings].sum())

    # --- scene switches -------------------------------------------------------------------------
    def set_fish_contacts(self, fish: np.ndarray | slice, enabled: bool) -> None:
        """Switch the hull contacts of the ``fish`` (indices, mask or slice) on or off."""
        hulls = self._hull_geoms[fish]
        self.model.geom_contype[hulls] = int(enabled)
        self.model.geom_conaffinity[hulls] = int(enabled)

    def set_appearance(
        self, water_rgb: np.ndarray, fog_end: float, light: float, gate_rgb: np.ndarray
    ) -> None:
        """Water (fog) colour, fog distance (m), sun intensity and gate colour of the renders.

        The haze is the water colour lightened by 0.15. The gates take their colour from their
        material, so geom rgba stays MuJoCo's default.
        """
        m = self.model
        m.vis.rgba.fog[:3] = water_rgb
        m.vis.rgba.haze[:3] = np.minimum(water_rgb + 0.15, 1.0)
        m.vis.map.fogend = fog_end
        m.light_diffuse[self._sun] = light
        m.mat_rgba[self._gate_mat, :3] = gate_rgb

    # --- actuation ------------------------------------------------------------------------------
    def set_servo_targets(self, targets: np.ndarray) -> None:
        """Velocity-servo targets (N, 6) in body frame: surge, sway, heave, roll, pitch, yaw rate."""
        self.data.ctrl[self.actuator_ids] = targets

    def step(self, substeps: int) -> None:
        """Advance the dynamics ``substeps`` physics steps (dynamic mode)."""
        mujoco.mj_step(self.model, self.data, substeps)

    def forward_kinematics(self) -> None:
        """Positions, cameras and contacts for the current qpos, no dynamics (kinematic mode)."""
        mujoco.mj_fwdPosition(self.model, self.data)

    # --- contacts -------------------------------------------------------------------------------
    def contact_flags(self) -> np.ndarray:
        """Per fish (N, 3) bool: touching a gate frame, another fish, the seabed."""
        flags = np.zeros((self.n_fish, 3), dtype=bool)
        ncon = self.data.ncon
        if ncon == 0:
            return flags
        geoms = self.data.contact.geom[:ncon]
        owners = self.geom_owner[geoms]  # (ncon, 2)
        for a, b in owners:
            for me, other in ((a, b), (b, a)):
                if me >= 0:
                    if other == OWNER_GATE:
                        flags[me, 0] = True
                    elif other >= 0:
                        flags[me, 1] = True
                    else:
                        flags[me, 2] = True
        return flags

    # --- rendering ------------------------------------------------------------------------------
    def _renderer(self, overview: bool) -> mujoco.Renderer:
        if overview:
            if self._overview_renderer is None:
                h, w = self._overview_size
                self._overview_renderer = mujoco.Renderer(self.model, h, w)
            return self._overview_renderer
        if self._fpv_renderer is None:
            h, w = self._fpv_size
            self._fpv_renderer = mujoco.Renderer(self.model, h, w)
            # Fog is a renderer flag, not a model option: the renderer must switch it on.
            self._fpv_renderer.scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = 1
        return self._fpv_renderer

    def render_fpv(self, i: int) -> np.ndarray:
        """FPV image of fish ``i``: uint8 (H, W, 3)."""
        r = self._renderer(False)
        r.update_scene(self.data, camera=self.fpv_camera_ids[i])
        return r.render()

    def render_camera(self, camera: str, fog: bool = False) -> np.ndarray:
        """An overview-size render from any named camera (e.g. ``overview``, ``fish0_chase``)."""
        r = self._renderer(True)
        r.scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = int(fog)
        r.update_scene(self.data, camera=camera)
        return r.render()

    def close(self) -> None:
        """Free the GL contexts."""
        for r in (self._fpv_renderer, self._overview_renderer):
            if r is not None:
                r.close()
        self._fpv_renderer = self._overview_renderer = None

    def __getstate__(self) -> dict:
        raise TypeError("FishPhysics holds GL contexts; pickle the env, which rebuilds its physics")
