"""Fuel-optimal MPC (``controller.kind: mpc_fuel``): an L1 (delta-v) cost, a fixed deadline.

Each step solves the minimum-fuel LP of :mod:`.fuel_lp` from the measured state: thrust within
the per-axis limits (eq 15), the eq 17 output bounds as exact-penalty (L1 slack) soft
constraints, the disturbance held over the horizon (eq 18 feed-forward), and a terminal
condition: at rest at the origin after ``N`` steps. The receding horizon of a fuel cost alone
would put the manoeuvre off for ever (a later arrival is always cheaper), so ``N`` counts
down to a deadline instead:

- **plan**: on the first command (and whenever the terminal condition cannot be met, e.g.
  after missed commands or a push), the fewest steps ``n*`` that can null the state under
  the hard constraints (bisection on LP feasibility, HiGHS), and the deadline
  ``t + max(hold, ceil(time_factor * n*)) dt``, at most ``horizon`` steps ahead;
- **manoeuvre**: ``N`` = the steps left to the deadline (at most ``horizon``): a shrinking
  horizon, so each step re-solves the remainder of the same fixed-time, minimum-fuel problem
  (the plan does not move unless the state leaves it);
- **hold** (after the deadline): a receding horizon of ``hold`` steps with the same terminal
  condition, which keeps the spacecraft at the reference against the disturbances;
- **approach** (when no plan of ``horizon`` steps can null the state): a receding horizon of
  ``horizon`` steps, the terminal miss priced by its exact penalty, until the origin comes
  within reach; then a plan.

A terminal miss above ``replan_miss_m`` (position, or velocity times dt) starts a new plan
(at most once a step). When the solver returns no solution the shifted previous plan is
flown, then zero thrust; the command is always within the limits.

HiGHS (dual simplex) solves the LP to a vertex, each LP size held in one persistent model
(:mod:`.hot_lp`) that is re-solved from its last basis; only the dynamics rows' bounds change
between steps. OSQP on the same LP (with a small quadratic term on the thrust for uniqueness,
warm started) is slower and less accurate, and scipy's ``milp`` (a new model per call) spends
about half the step building it: ``bench/bench_leo.py`` measures all three on the same
problems (docs/leo_frontier.md).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..validation import (ParameterError, require_bounds, require_choice, require_int_range, require_positive,
                          require_vector)
from .cw_model import DiscreteCW
from .fuel_lp import BOUND_SLACKS, FuelLp
from .hot_lp import HotLp, interface
from .output import ControlOutput
from .step_input import all_finite, step_vector

_ZERO3 = np.zeros(3)


class FuelMpcController:
    """Minimum-fuel MPC with a deadline (see the module docstring).

    Parameters
    ----------
    model : DiscreteCW prediction model (its dt is the controller sample time)
    horizon_steps : longest plan [steps]
    hold_steps : terminal step of the station-keeping plan after the deadline [steps], <= horizon
    time_factor : deadline = time_factor x the fewest steps that can null the state (>= 1)
    max_force_N : (3,) per-axis thrust limits [N]
    output_min_m, output_max_m : (3,) position bounds [m]; None entries unbounded
    feedforward : hold the disturbance estimate over the horizon (eq 18)
    bound_penalty : price of one m of output-bound violation [(m/s) / m]
    bound_slack : ``'per_step'`` (the price on the sum of the plan's violations) or ``'peak'``
        (on each side's largest violation over the plan): :class:`.fuel_lp.FuelLp`
    terminal_penalty : price of one m (one mm/s) of terminal position (velocity) miss [(m/s) / m]
    replan_miss_m : terminal miss [m] (velocity: times dt) above which a new deadline is planned

    Examples
    --------
    >>> from orbit_gnc_core.control.cw_model import discretise_cw
    >>> mpc = FuelMpcController(discretise_cw(1.1e-3, 60.0, 100.0), 60, 10, 1.2, [0.2] * 3,
    ...                         [0.0, None, None], [5000.0] * 3)
    >>> out = mpc.command(0.0, [1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0])
    >>> bool(out.status == 'ok' and abs(out.u_hill_N).max() <= 0.2)
    True
    """

    def __init__(self, model: DiscreteCW, horizon_steps, hold_steps, time_factor, max_force_N,
                 output_min_m=None, output_max_m=None, feedforward=True, bound_penalty=0.1,
                 terminal_penalty=0.1, replan_miss_m=1.0, bound_slack='per_step'):
        self.model = model
        self.horizon = require_int_range('controller.mpc_fuel.horizon_steps', horizon_steps, 1, 5000)
        self.hold = require_int_range('controller.mpc_fuel.hold_steps', hold_steps, 1, 5000)
        if self.hold > self.horizon:
            raise ParameterError(f'controller.mpc_fuel hold={self.hold} steps is invalid: '
                                 f'must be <= the horizon, {self.horizon} steps')
        self.time_factor = float(time_factor)
        if not (math.isfinite(self.time_factor) and self.time_factor >= 1.0):
            raise ParameterError(f'controller.mpc_fuel.time_factor={time_factor!r} is invalid: must be >= 1')
        self.u_max_N = require_vector('thrusters.max_force_N', max_force_N, 3)
        if np.any(self.u_max_N <= 0):
            raise ParameterError(f'thrusters.max_force_N={self.u_max_N.tolist()} is invalid: must be > 0 for MPC')
        lo, hi = require_bounds('controller.mpc_fuel.output_m', output_min_m, output_max_m, 3)
        self.y_min_m = [None if not np.isfinite(v) else float(v) for v in lo]
        self.y_max_m = [None if not np.isfinite(v) else float(v) for v in hi]
        self.feedforward = bool(feedforward)
        self.bound_penalty = require_positive('controller.mpc_fuel.bound_penalty', bound_penalty)
        self.bound_slack = require_choice('controller.mpc_fuel.bound_slack', bound_slack, set(BOUND_SLACKS))
        self.terminal_penalty = require_positive('controller.mpc_fuel.terminal_penalty', terminal_penalty)
        self.replan_miss_m = require_positive('controller.mpc_fuel.replan_miss_m', replan_miss_m)
        self._soft, self._hard, self._free = {}, {}, {}
        self.deadline_s = None
        self.approach = False      # no plan can null the state within the horizon: approach it
        self._last = None          # (FuelLp, solution) of the last accepted plan
        # cold_restarts: solves whose hot start hit HiGHS's iteration limit, solved again from
        # scratch (hot_lp.iteration_limit; on /diagnostics with every step)
        self.stats = {'solves': 0, 'plans': 0, 'fallbacks': 0, 'shifted_starts': 0, 'cold_restarts': 0}
        self._last_hot = None      # the model of the last solve (its basis starts the next size)
        # 'c_api' (the step compiled whole, fuel_fused) or 'python' (highspy): on /diagnostics
        self.highs_interface = interface()

    # -- the LPs, built once per horizon length -------------------------------
    def lp_for(self, n: int) -> FuelLp:
        """The soft LP of ``n`` steps (built once, then reused)."""
        return self._soft_model(n).lp

    def _soft_model(self, n: int) -> HotLp:
        hot = self._soft.get(n)
        if hot is None:
            hot = self._soft[n] = HotLp(FuelLp(self.model, self.u_max_N, n, self.y_min_m, self.y_max_m, soft=True,
                                               bound_penalty=self.bound_penalty,
                                               terminal_penalty=self.terminal_penalty,
                                               bound_slack=self.bound_slack))
        return hot

    def _feasible(self, n: int, x, d, bounded: bool) -> bool:
        cache = self._hard if bounded else self._free
        hot = cache.get(n)
        if hot is None:
            hot = cache[n] = HotLp(FuelLp(self.model, self.u_max_N, n, self.y_min_m if bounded else None,
                                          self.y_max_m if bounded else None, soft=False), feasibility=True)
        res = hot.solve(x, d)
        self.stats['cold_restarts'] += res.restarted
        return res.status == 0

    def min_steps(self, x, d=None):
        """Fewest steps (<= horizon) that null ``x`` under the hard constraints; without the
        output bounds if they cannot be kept; None if neither can within the horizon."""
        for bounded in (True, False):
            if not self._feasible(self.horizon, x, d, bounded):
                continue
            lo, hi = 0, self.horizon                  # lo infeasible (or 0 steps), hi feasible
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if self._feasible(mid, x, d, bounded):
                    hi = mid
                else:
                    lo = mid
            return hi
        return None

    def _plan(self, t_s, x, d):
        self.stats['plans'] += 1
        n_min = self.min_steps(x, d)
        self.approach = n_min is None
        n = self.horizon if n_min is None else min(self.horizon, max(self.hold, math.ceil(self.time_factor * n_min - 1e-9)))
        self.deadline_s = t_s + n * self.model.dt_s
        return n_min

    def _steps(self, t_s) -> int:
        left = math.ceil((self.deadline_s - t_s) / self.model.dt_s - 1e-6)
        return min(self.horizon, left) if left >= 1 else self.hold

    # -- the solver ---------------------------------------------------------------
    def _solve(self, n, x, d):
        """(FuelLp, solution or None, solver status, HotResult, plan_summary or None)."""
        hot = self._soft_model(n)
        last, self._last_hot = self._last_hot, hot
        if last is not None and last is not hot and last.lp.n == n + 1 and hot.start_from(last):
            self.stats['shifted_starts'] += 1   # the countdown: the last plan, one step on
        self.stats['solves'] += 1
        res, summary = hot.solve_summary(x, d)
        self.stats['cold_restarts'] += res.restarted
        ok = res.status == 0
        return hot.lp, (res.x if ok else None), ('optimal' if ok else res.message), res, summary

    # -- each step ----------------------------------------------------------------
    def command(self, t_s: float, x_hill, a_dist_hill=None) -> ControlOutput:
        """The next thrust [N] from the measured Hill state (m, m/s) at time ``t_s`` [s]."""
        t0 = time.perf_counter()
        x = step_vector(x_hill, 6)
        if not all_finite(x):
            return self._fallback(t0, 'non_finite_state', {})
        d = _ZERO3
        if self.feedforward and a_dist_hill is not None:
            a = step_vector(a_dist_hill, 3)
            if all_finite(a):
                d = a
        replanned = self.deadline_s is None
        min_steps = self._plan(t_s, x, d) if replanned else None
        if self.approach and not replanned:
            self.deadline_s = t_s + self.horizon * self.model.dt_s   # out of reach: the horizon recedes
        n = self._steps(t_s)
        lp, sol, status, res, summary = self._solve(n, x, d)
        own_ms, call_ms, iterations = res.own_ms, res.run_call_ms, res.iterations
        # A plan again when the terminal condition is missed (pushed off the plan), or, while
        # approaching, as soon as it is met (the origin came within reach of the horizon).
        if (sol is not None and not replanned
                and (max(summary[3], summary[4] * self.model.dt_s) > self.replan_miss_m) != self.approach):
            min_steps, replanned = self._plan(t_s, x, d), True
            n = self._steps(t_s)
            lp, sol, status, res, summary = self._solve(n, x, d)
            own_ms, call_ms = own_ms + res.own_ms, call_ms + res.run_call_ms
            iterations += res.iterations
        info = {'replanned': replanned, 'solver_status': status, 'horizon_steps': n,
                # the calls into HiGHS, wall, and HiGHS's own clock over them [ms]
                'solver_time_ms': call_ms, 'highs_run_time_ms': own_ms, 'simplex_iterations': iterations,
                'deadline_s': self.deadline_s, 'highs_interface': self.highs_interface,
                'cold_restarts': self.stats['cold_restarts'],
                'mode': 'approach' if self.approach else ('manoeuvre' if self.deadline_s - t_s > 1e-6 else 'hold')}
        if replanned:
            info['min_steps'] = min_steps
        # the summary's thrust is clipped to the limits when finite (fuel_fused.plan_summary);
        # three bounded values sum to a finite number exactly when each is finite
        if summary is None or not math.isfinite(summary[0] + summary[1] + summary[2]):
            return self._fallback(t0, 'solver_failed', info)
        u0, u1, u2, info['terminal_miss_m'], info['terminal_miss_m_s'], info['max_slack_m'], \
            info['planned_delta_v_m_s'] = summary
        self._last = (lp, sol)
        info['solve_time_ms'] = 1e3 * (time.perf_counter() - t0)
        return ControlOutput(np.array((u0, u1, u2)), 'ok', info)

    def _fallback(self, t0, reason, info):
        self.stats['fallbacks'] += 1
        info['fallback_reason'] = reason
        if self._last is not None and self._last[0].n > 1:
            lp, sol = self._last
            nxt = self.lp_for(lp.n - 1) if lp.n > 1 else lp
            shifted = nxt.shifted(sol, lp)
            self._last = (nxt, shifted)
            status, u = 'shifted_plan', np.clip(nxt.thrust_N(shifted)[0], -self.u_max_N, self.u_max_N)
        else:
            self._last = None
            status, u = 'zero', np.zeros(3)
        info['solve_time_ms'] = 1e3 * (time.perf_counter() - t0)
        return ControlOutput(u, status, info)

    def reset(self):
        """Forget the plan and the deadline (a new one is planned at the next command)."""
        self.deadline_s = None
        self.approach = False
        self._last = None
        self._last_hot = None
