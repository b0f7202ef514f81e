"""Keplerian elements to ECI state."""
from __future__ import annotations

import numpy as np


def rotation_313(raan_rad: float, inc_rad: float, argp_rad: float) -> np.ndarray:
    """Perifocal-to-ECI rotation R3(-RAAN) R1(-i) R3(-argp) (LEO paper eq 6 with nu = 0)."""
    cO, sO = np.cos(raan_rad), np.sin(raan_rad)
    ci, si = np.cos(inc_rad), np.sin(inc_rad)
    cw, sw = np.cos(argp_rad), np.sin(argp_rad)
    return np.array([
        [cO * cw - sO * sw * ci, -cO * sw - sO * cw * ci, sO * si],
        [sO * cw + cO * sw * ci, -sO * sw + cO * cw * ci, -cO * si],
        [sw * si, cw * si, ci],
    ])


def elements_to_rv(a_m: float, ecc: float, inc_rad: float, raan_rad: float,
                   argp_rad: float, nu_rad: float, mu_m3_s2: float) -> tuple[np.ndarray, np.ndarray]:
    """Classical elements to ECI position [m] and velocity [m/s]. Vallado algorithm 10 (COE2RV)."""
    if a_m <= 0.0 or not 0.0 <= ecc < 1.0:
        raise ValueError(f'elements: a_m={a_m!r} must be > 0 and ecc={ecc!r} in [0, 1)')
    p = a_m * (1.0 - ecc**2)
    r_pf = p / (1.0 + ecc * np.cos(nu_rad)) * np.array([np.cos(nu_rad), np.sin(nu_rad), 0.0])
    v_pf = np.sqrt(mu_m3_s2 / p) * np.array([-np.sin(nu_rad), ecc + np.cos(nu_rad), 0.0])
    rot = rotation_313(raan_rad, inc_rad, argp_rad)
    return rot @ r_pf, rot @ v_pf
