"""The LEO force model (two-body + J2 + drag) for the chaser and the reference orbit.

Chaser and reference are propagated together as one (2, 6) batch, row 0 the
chaser, row 1 the reference; ``reference_model`` decides which perturbations
the reference feels:

- ``keplerian``: none. Leaves the full J2 differential (~1e-2 m/s^2 at 500 km)
  to the thrusters, five times what 0.2 N gives 100 kg: no controller can hold.
- ``j2`` (default): J2 only. The thrusters make up differential drag and the
  small J2 gradient over the offset.
- ``j2_drag``: J2 and the same drag; the reference is a "virtual" co-located
  twin; only the differential terms remain.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import EarthConstants, earth_constants
from ..dynamics.atmosphere import ExponentialAtmosphere
from ..dynamics.drag import drag_accel
from ..dynamics.gravity import j2_accel, two_body_accel
from ..validation import require_choice, require_positive

REFERENCE_MODELS = {'keplerian': (0.0, 0.0), 'j2': (1.0, 0.0), 'j2_drag': (1.0, 1.0)}


@dataclass(frozen=True)
class LeoForceModel:
    """Perturbing accelerations for the chaser/reference pair.

    Parameters
    ----------
    earth : EarthConstants
    ballistic_m2_kg : cD A / m of the chaser [m^2/kg]
    atmosphere : ExponentialAtmosphere
    corotating : drag on the velocity relative to a co-rotating atmosphere
    reference_model : 'keplerian' | 'j2' | 'j2_drag'
    """

    earth: EarthConstants
    ballistic_m2_kg: float
    atmosphere: ExponentialAtmosphere
    corotating: bool = True
    reference_model: str = 'j2'

    @staticmethod
    def from_scenario(sc: dict) -> 'LeoForceModel':
        craft = sc['spacecraft']
        mass = require_positive('spacecraft.mass_kg', craft['mass_kg'])
        area = require_positive('spacecraft.area_m2', craft['area_m2'])
        c_d = require_positive('spacecraft.drag_coefficient', craft['drag_coefficient'])
        atm_cfg = sc.get('atmosphere', {})
        model = require_choice('atmosphere.model', atm_cfg.get('model', 'vallado'),
                               {'vallado', 'single_band'})
        atmosphere = (ExponentialAtmosphere() if model == 'vallado' else
                      ExponentialAtmosphere.single_band(float(sc['orbit']['altitude_m'])))
        return LeoForceModel(
            earth=earth_constants(sc.get('constants')),
            ballistic_m2_kg=c_d * area / mass,
            atmosphere=atmosphere,
            corotating=bool(atm_cfg.get('corotating', True)),
            reference_model=require_choice('reference_model', sc.get('reference_model', 'j2'),
                                           set(REFERENCE_MODELS)))

    def _masks(self):
        j2_ref, drag_ref = REFERENCE_MODELS[self.reference_model]
        return np.array([[1.0], [j2_ref]]), np.array([[1.0], [drag_ref]])

    def j2(self, r_eci_m):
        e = self.earth
        return j2_accel(r_eci_m, e.mu_m3_s2, e.r_eq_m, e.j2)

    def drag(self, r_eci_m, v_eci_m_s):
        altitude = np.linalg.norm(r_eci_m, axis=-1) - self.earth.r_eq_m
        rho = self.atmosphere.density_kg_m3(altitude)
        return drag_accel(r_eci_m, v_eci_m_s, rho, self.ballistic_m2_kg,
                          self.earth.omega_rad_s, self.corotating)

    def pair_perturbation(self, rv_pair: np.ndarray) -> np.ndarray:
        """Perturbing accelerations (2, 3) [m/s^2] of chaser (row 0) and reference (row 1)."""
        r, v = rv_pair[:, :3], rv_pair[:, 3:]
        j2_mask, drag_mask = self._masks()
        return j2_mask * self.j2(r) + drag_mask * self.drag(r, v)

    def pair_rhs(self, rv_pair: np.ndarray, a_thrust_eci_m_s2: np.ndarray) -> np.ndarray:
        """d/dt of the (2, 6) pair state under thrust on the chaser only."""
        r = rv_pair[:, :3]
        acc = two_body_accel(r, self.earth.mu_m3_s2) + self.pair_perturbation(rv_pair)
        acc[0] += a_thrust_eci_m_s2
        return np.concatenate((rv_pair[:, 3:], acc), axis=1)

