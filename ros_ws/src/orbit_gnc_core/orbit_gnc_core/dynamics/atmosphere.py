"""Exponential atmosphere (Vallado's piecewise table) and the single-band variant.

rho(h) = rho0_i exp(-(h - h0_i) / H_i) for h0_i <= h < h0_{i+1}.
Source: Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed.,
table 8-4 (CIRA-72 based), altitudes in km there, SI here.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# (base altitude h0 [km], base density rho0 [kg/m^3], scale height H [km]); Vallado table 8-4.
VALLADO_TABLE_KM = np.array([
    (0.0, 1.225, 7.249), (25.0, 3.899e-2, 6.349), (30.0, 1.774e-2, 6.682),
    (40.0, 3.972e-3, 7.554), (50.0, 1.057e-3, 8.382), (60.0, 3.206e-4, 7.714),
    (70.0, 8.770e-5, 6.549), (80.0, 1.905e-5, 5.799), (90.0, 3.396e-6, 5.382),
    (100.0, 5.297e-7, 5.877), (110.0, 9.661e-8, 7.263), (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636), (140.0, 3.845e-9, 16.149), (150.0, 2.070e-9, 22.523),
    (180.0, 5.464e-10, 29.740), (200.0, 2.789e-10, 37.105), (250.0, 7.248e-11, 45.546),
    (300.0, 2.418e-11, 53.628), (350.0, 9.518e-12, 53.298), (400.0, 3.725e-12, 58.515),
    (450.0, 1.585e-12, 60.828), (500.0, 6.967e-13, 63.822), (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667), (800.0, 1.170e-14, 124.64), (900.0, 5.245e-15, 181.05),
    (1000.0, 3.019e-15, 268.00),
])


@dataclass(frozen=True)
class ExponentialAtmosphere:
    """Piecewise-exponential density model.

    Parameters
    ----------
    table_km : rows (h0 [km], rho0 [kg/m^3], H [km]), ascending h0.
        Use :func:`single_band` for one band everywhere (as Basilisk's
        ``exponentialAtmosphere`` does), e.g. for cross-checks.
    """

    table_km: np.ndarray = field(default_factory=lambda: VALLADO_TABLE_KM.copy())

    def density_kg_m3(self, altitude_m) -> np.ndarray:
        """Density [kg/m^3] at geometric altitude [m] above the equatorial radius."""
        h_km = np.asarray(altitude_m, dtype=float) / 1000.0
        idx = np.clip(np.searchsorted(self.table_km[:, 0], h_km, side='right') - 1,
                      0, len(self.table_km) - 1)
        h0, rho0, scale = self.table_km[idx].T
        return rho0 * np.exp(-(h_km - h0) / scale)

    @staticmethod
    def single_band(altitude_ref_m: float) -> 'ExponentialAtmosphere':
        """One Vallado band (the one holding ``altitude_ref_m``) extended to all altitudes."""
        row = VALLADO_TABLE_KM[np.searchsorted(VALLADO_TABLE_KM[:, 0], altitude_ref_m / 1000.0,
                                               side='right') - 1]
        return ExponentialAtmosphere(np.array([row]))
