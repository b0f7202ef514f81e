"""Condensed prediction matrices for MPC (LEO paper eq 12-14, 18).

Over Np steps with Nc free moves (inputs held after Nc):

    Y = Fx x0 + Fd d + G W,

Y the stacked positions y_1..y_Np, W the Nc stacked moves normalised by the
thrust limit (u_k = diag(u_max) w_min(k, Nc-1)), d a disturbance
acceleration held over the horizon (eq 18 feed-forward).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cw_model import DiscreteCW


@dataclass(frozen=True)
class Prediction:
    Fx: np.ndarray      # (3Np, 6)
    Fd: np.ndarray      # (3Np, 3)
    G: np.ndarray       # (3Np, 3Nc)
    hold: np.ndarray    # (3Np, 3Nc) maps W to the applied normalised inputs u_0..u_Np-1


def condensed_prediction(model: DiscreteCW, n_pred: int, n_ctrl: int, u_max_N: np.ndarray) -> Prediction:
    """Build Fx, Fd, G for positions, with inputs scaled by ``u_max_N`` [N]."""
    a, b, bd = model.A, model.B * u_max_N[None, :], model.Bd
    nx, nu = 6, 3
    hold = np.zeros((nu * n_pred, nu * n_ctrl))
    for k in range(n_pred):
        j = min(k, n_ctrl - 1)
        hold[nu * k:nu * (k + 1), nu * j:nu * (j + 1)] = np.eye(nu)
    powers = [np.eye(nx)]
    for _ in range(n_pred):
        powers.append(a @ powers[-1])
    fx = np.zeros((nx * n_pred, nx))
    fd = np.zeros((nx * n_pred, nu))
    gu = np.zeros((nx * n_pred, nu * n_pred))
    acc_d = np.zeros((nx, nu))
    for k in range(n_pred):              # state x_{k+1}
        rows = slice(nx * k, nx * (k + 1))
        fx[rows] = powers[k + 1]
        acc_d = a @ acc_d + bd
        fd[rows] = acc_d
        for i in range(k + 1):          # input u_i reaches x_{k+1} through A^(k-i)
            gu[rows, nu * i:nu * (i + 1)] = powers[k - i] @ b
    pos = np.zeros((3 * n_pred, nx * n_pred))
    for k in range(n_pred):
        pos[3 * k:3 * (k + 1), nx * k:nx * k + 3] = np.eye(3)
    return Prediction(pos @ fx, pos @ fd, pos @ gu @ hold, hold)
