"""Clohessy-Wiltshire relative motion in the Hill frame, and its discretisations (LEO paper eq 3, 7-10).

State x = [dx dy dz dvx dvy dvz] (m, m/s), input u = force [N], disturbance
d = acceleration [m/s^2], both in Hill axes:

    dx'' - 3 n^2 dx - 2 n dy' = ux/m + dx_a
    dy'' + 2 n dx'            = uy/m + dy_a
    dz'' + n^2 dz             = uz/m + dz_a
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from ..validation import require_choice, require_positive


def cw_continuous(n_rad_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Continuous (A, Bd): x' = A x + Bd (u/m + d), Bd maps accelerations."""
    n2 = n_rad_s**2
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    a[3, 0] = 3.0 * n2
    a[3, 4] = 2.0 * n_rad_s
    a[4, 3] = -2.0 * n_rad_s
    a[5, 2] = -n2
    bd = np.vstack((np.zeros((3, 3)), np.eye(3)))
    return a, bd


@dataclass(frozen=True)
class DiscreteCW:
    """x_{k+1} = A x_k + B u_k + Bd d_k, u in N, d in m/s^2, sample time ``dt_s``."""

    A: np.ndarray
    B: np.ndarray
    Bd: np.ndarray
    dt_s: float
    n_rad_s: float
    method: str
    mass_kg: float


def discretise_cw(n_rad_s: float, dt_s: float, mass_kg: float, method: str = 'zoh') -> DiscreteCW:
    """Discretise the CW model.

    ``zoh``: exact zero-order hold, [A Bd; 0 0] -> expm (Van Loan).
    ``euler``: the paper's forward Euler, A = I + A_c dt, Bd = Bd_c dt (eq 10);
    it misses the dt^2/2 position response to thrust and drifts.
    """
    require_positive('n_rad_s', n_rad_s)
    dt_s = require_positive('control_dt_s', dt_s)
    mass_kg = require_positive('mass_kg', mass_kg)
    require_choice('discretisation', method, {'zoh', 'euler'})
    a_c, bd_c = cw_continuous(n_rad_s)
    if method == 'zoh':
        m = np.zeros((9, 9))
        m[:6, :6] = a_c
        m[:6, 6:] = bd_c
        e = expm(m * dt_s)
        a_d, bd_d = e[:6, :6], e[:6, 6:]
    else:
        a_d, bd_d = np.eye(6) + a_c * dt_s, bd_c * dt_s
    return DiscreteCW(a_d, bd_d / mass_kg, bd_d, dt_s, n_rad_s, method, mass_kg)


def mean_motion(mu_m3_s2: float, radius_m: float) -> float:
    """n = sqrt(mu / r0^3) [rad/s]."""
    return float(np.sqrt(mu_m3_s2 / radius_m**3))
