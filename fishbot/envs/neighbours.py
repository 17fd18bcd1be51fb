"""What a fish knows of its school: its lane slot, and an acoustic range and bearing of its nearest neighbour.

A real robot fish can be told its lane slot in the formation and can range its nearest neighbour
acoustically; :func:`school_awareness` gives each fish exactly that, as ``observation.environment_state``
(``schema.ENV_STATE_NAMES``, all dimensionless in [-1, 1]). The physical meaning is in
docs/simulator.md ("What a fish knows of its school").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

NOISE_STREAM = 0x6E6272
"""Second word of the sensor noise's seed, ``[reset seed, NOISE_STREAM]``: a stream of its own, apart
from the env's randomisation (``np_random``), so seeding the noise changes no other draw."""


@dataclass(frozen=True)
class NeighbourSensor:
    """An acoustic range-and-bearing sensor that finds a fish's nearest neighbour (checked on construction).

    Raises:
        ValueError: a value that is not a finite number in its range (the message names the field).
    """

    range: float = 3.0
    """Sensing range (m): a neighbour farther than this (3-D distance between fish centres) is not heard."""
    range_noise: float = 0.05
    """Standard deviation of the Gaussian noise on the measured range (m); 0 for exact readings."""
    bearing_noise: float = 0.05
    """Standard deviation of the Gaussian noise on the measured bearing (rad); 0 for exact readings."""

    def __post_init__(self) -> None:
        for name, bound, unit in (
            ("range", "> 0", "m"),
            ("range_noise", ">= 0", "m"),
            ("bearing_noise", ">= 0", "rad"),
        ):
            v = getattr(self, name)
            number = isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)
            if not (number and math.isfinite(v)) or (v <= 0 if bound == "> 0" else v < 0):
                what = "the sensing range" if name == "range" else "a noise standard deviation"
                raise ValueError(
                    f"NeighbourSensor.{name} ({what}) must be a finite number {bound} {unit}, got {v!r}"
                )


def lane_slots(lanes: np.ndarray, spacing: float) -> np.ndarray:
    """Each fish's lane slot: its lane offset (m) over the lane spacing (m); all 0 when ``spacing`` is 0.

    -1, 0, +1 for three lanes, ±0.5 for two, 0 for a fish alone (+ left, as the offsets).
    """
    lanes = np.asarray(lanes, dtype=np.float64)
    return lanes / spacing if spacing > 0 else np.zeros_like(lanes)


def school_awareness(
    poses: np.ndarray,
    slots: np.ndarray,
    present: np.ndarray,
    sensor: NeighbourSensor,
    rng: np.random.Generator,
) -> np.ndarray:
    """``observation.environment_state`` (N, 3) float32 of every fish: ``[lane, nb_range, nb_bearing]``.

    The nearest neighbour is the other present fish nearest in 3-D (centre to centre; the first of
    equals). Its range plus Gaussian noise (``sensor.range_noise``) over ``sensor.range``, clipped to
    [0, 1], and its bearing in the fish's heading frame (``atan2`` of its relative position, rotated by
    the fish's yaw; + left) plus Gaussian noise (``sensor.bearing_noise``), wrapped to (-π, π], over π.
    With no neighbour within ``sensor.range`` (decided on the true range) a fish reads ``nb_range = 1``
    and ``nb_bearing = 0``. Scalar on purpose: it runs at every step, and a school is a few fish.

    Args:
        poses: (N, 6) true poses ``[x, y, z, roll, pitch, yaw]``.
        slots: (N,) lane slots (:func:`lane_slots`).
        present: (N,) bool: the fish that can be heard (a finished fish has left the school).
        sensor: the sensor's range and noise.
        rng: the noise's generator; with more than one fish, 2 N standard normals per call (range,
            bearing; fish by fish) whether or not a neighbour is heard; none for a fish alone.

    Returns:
        A new (N, 3) float32 array.
    """
    n = len(poses)
    lanes = np.asarray(slots, dtype=np.float64).tolist()
    if n < 2:
        return np.array([(lane, 1.0, 0.0) for lane in lanes], dtype=np.float32).reshape(n, 3)
    noise = rng.standard_normal(2 * n).tolist()
    xs, ys, zs, _, _, yaws = poses.T.tolist()
    hearable = [j for j, p in enumerate(present.tolist()) if p]
    reach, range_noise, bearing_noise = sensor.range, sensor.range_noise, sensor.bearing_noise
    reach2 = reach * reach
    rows = []
    for i in range(n):
        xi, yi, zi = xs[i], ys[i], zs[i]
        best2, nearest = reach2, -1
        for j in hearable:
            if j != i:
                dx, dy, dz = xs[j] - xi, ys[j] - yi, zs[j] - zi
                d2 = dx * dx + dy * dy + dz * dz
                if d2 < best2 or (nearest < 0 and d2 <= reach2):  # NaN compares false: never heard
                    best2, nearest = d2, j
        if nearest < 0:
            rows.append((lanes[i], 1.0, 0.0))
            continue
        measured = (math.sqrt(best2) + range_noise * noise[2 * i]) / reach
        measured = 0.0 if measured < 0.0 else 1.0 if measured > 1.0 else measured
        bearing = math.atan2(ys[nearest] - yi, xs[nearest] - xi) - yaws[i] + bearing_noise * noise[2 * i + 1]
        bearing = math.pi - (math.pi - bearing) % (2 * math.pi)  # wrapped to (-π, π]
        rows.append((lanes[i], measured, bearing / math.pi))
    return np.array(rows, dtype=np.float32)
