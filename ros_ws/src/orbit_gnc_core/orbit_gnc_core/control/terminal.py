"""Terminal ingredients of the stable quadratic MPC (``controller.mpc.terminal: riccati``).

The textbook conditions for a receding-horizon controller to be stable for every
horizon (Mayne et al. 2000, "Constrained model predictive control: stability and
optimality"): a terminal controller u = -K_f x, a terminal cost V_f(x) = x' P_f x
with

    V_f((A - B K_f) x) - V_f(x) = -(x' Q_x x + x' K_f' R K_f x)         (decrease)

and a terminal set X_f, invariant under A - B K_f, in which -K_f x respects the
thrust limits. Then the shifted previous plan followed by -K_f x is always a
feasible candidate whose cost is lower by the stage cost: the optimal cost is a
Lyapunov function of the closed loop.

K_f is the discrete LQR gain from the Riccati equation (``scipy.linalg.
solve_discrete_are``) on the controller's CW model, for the stage weights Q_x =
C' Q C and ``gain_scale`` R. With ``gain_scale`` = 1 it is the paper's LQR (P_f is
then the Riccati solution itself), but that LQR asks for 47-280 N at the 1 km
start (0.2 N available): its admissible set is a few metres wide, and an MPC
that trusts it to finish the manoeuvre after the horizon diverges exactly as the
paper's form does at dt 10 s (measured: docs/leo_stable_mpc.md). A larger
``gain_scale`` gives a slower, low-gain K_f (the CW model is neutrally stable,
so every bounded set is reachable with a small enough gain); P_f is then the
stage cost summed along K_f's closed loop (discrete Lyapunov equation), which
keeps the decrease condition exact. :func:`choose_gain_scale` picks the most
aggressive K_f whose admissible invariant ellipsoid {x' P_f x <= alpha} holds a
stated region (every position within ``region_m`` of the reference, at rest).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import LinAlgWarning, solve_discrete_are, solve_discrete_lyapunov

from .cw_model import DiscreteCW

POSITION_OUTPUT = np.hstack((np.eye(3), np.zeros((3, 3))))
# Candidate R multipliers of the terminal LQR: half decades from 1 (the paper's LQR) to 1e16.
GAIN_SCALES = tuple(10.0 ** (k / 2.0) for k in range(33))


@dataclass(frozen=True)
class TerminalController:
    """u = -K x [N] on x [m, m/s]; cost to go x' P x (stage cost Q_x, R); invariant ellipsoid level alpha."""

    K: np.ndarray           # (3, 6)
    phi: np.ndarray         # (6, 6) A - B K
    P: np.ndarray           # (6, 6)
    gain_scale: float       # R multiplier K was designed with
    alpha: float            # {x' P x <= alpha} is invariant and -K x within ``u_limit_N`` in it
    u_limit_N: np.ndarray   # (3,) the limits alpha was computed for

    def contains(self, x) -> bool:
        x = np.asarray(x, dtype=float)
        return bool(x @ self.P @ x <= self.alpha)


def terminal_controller(model: DiscreteCW, q_state: np.ndarray, r: np.ndarray, u_limit_N,
                        gain_scale: float = 1.0) -> TerminalController:
    """K_f from the DARE with (Q_x, gain_scale R); P_f the cost to go of (Q_x, R) under it."""
    a, b = model.A, model.B
    r_design = gain_scale * r
    p_are = solve_discrete_are(a, b, q_state, r_design)
    k = np.linalg.solve(r_design + b.T @ p_are @ b, b.T @ p_are @ a)
    phi = a - b @ k
    if gain_scale == 1.0:
        p = p_are
    else:
        p = solve_discrete_lyapunov(phi.T, q_state + k.T @ r @ k)
    p = 0.5 * (p + p.T)
    u_limit_N = np.asarray(u_limit_N, dtype=float)
    alpha = ellipsoid_level(p, k, u_limit_N)
    return TerminalController(k, phi, p, float(gain_scale), alpha, u_limit_N)


def ellipsoid_level(p: np.ndarray, k: np.ndarray, u_limit_N: np.ndarray) -> float:
    """Largest alpha with |K_i x| <= u_i on {x' P x <= alpha}: min_i u_i^2 / (K_i P^-1 K_i').

    The level set is invariant (P is a Lyapunov function of A - B K), so the terminal
    controller never saturates after entering it.
    """
    p_inv = np.linalg.inv(p)
    return float(min(u_limit_N[i] ** 2 / (k[i] @ p_inv @ k[i]) for i in range(k.shape[0])))


def region_states(region_m: float) -> np.ndarray:
    """The 8 corners of the position box |dx|, |dy|, |dz| <= region_m, at rest (a convex set's vertices)."""
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return np.hstack((region_m * corners, np.zeros((8, 3))))


def choose_gain_scale(model: DiscreteCW, q_state, r, u_limit_N, region_m: float) -> TerminalController:
    """The most aggressive terminal LQR (smallest R multiplier of :data:`GAIN_SCALES`) whose
    invariant ellipsoid holds the whole position box of half-width ``region_m`` at rest."""
    states = region_states(region_m)
    for scale in GAIN_SCALES:
        # scipy warns of an ill-conditioned Lyapunov solve at many of the scales tried (five
        # LinAlgWarnings for a forward-Euler model, none of whose scales then holds the box):
        # only the chosen controller's warning is passed on, once.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter('always', LinAlgWarning)
            tc = terminal_controller(model, q_state, r, u_limit_N, scale)
        if max(float(x @ tc.P @ x) for x in states) <= tc.alpha:
            for w in caught[:1]:
                warnings.warn(f'terminal LQR (R x {scale:g}): {w.message}', LinAlgWarning, stacklevel=2)
            return tc
    raise ValueError(f'controller.mpc.terminal_region_m={region_m} is invalid: no terminal LQR '
                     f'(R scaled up to {GAIN_SCALES[-1]:g}) holds it within the thrust limits')


@dataclass(frozen=True)
class DualModePrediction:
    """Predictions over Np steps: Nc free moves, then u_k = -K_f x_k - m d (k = Nc .. Np-1):
    the terminal LQR, with the held disturbance estimate d [m/s^2] cancelled (m the mass).

    Every map is ``F @ [x0; d] + G @ W`` with W the Nc moves normalised by the thrust limit:
    ``y`` the positions y_1..y_Np (3Np rows, m), ``u_tail`` the terminal controller's
    inputs over the horizon (3(Np-Nc) rows, N), ``x_end`` the state x_Np (6 rows).
    """

    Fy: np.ndarray
    Gy: np.ndarray
    Fu: np.ndarray
    Gu: np.ndarray
    Fn: np.ndarray
    Gn: np.ndarray


def dual_mode_prediction(model: DiscreteCW, n_pred: int, n_ctrl: int, u_max_N: np.ndarray,
                         k_f: np.ndarray) -> DualModePrediction:
    a, b, bd = model.A, model.B * u_max_N[None, :], model.Bd
    n_w = 3 * n_ctrl
    fx = np.hstack((np.eye(6), np.zeros((6, 3))))   # x_k = fx [x0; d] + gx W
    gx = np.zeros((6, n_w))
    d_in = np.hstack((np.zeros((6, 6)), bd))
    # The tail cancels the held disturbance: B = Bd / m, so -m d is exactly the thrust that
    # offsets d. Without it u = -K_f x settles at an offset (I - A + B K_f)^-1 Bd d, a few cm
    # below eq 17's dy >= 0 for the slow K_f: every long plan then priced a violation, and
    # each L1 QP ran to 3,400 OSQP iterations once the chaser had settled (docs/leo_stable_mpc.md).
    u_ff = np.hstack((np.zeros((3, 6)), -model.mass_kg * np.eye(3)))
    fy, gy, fu, gu = [], [], [], []
    for k in range(n_pred):
        if k < n_ctrl:
            fx = a @ fx + d_in
            gx = a @ gx
            gx[:, 3 * k:3 * k + 3] += b
        else:
            # u_k = -K_f x_k - m d, in N
            fu.append(-k_f @ fx + u_ff)
            gu.append(-k_f @ gx)
            fx = a @ fx + model.B @ fu[-1] + d_in
            gx = a @ gx + model.B @ gu[-1]
        fy.append(fx[:3])
        gy.append(gx[:3])
    empty = np.zeros((0, 9)), np.zeros((0, n_w))
    return DualModePrediction(np.vstack(fy), np.vstack(gy),
                              np.vstack(fu) if fu else empty[0], np.vstack(gu) if gu else empty[1],
                              fx, gx)
