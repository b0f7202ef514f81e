"""The controller's own disturbance model for feed-forward (LEO paper eq 6, 18).

On board, the controller knows the reference ephemeris and measures the Hill
relative state; it rebuilds the chaser's ECI state from them and evaluates
its J2 + drag model on both, returning the differential perturbation rotated
into Hill axes (the paper's 3-1-3 rotation is the Hill DCM).
"""
from __future__ import annotations

import numpy as np

from ..dynamics.frames import hill_dcm, hill_to_eci_state
from .fast_frames import hill_disturbance
from .fast_propagator import (CH_RX, CH_VX, N_PAIR, REF_RX, REF_VX, pack_force_model,
                              pair_perturbation, reference_accel)
from .force_model import LeoForceModel


class DisturbanceModel:
    """Differential perturbation estimate d [m/s^2] in Hill axes."""

    def __init__(self, force_model: LeoForceModel):
        self.force_model = force_model
        self._packed = pack_force_model(force_model)

    @classmethod
    def from_scenario(cls, sc: dict) -> 'DisturbanceModel':
        return cls(LeoForceModel.from_scenario(sc))

    def hill_accel(self, r_ref_eci_m, v_ref_eci_m_s, x_hill) -> np.ndarray:
        """d = C_hill_eci (a_p(chaser) - a_p(reference)) from the reference state and Hill state.

        Compiled (``fast_frames.hill_disturbance``); :meth:`hill_accel_numpy` is the reference.
        """
        return hill_disturbance(np.asarray(r_ref_eci_m, dtype=float), np.asarray(v_ref_eci_m_s, dtype=float),
                                np.asarray(x_hill, dtype=float), *self._packed)

    def hill_accel_numpy(self, r_ref_eci_m, v_ref_eci_m_s, x_hill) -> np.ndarray:
        """The same estimate with the readable numpy frame functions."""
        r_ref = np.asarray(r_ref_eci_m, dtype=float)
        v_ref = np.asarray(v_ref_eci_m_s, dtype=float)
        y = np.empty(N_PAIR)
        y[REF_RX:REF_RX + 3], y[REF_VX:REF_VX + 3] = r_ref, v_ref
        # The Hill frame's rate includes the reference's own J2 (out-of-plane) acceleration.
        a_ref = reference_accel(y, *self._packed)
        y[CH_RX:CH_RX + 3], y[CH_VX:CH_VX + 3] = hill_to_eci_state(r_ref, v_ref, np.asarray(x_hill, dtype=float), a_ref)
        a_pair = pair_perturbation(y, *self._packed)
        return hill_dcm(r_ref, v_ref) @ (a_pair[0] - a_pair[1])
