"""Rigid-body attitude dynamics with reaction wheels and the orbital reference frame.

Orbital reference frame R (Sidi, paper 001 sec. 2-2): z_R nadir (-r/|r|),
y_R minus the orbit normal (-(r x v)/|r x v|), x_R = y_R x z_R (along-track).
For a Keplerian orbit its inertial rate, in R axes, is ``[0, -|r x v|/r^2, 0]``
(eq 12-14; for a circular orbit ``-omega_0``).
"""
from __future__ import annotations

import numpy as np


def orbital_frame_dcm(r_eci_m, v_eci_m_s) -> np.ndarray:
    """``C_R_eci`` (rows x_R, y_R, z_R in ECI), batch-ready."""
    r = np.asarray(r_eci_m, float)
    h = np.cross(r, v_eci_m_s)
    z = -r / np.linalg.norm(r, axis=-1, keepdims=True)
    y = -h / np.linalg.norm(h, axis=-1, keepdims=True)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=-2)


def orbital_rate_R(r_eci_m, v_eci_m_s, a_eci_m_s2=None) -> np.ndarray:
    """Inertial rate of R in R axes, omega_RI (eq 12), batch-ready.

    ``omega_RI = -(h/r^2) y_R - (r (a . h_hat)/h) z_R``: the first term is eq 13-14, the
    second is the rotation about the radius that an out-of-plane acceleration ``a``
    causes (zero for a Keplerian orbit, as the paper notes).
    """
    r = np.asarray(r_eci_m, float)
    hv = np.cross(r, v_eci_m_s)
    h = np.linalg.norm(hv, axis=-1)
    rn = np.linalg.norm(r, axis=-1)
    wz = np.zeros_like(h)
    if a_eci_m_s2 is not None:
        wz = -rn * np.sum(np.asarray(a_eci_m_s2) * hv, axis=-1) / (h * h)
    return np.stack([np.zeros_like(h), -h / rn**2, wz], axis=-1)


def euler_rhs(omega_body_rad_s, h_wheel_body_Nms, inertia_diag_kg_m2,
              torque_ext_body_Nm, h_wheel_dot_body_Nm):
    """Euler's law with wheel momentum, eq 16-19 (principal axes).

    ``I w' = T - h_w' - w x (I w + h_w)``, w the body rate relative to inertial space.
    With reaction wheels producing the control torque, ``h_w' = -T_C`` and ``T = T_d``.
    """
    w = np.asarray(omega_body_rad_s, float)
    i = np.asarray(inertia_diag_kg_m2, float)
    h = i * w + h_wheel_body_Nms
    return (np.asarray(torque_ext_body_Nm) - h_wheel_dot_body_Nm - np.cross(w, h)) / i
