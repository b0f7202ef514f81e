"""Infinite-horizon discrete LQR baseline (LEO paper eq 19-20)."""
from __future__ import annotations

import numpy as np
from scipy.linalg import solve_discrete_are

from ..validation import require_weight_matrix
from .cw_model import DiscreteCW
from .output import ControlOutput

POSITION_OUTPUT = np.hstack((np.eye(3), np.zeros((3, 3))))


def dlqr_gain(a: np.ndarray, b: np.ndarray, q_state: np.ndarray, r: np.ndarray) -> np.ndarray:
    """K of u = -K x minimising sum x'Qx + u'Ru, from the discrete algebraic Riccati equation.

    Examples
    --------
    Scalar system x+ = x + u, Q = R = 1: P = (1 + sqrt 5)/2, K = P / (1 + P).

    >>> import numpy as np
    >>> k = dlqr_gain(np.eye(1), np.eye(1), np.eye(1), np.eye(1))
    >>> round(float(k[0, 0]), 6)
    0.618034
    """
    p = solve_discrete_are(a, b, q_state, r)
    return np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)


class LqrController:
    """u = -K x with K from the DARE with Q on the position outputs (Q_x = C'QC) and R.

    Parameters
    ----------
    model : DiscreteCW
    q : output weight (3 diagonal values or 3x3) [1/m^2]
    r : input weight [1/N^2]
    max_force_N : (3,) limits, used only when ``saturate`` is true
    saturate : clip the command to the limits (the paper's LQR does not)
    feedforward : cancel the modelled disturbance, u_ff = -m d (off in the paper)
    """

    def __init__(self, model: DiscreteCW, q, r, max_force_N, saturate=False, feedforward=False):
        self.model = model
        q_out = require_weight_matrix('controller.mpc.q', q, 3, positive=False)
        self.r = require_weight_matrix('controller.mpc.r', r, 3, positive=True)
        self.q_state = POSITION_OUTPUT.T @ q_out @ POSITION_OUTPUT
        self.K = dlqr_gain(model.A, model.B, self.q_state, self.r)
        self.max_force_N = np.asarray(max_force_N, dtype=float)
        self.saturate = bool(saturate)
        self.feedforward = bool(feedforward)

    def command(self, t_s: float, x_hill, a_dist_hill=None) -> ControlOutput:
        u = -self.K @ np.asarray(x_hill, dtype=float)
        if self.feedforward and a_dist_hill is not None:
            u = u - self.model.mass_kg * np.asarray(a_dist_hill, dtype=float)
        status = 'ok'
        if self.saturate:
            clipped = np.clip(u, -self.max_force_N, self.max_force_N)
            status = 'saturated' if np.any(clipped != u) else 'ok'
            u = clipped
        return ControlOutput(u, status, {'solver_status': 'closed_form'})
