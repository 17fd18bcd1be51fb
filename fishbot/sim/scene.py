"""MJCF scene built from code: boxfish-like robots, red rectangular gate frames, an underwater look.

Every element is named (a test checks it) so that physics accessors look things up by name.
Render settings follow the measured render-cost note: no shadows, no multisampling, a coarse floor
grid; fog is switched on by the renderer (``mjRND_FOG``), its distances are in metres because the
model's ``statistic extent`` is pinned to 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fishbot import schema
from fishbot.sim.kinematics import euler_to_quat
from fishbot.tracks import GateSize, Track

# --- fish geometry (a boxfish, Ostracion-like: ~0.32 m long, nearly square cross-section) ----------
HULL_HALF = (0.15, 0.07, 0.065)
"""Half sizes of the boxy hull (m)."""
HULL_MASS = 4.2
"""Hull mass (kg); fins add a little, the keel ballast sits below the centroid."""
KEEL_MASS = 1.5
"""Ballast mass (kg) below the centroid: with buoyancy at the centroid it gives the righting moment."""
KEEL_DEPTH = 0.06
"""Ballast depth below the centroid (m)."""
FIN_MASS = 0.05
"""Mass of each fin (kg)."""


def fish_body(i: int) -> str:
    """Body name of fish ``i``."""
    return f"fish{i}"


FISH_JOINTS = ("x", "y", "z", "yaw", "pitch", "roll")
"""Per-fish joints in qpos order."""
ATTITUDE_STIFFNESS = 20.0
"""Pitch/roll righting stiffness (N·m/rad)."""
ATTITUDE_DAMPING = 1.5
"""Pitch/roll damping (N·m·s/rad)."""


def fish_joint(i: int, axis: str) -> str:
    """Name of fish ``i``'s joint along/about ``axis`` (one of FISH_JOINTS)."""
    return f"fish{i}_{axis}"


def fish_camera(i: int) -> str:
    """FPV camera name of fish ``i``."""
    return f"fish{i}_fpv"


def gate_body(k: int) -> str:
    """Body name of gate ``k``."""
    return f"gate{k}"


ACTUATED_AXES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""Per-fish velocity servos (body frame); roll and pitch servos are held at 0 (self-stabilisation)."""

MAX_DISTRACTORS = 8
"""Most distractor objects per gate (``SceneConfig.distractors``)."""
DISTRACTOR_STREAM = 0xD157
"""Second word of the distractors' seed, ``[track seed, DISTRACTOR_STREAM]``: the same track always gets
the same objects, and no other draw moves."""
DISTRACTOR_KINDS = ("seaweed", "rock", "frame")
"""Distractor kinds, taken in turn over all of a track's objects (gate by gate)."""
DISTRACTOR_CLEARANCE = 2.0
"""Least horizontal distance (m) from any part of a distractor to the fish's path (start, then the gates
in order), so none stands in an opening; a gate wider than 3 m pushes it out to half its width + 0.5 m."""
DISTRACTOR_BAND = 4.0
"""Width (m) of the band beyond the clearance where a distractor's nearest edge lies (2-6 m by default)."""


def distractor_body(k: int, j: int) -> str:
    """Body name of distractor ``j`` beside gate ``k``."""
    return f"distractor_{k}_{j}"


@dataclass(frozen=True)
class SceneConfig:
    """Look and sensors of the scene (anything the physics does not depend on)."""

    fpv_width: int = schema.FPV_WIDTH
    """FPV image width (pixels)."""
    fpv_height: int = schema.FPV_HEIGHT
    """FPV image height (pixels)."""
    fpv_fovy: float = 80.0
    """FPV vertical field of view (degrees)."""
    overview_width: int = 320
    """Overview/chase camera image width (pixels)."""
    overview_height: int = 240
    """Overview/chase camera image height (pixels)."""
    water_rgb: tuple[float, float, float] = (0.05, 0.32, 0.38)
    """Fog (water) colour."""
    fog_start: float = 1.0
    """Distance where the fog starts (m)."""
    fog_end: float = 28.0
    """Distance where the fog is opaque (m)."""
    gate_rgb: tuple[float, float, float] = (0.85, 0.08, 0.06)
    """Gate frame colour (red, as in the paper)."""
    timestep: float = 0.01
    """Physics timestep (s)."""
    light: float | None = None
    """Sun's diffuse intensity, the same on all three channels, in [0, 2]; None keeps the default
    slightly blue-green sun (0.55, 0.6, 0.6)."""
    distractors: int = 0
    """Visual-only objects placed beside the track per gate, in [0, 8] (0: none): seaweed, rocks and
    yellow frames in turn, 2-6 m to the side of each gate, never in the fish's path and never touched."""
    camera_noise: float = 0.0
    """Standard deviation of Gaussian noise added to every FPV pixel, in 8-bit levels (0-255 scale),
    in [0, 128]; seeded by the reset seed on a stream of its own."""
    camera_blur: float = 0.0
    """Sigma (pixels) of a Gaussian blur on every FPV frame, in [0, 10]; applied before the noise."""

    def validate(self) -> None:
        """Raise ValueError on invalid values."""
        for name in ("fpv_width", "fpv_height", "overview_width", "overview_height"):
            v = getattr(self, name)
            if not isinstance(v, int) or not 8 <= v <= 2048:
                raise ValueError(f"{name} must be an integer in [8, 2048] pixels, got {v!r}")
        if not 10.0 <= self.fpv_fovy <= 160.0:
            raise ValueError(f"fpv_fovy must be in [10, 160] degrees, got {self.fpv_fovy!r}")
        if not 0 <= self.fog_start < self.fog_end:
            raise ValueError(f"need 0 <= fog_start < fog_end, got {self.fog_start}, {self.fog_end}")
        if self.light is not None and not (_is_real(self.light) and 0.0 <= self.light <= 2.0):
            raise ValueError(f"light must be None or in [0, 2], got {self.light!r}")
        d = self.distractors
        if not isinstance(d, int | np.integer) or isinstance(d, bool) or not 0 <= d <= MAX_DISTRACTORS:
            raise ValueError(f"distractors must be an integer in [0, {MAX_DISTRACTORS}] per gate, got {d!r}")
        if not (_is_real(self.camera_noise) and 0.0 <= self.camera_noise <= 128.0):
            raise ValueError(f"camera_noise must be in [0, 128] 8-bit levels, got {self.camera_noise!r}")
        if not (_is_real(self.camera_blur) and 0.0 <= self.camera_blur <= 10.0):
            raise ValueError(f"camera_blur must be in [0, 10] pixels, got {self.camera_blur!r}")


def _is_real(v: object) -> bool:
    """A finite int or float (not a bool)."""
    return (
        isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool) and math.isfinite(v)
    )


def _f(*v: float) -> str:
    return " ".join(f"{x:.6g}" for x in v)


def lane_spacing(n_fish: int, gate: GateSize) -> float:
    """Lateral distance between neighbouring lanes inside the opening (m); 0 for a fish alone."""
    return min(0.45, gate.width * 0.28) if min(n_fish, 3) > 1 else 0.0


def lane_offsets(n_fish: int, gate: GateSize) -> np.ndarray:
    """Lateral lane of each fish inside the opening (m, + left): up to three lanes, then rows behind.

    Lane ``i % 3`` of :func:`lane_spacing` apart, centred on the opening: fish 3 and 4 (in the rows
    behind) share the lanes of fish 0 and 1.
    """
    lanes = min(n_fish, 3)
    spacing = lane_spacing(n_fish, gate)
    return np.array([((i % lanes) - (lanes - 1) / 2) * spacing for i in range(n_fish)])


def fish_start_poses(track: Track, n_fish: int) -> np.ndarray:
    """Start poses (n_fish, 6) facing the start heading.

    Each fish starts in its lane (``lane_offsets``); a fourth fish and beyond in rows 1.2 m behind.
    """
    yaw = track.start_yaw
    fwd = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    lanes = lane_offsets(n_fish, track.spec.gate)
    poses = np.zeros((n_fish, 6))
    for i in range(n_fish):
        poses[i, :3] = track.start_pos + left * lanes[i] - fwd * 1.2 * (i // 3)
        poses[i, 5] = yaw
    return poses


def _fish_xml(i: int) -> str:
    hx, hy, hz = HULL_HALF
    fin_total = 3 * FIN_MASS
    body_mass = HULL_MASS + fin_total
    # Buoyancy acts at the centroid: gravcomp > 1 on the hull body lifts the keel's weight too, so the
    # fish is neutrally buoyant and the keel below gives a passive righting moment (MuJoCo's fluid
    # model has drag and added mass but no buoyancy).
    gravcomp = (body_mass + KEEL_MASS) / body_mass
    # The lift acts at the hull body's centre of mass, which the tail pulls aft: put the keel right
    # under it, or lift and ballast weight make a pitching couple.
    com_x = (FIN_MASS * (-hx - 0.05) + 2 * FIN_MASS * 0.02) / body_mass
    # Thrust acts on the hull's centre line, level with the drag, so steady swimming does not pitch.
    n = fish_body(i)
    hull_rgba = "0.95 0.80 0.15 1"  # boxfish yellow
    # Six joints in one body = a free rigid body in the paper's coordinates: slides along the
    # inertial axes, then yaw ψ, pitch θ, roll φ (the ZYX order of Eq. 2), so qpos is η itself.
    # Springs on pitch and roll model the passive stability of the boxfish's carapace and keel; they
    # also beat the ellipsoid model's destabilising Munk moment at speed.
    joints = "\n".join(
        f'      <joint name="{fish_joint(i, a)}" type="{kind}" axis="{axis}" {extra}/>'
        for a, kind, axis, extra in (
            ("x", "slide", "1 0 0", ""),
            ("y", "slide", "0 1 0", ""),
            ("z", "slide", "0 0 1", ""),
            ("yaw", "hinge", "0 0 1", ""),
            ("pitch", "hinge", "0 1 0", f'stiffness="{ATTITUDE_STIFFNESS}" damping="{ATTITUDE_DAMPING}"'),
            ("roll", "hinge", "1 0 0", f'stiffness="{ATTITUDE_STIFFNESS}" damping="{ATTITUDE_DAMPING}"'),
        )
    )
    return f"""
    <body name="{n}" pos="0 0 0" gravcomp="{gravcomp:.6g}">
{joints}
      <geom name="{n}_hull" type="box" size="{_f(hx, hy, hz)}" mass="{HULL_MASS}" rgba="{hull_rgba}"
            fluidshape="ellipsoid" contype="1" conaffinity="1" group="0"/>
      <geom name="{n}_tail" type="box" pos="{_f(-hx - 0.05, 0, 0)}" size="0.05 0.004 0.055"
            mass="{FIN_MASS}" rgba="0.9 0.7 0.1 1" contype="0" conaffinity="0" group="1"/>
      <geom name="{n}_fin_left" type="box" pos="{_f(0.02, hy + 0.025, -0.01)}" euler="0.3 0 0"
            size="0.035 0.025 0.003" mass="{FIN_MASS}" rgba="0.9 0.7 0.1 1" contype="0" conaffinity="0"
            group="1"/>
      <geom name="{n}_fin_right" type="box" pos="{_f(0.02, -hy - 0.025, -0.01)}" euler="-0.3 0 0"
            size="0.035 0.025 0.003" mass="{FIN_MASS}" rgba="0.9 0.7 0.1 1" contype="0" conaffinity="0"
            group="1"/>
      <geom name="{n}_eye_left" type="sphere" pos="{_f(hx - 0.03, hy, 0.03)}" size="0.015" mass="0"
            rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" group="1"/>
      <geom name="{n}_eye_right" type="sphere" pos="{_f(hx - 0.03, -hy, 0.03)}" size="0.015" mass="0"
            rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" group="1"/>
      <site name="{n}_thrust" pos="{_f(com_x, 0, 0)}" size="0.01" group="5"/>
      <camera name="{fish_camera(i)}" pos="{_f(hx + 0.005, 0, 0.02)}" xyaxes="0 -1 0 0 0 1" fovy="FOVY"/>
      <camera name="{n}_chase" pos="-1.6 0 0.6" xyaxes="0 -1 0 0.35 0 1" fovy="60"/>
      <body name="{n}_keel" pos="{_f(com_x, 0, -KEEL_DEPTH)}">
        <geom name="{n}_keel_geom" type="box" size="0.06 0.03 0.005" mass="{KEEL_MASS}"
              rgba="0.8 0.65 0.1 1" contype="0" conaffinity="0" group="1" fluidshape="ellipsoid"
              fluidcoef="0 0 0 0 0"/>
      </body>
    </body>"""


def _frame_bars(g: GateSize) -> dict[str, tuple[tuple[float, ...], tuple[float, ...]]]:
    """Local (position, half size) of a gate frame's four bars; the frame is the local y-z plane."""
    w2, h2, b2 = g.width / 2, g.height / 2, g.bar / 2
    return {
        "top": ((0, 0, h2 + b2), (b2, w2 + 2 * b2, b2)),
        "bottom": ((0, 0, -h2 - b2), (b2, w2 + 2 * b2, b2)),
        "left": ((0, w2 + b2, 0), (b2, b2, h2)),
        "right": ((0, -w2 - b2, 0), (b2, b2, h2)),
    }


def _gate_xml(k: int, pos: np.ndarray, yaw: float, track: Track) -> str:
    # The gate plane is the body's local y-z plane; passage is along local +x.
    q = euler_to_quat(np.array([0.0, 0.0, yaw]))
    n = gate_body(k)
    bars = _frame_bars(track.spec.gate)
    geoms = "\n".join(
        f'      <geom name="{n}_{side}" type="box" pos="{_f(*p)}" size="{_f(*s)}" material="gate_mat"'
        f' contype="1" conaffinity="1" group="0"/>'
        for side, (p, s) in bars.items()
    )
    return f'    <body name="{n}" pos="{_f(*pos)}" quat="{_f(*q)}">\n{geoms}\n    </body>'


def _path_distance(xy: np.ndarray, path: np.ndarray) -> float:
    """Horizontal distance (m) from point ``xy`` to the polyline ``path`` (M, 2)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.clip(((xy - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-12), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + t[:, None] * ab - xy, axis=1)))


def _distractors_xml(track: Track, per_gate: int) -> str:
    """Visual-only objects beside each gate (no contacts, so dynamics and gate passes are unchanged).

    Drawn in a fixed order from ``[track seed, DISTRACTOR_STREAM]``: per object its size, then its
    place: an along-track offset within half the distance to the next gate (±3 m for the last gate)
    and a lateral offset, on a random side, of 2-6 m from the gate's centre line to the object's
    nearest edge. A place closer than the clearance to the fish's path (start, then the gates in
    order) is drawn again; an object with no free place in 100 draws is left out.
    """
    rng = np.random.default_rng([int(track.spec.seed), DISTRACTOR_STREAM])
    gates, g = track.gate_pos, track.spec.gate
    clear = max(DISTRACTOR_CLEARANCE, g.width / 2 + g.bar + 0.5)
    path = np.vstack([track.start_pos[None, :2], gates[track.sequence, :2]])
    if len(path) < 2:
        path = np.vstack([path, path])
    bodies = []
    for k in range(len(gates)):
        yaw = float(track.gate_yaw[k])
        fwd = np.array([math.cos(yaw), math.sin(yaw)])
        left = np.array([-math.sin(yaw), math.cos(yaw)])
        along = float(np.linalg.norm(gates[k + 1, :2] - gates[k, :2])) / 2 if k + 1 < len(gates) else 3.0
        for j in range(per_gate):
            kind = DISTRACTOR_KINDS[(k * per_gate + j) % len(DISTRACTOR_KINDS)]
            if kind == "seaweed":
                height, radius = rng.uniform(1.5, 3.0), rng.uniform(0.06, 0.12)
                reach = radius
            elif kind == "rock":
                half = rng.uniform(0.3, 0.8, size=3)
                reach = float(max(half[0], half[1]))
            else:
                frame_yaw = rng.uniform(-math.pi, math.pi)
                reach = g.width / 2 + g.bar  # the top bar's half length
            for _ in range(100):
                a = rng.uniform(-along, along)
                side = 1.0 if rng.random() < 0.5 else -1.0
                lateral = side * (rng.uniform(clear, clear + DISTRACTOR_BAND) + reach)
                xy = gates[k, :2] + a * fwd + lateral * left
                if _path_distance(xy, path) - reach >= clear:
                    break
            else:
                continue
            n = distractor_body(k, j)
            if kind == "seaweed":
                geoms = (
                    f'      <geom name="{n}_stem" type="capsule" fromto="0 0 0 0 0 {height:.6g}"'
                    f' size="{radius:.6g}" rgba="0.2 0.5 0.15 1" contype="0" conaffinity="0" group="0"/>'
                )
                pos, q = (*xy, 0.0), (1.0, 0.0, 0.0, 0.0)
            elif kind == "rock":
                geoms = (
                    f'      <geom name="{n}_rock" type="ellipsoid" size="{_f(*half)}"'
                    f' rgba="0.42 0.42 0.4 1" contype="0" conaffinity="0" group="0"/>'
                )
                pos, q = (*xy, 0.0), (1.0, 0.0, 0.0, 0.0)  # half sunk in the sand
            else:
                geoms = "\n".join(
                    f'      <geom name="{n}_{bar}" type="box" pos="{_f(*p)}" size="{_f(*s)}"'
                    f' material="distractor_frame_mat" contype="0" conaffinity="0" group="0"/>'
                    for bar, (p, s) in _frame_bars(g).items()
                )
                pos, q = (*xy, float(gates[k, 2])), tuple(euler_to_quat(np.array([0.0, 0.0, frame_yaw])))
            bodies.append(f'    <body name="{n}" pos="{_f(*pos)}" quat="{_f(*q)}">\n{geoms}\n    </body>')
    return "".join(f"\n{b}" for b in bodies)


def build_mjcf(track: Track, n_fish: int, config: SceneConfig) -> str:
    """MJCF text of the scene: ``n_fish`` fish (placed at reset: their joints are the pose) and the gates."""
    config.validate()
    lo, hi = track.bounds(margin=30.0)
    centre = (lo + hi) / 2
    half = (hi - lo) / 2
    span = float(max(half[0], half[1]))
    fish = "".join(_fish_xml(i) for i in range(n_fish)).replace("FOVY", f"{config.fpv_fovy:g}")
    gates = "\n".join(
        _gate_xml(k, track.gate_pos[k], track.gate_yaw[k], track) for k in range(len(track.gate_pos))
    )
    acts = []
    for i in range(n_fish):
        n = fish_body(i)
        # Velocity servos on a site transmission: actuator velocity is the body-frame velocity along
        # (or about) the gear axis, so MuJoCo runs the inner loop at every substep (implicitly, stable).
        gains = {
            "surge": (60, 40),
            "sway": (60, 25),
            "heave": (60, 25),
            "roll": (0.3, 2),
            "pitch": (0.3, 2),
            "yaw": (3, 3),
        }
        for a, axis in enumerate(ACTUATED_AXES):
            gear = [0] * 6
            gear[a] = 1
            kv, limit = gains[axis]
            acts.append(
                f'    <velocity name="{n}_{axis}" site="{n}_thrust" gear="{_f(*gear)}" kv="{kv}"'
                f' forcelimited="true" forcerange="{-limit} {limit}"/>'
            )
    overview_h = max(25.0, 1.2 * span)
    wr, wg, wb = config.water_rgb
    sun = "0.55 0.6 0.6" if config.light is None else _f(config.light, config.light, config.light)
    # Only with distractors: the default scene's text stays as it was.
    distractors = _distractors_xml(track, config.distractors) if config.distractors else ""
    frame_mat = (
        '\n    <material name="distractor_frame_mat" rgba="0.95 0.8 0.1 1" specular="0.1" emission="0.25"/>'
        if config.distractors
        else ""
    )
    xml = f"""<mujoco model="fishbot_gates">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{config.timestep}" integrator="implicitfast" density="1000" viscosity="0.0009"
          gravity="0 0 -9.81"/>
  <statistic extent="1" center="{_f(*centre)}"/>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <global offwidth="{max(config.overview_width, config.fpv_width)}"
            offheight="{max(config.overview_height, config.fpv_height)}" fovy="60"/>
    <map znear="0.02" zfar="{max(120.0, 2 * overview_h):.0f}" fogstart="{config.fog_start}"
         fogend="{config.fog_end}" haze="0.4"/>
    <rgba fog="{_f(wr, wg, wb)} 1" haze="{_f(min(1, wr + 0.15), min(1, wg + 0.15), min(1, wb + 0.15))} 1"/>
    <headlight ambient="0.35 0.4 0.42" diffuse="0.4 0.45 0.45" specular="0 0 0"/>
  </visual>
  <asset>
    <texture name="water_sky" type="skybox" builtin="gradient" rgb1="{_f(wr + 0.1, wg + 0.1, wb + 0.1)}"
             rgb2="{_f(wr * 0.3, wg * 0.3, wb * 0.3)}" width="64" height="64"/>
    <texture name="sand_tex" type="2d" builtin="checker" rgb1="0.54 0.5 0.36" rgb2="0.5 0.46 0.33"
             mark="random" random="0.15" markrgb="0.4 0.37 0.26" width="128" height="128"/>
    <material name="sand_mat" texture="sand_tex" texrepeat="{span / 2:.1f} {span / 2:.1f}" specular="0"/>
    <material name="gate_mat" rgba="{_f(*config.gate_rgb)} 1" specular="0.1" emission="0.25"/>{frame_mat}
  </asset>
  <worldbody>
    <light name="sun" pos="{_f(centre[0], centre[1], 40)}" dir="0 0.2 -1" directional="true"
           diffuse="{sun}" castshadow="false"/>
    <geom name="seabed" type="plane" pos="{_f(centre[0], centre[1], 0)}" size="{_f(half[0], half[1], 5)}"
          material="sand_mat" contype="1" conaffinity="1" group="0"/>
    <camera name="overview" pos="{_f(centre[0], centre[1], overview_h)}" xyaxes="1 0 0 0 1 0" fovy="70"/>
{gates}
{fish}{distractors}
  </worldbody>
  <actuator>
{chr(10).join(acts)}
  </actuator>
</mujoco>
"""
    return xml
