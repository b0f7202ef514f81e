"""The controller's own disturbance model for feed-forward (LEO paper eq 6, 18).

On board, the controller knows the reference ephemeris and measures the Hill
relative state; it rebuilds the chaser's ECI state from them and evaluates
its J2 + drag model on both, returning the differential perturbation rotated
into Hill axes (the paper's 3-1-3 rotation is the Hill DCM).
"""
from __future__ import annotations

import numpy as np

from ..dynamics.frames import hill_dcm, hill_to_eci_state
from .force_model import LeoForceModel


class DisturbanceModel:
    """Differential perturbation estimate d [m/s^2] in Hill axes."""

    def __init__(self, force_model: LeoForceModel):
        self.force_model = force_model

    @classmethod
    def from_scenario(cls, sc: dict) -> 'DisturbanceModel':
        return cls(LeoForceModel.from_scenario(sc))

    def hill_accel(self, r_ref_eci_m, v_ref_eci_m_s, x_hill) -> np.ndarray:
        """d = C_hill_eci (a_p(chaser) - a_p(reference)) from the reference state and Hill state."""
        r_ref = np.asarray(r_ref_eci_m, dtype=float)
        v_ref = np.asarray(v_ref_eci_m_s, dtype=float)
        rv_ref = np.concatenate((r_ref, v_ref))
        # The Hill frame's rate includes the reference's own J2 (out-of-plane) acceleration.
        a_ref = self.force_model.pair_rhs(np.vstack((rv_ref, rv_ref)), np.zeros(3))[1, 3:]
        r_c, v_c = hill_to_eci_state(r_ref, v_ref, np.asarray(x_hill, dtype=float), a_ref)
        pair = np.vstack((np.concatenate((r_c, v_c)), rv_ref))
        a_pair = self.force_model.pair_perturbation(pair)
        return hill_dcm(r_ref, v_ref) @ (a_pair[0] - a_pair[1])
