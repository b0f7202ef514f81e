"""Hill (LVLH) frame of a reference orbit, and exact relative states.

Hill axes: x radial outward, y along-track (completes the triad), z orbit
normal (angular momentum). Relative velocity is the time derivative seen in
the rotating frame: v_rel_hill = C (v_c - v_r - omega_hill x (r_c - r_r)).
"""
from __future__ import annotations

import math

import numpy as np


def _cross(a, b) -> np.ndarray:
    """3-vector cross product; np.cross costs ~40 us of axis handling per call on the hot path."""
    return np.array((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]))


def _norm(a) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def hill_dcm(r_ref_eci_m: np.ndarray, v_ref_eci_m_s: np.ndarray) -> np.ndarray:
    """Rotation matrix C_hill_eci (rows = Hill axes in ECI): x_hill = C @ x_eci."""
    x_hat = r_ref_eci_m / _norm(r_ref_eci_m)
    h = _cross(r_ref_eci_m, v_ref_eci_m_s)
    z_hat = h / _norm(h)
    return np.array((x_hat, _cross(z_hat, x_hat), z_hat))


def hill_rate_eci(r_ref_eci_m, v_ref_eci_m_s, a_ref_eci_m_s2=None) -> np.ndarray:
    """Angular velocity of the Hill frame w.r.t. ECI [rad/s], in ECI axes.

    omega = z_hat |h| / r^2 + x_hat r (a . z_hat) / |h|. The second term is the
    rotation of the orbit plane about the radius caused by an out-of-plane
    acceleration (J2 on the reference); it is zero for a Keplerian reference.
    """
    r = _norm(r_ref_eci_m)
    h = _cross(r_ref_eci_m, v_ref_eci_m_s)
    h_norm = _norm(h)
    z_hat = h / h_norm
    omega = z_hat * h_norm / r**2
    if a_ref_eci_m_s2 is not None:
        x_hat = r_ref_eci_m / r
        omega = omega + x_hat * r * float(np.dot(a_ref_eci_m_s2, z_hat)) / h_norm
    return omega


def eci_to_hill_relative(r_ref_eci_m, v_ref_eci_m_s, r_eci_m, v_eci_m_s,
                         a_ref_eci_m_s2=None) -> np.ndarray:
    """Exact relative state [dx dy dz dvx dvy dvz] (m, m/s) of a chaser in the reference's Hill frame."""
    dcm = hill_dcm(r_ref_eci_m, v_ref_eci_m_s)
    omega = hill_rate_eci(r_ref_eci_m, v_ref_eci_m_s, a_ref_eci_m_s2)
    dr = np.asarray(r_eci_m) - r_ref_eci_m
    dv = np.asarray(v_eci_m_s) - v_ref_eci_m_s - _cross(omega, dr)
    return np.concatenate((dcm @ dr, dcm @ dv))


def hill_to_eci_state(r_ref_eci_m, v_ref_eci_m_s, x_hill, a_ref_eci_m_s2=None):
    """Inverse of :func:`eci_to_hill_relative`: chaser ECI (r [m], v [m/s]) from a Hill relative state."""
    dcm = hill_dcm(r_ref_eci_m, v_ref_eci_m_s)
    omega = hill_rate_eci(r_ref_eci_m, v_ref_eci_m_s, a_ref_eci_m_s2)
    dr = dcm.T @ np.asarray(x_hill[:3], dtype=float)
    dv = dcm.T @ np.asarray(x_hill[3:6], dtype=float)
    return r_ref_eci_m + dr, v_ref_eci_m_s + dv + _cross(omega, dr)
