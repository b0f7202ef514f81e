"""Gravity accelerations in ECI, shaped for an ODE right-hand side.

Inputs may be a single position (3,) or a batch (..., 3).
"""
from __future__ import annotations

import numpy as np


def two_body_accel(r_eci_m: np.ndarray, mu_m3_s2: float) -> np.ndarray:
    """Point-mass gravity a = -mu r / |r|^3 [m/s^2] (LEO paper eq 1)."""
    r_norm = np.linalg.norm(r_eci_m, axis=-1, keepdims=True)
    return -mu_m3_s2 * r_eci_m / r_norm**3


def j2_accel(r_eci_m: np.ndarray, mu_m3_s2: float, r_eq_m: float, j2: float) -> np.ndarray:
    """J2 zonal perturbation [m/s^2] in ECI (LEO paper eq 5, with the square the print drops).

    a_J2 = (3 J2 mu R^2 / (2 r^5)) [ (5 (r.K)^2 / r^2 - 1) r - 2 (r.K) K ],
    K the ECI z axis (Earth spin axis). Source: Vallado, 4th ed., eq 8-30;
    Montenbruck & Gill, *Satellite Orbits*, sec. 3.2.

    Examples
    --------
    On the equator at r = R the radial term is -3/2 J2 mu / R^2:

    >>> import numpy as np
    >>> a = j2_accel(np.array([6378137.0, 0, 0]), 3.986004418e14, 6378137.0, 1.08263e-3)
    >>> round(float(a[0]), 6)
    -0.015912
    """
    r = np.asarray(r_eci_m, dtype=float)
    r_norm = np.linalg.norm(r, axis=-1, keepdims=True)
    z = r[..., 2:3]
    factor = 1.5 * j2 * mu_m3_s2 * r_eq_m**2 / r_norm**5
    a = factor * (5.0 * z**2 / r_norm**2 - 1.0) * r
    a[..., 2:3] -= factor * 2.0 * z
    return a
