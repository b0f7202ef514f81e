"""Quaternions in Sidi's convention (paper 001 eq 7-11): ``q = [q1, q2, q3, q4]``, scalar LAST.

``q_vec = e sin(alpha/2)``, ``q4 = cos(alpha/2)`` (eq 7), ``|q| = 1`` (eq 8).
``A(q)`` (eq 9) is the attitude matrix *body from reference*: ``v_B = A(q) v_R``,
``A = (q4^2 - |q_v|^2) I + 2 q_v q_v^T - 2 q4 [q_v x]``.
Kinematics (eq 10-11): ``q' = 1/2 Omega(w) q`` with ``w`` the body rate relative to the
reference frame, body axes.  Composition: ``A(quat_multiply(a, b)) = A(a) A(b)``.
All functions are batch-ready over leading axes.
"""
from __future__ import annotations

import warnings

import numpy as np

#: |theta| beyond which the 3-2-1 extraction is flagged as near its singularity [deg].
EULER_SINGULARITY_WARN_DEG = 85.0


class EulerSingularityWarning(RuntimeWarning):
    """3-2-1 Euler angles requested with |theta| near 90 deg (gimbal lock)."""


def normalize(q: np.ndarray) -> np.ndarray:
    """Unit quaternion (eq 8); RK4 does not preserve the norm, so renormalise each step."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def dcm_from_quat(q: np.ndarray) -> np.ndarray:
    """Attitude matrix A(q), eq 9 (body from reference)."""
    q = np.asarray(q, dtype=float)
    q1, q2, q3, q4 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    a = np.empty(q.shape[:-1] + (3, 3))
    a[..., 0, 0] = q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4
    a[..., 0, 1] = 2 * (q1 * q2 + q3 * q4)
    a[..., 0, 2] = 2 * (q1 * q3 - q2 * q4)
    a[..., 1, 0] = 2 * (q1 * q2 - q3 * q4)
    a[..., 1, 1] = -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4
    a[..., 1, 2] = 2 * (q2 * q3 + q1 * q4)
    a[..., 2, 0] = 2 * (q1 * q3 + q2 * q4)
    a[..., 2, 1] = 2 * (q2 * q3 - q1 * q4)
    a[..., 2, 2] = -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4
    return a


def quat_from_dcm(a: np.ndarray) -> np.ndarray:
    """Inverse of :func:`dcm_from_quat` (Shepperd's method, robust for any angle), q4 >= 0."""
    a = np.asarray(a, dtype=float)
    tr = np.trace(a, axis1=-2, axis2=-1)
    cand = np.stack([a[..., 0, 0], a[..., 1, 1], a[..., 2, 2], tr], axis=-1)
    k = np.argmax(cand, axis=-1)
    q = np.empty(a.shape[:-2] + (4,))
    flat_a = a.reshape(-1, 3, 3)
    flat_q = q.reshape(-1, 4)
    for n, (m, kk) in enumerate(zip(flat_a, k.reshape(-1))):
        t = np.trace(m)
        if kk == 3:
            q4 = 0.5 * np.sqrt(1.0 + t)
            v = np.array([m[1, 2] - m[2, 1], m[2, 0] - m[0, 2], m[0, 1] - m[1, 0]]) / (4 * q4)
            flat_q[n] = [*v, q4]
        else:
            i, j, l = kk, (kk + 1) % 3, (kk + 2) % 3
            qi = 0.5 * np.sqrt(1.0 + 2 * m[i, i] - t)
            out = np.empty(4)
            out[i] = qi
            out[j] = (m[i, j] + m[j, i]) / (4 * qi)
            out[l] = (m[i, l] + m[l, i]) / (4 * qi)
            out[3] = (m[j, l] - m[l, j]) / (4 * qi)
            flat_q[n] = out
    q = flat_q.reshape(q.shape)
    return q * np.where(q[..., 3:4] < 0, -1.0, 1.0)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Composition with ``A(a (x) b) = A(a) A(b)`` (Shuster's product, scalar last)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    av, aw = a[..., :3], a[..., 3:4]
    bv, bw = b[..., :3], b[..., 3:4]
    vec = aw * bv + bw * av - np.cross(av, bv)
    sc = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    return np.concatenate([vec, sc], axis=-1)


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    q = np.array(q, dtype=float)
    q[..., :3] *= -1.0
    return q


def omega_matrix(w: np.ndarray) -> np.ndarray:
    """Omega(p, q, r) of eq 11 (so that q' = 1/2 Omega q, eq 10)."""
    p, q, r = np.asarray(w, dtype=float)[..., 0], w[..., 1], w[..., 2]
    z = np.zeros_like(p)
    return np.stack([np.stack([z, r, -q, p], -1), np.stack([-r, z, p, q], -1),
                     np.stack([q, -p, z, r], -1), np.stack([-p, -q, -r, z], -1)], -2)


def quat_derivative(q: np.ndarray, w_body_rad_s: np.ndarray) -> np.ndarray:
    """``q' = 1/2 Omega(w) q`` (eq 10)."""
    return 0.5 * np.einsum('...ij,...j->...i', omega_matrix(np.asarray(w_body_rad_s, float)), q)


def dcm_from_euler321(phi_rad, theta_rad, psi_rad) -> np.ndarray:
    """``A = R1(phi) R2(theta) R3(psi)`` (3-2-1 / ZYX sequence, passive rotations)."""
    c1, s1 = np.cos(phi_rad), np.sin(phi_rad)
    c2, s2 = np.cos(theta_rad), np.sin(theta_rad)
    c3, s3 = np.cos(psi_rad), np.sin(psi_rad)
    return np.array([
        [c2 * c3, c2 * s3, -s2],
        [s1 * s2 * c3 - c1 * s3, s1 * s2 * s3 + c1 * c3, s1 * c2],
        [c1 * s2 * c3 + s1 * s3, c1 * s2 * s3 - s1 * c3, c1 * c2]])


def quat_from_euler321(phi_rad, theta_rad, psi_rad) -> np.ndarray:
    return quat_from_dcm(dcm_from_euler321(phi_rad, theta_rad, psi_rad))


def euler321_from_quat(q: np.ndarray, warn_deg: float = EULER_SINGULARITY_WARN_DEG) -> np.ndarray:
    """3-2-1 Euler angles [phi, theta, psi] [rad] from q, eq 28.

    ``tan phi = a23/a33``, ``sin theta = -a13``, ``tan psi = a12/a11``.  At theta = +-90 deg
    phi and psi are not separable (gimbal lock); an :class:`EulerSingularityWarning` is
    raised when |theta| exceeds ``warn_deg`` -- use the quaternion-error PD there.
    """
    a = dcm_from_quat(normalize(q))
    s = np.clip(-a[..., 0, 2], -1.0, 1.0)
    theta = np.arcsin(s)
    if np.any(np.abs(np.degrees(theta)) > warn_deg):
        warnings.warn(f'3-2-1 Euler angles: |theta| = {np.degrees(np.abs(theta)).max():.2f} deg '
                      f'> {warn_deg} deg, near the +-90 deg singularity: phi and psi are '
                      f'ill-conditioned (use the quaternion-error PD law)',
                      EulerSingularityWarning, stacklevel=2)
    phi = np.arctan2(a[..., 1, 2], a[..., 2, 2])
    psi = np.arctan2(a[..., 0, 1], a[..., 0, 0])
    return np.stack([phi, theta, psi], axis=-1)


def euler321_rates_to_body_rates(euler_rad, euler_rates_rad_s) -> np.ndarray:
    """Body rate relative to the reference from 3-2-1 Euler-angle rates (table 4 gives these).

    ``p = phi' - psi' sin theta``
    ``q = theta' cos phi + psi' sin phi cos theta``
    ``r = -theta' sin phi + psi' cos phi cos theta``
    """
    phi, theta = np.asarray(euler_rad, float)[..., 0], np.asarray(euler_rad, float)[..., 1]
    dphi, dth, dpsi = (np.asarray(euler_rates_rad_s, float)[..., k] for k in range(3))
    return np.stack([dphi - dpsi * np.sin(theta),
                     dth * np.cos(phi) + dpsi * np.sin(phi) * np.cos(theta),
                     -dth * np.sin(phi) + dpsi * np.cos(phi) * np.cos(theta)], axis=-1)


def principal_angle_rad(q: np.ndarray) -> np.ndarray:
    """Rotation angle alpha of q (eq 7), in [0, pi]."""
    return 2.0 * np.arccos(np.clip(np.abs(normalize(q)[..., 3]), 0.0, 1.0))
