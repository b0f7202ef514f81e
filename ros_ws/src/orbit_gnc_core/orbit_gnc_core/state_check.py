"""Is a plant's state still one that the next step can mean anything from?

A run whose state has left physics (a non-finite number, a spacecraft inside the Earth)
cannot go on: every later step would integrate nonsense and report it as a trajectory.
The plants call :func:`position_failure` after each step and the node graph and the
in-process loop stop the run there, naming the step and the reason (``Plant.failure``).
"""
from __future__ import annotations

import math

import numpy as np

from .constants import R_EARTH_M, R_EARTH_POLAR_M


def position_failure(r_eci_m: np.ndarray, what: str, a_m: float = R_EARTH_M,
                     b_m: float = R_EARTH_POLAR_M) -> str | None:
    """One line when the ECI position ``r_eci_m`` [m] is non-finite or inside the Earth's
    ellipsoid (semi-axes ``a_m`` equatorial, ``b_m`` polar [m]; default WGS-84:
    (x^2 + y^2) / a^2 + z^2 / b^2 < 1, whatever the Earth's rotation angle, since the
    ellipsoid is symmetric about the ECI z axis); None when it is neither. ``what`` names
    the body in the line.

    >>> position_failure(np.array([7.0e6, 0.0, 0.0]), 'chaser') is None
    True
    >>> position_failure(np.array([6.37e6, 0.0, 0.0]), 'chaser')
    'chaser below the Earth surface (inside the WGS-84 ellipsoid): r = 6370.000 km, latitude 0.0 deg'
    >>> position_failure(np.array([0.0, 0.0, 6.37e6]), 'chaser') is None   # above the pole
    True
    >>> position_failure(np.array([np.nan, 0.0, 0.0]), 'chaser')
    'chaser position not finite'
    """
    x, y, z = float(r_eci_m[0]), float(r_eci_m[1]), float(r_eci_m[2])
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return f'{what} position not finite'
    if (x * x + y * y) / (a_m * a_m) + z * z / (b_m * b_m) >= 1.0:
        return None
    r = math.sqrt(x * x + y * y + z * z)
    lat = math.degrees(math.atan2(z, math.hypot(x, y)))
    return (f'{what} below the Earth surface (inside the WGS-84 ellipsoid): r = {r / 1e3:.3f} km, '
            f'latitude {lat:.1f} deg')


def vector_failure(values: np.ndarray, what: str) -> str | None:
    """``'<what> not finite'`` when any entry of ``values`` is NaN or infinite, else None."""
    return None if bool(np.isfinite(values).all()) else f'{what} not finite'
