"""Constrained linear MPC on the CW model, solved by OSQP (LEO paper eq 12-18).

The condensed QP in the normalised moves W (|w| <= 1 means within the thrust
limit), with positions in km so OSQP sees numbers of order one:

    min  (Y - 0)' Qbar (Y - 0) + U' Rbar U        Y = Fx x0 + Fd d + G W
    s.t. -1 <= W <= 1                             (eq 15)
         y_min <= Y <= y_max                      (eq 16-17)

P and A never change: OSQP is set up once and each step only ``update``s
q, l, u and warm-starts from the shifted previous plan. Fallbacks, in
order, when OSQP does not return a solution: a soft-constrained QP (slack on
the output bounds, heavy L1+L2 penalty), then the shifted previous plan,
then zero thrust. The command is always clipped to the limits.
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..validation import (ParameterError, require_bounds, require_int_range,
                          require_positive, require_vector, require_weight_matrix)
from .cw_model import DiscreteCW
from .mpc_kernels import clipped_moves, load_state, output_bounds
from .osqp_problem import OsqpProblem
from .output import ControlOutput
from .prediction import condensed_prediction

M_PER_KM = 1000.0
ACCEPTED = {'solved', 'solved inaccurate'}
DEFAULT_OSQP = {'eps_abs': 1e-6, 'eps_rel': 1e-6, 'max_iter': 10000, 'polishing': True}


class MpcController:
    """Receding-horizon MPC with thrust and output bounds.

    Parameters
    ----------
    model : DiscreteCW prediction model (its dt is the controller sample time)
    n_pred, n_ctrl : horizons Np >= Nc >= 1 [steps]
    q : output weight, 3 diagonal values or 3x3 [1/m^2]
    r : input weight [1/N^2]
    max_force_N : (3,) per-axis thrust limits [N]
    output_min_m, output_max_m : (3,) position bounds [m]; None entries unbounded
    feedforward : use the disturbance estimate over the horizon (eq 18)
    soft_penalty : weight of an output-bound violation in the soft fallback QP,
        relative to the output weight of one step (dimensionless). Must stay
        small: a violation priced above tracking makes the fallback chase an
        infeasible bound (y >= 0 early in the manoeuvre) and diverge.
    osqp_settings : OSQP settings (eps_abs, eps_rel, max_iter, polish, ...)

    Examples
    --------
    >>> from orbit_gnc_core.control.cw_model import discretise_cw
    >>> m = discretise_cw(1.1e-3, 30.0, 100.0)
    >>> mpc = MpcController(m, 10, 4, [0.015] * 3, [0.08] * 3, [0.2] * 3, [0, 0, 0], None)
    >>> out = mpc.command(0.0, [1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0])
    >>> bool(abs(out.u_hill_N).max() <= 0.2)
    True
    """

    def __init__(self, model: DiscreteCW, n_pred, n_ctrl, q, r, max_force_N,
                 output_min_m=None, output_max_m=None, feedforward=True,
                 soft_penalty=0.05, osqp_settings=None):
        self.n_pred = require_int_range('controller.mpc.np', n_pred, 1, 2000)
        self.n_ctrl = require_int_range('controller.mpc.nc', n_ctrl, 1, 2000)
        if self.n_ctrl > self.n_pred:
            raise ParameterError(f'controller.mpc.nc={self.n_ctrl} is invalid: must be <= np={self.n_pred}')
        self.model = model
        self.u_max_N = require_vector('thrusters.max_force_N', max_force_N, 3)
        if np.any(self.u_max_N <= 0):
            raise ParameterError(f'thrusters.max_force_N={self.u_max_N.tolist()} is invalid: must be > 0 for MPC')
        self.y_min_m, self.y_max_m = require_bounds('controller.mpc.output_m', output_min_m, output_max_m, 3)
        self.feedforward = bool(feedforward)
        self.soft_penalty = require_positive('controller.mpc.soft_penalty', soft_penalty)
        self.settings = {**DEFAULT_OSQP, **(osqp_settings or {}), 'verbose': False}
        self._build(require_weight_matrix('controller.mpc.q', q, 3, positive=False),
                    require_weight_matrix('controller.mpc.r', r, 3, positive=True))
        self._plan = None
        self._soft_slack = None   # slacks of the last step when it took the soft fallback
        self.stats = {'solves': 0, 'fallbacks': 0}

    # -- set-up (once) ------------------------------------------------------
    def _build(self, q, r):
        pred = condensed_prediction(self.model, self.n_pred, self.n_ctrl, self.u_max_N)
        self._f_km = np.hstack((pred.Fx, pred.Fd)) / M_PER_KM   # y_free = F [x; d]
        self._xd = np.zeros(9)
        self._no_dist = np.zeros(3)
        g_km = pred.G / M_PER_KM
        self._q_km = np.diag(q) * M_PER_KM**2
        q_bar = np.kron(np.eye(self.n_pred), q * M_PER_KM**2)
        u_scale = np.kron(np.eye(self.n_pred), np.diag(self.u_max_N))
        r_w = pred.hold.T @ u_scale @ np.kron(np.eye(self.n_pred), r) @ u_scale @ pred.hold
        hess = g_km.T @ q_bar @ g_km + r_w
        self._cost_scale = float(np.max(np.abs(np.diag(hess))))
        self._p = hess / self._cost_scale
        self._gq = g_km.T @ q_bar / self._cost_scale       # q = _gq @ y_free
        self._g_km = g_km
        n_w, n_y = 3 * self.n_ctrl, 3 * self.n_pred
        self._n_w, self._n_y = n_w, n_y
        self._y_lo_km = np.tile(self.y_min_m, self.n_pred) / M_PER_KM
        self._y_hi_km = np.tile(self.y_max_m, self.n_pred) / M_PER_KM
        a_hard = np.vstack((np.eye(n_w), g_km))
        # Bound vectors reused every step: the first n_w rows (|w| <= 1) never change.
        self._l_hard = np.concatenate((-np.ones(n_w), self._y_lo_km))
        self._u_hard = np.concatenate((np.ones(n_w), self._y_hi_km))
        self._hard = OsqpProblem(sp.csc_matrix(np.triu(self._p)), sp.csc_matrix(a_hard),
                                 self._l_hard, self._u_hard, self.settings)
        self._build_soft()

    def _build_soft(self):
        n_w, n_y = self._n_w, self._n_y
        penalty = self.soft_penalty * float(np.max(self._q_km)) / self._cost_scale
        p_soft = sp.block_diag((sp.csc_matrix(np.triu(self._p)), penalty * sp.eye(n_y)), format='csc')
        a_soft = sp.bmat([[sp.eye(n_w), None],
                          [sp.csc_matrix(self._g_km), sp.eye(n_y)],
                          [sp.csc_matrix(self._g_km), -sp.eye(n_y)],
                          [None, sp.eye(n_y)]], format='csc')
        self._soft_q_slack = penalty * np.ones(n_y)
        self._soft = OsqpProblem(p_soft, a_soft, np.zeros(n_w + 3 * n_y), np.ones(n_w + 3 * n_y),
                                 self.settings)

    # -- each step ----------------------------------------------------------
    def command(self, t_s: float, x_hill, a_dist_hill=None) -> ControlOutput:
        """Solve for the next thrust [N] from the measured Hill state (m, m/s)."""
        t0 = time.perf_counter()
        x = np.asarray(x_hill, dtype=float).reshape(6)
        a = self._no_dist if a_dist_hill is None else np.asarray(a_dist_hill, dtype=float).reshape(3)
        if not load_state(x, a, self.feedforward and a_dist_hill is not None, self._xd):
            return self._fallback(t0, 'non_finite_state', {})
        y_free = self._f_km @ self._xd
        q = self._gq @ y_free
        n_w = self._n_w
        output_bounds(self._y_lo_km, self._y_hi_km, y_free, self._l_hard, self._u_hard, n_w,
                      self._hard.inf)
        lo, hi = self._l_hard[n_w:], self._u_hard[n_w:]
        self._hard.update(q, self._l_hard, self._u_hard, clipped=True)
        if self._plan is not None:
            self._hard.warm_start(self._shifted_plan())
        status, w, y, iterations, run_time_s = self._hard.solve_raw()
        self.stats['solves'] += 1
        info = {'solver_status': status, 'iterations': iterations, 'osqp_run_time_ms': 1e3 * run_time_s}
        if status in ACCEPTED:
            w_clipped = np.empty(n_w)
            finite, active = clipped_moves(w, y, 1e-7, w_clipped)
            if finite:
                info['active_constraints'] = active
                return self._accept_clipped(w_clipped, t0, 'ok', info)
        return self._solve_soft(q, lo, hi, t0, info)

    def _solve_soft(self, q, lo, hi, t0, info):
        n_w, n_y = self._n_w, self._n_y
        big = np.inf
        self._soft.update(np.concatenate((q, self._soft_q_slack)),
                          np.concatenate((-np.ones(n_w), lo, np.full(n_y, -big), np.zeros(n_y))),
                          np.concatenate((np.ones(n_w), np.full(n_y, big), hi, np.full(n_y, big))))
        if self._plan is not None:
            # Warm start as the hard QP does: the shifted plan, and the shifted slacks if the
            # last step was a soft one too (measured: 40 % fewer iterations on the paper case).
            s = self._soft_slack
            s = np.zeros(n_y) if s is None else np.concatenate((s[3:], s[-3:]))
            self._soft.warm_start(np.concatenate((self._shifted_plan(), s)))
        res = self._soft.solve()
        info['soft_solver_status'] = res.status
        info['soft_osqp_run_time_ms'] = 1e3 * res.run_time_s
        info['iterations'] += res.iterations
        if res.status in ACCEPTED and np.all(np.isfinite(res.x)):
            info['max_slack_m'] = float(np.max(res.x[n_w:]) * M_PER_KM)
            self.stats['fallbacks'] += 1
            out = self._accept(res.x[:n_w], t0, 'soft_constraints', info)
            self._soft_slack = res.x[n_w:].copy()
            return out
        return self._fallback(t0, 'solver_failed', info)

    def _accept(self, w, t0, status, info):
        return self._accept_clipped(np.minimum(np.maximum(w, -1.0), 1.0), t0, status, info)

    def _accept_clipped(self, w, t0, status, info):
        self._plan = w
        self._soft_slack = None   # set again by the soft path when it was the one accepted
        info['solve_time_ms'] = 1e3 * (time.perf_counter() - t0)
        return ControlOutput(self.u_max_N * w[:3], status, info)

    def _fallback(self, t0, reason, info):
        self.stats['fallbacks'] += 1
        self._soft_slack = None
        info['fallback_reason'] = reason
        if self._plan is not None:
            self._plan = self._shifted_plan()
            status = 'shifted_plan'
            u = self.u_max_N * np.clip(self._plan[:3], -1.0, 1.0)
        else:
            status, u = 'zero', np.zeros(3)
        info['solve_time_ms'] = 1e3 * (time.perf_counter() - t0)
        return ControlOutput(u, status, info)

    def _shifted_plan(self) -> np.ndarray:
        """The previous plan one step on: moves 2..Nc, the last one held."""
        plan = self._plan
        shifted = np.empty_like(plan)
        shifted[:-3] = plan[3:]
        shifted[-3:] = plan[-3:]
        return shifted

    def reset(self):
        """Forget the previous plan (after a restart or a large state jump)."""
        self._plan = None
        self._soft_slack = None
