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

Two options, both off in the paper's form (``terminal: none``, ``soft: fallback``):

- ``terminal: riccati``, stable by construction (module ``terminal``): after the
  Nc free moves the plan follows a terminal LQR u = -K_f x - m d (instead of holding
  the last move; -m d cancels the held disturbance estimate) and pays the terminal
  cost x_Np' P_f x_Np, so without a disturbance the QP's cost is the plan's
  infinite-horizon cost and the optimal cost decreases along the closed loop.
  Its QP is solved whitened (see :meth:`MpcController._build_stable`).
- ``soft: l1``, exact penalty: one QP with a slack per output bound priced per
  unit (L1) instead of the hard QP and its fallback (the hard QP is tried first
  only near the reference after a plan that kept the bounds, where the L1 QP is
  degenerate and slow). See :meth:`MpcController._build_l1`.
"""
from __future__ import annotations

import copy
import functools
import time
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from ..validation import (ParameterError, require_bounds, require_choice, require_int_range,
                          require_positive, require_vector, require_weight_matrix)
from .cw_model import DiscreteCW
from .mpc_fused import (ACTIVE_TOL, FLAG_HAVE_PLAN, FLAG_PLAN_1, FLAG_USE_A, STEP_BAD_SHAPE, STEP_NOT_FINITE,
                        STEP_SOLVED, hard_step, matvec, shift_plan, step_row)
from .mpc_kernels import clipped_moves, load_state, output_bounds
from .osqp_capi import c_api
from .osqp_problem import OsqpProblem
from .output import ControlOutput
from .prediction import condensed_prediction
from .step_input import step_vector
from .terminal import POSITION_OUTPUT, choose_gain_scale, dual_mode_prediction

M_PER_KM = 1000.0
ACCEPTED = {'solved', 'solved inaccurate'}
TERMINALS = ('none', 'riccati')     # the paper's form | terminal LQR and cost (stable)
SOFT_MODES = ('fallback', 'l1')     # hard QP, then the soft fallback QP | the exact-penalty QP
L1_SLACK_TOL = 10.0                 # an L1 slack above 10 eps_abs [km] is a planned violation
# Stable form: the whitened QP unless the unconstrained minimiser asks for more than this
# many times the thrust limit (far from the reference: the thrust box decides, and OSQP
# converges in the plain coordinates, not in the whitened ones; measured, bench below).
WHITE_MAX_W = 3.0


@functools.lru_cache(maxsize=1)
def _leo_mpc_section() -> dict:
    from ..scenario import load_scenario
    return load_scenario('leo')['controller']['mpc']


def mpc_defaults() -> dict:
    """The MPC settings as ``config/leo.yaml`` defines them: the one place their defaults live.

    :class:`MpcController` fills every optional argument left ``None`` from here, so a
    controller built in code and one built from a scenario start from the same values.
    """
    return copy.deepcopy(_leo_mpc_section())


class _Fused(NamedTuple):
    """What the compiled hard step (``mpc_fused.hard_step``) needs besides the step's values."""

    row: np.ndarray      # mpc_fused.step_row: the C functions, the solver, the buffers' addresses
    plans: tuple         # the two plan buffers: the controller's plan is one of them after a fused step
    qp: object           # the osqp_capi.CApiQp (kept alive with its solver)
    buffers: tuple       # every array the row points into, kept alive with it


class _Coords:
    """The OSQP problems (hard, soft fallback, L1) in one choice of variable z, W = T z."""

    def __init__(self, white, white_inv):
        self.T, self.T_inv = white, white_inv     # None: z = W
        self.hard = self.soft = self.l1 = None

    def q(self, q):
        return q if self.T is None else self.T.T @ q

    def start(self, w):
        return w if self.T is None else self.T_inv @ w

    def moves(self, z):
        return z if self.T is None or z is None else self.T @ z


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
    osqp_settings : OSQP settings (eps_abs, eps_rel, max_iter, polishing, ...), over
        config/leo.yaml's ``controller.mpc.osqp``

    Every option after ``output_max_m`` left ``None`` takes its value in config/leo.yaml
    (:func:`mpc_defaults`), the one place the MPC's defaults are defined.
    terminal : 'none' (the paper's form: inputs held after Nc, no terminal term) or
        'riccati' (terminal LQR after Nc and its cost to go: stable for every horizon)
    soft : 'fallback' (hard QP, then the soft QP when it is infeasible) or 'l1'
        (one exact-penalty QP: bounds exact whenever a plan keeping them exists and
        ``l1_penalty`` exceeds their multipliers)
    terminal_region_m : ``riccati``: the terminal LQR is the most aggressive whose
        admissible invariant ellipsoid holds every position within this box, at rest [m]
    l1_penalty : ``l1``: price of 1 km of output-bound violation, in units of the QP's
        normalised cost (its Hessian's largest diagonal entry is 1)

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
                 output_min_m=None, output_max_m=None, feedforward=None,
                 soft_penalty=None, osqp_settings=None, terminal=None, soft=None,
                 terminal_region_m=None, l1_penalty=None):
        defaults = mpc_defaults()
        osqp_settings = {**defaults['osqp'], **(osqp_settings or {})}
        given = {'feedforward': feedforward, 'soft_penalty': soft_penalty, 'osqp': osqp_settings,
                 'terminal': terminal, 'soft': soft, 'terminal_region_m': terminal_region_m,
                 'l1_penalty': l1_penalty}
        opt = {**defaults, **{k: v for k, v in given.items() if v is not None}}
        feedforward, soft_penalty, osqp_settings = opt['feedforward'], opt['soft_penalty'], opt['osqp']
        terminal, soft, terminal_region_m, l1_penalty = (
            opt['terminal'], opt['soft'], opt['terminal_region_m'], opt['l1_penalty'])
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
        self.terminal = require_choice('controller.mpc.terminal', terminal, set(TERMINALS))
        self.soft = require_choice('controller.mpc.soft', soft, set(SOFT_MODES))
        self._l1 = self.soft == 'l1'      # read every step
        self.terminal_region_m = require_positive('controller.mpc.terminal_region_m', terminal_region_m)
        self.l1_penalty = require_positive('controller.mpc.l1_penalty', l1_penalty)
        self.terminal_controller = None   # the stable form's TerminalController
        self.settings = {**osqp_settings, 'verbose': False}
        self._build(require_weight_matrix('controller.mpc.q', q, 3, positive=False),
                    require_weight_matrix('controller.mpc.r', r, 3, positive=True))
        self._plan = None
        self._kept = False
        self._soft_slack = None   # slacks of the last step when it took the soft fallback
        self.stats = {'solves': 0, 'fallbacks': 0}

    # -- set-up (once) ------------------------------------------------------
    def _build(self, q, r):
        self._lin = None          # the stable form's linear cost map on [x; d] (paper form: _gqf)
        self._end_map = None      # the stable form's x_Np map
        if self.terminal == 'none':
            self._build_paper(q, r)
            self._coords = [_Coords(None, None)]
        else:
            white_inv = self._build_stable(q, r)
            # Whitened first (index 0), the plain coordinates second.
            self._coords = [_Coords(np.linalg.inv(white_inv), white_inv), _Coords(None, None)]
        n_w = 3 * self.n_ctrl
        self._n_w, self._n_y = n_w, self._g_km.shape[0]
        # Bound vectors reused every step: the first n_w rows (|w| <= 1) never change.
        self._l_hard = np.concatenate((-np.ones(n_w), self._y_lo_km))
        self._u_hard = np.concatenate((np.ones(n_w), self._y_hi_km))
        self._y_free = np.empty(self._n_y)    # F [x; d], every step
        self._q_buf = np.empty(n_w)           # the paper form's q, every step
        for c in self._coords:
            self._build_coords(c)
        self._fused = self._build_fused()
        # How OSQP is reached (in every command's info, so /diagnostics says it):
        # 'c_api fused' (mpc_fused), 'c_api' or 'python' (osqp_problem).
        self.osqp_interface = self._coords[0].hard.interface + (' fused' if self._fused else '')

    def _build_fused(self):
        """The paper form's hard step as one compiled call (``mpc_fused``), when its QP is on
        OSQP's C API; None otherwise (the stable form, the Python interface)."""
        hard = self._coords[0].hard
        if self._lin is not None or hard.interface != 'c_api':
            return None
        qp = hard.c_api_problem
        buffers = dict(xd=self._xd, f_km=self._f_km, gqf=self._gqf, y_free=self._y_free, y_lo=self._y_lo_km,
                       y_hi=self._y_hi_km, lower=self._l_hard, upper=self._u_hard, inf=np.array([hard.inf]),
                       q=self._q_buf, warm=np.empty(self._n_w), u_max=self.u_max_N,
                       plan_0=np.empty(self._n_w), plan_1=np.empty(self._n_w))
        row = step_row(c_api(), qp, **buffers)
        return _Fused(row, (buffers['plan_0'], buffers['plan_1']), qp, tuple(buffers.values()))

    def _build_coords(self, c: _Coords):
        n_w, n_y = self._n_w, self._n_y
        if c.T is None:
            p_qp, box, g_qp = sp.csc_matrix(np.triu(self._p)), sp.eye(n_w), self._g_km
        else:
            p_qp, box, g_qp = sp.eye(n_w, format='csc'), sp.csc_matrix(c.T), self._g_km @ c.T
        a_hard = np.vstack((np.eye(n_w) if c.T is None else c.T, g_qp))
        c.hard = OsqpProblem(p_qp, sp.csc_matrix(a_hard), self._l_hard, self._u_hard, self.settings)
        # Soft fallback: slack on the output bounds, heavy L1+L2 penalty.
        penalty = self.soft_penalty * float(np.max(self._q_km)) / self._cost_scale
        p_soft = sp.block_diag((p_qp, penalty * sp.eye(n_y)), format='csc')
        a_soft = sp.bmat([[box, None],
                          [sp.csc_matrix(g_qp), sp.eye(n_y)],
                          [sp.csc_matrix(g_qp), -sp.eye(n_y)],
                          [None, sp.eye(n_y)]], format='csc')
        self._soft_q_slack = penalty * np.ones(n_y)
        c.soft = OsqpProblem(p_soft, a_soft, np.zeros(n_w + 3 * n_y), np.ones(n_w + 3 * n_y),
                             self.settings)
        if self.soft == 'l1':
            self._build_l1(c, p_qp, a_soft)

    def _build_paper(self, q, r):
        """The paper's form: output cost over Np, inputs held after Nc, no terminal term."""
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
        # q = G' Qbar y_free / scale = (G' Qbar F / scale) [x; d]: one product of n_w x 9 entries
        # per step, not n_w x n_y
        self._gqf = np.ascontiguousarray((g_km.T @ q_bar / self._cost_scale) @ self._f_km)
        self._g_km = g_km
        self._y_lo_km = np.tile(self.y_min_m, self.n_pred) / M_PER_KM
        self._y_hi_km = np.tile(self.y_max_m, self.n_pred) / M_PER_KM

    def _build_stable(self, q, r) -> np.ndarray:
        """Stable by construction (``terminal: riccati``, module ``terminal``).

        Nc free moves, then the terminal LQR u_k = -K_f x_k - m d up to Np (instead of the
        held last move; -m d cancels the held disturbance, so the tail has no offset), and
        the terminal cost x_Np' (P_f - Q_x) x_Np: with d = 0 the QP's cost is the
        infinite-horizon cost of the plan (tail inputs included). The rows are the paper's:
        the outputs y_1..y_Np [km] against eq 17's bounds. Returns L' (P = L L').

        The Hessian spans 8 to 10 decades (P_f of a low-gain LQR against the input weight),
        and OSQP's absolute tolerance then leaves the first move wrong by 30-100 % near the
        reference (metre-level offsets in closed loop, measured). So OSQP also gets the QP
        whitened, z = L' W: Hessian the identity, rows G L'^-1, the same minimiser, 50-70
        iterations to 4e-5 of the limit. Far from the reference (the thrust box decides),
        the whitened QP stalls and the plain one converges: :data:`WHITE_MAX_W` chooses.
        """
        n_p, n_c = self.n_pred, self.n_ctrl
        q_state = POSITION_OUTPUT.T @ q @ POSITION_OUTPUT
        tc = choose_gain_scale(self.model, q_state, r, self.u_max_N, self.terminal_region_m)
        self.terminal_controller = tc
        pred = dual_mode_prediction(self.model, n_p, n_c, self.u_max_N, tc.K)
        q_bar = np.kron(np.eye(n_p), q)
        r_free = np.kron(np.eye(n_c), np.diag(self.u_max_N) @ r @ np.diag(self.u_max_N))
        r_tail = np.kron(np.eye(n_p - n_c), r)
        w_end = tc.P - q_state       # x_Np' Q_x x_Np is already the last output term
        hess = (pred.Gy.T @ q_bar @ pred.Gy + r_free + pred.Gu.T @ r_tail @ pred.Gu
                + pred.Gn.T @ w_end @ pred.Gn)
        hess = 0.5 * (hess + hess.T)
        lin = pred.Gy.T @ q_bar @ pred.Fy + pred.Gu.T @ r_tail @ pred.Fu + pred.Gn.T @ w_end @ pred.Fn
        self._q_km = np.diag(q) * M_PER_KM**2
        self._cost_scale = float(np.max(np.abs(np.diag(hess))))
        self._p = hess / self._cost_scale
        self._lin = lin / self._cost_scale
        # The cost's part free of W: J = W' H W + 2 W' lin [x; d] + [x; d]' M [x; d] (SI).
        self._cost_const = (pred.Fy.T @ q_bar @ pred.Fy + pred.Fu.T @ r_tail @ pred.Fu
                            + pred.Fn.T @ w_end @ pred.Fn)
        # The unconstrained minimiser -P^-1 q as a map on [x; d]: when it keeps every bound
        # it is the QP's solution, exactly (the QP is convex), and OSQP is not called.
        self._w_free = -np.linalg.solve(self._p, self._lin)
        self._end_map = (pred.Fn, pred.Gn)   # x_Np = Fn [x; d] + Gn W
        self._f_km = pred.Fy / M_PER_KM
        self._g_km = pred.Gy / M_PER_KM
        self._xd = np.zeros(9)
        self._no_dist = np.zeros(3)
        self._y_lo_km = np.tile(self.y_min_m, n_p) / M_PER_KM
        self._y_hi_km = np.tile(self.y_max_m, n_p) / M_PER_KM
        return np.linalg.cholesky(self._p).T

    def _build_l1(self, c: _Coords, p_qp, a_soft):
        """Exact penalty (``soft: l1``): one QP, a slack s >= 0 per output bound row priced
        ``l1_penalty`` per km, plus 1/2 s^2 (per km^2: the scale of the normalised Hessian;
        measured: 50 OSQP iterations a step, against 600-10,000 with the soft fallback's tiny
        quadratic weight). The quadratic term leaves the penalty exact: its slope at s = 0 is
        ``l1_penalty``.

        When a plan keeping every bound exists and the price exceeds the bounds' Lagrange
        multipliers, the slacks are zero and the plan is the hard QP's (exact penalty);
        otherwise the plan trades violation against cost at that price.
        """
        n_w, n_y = self._n_w, self._n_y
        p_l1 = sp.block_diag((p_qp, sp.eye(n_y)), format='csc')
        self._l1_q_slack = self.l1_penalty * np.ones(n_y)
        lo = np.concatenate((-np.ones(n_w), np.zeros(n_y), np.full(n_y, -np.inf), np.zeros(n_y)))
        hi = np.concatenate((np.ones(n_w), np.full(n_y, np.inf), np.zeros(n_y), np.full(n_y, np.inf)))
        self._l1_lo, self._l1_hi = lo, hi
        self._l1_tol_km = L1_SLACK_TOL * float(self.settings.get('eps_abs', 1e-3))
        c.l1 = OsqpProblem(p_l1, a_soft, lo, hi, self.settings)

    @property
    def _hard(self) -> OsqpProblem:
        """The hard QP in the plain coordinates (the paper form's only one)."""
        return self._coords[-1].hard

    @property
    def _soft(self) -> OsqpProblem:
        return self._coords[-1].soft

    # -- each step ----------------------------------------------------------
    def command(self, t_s: float, x_hill, a_dist_hill=None) -> ControlOutput:
        """Solve for the next thrust [N] from the measured Hill state (m, m/s).

        The paper form on OSQP's C API takes its hard QP in one compiled call
        (``mpc_fused.hard_step``), written out here: at Np 10 OSQP's own time is 7-10 us, and
        each call on this path is a percent of it (``docs/leo_mpc_overhead.md``). The other
        forms, and a fused step that OSQP rejects, go on in :meth:`_command_python`."""
        t0 = time.perf_counter()
        f = self._fused
        if f is None or (self._l1 and (self._plan is None or not self._kept)):
            return self._command_python(t0, x_hill, a_dist_hill)
        if a_dist_hill is None:
            a, flags = self._no_dist, 0
        else:
            a, flags = a_dist_hill, (FLAG_USE_A if self.feedforward else 0)
        plan = self._plan
        plan_0, plan_1 = f.plans
        if plan is plan_1:
            flags |= FLAG_HAVE_PLAN | FLAG_PLAN_1
        elif plan is not None:
            if plan is not plan_0:        # a plan of the Python path (fallback, shifted): into buffer 0
                plan_0[:] = plan
            flags |= FLAG_HAVE_PLAN
        u = np.empty(3)
        # the vectors as they come: numba's dispatch checks their type, the step their length
        try:
            code, status, iters, run_time, active = hard_step(f.row, x_hill, a, u, flags)
        except TypeError:
            code = STEP_BAD_SHAPE
        if code == STEP_BAD_SHAPE:      # converted (a fresh writable copy), or ValueError
            x, a = np.array(step_vector(x_hill, 6)), np.array(step_vector(a, 3))
            code, status, iters, run_time, active = hard_step(f.row, x, a, u, flags)
        if code != STEP_SOLVED:
            return self._fused_rejected(t0, code, status, iters, run_time)
        self.stats['solves'] += 1
        # as _hard_accepted then _accept_clipped (the paper form has no terminal set); the new
        # plan is in the other buffer, the one the last plan is not in
        self._plan = plan_0 if flags & FLAG_PLAN_1 else plan_1
        self._kept = True
        self._soft_slack = None
        qp = f.qp
        name = qp.status_names.get(status) or qp.status_name(status)   # the cache, without a call
        if self._l1:
            info = {'solver_status': name, 'iterations': iters, 'osqp_run_time_ms': 1e3 * run_time,
                    'active_constraints': active, 'max_slack_m': 0.0, 'osqp_interface': self.osqp_interface}
        else:
            info = {'solver_status': name, 'iterations': iters, 'osqp_run_time_ms': 1e3 * run_time,
                    'active_constraints': active, 'osqp_interface': self.osqp_interface}
        info['solve_time_ms'] = 1e3 * (time.perf_counter() - t0)
        return ControlOutput(u, 'ok', info)

    def _fused_rejected(self, t0, code, status, iters, run_time) -> ControlOutput:
        """A fused step that did not end in an accepted plan: a non-finite state, or OSQP's
        status not accepted (then the same fallback chain as :meth:`_solve`)."""
        if code == STEP_NOT_FINITE:
            return self._fallback(t0, 'non_finite_state', {})
        self.stats['solves'] += 1
        info = {'solver_status': self._fused.qp.status_name(status), 'iterations': iters,
                'osqp_run_time_ms': 1e3 * run_time}
        n_w = self._n_w
        return self._after_hard(self._coords[0], self._q_buf, self._l_hard[n_w:], self._u_hard[n_w:],
                                t0, info, True)

    def _command_python(self, t0, x_hill, a_dist_hill) -> ControlOutput:
        """The step without the compiled call: the stable form, the Python interface, and the
        L1 form's steps away from a plan that kept the bounds."""
        x = step_vector(x_hill, 6)
        a = self._no_dist if a_dist_hill is None else step_vector(a_dist_hill, 3)
        use_a = self.feedforward and a_dist_hill is not None
        if not load_state(x, a, use_a, self._xd):
            return self._fallback(t0, 'non_finite_state', {})
        y_free = self._y_free
        matvec(self._f_km, self._xd, y_free)
        n_w = self._n_w
        output_bounds(self._y_lo_km, self._y_hi_km, y_free, self._l_hard, self._u_hard, n_w,
                      self._coords[0].hard.inf)
        lo, hi = self._l_hard[n_w:], self._u_hard[n_w:]
        # soft: l1 tries the hard QP first only near the reference after a plan that kept the
        # bounds (there the L1 QP is degenerate, bounds active at zero slack, and OSQP needs
        # 10^3-10^4 iterations; the hard plan is its solution whenever the penalty is exact).
        kept = self._plan is not None and self._kept
        if self._lin is None:
            matvec(self._gqf, self._xd, self._q_buf)
            return self._solve(self._coords[0], self._q_buf, lo, hi, t0, last=True,
                               hard_first=not self._l1 or kept)
        q = self._lin @ self._xd
        w = self._w_free @ self._xd
        w_max = float(np.max(np.abs(w)))
        if w_max <= 1.0:
            gw = self._g_km @ w
            if np.all(gw >= lo) and np.all(gw <= hi):
                self.stats['solves'] += 1
                info = {'solver_status': 'unconstrained', 'iterations': 0, 'osqp_run_time_ms': 0.0}
                if self._l1:
                    info['max_slack_m'] = 0.0
                return self._accept_clipped(w, t0, 'ok', info)
        near = w_max <= WHITE_MAX_W
        order = self._coords if near else self._coords[::-1]
        hard_first = not self._l1 or (near and kept)
        out = self._solve(order[0], q, lo, hi, t0, last=False, hard_first=hard_first)
        if out is None:
            out = self._solve(order[1], q, lo, hi, t0, last=True, hard_first=hard_first)
        return out

    def _solve(self, c: _Coords, q, lo, hi, t0, last: bool, hard_first: bool = True):
        """The chain in coordinates ``c``: the hard QP, then the soft fallback or the L1 QP
        (``soft: l1`` goes straight to its QP unless ``hard_first``).

        Returns None on failure unless ``last`` (then the shifted plan or zero thrust)."""
        if self._l1 and not hard_first:
            self.stats['solves'] += 1
            info = {'solver_status': 'not tried', 'iterations': 0, 'osqp_run_time_ms': 0.0}
            return self._solve_l1(c, q, lo, hi, t0, info, last)
        n_w = self._n_w
        c.hard.update(c.q(q), self._l_hard, self._u_hard, clipped=True)
        if self._plan is not None:
            c.hard.warm_start(c.start(self._shifted_plan()))
        status, w, y, iterations, run_time_s = c.hard.solve_raw()
        self.stats['solves'] += 1
        info = {'solver_status': status, 'iterations': iterations, 'osqp_run_time_ms': 1e3 * run_time_s}
        if status in ACCEPTED:
            w_clipped = np.empty(n_w)
            finite, active = clipped_moves(c.moves(w), y, ACTIVE_TOL, w_clipped)
            if finite:
                return self._hard_accepted(w_clipped, active, t0, info)
        return self._after_hard(c, q, lo, hi, t0, info, last)

    def _hard_accepted(self, w_clipped, active: int, t0, info) -> ControlOutput:
        """The hard QP's plan (clipped), with ``active`` constraints: the step's command."""
        info['active_constraints'] = active
        if self._l1:
            info['max_slack_m'] = 0.0
        return self._accept_clipped(w_clipped, t0, 'ok', info)

    def _after_hard(self, c, q, lo, hi, t0, info, last):
        """The hard QP was rejected: the L1 QP (``soft: l1``) or the soft fallback."""
        if self._l1:
            return self._solve_l1(c, q, lo, hi, t0, info, last)
        return self._solve_soft(c, q, lo, hi, t0, info, last)

    def _solve_soft(self, c, q, lo, hi, t0, info, last=True):
        n_w, n_y = self._n_w, self._n_y
        big = np.inf
        c.soft.update(np.concatenate((c.q(q), self._soft_q_slack)),
                      np.concatenate((-np.ones(n_w), lo, np.full(n_y, -big), np.zeros(n_y))),
                      np.concatenate((np.ones(n_w), np.full(n_y, big), hi, np.full(n_y, big))))
        if self._plan is not None:
            # Warm start as the hard QP does: the shifted plan, and the shifted slacks if the
            # last step was a soft one too (measured: 40 % fewer iterations on the paper case).
            c.soft.warm_start(np.concatenate((c.start(self._shifted_plan()), self._shifted_slack())))
        res = c.soft.solve()
        info['soft_solver_status'] = res.status
        info['soft_osqp_run_time_ms'] = 1e3 * res.run_time_s
        info['iterations'] += res.iterations
        if res.status in ACCEPTED and np.all(np.isfinite(res.x)):
            info['max_slack_m'] = float(np.max(res.x[n_w:]) * M_PER_KM)
            self.stats['fallbacks'] += 1
            out = self._accept(c.moves(res.x[:n_w]), t0, 'soft_constraints', info)
            self._soft_slack = res.x[n_w:].copy()
            return out
        return self._fallback(t0, 'solver_failed', info) if last else None

    def _solve_l1(self, c, q, lo, hi, t0, info, last=True):
        n_w, n_y = self._n_w, self._n_y
        self._l1_lo[n_w:n_w + n_y] = lo
        self._l1_hi[n_w + n_y:n_w + 2 * n_y] = hi
        c.l1.update(np.concatenate((c.q(q), self._l1_q_slack)), self._l1_lo, self._l1_hi)
        if self._plan is not None:
            c.l1.warm_start(np.concatenate((c.start(self._shifted_plan()), self._shifted_slack())))
        res = c.l1.solve()
        info['soft_solver_status'] = res.status
        info['soft_osqp_run_time_ms'] = 1e3 * res.run_time_s
        info['iterations'] += res.iterations
        if res.status in ACCEPTED and np.all(np.isfinite(res.x)):
            slack = np.maximum(res.x[n_w:], 0.0)
            info['max_slack_m'] = float(np.max(slack) * M_PER_KM)
            violated = bool(np.max(slack) > self._l1_tol_km)
            if violated:
                self.stats['fallbacks'] += 1
            out = self._accept(c.moves(res.x[:n_w]), t0, 'soft_constraints' if violated else 'ok', info)
            self._soft_slack = res.x[n_w:].copy()
            return out
        return self._fallback(t0, 'solver_failed', info) if last else None

    def _shifted_slack(self) -> np.ndarray:
        """The last soft step's slacks one step on (zeros after a hard step)."""
        s = self._soft_slack
        return np.zeros(self._n_y) if s is None else np.concatenate((s[3:], s[-3:]))

    def _accept(self, w, t0, status, info):
        return self._accept_clipped(np.minimum(np.maximum(w, -1.0), 1.0), t0, status, info)

    def _accept_clipped(self, w, t0, status, info):
        self._plan = w
        self._kept = status == 'ok'   # the plan keeps every bound
        self._soft_slack = None   # set again by the soft path when it was the one accepted
        if self._end_map is not None:
            # Does the plan end in the terminal set {x' P_f x <= alpha}? (From there on the
            # terminal LQR keeps the thrust within its limits: the guarantee's region.)
            fn, gn = self._end_map
            x_end = fn @ self._xd + gn @ w
            tc = self.terminal_controller
            info['terminal_set'] = bool(x_end @ tc.P @ x_end <= tc.alpha)
        info['osqp_interface'] = self.osqp_interface
        info['solve_time_ms'] = 1e3 * (time.perf_counter() - t0)
        return ControlOutput(self.u_max_N * w[:3], status, info)

    def _fallback(self, t0, reason, info):
        self.stats['fallbacks'] += 1
        self._soft_slack = None
        self._kept = False
        info['fallback_reason'] = reason
        if self._plan is not None:
            self._plan = self._shifted_plan()
            status = 'shifted_plan'
            u = self.u_max_N * np.clip(self._plan[:3], -1.0, 1.0)
        else:
            status, u = 'zero', np.zeros(3)
        info['osqp_interface'] = self.osqp_interface
        info['solve_time_ms'] = 1e3 * (time.perf_counter() - t0)
        return ControlOutput(u, status, info)

    def _shifted_plan(self) -> np.ndarray:
        """The previous plan one step on: moves 2..Nc, the last one held."""
        shifted = np.empty_like(self._plan)
        shift_plan(self._plan, shifted)
        return shifted

    def plan_cost(self, x_hill, a_dist_hill=None) -> float:
        """The stable form's cost (SI, infinite horizon) of the last plan from ``x_hill``.

        Sum of y'Qy + u'Ru over the plan and the terminal LQR after it (no slack terms):
        the Lyapunov function of the stable form's closed loop on its own model.
        """
        if self._end_map is None or self._plan is None:
            raise ValueError('plan_cost needs the stable form (terminal: riccati) and a plan')
        xd = np.concatenate((np.asarray(x_hill, dtype=float),
                             np.zeros(3) if a_dist_hill is None else np.asarray(a_dist_hill, dtype=float)))
        w = self._plan
        scaled = w @ self._p @ w + 2.0 * w @ (self._lin @ xd)
        return float(scaled * self._cost_scale + xd @ self._cost_const @ xd)

    def reset(self):
        """Forget the previous plan (after a restart or a large state jump)."""
        self._plan = None
        self._soft_slack = None
