"""Physical constants, in one place, SI units, with their sources.

Every constant can be overridden per scenario (``constants:`` block of a
scenario YAML); :func:`earth_constants` merges such overrides.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

#: Earth gravitational parameter [m^3/s^2]. EGM2008 / WGS-84 (G*M_E incl. atmosphere).
MU_EARTH_M3_S2 = 3.986004418e14
#: Earth equatorial radius [m]. WGS-84 semi-major axis.
R_EARTH_M = 6378137.0
#: Earth polar radius [m]. WGS-84 semi-minor axis b = a (1 - f), f = 1/298.257223563 (the
#: ellipsoid that ``state_check`` takes as the surface).
R_EARTH_POLAR_M = 6356752.314245
#: Second zonal harmonic J2 [-]. Unnormalised, as in the LEO paper (table 3) and
#: Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., table D-1.
J2_EARTH = 1.08263e-3
#: Earth rotation rate [rad/s]. WGS-84 / IERS nominal.
OMEGA_EARTH_RAD_S = 7.292115e-5
#: Earth gravitational parameter used by the GEO paper (Kosari & Beglari), 398601.2 km^3/s^2.
MU_EARTH_GEO_PAPER_M3_S2 = 398601.2e9


@dataclass(frozen=True)
class EarthConstants:
    """The set of Earth constants a dynamics model uses.

    Attributes
    ----------
    mu_m3_s2 : gravitational parameter [m^3/s^2]
    r_eq_m : equatorial radius [m]
    j2 : second zonal harmonic [-]
    omega_rad_s : rotation rate about the ECI z axis [rad/s]
    """

    mu_m3_s2: float = MU_EARTH_M3_S2
    r_eq_m: float = R_EARTH_M
    j2: float = J2_EARTH
    omega_rad_s: float = OMEGA_EARTH_RAD_S


def earth_constants(overrides: dict | None = None) -> EarthConstants:
    """Return :class:`EarthConstants`, with scenario overrides applied.

    >>> earth_constants({'j2': 0.0}).j2
    0.0
    """
    base = EarthConstants()
    if not overrides:
        return base
    unknown = set(overrides) - set(base.__dataclass_fields__)
    if unknown:
        raise ValueError(
            f'constants: unknown key(s) {sorted(unknown)}; allowed: '
            f'{sorted(base.__dataclass_fields__)}')
    return replace(base, **{k: float(v) for k, v in overrides.items()})
