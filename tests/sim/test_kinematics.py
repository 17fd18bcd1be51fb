"""The kinematic model (paper Eq. 1-5) against closed forms."""

import math

import numpy as np
import pytest

from fishbot.sim import kinematics as k


def test_S_is_orthogonal_and_matches_eq2_transpose():
    rng = np.random.default_rng(0)
    att = rng.uniform([-1, -1.4, -3], [1, 1.4, 3], size=(50, 3))
    S = k.rotation_S(att)
    eye = np.broadcast_to(np.eye(3), S.shape)
    np.testing.assert_allclose(S @ np.swapaxes(S, -1, -2), eye, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(S), 1.0, atol=1e-12)
    # Eq. 2 prints S^T; its first row is [cψcθ, sψcθ, -sθ].
    _, theta, psi = att[7]
    np.testing.assert_allclose(
        S[7].T[0], [math.cos(psi) * math.cos(theta), math.sin(psi) * math.cos(theta), -math.sin(theta)]
    )


def test_S_equals_zyx_rotation_product():
    phi, theta, psi = 0.3, -0.4, 1.1
    Rz = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]])
    Ry = np.array([[math.cos(theta), 0, math.sin(theta)], [0, 1, 0], [-math.sin(theta), 0, math.cos(theta)]])
    Rx = np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]])
    np.testing.assert_allclose(k.rotation_S(np.array([phi, theta, psi])), Rz @ Ry @ Rx, atol=1e-12)
    np.testing.assert_allclose(k.rotation_to_euler(Rz @ Ry @ Rx), [phi, theta, psi], atol=1e-12)


def test_pure_surge_along_heading():
    psi = 0.7
    pose = np.array([1.0, 2.0, 3.0, 0.0, 0.0, psi])
    nu = np.array([1.5, 0, 0, 0, 0, 0])
    out = k.integrate(pose, nu, dt=2.0, substeps=4)
    np.testing.assert_allclose(out[:3], [1 + 3 * math.cos(psi), 2 + 3 * math.sin(psi), 3.0], atol=1e-12)
    np.testing.assert_allclose(out[3:], [0, 0, psi], atol=1e-12)


def test_pure_yaw_and_surge_plus_yaw_circle():
    pose = np.zeros(6)
    out = k.integrate(pose, np.array([0, 0, 0, 0, 0, 0.5]), dt=1.0)
    np.testing.assert_allclose(out, [0, 0, 0, 0, 0, 0.5], atol=1e-12)
    # u and r constant: a circle of radius u / r; after a quarter turn the fish is at (R, R).
    u, r = 1.0, 0.25
    R = u / r
    t = (math.pi / 2) / r
    out = k.integrate(pose, np.array([u, 0, 0, 0, 0, r]), dt=t, substeps=200)
    np.testing.assert_allclose(out[:3], [R, R, 0], atol=1e-6)
    np.testing.assert_allclose(out[5], math.pi / 2, atol=1e-9)


def test_pitch_and_roll_composition():
    # Pitched nose-down by θ: surge moves forward and down (ζ̇ = -u sin θ).
    theta = 0.3
    d = k.pose_derivative(np.array([0, 0, 0, 0, theta, 0.0]), np.array([1.0, 0, 0, 0, 0, 0]))
    np.testing.assert_allclose(d[:3], [math.cos(theta), 0, -math.sin(theta)], atol=1e-12)
    # Rolled by φ: heave w goes partly sideways (η̇ = -w sin φ for ψ = θ = 0).
    phi = 0.4
    d = k.pose_derivative(np.array([0, 0, 0, phi, 0, 0.0]), np.array([0, 0, 1.0, 0, 0, 0]))
    np.testing.assert_allclose(d[:3], [0, -math.sin(phi), math.cos(phi)], atol=1e-12)
    # Eq. 5's rates with roll and pitch: q and r mix into θ̇ and ψ̇.
    phi, theta = 0.2, 0.5
    d = k.pose_derivative(np.array([0, 0, 0, phi, theta, 0.0]), np.array([0, 0, 0, 0.1, 0.2, 0.3]))
    np.testing.assert_allclose(
        d[3:],
        [
            0.1 + 0.2 * math.sin(phi) * math.tan(theta) + 0.3 * math.cos(phi) * math.tan(theta),
            0.2 * math.cos(phi) - 0.3 * math.sin(phi),
            (0.2 * math.sin(phi) + 0.3 * math.cos(phi)) / math.cos(theta),
        ],
        atol=1e-12,
    )


def test_J_is_block_diagonal_and_matches_derivative():
    rng = np.random.default_rng(1)
    pose = rng.uniform(-1, 1, size=(5, 6))
    nu = rng.uniform(-1, 1, size=(5, 6))
    J = k.jacobian_J(pose)
    np.testing.assert_array_equal(J[:, :3, 3:], 0)
    np.testing.assert_array_equal(J[:, 3:, :3], 0)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", J, nu), k.pose_derivative(pose, nu), atol=1e-12)


@pytest.mark.parametrize("theta", [math.pi / 2, -math.pi / 2])
def test_C_singularity_raises_clear_error(theta):
    with pytest.raises(k.KinematicSingularityError, match="pitch"):
        k.rates_C(np.array([0.0, theta, 0.0]))


def test_bad_inputs():
    with pytest.raises(ValueError, match="dt > 0"):
        k.integrate(np.zeros(6), np.zeros(6), dt=0.0)
    with pytest.raises(ValueError, match="last dimension of 6"):
        k.pose_derivative(np.zeros(5), np.zeros(6))


def test_euler_to_quat_matches_rotation():
    import mujoco

    att = np.array([0.3, -0.2, 2.5])
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, k.euler_to_quat(att))
    np.testing.assert_allclose(mat.reshape(3, 3), k.rotation_S(att), atol=1e-12)


def test_eq5_expansion_equals_matrix_form_and_inverse():
    rng = np.random.default_rng(2)
    pose = rng.uniform([-5, -5, 0, -1, -1.4, -3], [5, 5, 5, 1, 1.4, 3], size=(40, 6))
    nu = rng.uniform(-2, 2, size=(40, 6))
    rates = k.pose_derivative(pose, nu)
    np.testing.assert_allclose([k.eq5_rates(p, n) for p, n in zip(pose, nu, strict=True)], rates, atol=1e-12)
    np.testing.assert_allclose(k.body_velocity(pose, rates), nu, atol=1e-10)
    with pytest.raises(k.KinematicSingularityError):
        k.eq5_rates([0, 0, 0, 0, math.pi / 2, 0], np.zeros(6))
    with pytest.raises(ValueError, match="same shape"):
        k.integrate(np.zeros((2, 6)), np.zeros(6), dt=0.1)
