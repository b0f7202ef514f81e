"""The minimum-fuel linear program of an N-step CW manoeuvre, sparse (states kept as variables).

Shared by the fuel-optimal MPC (:mod:`.mpc_fuel`, soft constraints, re-solved each step) and
the LP time-fuel frontier (:mod:`.bounds`, hard constraints). Variables, in this order:

    w+_k, w-_k in [0, 1]  k = 0..N-1   thrust u_k = u_max (w+_k - w-_k), normalised per axis
    z_k                   k = 1..N     state, in units of ``scale`` (default m, m/s)
    s                                  output-bound slacks, in the position unit (soft form only)
    e+, e- (6 each)                    terminal miss, scaled as z (soft form only)

    min  sum_k (dt u_max / m) . (w+_k + w-_k)            delta-v summed over axes [m/s]
         + rho_b sum s + rho_t sum (e+ + e-)             exact (L1) penalties (soft form)
    s.t. z_{k+1} = A z_k + B (w+_k - w-_k) + Bd d        d held over the horizon (eq 18), z_0 measured
         lo_i - s <= position_i(z_k) <= hi_i + s         eq 17 output bounds, k = 1..N
         z_N + e+ - e- = 0                               terminal condition: at rest at the origin

With an exact (L1) penalty priced above the constraints' multipliers, the soft LP's optimum
keeps every bound and the terminal condition whenever some plan can, and otherwise violates
them least (sum of violations) [Fletcher, Practical Methods of Optimization, ch. 14]. The
hard form puts the bounds on the state variables instead (no rows, no slacks): its
infeasibility is the test of "cannot be done in N steps". HiGHS (scipy ``milp``, an LP
without integrality: two-sided rows, no splitting) or OSQP (the same LP with a small
quadratic term on the thrust, which makes the optimum unique) solves it.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.optimize import Bounds, LinearConstraint, linprog, milp

from .cw_model import DiscreteCW
from .fuel_fused import dynamics_rhs

M_PER_KM = 1000.0
# HiGHS solves this LP fastest with the state in m and m/s (its own scaling does the rest):
# with positions in km the hard 10 s frontier LPs took 3 to 5 times longer (N = 300: 0.54 vs
# 0.11 s; N = 500: 1.75 vs 0.52 s), the 60 s MPC LP (N = 52) the same (6.9 vs 7.0 ms median).
UNIT_SCALE = (1.0, 1.0)
_ZERO3 = np.zeros(3)
BOUND_SLACKS = ('per_step', 'peak')   # FuelLp's bound_slack: the sum of violations priced | each side's largest


def _sides(lower_m, upper_m):
    """[(axis, is_lower, value_m)] of the finite output bounds, lower ones first."""
    lower = [None] * 3 if lower_m is None else list(lower_m)
    upper = [None] * 3 if upper_m is None else list(upper_m)
    return ([(i, True, float(v)) for i, v in enumerate(lower) if v is not None and np.isfinite(v)]
            + [(i, False, float(v)) for i, v in enumerate(upper) if v is not None and np.isfinite(v)])


def _dynamics_entries(n: int, a, b, off_z: int):
    """(rows, columns, values) of the dynamics rows z_{k+1} - a z_k - b (w+_k - w-_k), k = 0..n-1
    (w+ in columns 0..3n-1, w- in 3n..6n-1, z_1..z_n from ``off_z``); exact zeros of ``a`` and
    ``b`` left out."""
    k = np.arange(n)
    ib, jb = np.nonzero(b)
    rows_b = (6 * k[:, None] + ib[None, :]).ravel()
    cols_b = (3 * k[:, None] + jb[None, :]).ravel()
    vals_b = np.tile(b[ib, jb], n)
    ia, ja = np.nonzero(a)
    km = k[1:]
    rows_a = (6 * km[:, None] + ia[None, :]).ravel()
    cols_a = (off_z + 6 * (km[:, None] - 1) + ja[None, :]).ravel()
    diag = np.arange(6 * n)
    return (np.concatenate((rows_b, rows_b, diag, rows_a)),
            np.concatenate((cols_b, cols_b + 3 * n, off_z + diag, cols_a)),
            np.concatenate((-vals_b, vals_b, np.ones(6 * n), -np.tile(a[ia, ja], n - 1))))


def _terminal_entries(n: int, off_z: int, off_e: int, first_row: int):
    """(rows, columns, values) of the soft terminal rows z_N + e+ - e- = 0."""
    i = np.arange(6)
    rows = first_row + np.concatenate((i, i, i))
    cols = np.concatenate((off_z + 6 * (n - 1) + i, off_e + i, off_e + 6 + i))
    return rows, cols, np.concatenate((np.ones(6), np.ones(6), -np.ones(6)))


def _bound_entries(n: int, sides, scale, off_z: int, off_s: int, first_row: int, peak: bool = False):
    """((rows, columns, values), row_lo, row_hi) of the soft output-bound rows, one per step and
    side: lo - s <= position <= hi + s, ordered by step, then side; a slack per row, or with
    ``peak`` one per side shared by all steps."""
    n_sides = len(sides)
    axis = np.array([a for a, _, _ in sides], dtype=np.int64)
    lower = np.array([low for _, low, _ in sides], dtype=bool)
    bound = np.array([v * scale[a] for a, _, v in sides], dtype=float)
    k = np.repeat(np.arange(n), n_sides)
    local = np.arange(n * n_sides)
    rows = first_row + local
    cols_z = off_z + 6 * k + np.tile(axis, n)
    signs = np.where(np.tile(lower, n), 1.0, -1.0)
    lo = np.where(lower, bound, -np.inf)
    hi = np.where(lower, np.inf, bound)
    cols_s = off_s + (np.tile(np.arange(n_sides), n) if peak else local)
    return ((np.concatenate((rows, rows)), np.concatenate((cols_z, cols_s)),
             np.concatenate((np.ones(n * n_sides), signs))), np.tile(lo, n), np.tile(hi, n))


class FuelLp:
    """The LP above for ``n_steps`` steps of ``model`` (see the module docstring).

    Parameters
    ----------
    model : DiscreteCW (its dt and mass price the thrust)
    u_max_N : (3,) per-axis thrust limits [N]
    n_steps : N >= 1
    lower_m, upper_m : (3,) position bounds [m], None entries unbounded (or None: none)
    soft : exact-penalty slacks on the bounds and the terminal condition (else hard)
    bound_penalty : price of one m of bound violation [(m/s of delta-v) / m]
    bound_slack : ``'per_step'``: a slack per step and side, the price paid on the sum of the
        violations; ``'peak'``: one slack per side for the whole plan, the price paid on each
        side's largest violation (the excursion outside the box)
    terminal_penalty : price of one m of terminal position miss and of one mm/s of
        terminal velocity miss [(m/s) / m]
    scale : (position unit [m], velocity unit [m/s]) of the LP's state variables

    Examples
    --------
    >>> from orbit_gnc_core.control.cw_model import discretise_cw
    >>> lp = FuelLp(discretise_cw(1.1e-3, 60.0, 100.0), [0.2] * 3, 50, [0.0, None, None])
    >>> res = lp.solve([1000.0, 1000.0, 1000.0, 0, 0, 0])     # the paper's start, 3,000 s
    >>> bool(res.status == 0 and 7.0 < lp.delta_v_m_s(res.x) < 8.0)
    True
    """

    def __init__(self, model: DiscreteCW, u_max_N, n_steps: int, lower_m=None, upper_m=None,
                 soft: bool = False, bound_penalty: float = 0.1, terminal_penalty: float = 0.1,
                 scale=UNIT_SCALE, bound_slack: str = 'per_step'):
        n = int(n_steps)
        if n < 1:
            raise ValueError(f'n_steps={n_steps!r} is invalid: must be >= 1')
        self.n = n
        self.model = model
        self.u_max_N = np.asarray(u_max_N, dtype=float).reshape(3)
        self.soft = bool(soft)
        if bound_slack not in BOUND_SLACKS:
            raise ValueError(f'bound_slack={bound_slack!r} is invalid: must be one of {", ".join(BOUND_SLACKS)}')
        self.bound_slack = bound_slack
        peak = bound_slack == 'peak'
        self.scale = np.array([1.0 / scale[0]] * 3 + [1.0 / scale[1]] * 3)   # z = scale * x
        s = self.scale
        self.a = (s[:, None] * model.A) / s[None, :]
        self.b = s[:, None] * model.B * self.u_max_N[None, :]
        self.bd = s[:, None] * model.Bd
        sides = _sides(lower_m, upper_m)
        self.sides = sides
        n_w, n_z = 6 * n, 6 * n
        n_s = len(sides) * (1 if peak else n) if self.soft else 0
        n_e = 12 if self.soft else 0
        self.off_z, self.off_s, self.off_e = n_w, n_w + n_z, n_w + n_z + n_s
        self.n_var = n_w + n_z + n_s + n_e
        # Dynamics rows: z_{k+1} - A z_k - B (w+_k - w-_k) = Bd d (+ A z_0 for k = 0).
        entries = [_dynamics_entries(n, self.a, self.b, self.off_z)]
        self.cost = np.zeros(self.n_var)
        self.cost[:n_w] = np.tile(model.dt_s * self.u_max_N / model.mass_kg, 2 * n)
        self.lb = np.concatenate((np.zeros(n_w), np.full(n_z, -np.inf), np.zeros(n_s + n_e)))
        self.ub = np.concatenate((np.ones(n_w), np.full(n_z, np.inf), np.full(n_s + n_e, np.inf)))
        row_lo, row_hi = [], []
        if self.soft:
            entries.append(_terminal_entries(n, self.off_z, self.off_e, 6 * n))
            rows_b, lo_b, hi_b = _bound_entries(n, sides, s, self.off_z, self.off_s, 6 * n + 6, peak)
            entries.append(rows_b)
            row_lo, row_hi = lo_b, hi_b
            self.cost[self.off_s:self.off_e] = bound_penalty / s[0]
            per_unit = np.concatenate((terminal_penalty / s[:3], terminal_penalty * M_PER_KM / s[3:]))
            self.cost[self.off_e:] = np.tile(per_unit, 2)
        else:
            steps = self.off_z + 6 * np.arange(n)
            for axis, is_lower, value in sides:
                cols = steps + axis
                if is_lower:
                    self.lb[cols] = np.maximum(self.lb[cols], value * s[axis])
                else:
                    self.ub[cols] = np.minimum(self.ub[cols], value * s[axis])
            self.lb[self.off_s - 6:self.off_s] = 0.0   # z_N = 0
            self.ub[self.off_s - 6:self.off_s] = 0.0
        n_dyn = 6 * n
        n_rows = n_dyn + (6 + len(sides) * n if self.soft else 0)
        r, c, v = (np.concatenate(part) for part in zip(*entries))
        # one COO -> CSC conversion (sorted, as scipy's block builders give it: test_fuel_lp.py),
        # 20 times faster than stacking scipy blocks: a new LP size is built inside an MPC step
        self.A = sp.csc_matrix((v, (r, c)), shape=(n_rows, self.n_var))
        self.row_lo = np.concatenate((np.zeros(n_dyn), np.zeros(6 if self.soft else 0), row_lo))
        self.row_hi = np.concatenate((np.zeros(n_dyn), np.zeros(6 if self.soft else 0), row_hi))
        self._bounds = Bounds(self.lb, self.ub)

    # -- per solve ------------------------------------------------------------
    def dynamics_rhs(self, x0, d=None, out=None) -> np.ndarray:
        """(6 N,) right-hand side of the dynamics rows (scaled) for measured state ``x0`` [m, m/s]
        and held disturbance ``d`` [m/s^2]; written into ``out`` when given."""
        rhs = np.empty(6 * self.n) if out is None else out
        d = _ZERO3 if d is None else np.ascontiguousarray(d, dtype=np.float64).reshape(3)
        # the compiled step's own kernel: the same LP whichever path poses it (fuel_fused)
        dynamics_rhs(self.a, self.bd, self.scale, np.ascontiguousarray(x0, dtype=np.float64).reshape(6), d, rhs)
        return rhs

    def row_bounds(self, x0, d=None):
        """(lo, hi) of the rows for measured state ``x0`` [m, m/s] and held disturbance ``d`` [m/s^2]."""
        rhs = self.dynamics_rhs(x0, d)
        lo, hi = self.row_lo.copy(), self.row_hi.copy()
        lo[:6 * self.n] = rhs
        hi[:6 * self.n] = rhs
        return lo, hi

    def solve(self, x0, d=None, feasibility: bool = False, method: str = 'simplex'):
        """Solve by HiGHS; ``feasibility``: zero cost (any feasible point).

        ``simplex``: scipy ``milp`` without integrality (an LP: HiGHS's dual simplex, two-sided
        rows). ``ipm``: ``linprog(method='highs-ipm')`` with crossover to a vertex, hard form
        only (its rows are equalities); on the frontier's long horizons (N = 1,703 at 10 s) it
        took 1.7 s where the simplex took 3.7 to 4.5 s.
        """
        lo, hi = self.row_bounds(x0, d)
        cost = np.zeros(self.n_var) if feasibility else self.cost
        if method == 'ipm' and not self.soft:
            return linprog(cost, A_eq=self.A, b_eq=lo, bounds=np.column_stack((self.lb, self.ub)),
                           method='highs-ipm')
        return milp(cost, constraints=LinearConstraint(self.A, lo, hi), bounds=self._bounds)

    # -- reading a solution ---------------------------------------------------
    def moves(self, x) -> np.ndarray:
        """(N, 3) normalised thrust w+ - w- of solution ``x``."""
        n = self.n
        return (x[:3 * n] - x[3 * n:6 * n]).reshape(n, 3)

    def thrust_N(self, x) -> np.ndarray:
        """(N, 3) thrust [N]."""
        return self.moves(x) * self.u_max_N

    def first_thrust_N(self, x) -> np.ndarray:
        """(3,) thrust [N] of the first step (``thrust_N(x)[0]``, without the rest)."""
        n = self.n
        return (x[0:3] - x[3 * n:3 * n + 3]) * self.u_max_N

    def states(self, x) -> np.ndarray:
        """(N, 6) predicted states z_1..z_N in m, m/s."""
        return x[self.off_z:self.off_s].reshape(self.n, 6) / self.scale

    def delta_v_m_s(self, x) -> float:
        """Planned delta-v [m/s] (sum over axes of |u| dt / m) of solution ``x``."""
        n = self.n
        return float(self.cost[:6 * n] @ np.abs(x[:6 * n]))

    def max_slack_m(self, x) -> float:
        """Largest output-bound violation [m] the plan accepts (0 in the hard form)."""
        if not self.soft or self.off_e == self.off_s:
            return 0.0
        return float(max(0.0, x[self.off_s:self.off_e].max()) / self.scale[0])

    def terminal_miss(self, x) -> tuple[float, float]:
        """(position [m], velocity [m/s]) largest terminal miss of the plan (0 in the hard form)."""
        if not self.soft:
            return 0.0, 0.0
        e = np.abs(x[self.off_e:self.off_e + 6] - x[self.off_e + 6:self.off_e + 12]) / self.scale
        return float(e[:3].max()), float(e[3:].max())

    def shifted(self, x_prev, prev: 'FuelLp') -> np.ndarray:
        """A start point from ``prev``'s solution one step on (moves, states, slacks; last held)."""
        out = np.zeros(self.n_var)
        n, m = self.n, prev.n
        idx = np.minimum(np.arange(1, n + 1), m - 1)              # step k of the new plan is k+1 of the old
        w_p = x_prev[:3 * m].reshape(m, 3)
        w_m = x_prev[3 * m:6 * m].reshape(m, 3)
        out[:3 * n] = w_p[idx].ravel()
        out[3 * n:6 * n] = w_m[idx].ravel()
        z = x_prev[prev.off_z:prev.off_s].reshape(m, 6)
        out[self.off_z:self.off_s] = z[idx].ravel()
        if self.soft and prev.soft and self.sides == prev.sides and self.sides:
            if self.bound_slack == prev.bound_slack == 'peak':
                out[self.off_s:self.off_e] = x_prev[prev.off_s:prev.off_e]
            elif self.bound_slack == prev.bound_slack:
                sl = x_prev[prev.off_s:prev.off_e].reshape(m, len(prev.sides))
                out[self.off_s:self.off_e] = sl[idx].ravel()
        return out
