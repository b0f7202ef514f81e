"""Quaternion-error PD attitude law (interim, until paper 001's eq 28-29 PD lands).

tau = -Kp sign(dq4) dq_vec - Kd omega, clipped per axis, where
dq = q (x) q_cmd^* is the attitude of the body relative to the commanded
frame (``A(dq) = A(q) A(q_cmd)^T``, Sidi's scalar-last convention of
:mod:`.quaternion`) and the sign picks the shorter rotation.
"""
from __future__ import annotations

import numpy as np

from ..validation import require_vector
from .quaternion import normalize, quat_conjugate, quat_multiply


class QuaternionPdController:
    """PD on the quaternion error.

    Parameters
    ----------
    kp_N_m, kd_N_m_s : (3,) gains [N m per unit quaternion], [N m s/rad], body axes
    torque_max_N_m : (3,) per-axis torque limit [N m]
    q_cmd : (4,) commanded attitude (x, y, z, w), body-from-reference
    """

    def __init__(self, kp_N_m, kd_N_m_s, torque_max_N_m, q_cmd=(0.0, 0.0, 0.0, 1.0)):
        self.kp = require_vector('kp_N_m', kp_N_m, 3)
        self.kd = require_vector('kd_N_m_s', kd_N_m_s, 3)
        self.torque_max_N_m = require_vector('torque_max_N_m', torque_max_N_m, 3)
        self.q_cmd = normalize(require_vector('q_cmd', q_cmd, 4))

    def command(self, q, omega_body_rad_s) -> np.ndarray:
        """Torque [N m], body axes, for attitude ``q`` (x, y, z, w) and body rate [rad/s]."""
        dq = quat_multiply(normalize(q), quat_conjugate(self.q_cmd))
        sign = 1.0 if dq[3] >= 0.0 else -1.0
        tau = -self.kp * sign * dq[:3] - self.kd * np.asarray(omega_body_rad_s, dtype=float)
        return np.clip(tau, -self.torque_max_N_m, self.torque_max_N_m)
