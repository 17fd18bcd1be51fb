"""Robotic-fish kinematic model: Eq. 1-5 of Wang et al. (the fish paper), in pure numpy.

Frames and symbols follow the paper:

* inertial frame ``E-ξηζ`` (here: x east, y north, z up) and body frame ``O-xyz`` (x forward, y left,
  z up) with its origin at the fish's centroid;
* pose ``η = [ξ, η, ζ, φ, θ, ψ]``: inertial position and roll φ, pitch θ, yaw ψ (rotation order
  ψ → θ → φ, i.e. ``R = Rz(ψ) Ry(θ) Rx(φ)``);
* body velocity ``ν = [u, v, w, p, q, r]``: surge, sway, heave and the body angular rates.

Eq. 1: ``[ξ̇, η̇, ζ̇]ᵀ = S [u, v, w]ᵀ`` with ``S⁻¹ = Sᵀ`` as printed in Eq. 2.
Eq. 3: ``[φ̇, θ̇, ψ̇]ᵀ = C [p, q, r]ᵀ``; C is singular at θ = ±90° (gimbal lock), where a clear error is raised.
Eq. 4: ``η̇ = J(η) ν`` with ``J = diag(S, C)``; Eq. 5 is its expansion.

Every function accepts one pose of shape ``(6,)`` or a batch ``(N, 6)``; no simulator is imported here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

POSE_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
"""Names of the pose components ``[ξ, η, ζ, φ, θ, ψ]``."""
BODY_VELOCITY_NAMES = ("u", "v", "w", "p", "q", "r")
"""Names of the body-velocity components ``[u, v, w, p, q, r]``."""

GIMBAL_LOCK_MARGIN = 1e-6
"""|cos θ| below this is treated as the θ = ±90° singularity of C (Eq. 3)."""


class KinematicSingularityError(ValueError):
    """Raised when C (Eq. 3) is evaluated at pitch θ = ±90°, where 1/cos θ is undefined."""


def _angles(attitude: np.ndarray) -> tuple[np.ndarray, ...]:
    phi, theta, psi = attitude[..., 0], attitude[..., 1], attitude[..., 2]
    return np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta), np.sin(psi), np.cos(psi)


def rotation_S(attitude: np.ndarray) -> np.ndarray:
    """Body→inertial rotation S of Eq. 1-2 for attitude ``[φ, θ, ψ]`` (shape (3,) or (N, 3)).

    Returns:
        S with shape (3, 3) or (N, 3, 3). It is orthogonal: ``S⁻¹ = Sᵀ`` (Eq. 2 prints Sᵀ).
    """
    attitude = np.asarray(attitude, dtype=np.float64)
    sf, cf, st, ct, sp, cp = _angles(attitude)
    S = np.empty((*attitude.shape[:-1], 3, 3))
    S[..., 0, 0] = cp * ct
    S[..., 0, 1] = cp * st * sf - sp * cf
    S[..., 0, 2] = cp * st * cf + sp * sf
    S[..., 1, 0] = sp * ct
    S[..., 1, 1] = sp * st * sf + cp * cf
    S[..., 1, 2] = sp * st * cf - cp * sf
    S[..., 2, 0] = -st
    S[..., 2, 1] = ct * sf
    S[..., 2, 2] = ct * cf
    return S


def rates_C(attitude: np.ndarray) -> np.ndarray:
    """Body-rate → Euler-rate matrix C of Eq. 3 for attitude ``[φ, θ, ψ]``.

    Raises:
        KinematicSingularityError: if any pitch is within ``GIMBAL_LOCK_MARGIN`` of ±90°.
    """
    attitude = np.asarray(attitude, dtype=np.float64)
    sf, cf, st, ct, _, _ = _angles(attitude)
    if np.any(np.abs(ct) < GIMBAL_LOCK_MARGIN):
        raise KinematicSingularityError(
            "pitch θ = ±90° makes C (Eq. 3) singular (1/cos θ); keep |pitch| < 90° "
            f"(got pitch {np.degrees(attitude[..., 1])} deg)"
        )
    tt = st / ct
    C = np.zeros((*attitude.shape[:-1], 3, 3))
    C[..., 0, 0] = 1.0
    C[..., 0, 1] = sf * tt
    C[..., 0, 2] = cf * tt
    C[..., 1, 1] = cf
    C[..., 1, 2] = -sf
    C[..., 2, 1] = sf / ct
    C[..., 2, 2] = cf / ct
    return C


def jacobian_J(pose: np.ndarray) -> np.ndarray:
    """The 6×6 block-diagonal ``J(η) = diag(S, C)`` of Eq. 4 (shape (6, 6) or (N, 6, 6))."""
    pose = np.asarray(pose, dtype=np.float64)
    J = np.zeros((*pose.shape[:-1], 6, 6))
    J[..., :3, :3] = rotation_S(pose[..., 3:])
    J[..., 3:, 3:] = rates_C(pose[..., 3:])
    return J


def pose_derivative(pose: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """``η̇ = J(η) ν`` (Eq. 4/5) for pose (…, 6) and body velocity (…, 6)."""
    pose = np.asarray(pose, dtype=np.float64)
    nu = np.asarray(nu, dtype=np.float64)
    if pose.shape[-1] != 6 or nu.shape[-1] != 6:
        raise ValueError(f"pose and nu need a last dimension of 6, got {pose.shape} and {nu.shape}")
    S = rotation_S(pose[..., 3:])
    C = rates_C(pose[..., 3:])
    lin = np.einsum("...ij,...j->...i", S, nu[..., :3])
    ang = np.einsum("...ij,...j->...i", C, nu[..., 3:])
    return np.concatenate([lin, ang], axis=-1)


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles to [-π, π)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def eq5_rates(pose: Sequence[float], nu: Sequence[float]) -> tuple[float, ...]:
    """Eq. 5 exactly as printed: ``η̇`` of one fish from its pose and body velocity, in scalar math.

    The expanded form of Eq. 4; :func:`pose_derivative` evaluates the matrix form, and a test checks
    that both agree. This one is ~10× faster for a few fish (no small-array numpy overhead), so the
    env's integrator uses it.

    Raises:
        KinematicSingularityError: at pitch θ = ±90°.
    """
    _, _, _, phi, theta, psi = pose
    u, v, w, p, q, r = nu
    return _eq5(phi, theta, psi, u, v, w, p, q, r)


def _eq5(
    phi: float, theta: float, psi: float, u: float, v: float, w: float, p: float, q: float, r: float
) -> tuple[float, float, float, float, float, float]:
    """:func:`eq5_rates` on unpacked scalars (only the attitude of the pose enters Eq. 5)."""
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)
    if abs(ct) < GIMBAL_LOCK_MARGIN:
        raise KinematicSingularityError(
            "pitch θ = ±90° makes C (Eq. 3) singular (1/cos θ); keep |pitch| < 90° "
            f"(got {math.degrees(theta)} deg)"
        )
    tt = st / ct
    return (
        u * cp * ct + v * (cp * st * sf - sp * cf) + w * (cp * st * cf + sp * sf),
        u * sp * ct + v * (sp * st * sf + cp * cf) + w * (sp * st * cf - cp * sf),
        -u * st + v * ct * sf + w * ct * cf,
        p + q * sf * tt + r * cf * tt,
        q * cf - r * sf,
        q * sf / ct + r * cf / ct,
    )


def integrate(pose: np.ndarray, nu: np.ndarray, dt: float, substeps: int = 1) -> np.ndarray:
    """Integrate Eq. 5 over ``dt`` seconds with body velocity ``nu`` held constant (classic RK4).

    Args:
        pose: (6,) or (N, 6) pose ``[ξ, η, ζ, φ, θ, ψ]``.
        nu: (6,) or (N, 6) body velocity ``[u, v, w, p, q, r]``.
        dt: step length in seconds (> 0).
        substeps: number of RK4 sub-steps.

    Returns:
        The new pose, yaw wrapped to [-π, π).
    """
    if not dt > 0 or substeps < 1:
        raise ValueError(f"need dt > 0 and substeps >= 1, got dt={dt}, substeps={substeps}")
    x = np.array(pose, dtype=np.float64)
    nus = np.asarray(nu, dtype=np.float64)
    if x.shape[-1] != 6 or nus.shape != x.shape:
        raise ValueError(f"pose and nu need the same shape (..., 6), got {x.shape} and {nus.shape}")
    rows = integrate_rows(x.reshape(-1, 6).tolist(), nus.reshape(-1, 6).tolist(), dt, substeps)
    return np.array(rows, dtype=np.float64).reshape(x.shape)


def integrate_rows(
    poses: list[list[float]], nus: list[list[float]], dt: float, substeps: int = 1
) -> list[list[float]]:
    """:func:`integrate` on Python lists, one ``[ξ, η, ζ, φ, θ, ψ]`` row per fish (no checks).

    The env's integrator: a school's few fish cost less as scalars than as small numpy arrays.
    """
    h = dt / substeps
    # RK4 unrolled: Eq. 5 reads only the stage's attitude, so the stages carry just the three
    # angles. Every sum is the textbook form's in its order (``a + 0.5 * h * b`` is
    # ``a + (0.5 * h) * b``), so the result is bit-identical to stepping full 6-vectors.
    hh, h6 = 0.5 * h, h / 6.0
    pi, two_pi = math.pi, 2 * math.pi
    out = []
    for y, (u, v, w, p, q, r) in zip(poses, nus, strict=True):
        for _ in range(substeps):
            a3, a4, a5 = y[3], y[4], y[5]
            k1 = _eq5(a3, a4, a5, u, v, w, p, q, r)
            k2 = _eq5(a3 + hh * k1[3], a4 + hh * k1[4], a5 + hh * k1[5], u, v, w, p, q, r)
            k3 = _eq5(a3 + hh * k2[3], a4 + hh * k2[4], a5 + hh * k2[5], u, v, w, p, q, r)
            k4 = _eq5(a3 + h * k3[3], a4 + h * k3[4], a5 + h * k3[5], u, v, w, p, q, r)
            y = [
                y[0] + h6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                y[1] + h6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
                y[2] + h6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]),
                y[3] + h6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3]),
                y[4] + h6 * (k1[4] + 2 * k2[4] + 2 * k3[4] + k4[4]),
                y[5] + h6 * (k1[5] + 2 * k2[5] + 2 * k3[5] + k4[5]),
            ]
        # wrap_angle in scalars: Python's float % is numpy's (fmod, then the divisor's sign).
        out.append([*y[:3], *[(a + pi) % two_pi - pi for a in y[3:]]])
    return out


def body_velocity(pose: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """Eq. 4 inverted: body velocity ``ν`` (N, 6) from poses and ``η̇`` (N, 6).

    Uses ``S⁻¹ = Sᵀ`` and the closed-form ``C⁻¹ = [[1, 0, -sθ], [0, cφ, sφcθ], [0, -sφ, cφcθ]]``.

    Scalar math per fish: a school has a handful of fish, and this runs every control step.
    """
    out = np.empty((len(pose), 6))
    for i, ((_, _, _, phi, theta, psi), (dx, dy, dz, dphi, dtheta, dpsi)) in enumerate(
        zip(np.asarray(pose).tolist(), np.asarray(rates).tolist(), strict=True)
    ):
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(psi), math.cos(psi)
        out[i] = (
            cp * ct * dx + sp * ct * dy - st * dz,
            (cp * st * sf - sp * cf) * dx + (sp * st * sf + cp * cf) * dy + ct * sf * dz,
            (cp * st * cf + sp * sf) * dx + (sp * st * cf - cp * sf) * dy + ct * cf * dz,
            dphi - st * dpsi,
            cf * dtheta + sf * ct * dpsi,
            -sf * dtheta + cf * ct * dpsi,
        )
    return out


def rotation_to_euler(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rotation_S`: ``[φ, θ, ψ]`` from a rotation matrix (…, 3, 3)."""
    R = np.asarray(R, dtype=np.float64)
    phi = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    theta = -np.arcsin(np.clip(R[..., 2, 0], -1.0, 1.0))
    psi = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([phi, theta, psi], axis=-1)


def euler_to_quat(attitude: np.ndarray) -> np.ndarray:
    """MuJoCo quaternion ``[w, x, y, z]`` of the ZYX Euler attitude ``[φ, θ, ψ]`` (…, 3) → (…, 4)."""
    a = np.asarray(attitude, dtype=np.float64) * 0.5
    cr, sr = np.cos(a[..., 0]), np.sin(a[..., 0])
    cp, sp = np.cos(a[..., 1]), np.sin(a[..., 1])
    cy, sy = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )
