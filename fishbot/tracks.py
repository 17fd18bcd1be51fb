"""Gate tracks: the one home for every track spec (paper §3.2) and the seeded track generators.

A :class:`TrackSpec` is a frozen description (kind, gate count, length, noise, seed, gate size,
direction); :func:`build_track` turns it into a :class:`Track` of concrete gate poses, deterministically:
the same spec (and therefore the same seed) always gives the same gates. A ``"cw"`` track is the mirror
image (y → −y) of its ``"ccw"`` twin: the same gates, heights and noise, turning the other way.

Conventions: x/y horizontal, z up; gates stand at ``DEFAULT_DEPTH_Z`` above the seabed (z = 0) unless
height noise moves them; a gate's ``yaw`` is the heading of its passage direction (its normal); a fish
starts ``first_gate_distance`` (3 m, paper §3.1) in front of the first gate, facing it, except on the
circle, where it starts at the centre (paper §3.2).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

DEFAULT_DEPTH_Z = 3.0
"""Height of the gate centres above the seabed (m)."""
CIRCLE_APPROACH = 5.0
"""On the circle, the start heading points this far before the first gate along its axis (m)."""


@dataclass(frozen=True)
class GateSize:
    """Rectangular gate frame, sizes in metres."""

    width: float = 1.6
    """Inner opening width (m)."""
    height: float = 1.2
    """Inner opening height (m)."""
    bar: float = 0.15
    """Thickness of the frame bars (m); at 64×64 and 80° FOV a pixel spans 0.11 m at 5 m, so thinner
    bars of distant gates alias away."""

    def validate(self) -> None:
        """Raise ValueError on non-positive sizes."""
        for name in ("width", "height", "bar"):
            value = getattr(self, name)
            if isinstance(value, bool) or not (
                isinstance(value, int | float) and math.isfinite(value) and value > 0
            ):
                raise ValueError(f"gate {name} must be a positive number of metres (> 0), got {value!r}")


@dataclass(frozen=True)
class TrackSpec:
    """Frozen description of a gate track.

    ``kind`` selects the geometry: ``"straight"``, ``"s_curve"`` (one sine period), ``"circle"`` or
    ``"random"`` (a seeded random walk of headings); ``direction`` which way it turns.
    """

    name: str
    """Registry name (also the LeRobot ``--env.task``)."""
    kind: str
    """Geometry family: straight, s_curve, circle or random."""
    n_gates: int
    """Number of physical gates."""
    length: float = 50.0
    """Path length from the start to the last gate (m); for the circle, its circumference."""
    laps: int = 1
    """How many times the gate sequence is traversed (circle: 3)."""
    amplitude: float = 8.0
    """Lateral amplitude of the S-curve (m)."""
    radius: float = 16.0
    """Circle radius (m)."""
    curvature: float = 0.06
    """Random tracks: std of the heading change per metre (rad/m)."""
    height_noise: float = 0.0
    """Half-range of the uniform z noise added to each gate (m)."""
    yaw_noise: float = 0.0
    """Half-range of the uniform yaw noise of each gate about its path tangent (rad)."""
    gate: GateSize = field(default_factory=GateSize)
    """Gate frame size."""
    first_gate_distance: float = 3.0
    """Distance from the start to the first gate (m, paper §3.1)."""
    seed: int = 0
    """Seed of the track's own noise (heights, yaws, random headings)."""
    tags: tuple[str, ...] = ()
    """Free labels, e.g. ``("paper",)`` or ``("held_out",)``."""
    direction: str = "ccw"
    """``"ccw"``: the geometry as drawn (the circle counter-clockwise, the S's first bend to the left);
    ``"cw"``: its mirror image about the start's x–z plane (y → −y), from the same seed."""

    def validate(self) -> None:
        """Raise ValueError naming the parameter and its allowed range (or type)."""
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"track name must be a non-empty string, got {self.name!r}")
        if self.kind not in TRACK_KINDS:
            raise ValueError(f"track kind must be one of {TRACK_KINDS}, got {self.kind!r}")
        for name in ("n_gates", "laps", "seed"):
            if not _is_int(getattr(self, name)):
                raise ValueError(f"{name} must be an integer, got {getattr(self, name)!r}")
        for name in _FLOAT_FIELDS:
            if not _is_number(getattr(self, name)):
                raise ValueError(f"{name} must be a number, got {getattr(self, name)!r}")
        if not isinstance(self.gate, GateSize):
            raise ValueError(f"gate must be a GateSize (width, height, bar), got {self.gate!r}")
        if not isinstance(self.tags, tuple) or not all(isinstance(t, str) for t in self.tags):
            raise ValueError(f"tags must be a list of strings, got {self.tags!r}")
        if self.n_gates < 1:
            raise ValueError(f"n_gates must be an integer >= 1, got {self.n_gates!r}")
        if self.laps < 1:
            raise ValueError(f"laps must be >= 1, got {self.laps!r}")
        if self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        if self.direction not in TRACK_DIRECTIONS:
            raise ValueError(
                f"direction must be one of {', '.join(TRACK_DIRECTIONS)}, got {self.direction!r}"
            )
        for name in ("length", "radius", "first_gate_distance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number of metres (> 0), got {value!r}")
        for name in ("amplitude", "curvature", "height_noise", "yaw_noise"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be >= 0, got {value!r}")
        if self.yaw_noise > math.radians(60):
            raise ValueError(f"yaw_noise must be in [0, {math.radians(60):.3f}] rad, got {self.yaw_noise!r}")
        if self.height_noise > DEFAULT_DEPTH_Z - 1.0:
            raise ValueError(
                f"height_noise must be in [0, {DEFAULT_DEPTH_Z - 1.0}] m (gates stay above the seabed), "
                f"got {self.height_noise!r}"
            )
        self.gate.validate()
        if self.kind != "circle" and self.length <= self.first_gate_distance:
            raise ValueError(
                f"length ({self.length} m) must exceed first_gate_distance ({self.first_gate_distance} m)"
            )
        if self.n_gates > 1:
            min_spacing = 2 * self.gate.width  # centre to centre
            spacing = self.gate_spacing()
            if self.kind == "circle":
                ratio = min_spacing / (2 * self.radius)
                most = int(math.pi / math.asin(ratio)) if ratio < 1 else 1
                what = f"radius {self.radius} m"
            else:
                most = int((self.length - self.first_gate_distance) / min_spacing) + 1
                what = f"length {self.length} m"
            if spacing < min_spacing:
                raise ValueError(
                    f"gates would be {spacing:.2f} m apart; need n_gates <= {most} for {what} and gate "
                    f"width {self.gate.width} m"
                )

    def gate_spacing(self) -> float:
        """Centre-to-centre distance of neighbouring gates (m); ``inf`` for a single gate.

        The chord on a circle, the path length between gates otherwise.
        """
        if self.n_gates < 2:
            return math.inf
        if self.kind == "circle":
            return 2 * self.radius * math.sin(math.pi / self.n_gates)
        return (self.length - self.first_gate_distance) / (self.n_gates - 1)

    def widest_gate(self) -> float:
        """The widest opening (m) the spacing allows: :meth:`validate` keeps gates two widths apart."""
        return self.gate_spacing() / 2


TRACK_KINDS = ("straight", "s_curve", "circle", "random")
TRACK_DIRECTIONS = ("ccw", "cw")
"""``TrackSpec.direction``: as drawn, or mirrored (y → −y)."""
_FLOAT_FIELDS = (
    "length",
    "amplitude",
    "radius",
    "curvature",
    "height_noise",
    "yaw_noise",
    "first_gate_distance",
)


def _is_int(value: object) -> bool:
    # bool is an int subclass, but `"laps": true` in a track file is a mistake, not 1 lap.
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def _is_number(value: object) -> bool:
    return _is_int(value) or isinstance(value, float | np.floating)


@dataclass(frozen=True)
class Track:
    """Concrete gate poses of a track.

    Attributes:
        spec: the spec it was built from.
        gate_pos: (n_gates, 3) gate-centre positions.
        gate_yaw: (n_gates,) heading of each gate's passage direction (rad).
        sequence: indices of the gates in the order they must be passed (laps × n_gates).
        start_pos: (3,) start position of the (first) fish.
        start_yaw: start heading (rad).
    """

    spec: TrackSpec
    gate_pos: np.ndarray
    gate_yaw: np.ndarray
    sequence: np.ndarray
    start_pos: np.ndarray
    start_yaw: float

    @property
    def n_targets(self) -> int:
        """Number of gate passages that make a complete run (laps × gates)."""
        return len(self.sequence)

    def bounds(self, margin: float = 15.0) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned arena box (lo, hi) around the gates and start, with ``margin`` metres."""
        pts = np.vstack([self.gate_pos, self.start_pos[None]])
        lo = pts.min(axis=0) - margin
        hi = pts.max(axis=0) + margin
        lo[2] = 0.0  # the seabed
        hi[2] = max(hi[2], DEFAULT_DEPTH_Z + margin / 2)
        return lo, hi


def _polyline_gates(points: np.ndarray, n_gates: int) -> tuple[np.ndarray, np.ndarray]:
    """Place ``n_gates`` at equal arc length along ``points`` (dense polyline starting at the first gate)."""
    seg = np.diff(points, axis=0)
    seglen = np.linalg.norm(seg, axis=1)
    s = np.concatenate([[0.0], np.cumsum(seglen)])
    targets = np.linspace(0.0, s[-1], n_gates) if n_gates > 1 else np.array([0.0])
    idx = np.clip(np.searchsorted(s, targets, side="right") - 1, 0, len(seg) - 1)
    frac = (targets - s[idx]) / np.maximum(seglen[idx], 1e-12)
    pos = points[idx] + frac[:, None] * seg[idx]
    yaw = np.arctan2(seg[idx, 1], seg[idx, 0])
    return pos, yaw


def build_track(spec: TrackSpec) -> Track:
    """Build the gate poses of ``spec`` (deterministic in ``spec.seed``)."""
    spec.validate()
    rng = np.random.default_rng(spec.seed)
    n = int(spec.n_gates)
    d0 = spec.first_gate_distance
    start: np.ndarray
    heading: np.ndarray
    if spec.kind == "circle":
        # Centre at the origin, gates evenly spaced counter-clockwise; the fish starts at the centre
        # (paper §3.2) facing a point 5 m before the first gate on its axis, so it swings onto the
        # circle with one left turn (several fish keep their side-by-side order into the lanes).
        ang = np.arange(n) * 2 * np.pi / n
        pos = np.stack([spec.radius * np.cos(ang), spec.radius * np.sin(ang), np.zeros(n)], axis=1)
        yaw = ang + np.pi / 2
        start = np.zeros(3)
        start_yaw = math.atan2(-CIRCLE_APPROACH, spec.radius)
    else:
        ds = 0.05
        path_len = spec.length - d0  # first gate → last gate
        s = np.arange(0.0, path_len + ds, ds)
        if spec.kind == "straight":
            heading = np.zeros_like(s)
        elif spec.kind == "s_curve":
            # y = A sin(2π x / X): an S of one period; heading from its derivative, integrated
            # in arc length so the polyline has exactly the requested length.
            X = path_len  # approx; the S keeps its shape for any length
            x_approx = np.linspace(0, X, len(s))
            heading = np.arctan(spec.amplitude * 2 * np.pi / X * np.cos(2 * np.pi * x_approx / X))
        else:  # random
            # Heading random walk: smooth curvature noise, low-pass filtered over ~5 m.
            noise = rng.normal(0.0, spec.curvature, size=len(s))
            win = max(1, int(5.0 / ds))
            k = np.convolve(noise, np.ones(win) / win, mode="same") * math.sqrt(win)
            heading = np.cumsum(k) * ds
            heading -= heading[0]
        pts = np.zeros((len(s), 3))
        pts[1:, 0] = np.cumsum(np.cos(heading[:-1]) * ds)
        pts[1:, 1] = np.cumsum(np.sin(heading[:-1]) * ds)
        pos, yaw = _polyline_gates(pts, n)
        # The fish starts d0 metres before the first gate along its passage direction.
        start = pos[0] - d0 * np.array([math.cos(yaw[0]), math.sin(yaw[0]), 0.0])
        start_yaw = float(yaw[0])
        pos = pos - start  # the start is the origin
        start = np.zeros(3)
    pos = pos.copy()
    pos[:, 2] = DEFAULT_DEPTH_Z
    if spec.height_noise > 0:
        pos[:, 2] += rng.uniform(-spec.height_noise, spec.height_noise, size=n)
    if spec.yaw_noise > 0:
        yaw = yaw + rng.uniform(-spec.yaw_noise, spec.yaw_noise, size=n)
    start = np.array(start, dtype=np.float64)
    start[2] = DEFAULT_DEPTH_Z
    yaw = (yaw + np.pi) % (2 * np.pi) - np.pi
    if spec.direction == "cw":
        # The mirror image about the start's x-z plane, after every draw: the same seed, the same gates
        # with y and every heading negated (exactly; only a heading of -pi stays -pi, in [-pi, pi)).
        pos[:, 1] = -pos[:, 1]
        yaw = np.where(yaw == -np.pi, yaw, -yaw)
        start[1] = -start[1]
        start_yaw = start_yaw if start_yaw == -math.pi else -start_yaw
    sequence = np.tile(np.arange(n), spec.laps)
    return Track(spec, pos, yaw, sequence, start, start_yaw)


# --- the registry: the paper's tracks (§3.2) and their mirror images ------------------------------
_S_CURVE = TrackSpec("s_curve", "s_curve", n_gates=10, length=90.0, amplitude=8.0, tags=("paper",))
_CIRCLE = TrackSpec(
    "circle", "circle", n_gates=14, length=2 * math.pi * 16.0, radius=16.0, laps=3, tags=("paper",)
)
TRACKS: dict[str, TrackSpec] = {
    s.name: s
    for s in (
        TrackSpec("straight", "straight", n_gates=8, length=50.0, tags=("paper",)),
        _S_CURVE,
        _CIRCLE,
        TrackSpec(
            "noisy_s_curve",
            "s_curve",
            n_gates=15,
            length=140.0,
            amplitude=10.0,
            height_noise=1.0,
            seed=7,
            tags=("paper", "benchmark"),
        ),
        # A short track for quick tests and CI evals.
        TrackSpec("short", "straight", n_gates=3, length=15.0, tags=("smoke",)),
        # The paper's circle flown clockwise and its S with the first bend to the right.
        dataclasses.replace(_CIRCLE, name="circle_cw", direction="cw", tags=("mirrored",)),
        dataclasses.replace(_S_CURVE, name="s_curve_cw", direction="cw", tags=("mirrored",)),
    )
}
"""Every named track. The paper's four carry the tag ``"paper"`` and turn as the paper draws them
(``direction="ccw"``: the circle counter-clockwise, the S-curve's first bend to the left); ``circle_cw``
and ``s_curve_cw`` are their mirror images (``direction="cw"``, tag ``"mirrored"``)."""

PAPER_TRACKS = tuple(name for name, s in TRACKS.items() if "paper" in s.tags)

DEFAULT_TRACK = "noisy_s_curve"
"""The track an env, a recording or an eval uses when none is named: the paper's benchmark (Table 1)."""


RANDOM_TASK_PREFIX = "random:"
"""``--env.task=random:<seed>[,key=value...]`` names a seeded random track (see :func:`get_track_spec`)."""
CIRCLE_TASK_PREFIX = "circle:"
"""``--env.task=circle:<seed>[,key=value...]`` names a seeded circle (see :func:`get_track_spec`)."""
_RANDOM_TASK_KEYS: dict[str, type] = {
    "n_gates": int,
    "spacing": float,
    "curvature": float,
    "height_noise": float,
    "yaw_noise": float,
    "gate_width": float,
    "gate_height": float,
    "direction": str,
}
"""The keys of a ``random:`` task and their types."""
_CIRCLE_TASK_KEYS: dict[str, type] = {"radius": float, "n_gates": int, "laps": int, "direction": str}
"""The keys of a ``circle:`` task and their types."""
CIRCLE_RADIUS_RANGE = (10.0, 24.0)
"""A seeded circle without ``radius`` draws it uniformly from this range (m)."""
CIRCLE_GATES_RANGE = (10, 18)
"""A seeded circle without ``n_gates`` draws it uniformly from these integers (both included)."""


def get_track_spec(name: str) -> TrackSpec:
    """Resolve a task string to a track spec, with a clear error listing what is accepted.

    Four forms:

    * a registry name (:data:`TRACKS`): ``noisy_s_curve``, ``circle_cw``;
    * a seeded random track: ``random:<seed>[,key=value...]`` with keys ``n_gates``, ``spacing``,
      ``curvature``, ``height_noise``, ``yaw_noise``, ``gate_width``, ``gate_height`` and ``direction``
      (defaults: those of :func:`random_track_spec`), e.g. ``random:12,curvature=0.09,gate_width=1.3``;
    * a seeded circle started from its centre: ``circle:<seed>[,key=value...]`` with keys ``radius``,
      ``n_gates``, ``laps`` and ``direction`` (see :func:`circle_track_spec`), e.g.
      ``circle:4,direction=cw``;
    * a track file: a path ending in ``.json`` holding :class:`TrackSpec` fields (``gate`` as an object).

    A seeded spec's name is the task string itself, so it resolves back to the same track.

    Args:
        name: the task string.

    Returns:
        The spec.
    """
    if name in TRACKS:
        return TRACKS[name]
    if name.startswith(RANDOM_TASK_PREFIX):
        return _parse_random_task(name)
    if name.startswith(CIRCLE_TASK_PREFIX):
        return _parse_circle_task(name)
    if name.endswith(".json"):
        return track_spec_from_file(name)
    raise ValueError(
        f"unknown track {name!r}; choose one of {sorted(TRACKS)}, a random track "
        f"'{RANDOM_TASK_PREFIX}<seed>[,key=value...]' (keys: {', '.join(_RANDOM_TASK_KEYS)}), a circle "
        f"'{CIRCLE_TASK_PREFIX}<seed>[,key=value...]' (keys: {', '.join(_CIRCLE_TASK_KEYS)}) or a track "
        "file '<path>.json'"
    )


def _parse_seeded_task(task: str, prefix: str, keys: dict[str, type]) -> tuple[int, dict[str, Any]]:
    """``<prefix><seed>[,key=value...]`` → (seed, {key: value}), each value of its key's type.

    Raises:
        ValueError: naming the task, and the bad seed, pair or value (with the accepted keys).
    """
    what = f"{prefix.rstrip(':')} track {task!r}"
    seed_text, *pairs = task[len(prefix) :].split(",")
    try:
        seed = int(seed_text)
    except ValueError:
        seed = -1
    if seed < 0:
        raise ValueError(f"{what}: the seed must be an integer >= 0, e.g. '{prefix}12', got {seed_text!r}")
    kwargs: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or key not in keys:
            raise ValueError(f"{what}: {pair!r} is not key=value with a key in {', '.join(keys)}")
        if key in kwargs:
            raise ValueError(f"{what}: {key} is given twice")
        kind = keys[key]
        try:
            kwargs[key] = kind(value)
        except ValueError:
            noun = "an integer" if kind is int else "a number"
            raise ValueError(f"{what}: {key} must be {noun}, got {value!r}") from None
    return seed, kwargs


def _parse_random_task(task: str) -> TrackSpec:
    """``random:<seed>[,key=value...]`` → the seeded random track (see :func:`get_track_spec`)."""
    seed, kwargs = _parse_seeded_task(task, RANDOM_TASK_PREFIX, _RANDOM_TASK_KEYS)
    width, height = kwargs.pop("gate_width", None), kwargs.pop("gate_height", None)
    gate = None
    if width is not None or height is not None:
        default = GateSize()
        gate = GateSize(
            width=default.width if width is None else float(width),
            height=default.height if height is None else float(height),
        )
    try:
        return random_track_spec(seed, gate=gate, name=task, **kwargs)
    except ValueError as e:
        raise ValueError(f"random track {task!r}: {e}") from None


def _parse_circle_task(task: str) -> TrackSpec:
    """``circle:<seed>[,key=value...]`` → the seeded circle (see :func:`get_track_spec`)."""
    seed, kwargs = _parse_seeded_task(task, CIRCLE_TASK_PREFIX, _CIRCLE_TASK_KEYS)
    try:
        return circle_track_spec(seed, name=task, **kwargs)
    except ValueError as e:
        raise ValueError(f"circle track {task!r}: {e}") from None


def track_spec_from_file(path: str | Path) -> TrackSpec:
    """Read a :class:`TrackSpec` from a JSON file (its fields; ``gate`` as an object of GateSize fields).

    Args:
        path: the file.

    Returns:
        The validated spec.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"track file {path} does not exist")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise ValueError(f"track file {path} is not valid JSON: {e}") from None
    if not isinstance(data, dict):
        raise ValueError(f"track file {path} must hold an object of TrackSpec fields")
    known = {f.name for f in dataclasses.fields(TrackSpec)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"track file {path}: unknown fields {unknown}; TrackSpec has {sorted(known)}")
    gate_fields = data.pop("gate", {})
    tags = data.get("tags", [])
    if not isinstance(gate_fields, dict):
        raise ValueError(f"track file {path}: gate must be an object of GateSize fields, got {gate_fields!r}")
    if not isinstance(tags, list):
        raise ValueError(f"track file {path}: tags must be a list of strings, got {tags!r}")
    try:
        gate = GateSize(**gate_fields)
        spec = TrackSpec(**{"name": path.stem, **data, "gate": gate, "tags": tuple(tags)})
    except TypeError as e:
        raise ValueError(f"track file {path}: {e}") from None
    try:
        spec.validate()
    except ValueError as e:
        raise ValueError(f"track file {path}: {e}; fix that field") from None
    return spec


def random_track_spec(
    seed: int,
    n_gates: int = 10,
    spacing: float = 8.0,
    curvature: float = 0.06,
    height_noise: float = 0.5,
    yaw_noise: float = 0.2,
    gate: GateSize | None = None,
    name: str | None = None,
    direction: str = "ccw",
) -> TrackSpec:
    """A seeded random track: ``n_gates`` about ``spacing`` metres apart along a random-curvature path.

    Args:
        seed: the track's seed; the same seed always gives the same track.
        n_gates: number of gates (>= 1).
        spacing: gate spacing along the path (m, > 0).
        curvature: std of the heading change per metre (rad/m).
        height_noise: half-range of the gates' z noise (m).
        yaw_noise: half-range of the gates' yaw noise (rad).
        gate: gate frame size.
        name: registry-style name; defaults to ``random_<seed>``.
        direction: ``"ccw"``, or ``"cw"`` for the mirror image of the same seed's track (its turns the
            other way).
    """
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a positive number of metres (> 0), got {spacing!r}")
    if not isinstance(n_gates, int | np.integer) or n_gates < 1:
        raise ValueError(f"n_gates must be an integer >= 1, got {n_gates!r}")
    spec = TrackSpec(
        name=name or f"random_{seed}",
        kind="random",
        n_gates=int(n_gates),
        length=3.0 + spacing * max(n_gates - 1, 1),
        curvature=curvature,
        height_noise=height_noise,
        yaw_noise=yaw_noise,
        gate=gate or GateSize(),
        seed=int(seed),
        tags=("random",),
        direction=direction,
    )
    spec.validate()
    return spec


def circle_track_spec(
    seed: int,
    radius: float | None = None,
    n_gates: int | None = None,
    laps: int = 1,
    direction: str = "ccw",
    gate: GateSize | None = None,
    name: str | None = None,
) -> TrackSpec:
    """A seeded circle of ``n_gates`` evenly spaced gates, started from its centre as the paper's circle.

    The seed draws what is not given, with ``np.random.default_rng(seed)``: the radius uniformly from
    :data:`CIRCLE_RADIUS_RANGE`, then the gate count uniformly from :data:`CIRCLE_GATES_RANGE` (both are
    always drawn, so giving one leaves the other as the seed draws it).

    Args:
        seed: the circle's seed (>= 0); the same seed always gives the same circle.
        radius: circle radius (m, > 0); None: drawn.
        n_gates: number of gates (>= 1); None: drawn.
        laps: how many times the gates are passed (>= 1).
        direction: ``"ccw"`` (counter-clockwise, as the paper's circle) or ``"cw"``.
        gate: gate frame size.
        name: registry-style name; defaults to ``circle_<seed>``.
    """
    if not _is_int(seed) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(seed)
    drawn_radius = float(rng.uniform(*CIRCLE_RADIUS_RANGE))
    drawn_gates = int(rng.integers(CIRCLE_GATES_RANGE[0], CIRCLE_GATES_RANGE[1] + 1))
    radius = drawn_radius if radius is None else radius
    if not (_is_number(radius) and math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be a positive number of metres (> 0), got {radius!r}")
    spec = TrackSpec(
        name=name or f"circle_{seed}",
        kind="circle",
        n_gates=drawn_gates if n_gates is None else n_gates,
        length=2 * math.pi * radius,
        laps=laps,
        radius=float(radius),
        gate=gate or GateSize(),
        seed=int(seed),
        tags=("circle",),
        direction=direction,
    )
    spec.validate()
    return spec


def with_gate_size(spec: TrackSpec, gate: GateSize) -> TrackSpec:
    """A copy of ``spec`` with another gate size."""
    return dataclasses.replace(spec, gate=gate)
