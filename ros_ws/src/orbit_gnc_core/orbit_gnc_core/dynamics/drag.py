"""Aerodynamic drag acceleration (LEO paper eq 4)."""
from __future__ import annotations

import numpy as np


def drag_accel(r_eci_m: np.ndarray, v_eci_m_s: np.ndarray, density_kg_m3,
               ballistic_m2_kg: float, omega_earth_rad_s: float,
               corotating: bool = True) -> np.ndarray:
    """a_drag = -1/2 rho |v_rel| (cD A / m) v_rel [m/s^2].

    ``v_rel = v - omega_E x r`` for an atmosphere co-rotating with the Earth
    (``corotating=True``, standard), or the inertial velocity otherwise.
    ``ballistic_m2_kg`` is cD A / m [m^2/kg]. Vallado 4th ed. eq 8-28.
    """
    r = np.asarray(r_eci_m, dtype=float)
    v_rel = np.array(v_eci_m_s, dtype=float)
    if corotating:
        v_rel[..., 0] += omega_earth_rad_s * r[..., 1]
        v_rel[..., 1] -= omega_earth_rad_s * r[..., 0]
    speed = np.linalg.norm(v_rel, axis=-1, keepdims=True)
    rho = np.asarray(density_kg_m3, dtype=float)[..., None] if np.ndim(density_kg_m3) else density_kg_m3
    return -0.5 * rho * ballistic_m2_kg * speed * v_rel
