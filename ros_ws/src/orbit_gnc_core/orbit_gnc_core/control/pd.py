"""Per-axis PD position law, saturated: F = -Kp dr - Kd dv (GEO paper eq 26-27 form)."""
from __future__ import annotations

import numpy as np

from ..validation import require_vector
from .output import ControlOutput


class PdPositionController:
    """F_i = -(Kp_i x_i + Kd_i v_i), clipped to the thruster limits.

    Parameters
    ----------
    kp_N_per_m, kd_N_s_per_m : (3,) gains [N/m], [N s/m], Hill axes
    max_force_N : (3,) thrust limits [N]
    """

    def __init__(self, kp_N_per_m, kd_N_s_per_m, max_force_N):
        self.kp = require_vector('controller.pd.kp_N_per_m', kp_N_per_m, 3)
        self.kd = require_vector('controller.pd.kd_N_s_per_m', kd_N_s_per_m, 3)
        self.max_force_N = np.asarray(max_force_N, dtype=float)

    def command(self, t_s: float, x_hill, a_dist_hill=None) -> ControlOutput:
        x = np.asarray(x_hill, dtype=float)
        u = -(self.kp * x[:3] + self.kd * x[3:6])
        clipped = np.clip(u, -self.max_force_N, self.max_force_N)
        return ControlOutput(clipped, 'saturated' if np.any(clipped != u) else 'ok',
                             {'solver_status': 'closed_form'})
