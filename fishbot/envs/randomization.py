"""Domain randomisation of ``FishGates-v0``: the ranges, and one draw of them per reset."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fishbot.sim import kinematics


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
    appearance: bool = True
    """Apply the drawn water, fog, light and gate colour; False keeps the scene's default look and
    jitters only the start poses (the draws still happen, so a seed gives the same start either way)."""


@dataclass(frozen=True)
class RandomizationDraw:
    """One draw of :class:`Randomization`: the scene's look and the start-pose offsets."""

    water_rgb: np.ndarray
    """(3,) water (fog) colour."""
    fog_end: float
    """Distance where the fog is opaque (m)."""
    light: float
    """Sun diffuse intensity."""
    gate_rgb_jitter: np.ndarray
    """(3,) offset added to the gate colour (then clipped to [0, 1])."""
    start_dxy: np.ndarray
    """(N, 2) start-position offsets (m)."""
    start_dyaw: np.ndarray
    """(N,) start-heading offsets (rad)."""

    @classmethod
    def sample(cls, ranges: Randomization, n_fish: int, rng: np.random.Generator) -> RandomizationDraw:
        """Draw every value once, in a fixed order (the same seed gives the same scene).

        Args:
            ranges: the ranges to draw from.
            n_fish: number of fish (one start offset each).
            rng: the generator (the env's ``np_random``).

        Returns:
            The drawn values.
        """
        r = ranges
        water = rng.uniform(r.water_rgb_low, r.water_rgb_high)
        fog_end = rng.uniform(*r.fog_end)
        light = rng.uniform(*r.light)
        jitter = rng.uniform(-r.gate_rgb_jitter, r.gate_rgb_jitter, size=3)
        d_xy = rng.uniform(-r.start_xy, r.start_xy, size=(n_fish, 2))
        d_yaw = rng.uniform(-r.start_yaw, r.start_yaw, size=n_fish)
        return cls(water, float(fog_end), float(light), jitter, d_xy, d_yaw)

    def start_poses(self, start: np.ndarray) -> np.ndarray:
        """``start`` (N, 6) with the position and heading offsets applied (a new array)."""
        start = start.copy()
        start[:, :2] += self.start_dxy
        start[:, 5] = kinematics.wrap_angle(start[:, 5] + self.start_dyaw)
        return start

    def info(self) -> dict[str, list[float] | float]:
        """The drawn values as plain Python (``info["randomization"]`` at reset)."""
        return {
            "water_rgb": self.water_rgb.tolist(),
            "fog_end": self.fog_end,
            "light": self.light,
            "gate_rgb_jitter": self.gate_rgb_jitter.tolist(),
            "start_dxy": self.start_dxy.tolist(),
            "start_dyaw": self.start_dyaw.tolist(),
        }
