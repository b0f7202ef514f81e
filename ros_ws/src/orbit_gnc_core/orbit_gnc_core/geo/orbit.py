"""Target orbit, chaser initial state and the LVLH frame for the GEO approach (paper 001).

Conventions
-----------
* ``rho = R_T - R_C`` (eq 4): relative position of the *target* seen from the chaser,
  inertial (ECI) axes, SI units [m, m/s].
* The chaser starts on an orbit whose semi-major axis is ``delta_a`` (60 km) below the
  target's, with the same e, i, omega, RAAN and true anomaly.  This reading reproduces
  the printed R_rel0 = [-29.0645, 52.4337, 0] km to 0.06 m, and gives V_rel0 of about
  2.2 m/s (the print's "x 10^3 km/s" is "x 10^-3 km/s").
* LVLH (``lvlh`` frame of docs/interfaces.md): x radial outward, y along-track,
  z orbit normal, of the target.
"""
from __future__ import annotations

import numpy as np

from ..validation import ParameterError, require_nonnegative, require_positive


def elements_to_rv(a_m: float, e: float, i_rad: float, raan_rad: float, argp_rad: float,
                   nu_rad: float, mu_m3_s2: float) -> tuple[np.ndarray, np.ndarray]:
    """Classical elements to ECI position [m] and velocity [m/s].

    Perifocal state ``r_pqw = p/(1+e cos nu) [cos nu, sin nu, 0]``,
    ``v_pqw = sqrt(mu/p) [-sin nu, e + cos nu, 0]``, rotated by the 3-1-3 sequence
    R3(-RAAN) R1(-i) R3(-omega) (Vallado, alg. 10).
    """
    require_positive('a_m', a_m)
    require_nonnegative('e', e)
    if e >= 1.0:
        raise ParameterError(f'e={e!r} is invalid: allowed [0, 1) (closed orbit)')
    require_positive('mu_m3_s2', mu_m3_s2)
    p = a_m * (1.0 - e * e)
    cnu, snu = np.cos(nu_rad), np.sin(nu_rad)
    r_pqw = p / (1.0 + e * cnu) * np.array([cnu, snu, 0.0])
    v_pqw = np.sqrt(mu_m3_s2 / p) * np.array([-snu, e + cnu, 0.0])
    rot = _r3(-raan_rad) @ _r1(-i_rad) @ _r3(-argp_rad)
    return rot @ r_pqw, rot @ v_pqw


def _r1(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def _r3(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def initial_relative_state(target_elements: dict, delta_a_m: float, mu_m3_s2: float):
    """Target ECI state and the chaser's relative state ``rho = R_T - R_C`` (eq 4).

    Parameters
    ----------
    target_elements : dict with a_m, e, i_rad, raan_rad, argp_rad, nu_rad
    delta_a_m : chaser semi-major axis below the target's [m] (paper: 60 km)

    Returns
    -------
    r_t_eci_m, v_t_eci_m_s, rho_eci_m, rho_dot_eci_m_s : (3,) arrays
    """
    el = dict(target_elements)
    r_t, v_t = elements_to_rv(mu_m3_s2=mu_m3_s2, **el)
    el['a_m'] = el['a_m'] - float(delta_a_m)
    r_c, v_c = elements_to_rv(mu_m3_s2=mu_m3_s2, **el)
    return r_t, v_t, r_t - r_c, v_t - v_c


def lvlh_dcm(r_eci_m: np.ndarray, v_eci_m_s: np.ndarray) -> np.ndarray:
    """DCM ``C_lvlh_eci`` (rows: x radial, y along-track, z orbit normal), batch-ready (..., 3)."""
    r = np.asarray(r_eci_m, dtype=float)
    v = np.asarray(v_eci_m_s, dtype=float)
    x = r / np.linalg.norm(r, axis=-1, keepdims=True)
    h = np.cross(r, v)
    z = h / np.linalg.norm(h, axis=-1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-2)


def to_lvlh(rho_eci_m, rho_dot_eci_m_s, r_t_eci_m, v_t_eci_m_s):
    """Express the relative state in the target's LVLH frame (for plots).

    Position ``rho_L = C rho``; velocity seen in the rotating frame
    ``rho_dot_L = C (rho_dot - omega x rho)`` with ``omega = (r x v)/r^2`` (Keplerian).
    Batch-ready over leading axes.
    """
    c = lvlh_dcm(r_t_eci_m, v_t_eci_m_s)
    r_t = np.asarray(r_t_eci_m, dtype=float)
    w = np.cross(r_t, v_t_eci_m_s) / np.sum(r_t * r_t, axis=-1, keepdims=True)
    rel_v = np.asarray(rho_dot_eci_m_s) - np.cross(w, rho_eci_m)
    return (np.einsum('...ij,...j->...i', c, rho_eci_m),
            np.einsum('...ij,...j->...i', c, rel_v))


def relative_accel_eci(rho_eci_m, r_t_eci_m, force_eci_n, mass_kg, mu_m3_s2):
    """Full nonlinear relative dynamics, eq 5 with the cubes the print drops.

    ``rho'' = -mu R_T/|R_T|^3 + mu (R_T - rho)/|R_T - rho|^3 - F_C/m_C``.
    Batch-ready (..., 3).  No linearisation: exact two-body difference.
    """
    r_t = np.asarray(r_t_eci_m, dtype=float)
    r_c = r_t - np.asarray(rho_eci_m, dtype=float)
    nt = np.linalg.norm(r_t, axis=-1, keepdims=True)
    nc = np.linalg.norm(r_c, axis=-1, keepdims=True)
    return (-mu_m3_s2 * r_t / nt**3 + mu_m3_s2 * r_c / nc**3
            - np.asarray(force_eci_n) / np.asarray(mass_kg)[..., None])


def from_lvlh(rho_lvlh_m, rho_dot_lvlh_m_s, r_t_eci_m, v_t_eci_m_s):
    """Inverse of :func:`to_lvlh`: the relative state in ECI from its LVLH form.

    ``rho = C^T rho_L``, ``rho_dot = C^T rho_dot_L + omega x rho`` with the same
    Keplerian ``omega = (r x v)/r^2``.  Batch-ready over leading axes.
    """
    c = lvlh_dcm(r_t_eci_m, v_t_eci_m_s)
    r_t = np.asarray(r_t_eci_m, dtype=float)
    w = np.cross(r_t, v_t_eci_m_s) / np.sum(r_t * r_t, axis=-1, keepdims=True)
    rho = np.einsum('...ji,...j->...i', c, rho_lvlh_m)
    return rho, np.einsum('...ji,...j->...i', c, rho_dot_lvlh_m_s) + np.cross(w, rho)


def lvlh_vector_to_eci(v_lvlh, r_t_eci_m, v_t_eci_m_s):
    """A free vector (force) from target-LVLH axes to ECI axes: ``C^T v``."""
    return np.einsum('...ji,...j->...i', lvlh_dcm(r_t_eci_m, v_t_eci_m_s), v_lvlh)


def eci_vector_to_lvlh(v_eci, r_t_eci_m, v_t_eci_m_s):
    """A free vector (force) from ECI axes to target-LVLH axes: ``C v``."""
    return np.einsum('...ij,...j->...i', lvlh_dcm(r_t_eci_m, v_t_eci_m_s), v_eci)
