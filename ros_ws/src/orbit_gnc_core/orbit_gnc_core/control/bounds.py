"""Physical limits of the manoeuvre on the CW model, by linear programming (HiGHS via scipy).

- Minimum time: the shortest N dt for which some |u_i| <= u_max nulls x0
  exactly, found by bisection on LP feasibility.
- Minimum fuel: min sum |u| dt / m (L1, i.e. delta-v summed over axes, the
  metric of results.json) over a stated horizon, same limits.
- The time-fuel frontier: the minimum fuel for each manoeuvre time from the
  minimum time on. It is non-increasing in the time (a manoeuvre that ends
  early can wait at the origin, an equilibrium, for free).
- The least violation: the smallest largest excursion outside output bounds
  (eq 17) of any manoeuvre that ends at rest at the origin within a stated
  horizon, where the bounds cannot hold (a min-max LP, one slack for all rows).
All ignore disturbances; with ``radial_min_m`` (eq 17's no-altitude-loss
bound dx >= radial_min_m, at every LP sample) they bound what a controller that
keeps it can do, without it what any controller can do with these thrusters.
"""
from __future__ import annotations

import numpy as np
import highspy
import scipy.sparse as sp
from scipy.optimize import linprog

from .cw_model import discretise_cw
from .fuel_lp import FuelLp
from .hot_lp import highs_model, quiet_highs


def _terminal_map(model, n_steps):
    """E, f with x_N = E U + f x0 for stacked inputs U (3N,) [N]."""
    cols, a_pow = [], np.eye(6)
    for _ in range(n_steps):
        cols.append(a_pow @ model.B)
        a_pow = model.A @ a_pow
    return np.hstack(cols[::-1]), a_pow


def _fuel_lp(model, x0, n_steps, u_max_N):
    e_mat, a_n = _terminal_map(model, n_steps)
    # U = U+ - U-, both in [0, u_max]: min sum (U+ + U-) is the L1 fuel.
    a_eq = np.hstack((e_mat, -e_mat))
    b_eq = -a_n @ x0
    bounds = np.tile(u_max_N, 2 * n_steps)
    res = linprog(np.ones(6 * n_steps), A_eq=a_eq, b_eq=b_eq,
                  bounds=list(zip(np.zeros_like(bounds), bounds)), method='highs')
    return res


def _feasible(model, x0, n_steps, u_max_N, radial_min_m):
    if radial_min_m is None:
        return _fuel_lp(model, x0, n_steps, u_max_N).status == 0
    lp = FuelLp(model, u_max_N, n_steps, [radial_min_m, None, None], soft=False)
    return lp.solve(x0, feasibility=True).status == 0


IPM_MIN_STEPS = 400   # longer dx-bounded fuel LPs go to HiGHS's interior point method first (faster)


def _min_fuel(model, x0, n_steps, u_max_N, radial_min_m):
    """Minimum delta-v [m/s] over exactly ``n_steps`` steps, or None if infeasible."""
    if radial_min_m is None:
        res = _fuel_lp(model, x0, n_steps, u_max_N)
        return float(res.fun * model.dt_s / model.mass_kg) if res.status == 0 else None
    lp = FuelLp(model, u_max_N, n_steps, [radial_min_m, None, None], soft=False)
    res = lp.solve(x0, method='ipm' if n_steps > IPM_MIN_STEPS else 'simplex')
    if res.status != 0 and n_steps > IPM_MIN_STEPS:
        # HiGHS's interior point method called an LP infeasible that its simplex solves (620 km,
        # dx >= 0, 5,640 s: `experiment leo --altitude 620` stopped there), so the simplex decides.
        res = lp.solve(x0, method='simplex')
    return float(res.fun) if res.status == 0 else None


def min_time_s(n_rad_s, mass_kg, x0, u_max_N, dt_s=10.0, n_max=2000, radial_min_m=None) -> float:
    """Shortest time [s] (resolution ``dt_s``) to bring ``x0`` to rest at the origin
    (keeping dx >= ``radial_min_m`` [m] at every sample, when given)."""
    model = discretise_cw(n_rad_s, dt_s, mass_kg)
    x0 = np.asarray(x0, dtype=float)
    u_max_N = np.asarray(u_max_N, dtype=float)
    lo, hi = 1, 1
    while not _feasible(model, x0, hi, u_max_N, radial_min_m):
        lo, hi = hi, hi * 2
        if hi > n_max:
            raise RuntimeError(f'no feasible manoeuvre within {n_max * dt_s} s')
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _feasible(model, x0, mid, u_max_N, radial_min_m):
            hi = mid
        else:
            lo = mid
    return hi * dt_s


def min_delta_v_m_s(n_rad_s, mass_kg, x0, u_max_N, horizon_s, dt_s=10.0, radial_min_m=None) -> float:
    """Minimum sum over axes of integral |F_i|/m dt [m/s] to null ``x0`` within ``horizon_s``
    (keeping dx >= ``radial_min_m`` [m] at every sample, when given)."""
    model = discretise_cw(n_rad_s, dt_s, mass_kg)
    n_steps = int(round(horizon_s / dt_s))
    dv = _min_fuel(model, np.asarray(x0, dtype=float), n_steps, np.asarray(u_max_N, dtype=float), radial_min_m)
    if dv is None:
        raise RuntimeError(f'minimum-fuel LP infeasible over {horizon_s} s')
    return dv


def frontier_times_s(t_min_s, t_max_s, n_points=16, dt_s=10.0) -> np.ndarray:
    """Manoeuvre times [s] from ``t_min_s`` to ``t_max_s`` on the ``dt_s`` grid, denser near the
    minimum time, where the frontier is steep (quadratic spacing)."""
    u = np.linspace(0.0, 1.0, int(n_points)) ** 2
    return np.unique(np.round((t_min_s + (t_max_s - t_min_s) * u) / dt_s) * dt_s)


def fuel_frontier(n_rad_s, mass_kg, x0, u_max_N, t_max_s, n_points=16, dt_s=10.0, radial_min_m=None) -> dict:
    """The LP time-fuel frontier: minimum delta-v [m/s] for manoeuvre times from the minimum
    time to ``t_max_s`` [s] (``frontier_times_s``), same limits; dx >= ``radial_min_m`` when given."""
    t_min = min_time_s(n_rad_s, mass_kg, x0, u_max_N, dt_s, radial_min_m=radial_min_m)
    times = frontier_times_s(t_min, max(t_min, t_max_s), n_points, dt_s)
    dv = [min_delta_v_m_s(n_rad_s, mass_kg, x0, u_max_N, t, dt_s, radial_min_m) for t in times]
    return {'min_time_s': t_min, 'time_s': times.tolist(), 'delta_v_m_s': dv, 'dt_s': dt_s,
            'radial_min_m': radial_min_m}


# The least-fuel stage may let the excursion exceed the least one by this much (relative, and
# in m), so that HiGHS's own tolerance on the first stage's optimum cannot make it infeasible.
VIOLATION_SLACK = 1e-7


def _violation_lp(model, u_max_N, n_steps, lower_m, upper_m):
    """FuelLp's dynamics and terminal rest, plus one excursion variable e >= 0 [m] (last) with
    lower_i - e <= position_i(z_k) <= upper_i + e for every finite bound, k = 1..N.
    Returns (lp, a, row_lo_fixed, row_hi_fixed): the rows after FuelLp's dynamics rows (whose
    right-hand side depends on x0, ``lp.dynamics_rhs``) are the bound rows."""
    lp = FuelLp(model, u_max_N, n_steps, soft=False)
    n_var = lp.n_var + 1
    rows, cols, vals, b_ub = [], [], [], []
    for k in range(lp.n):
        for axis in range(3):
            col = lp.off_z + 6 * k + axis
            for bound, sign in ((lower_m[axis], -1.0), (upper_m[axis], 1.0)):
                if bound is None or not np.isfinite(bound):
                    continue
                r = len(b_ub)      # sign z - e <= sign bound
                rows += [r, r]
                cols += [col, n_var - 1]
                vals += [sign, -1.0]
                b_ub.append(sign * bound * lp.scale[axis])
    a_dyn = sp.hstack((lp.A, sp.csr_matrix((lp.A.shape[0], 1))), format='csr')
    a_box = sp.csr_matrix((vals, (rows, cols)), shape=(len(b_ub), n_var))
    return lp, sp.vstack((a_dyn, a_box), format='csc'), np.full(len(b_ub), -np.inf), np.array(b_ub)


# How HiGHS is run on a least-violation LP, in turn until one ends optimal: from where the model
# stands (a hot start in the second stage), then from scratch with the simplex, then with the
# interior point method. On these degenerate LPs a hot start sometimes ends 'Unknown' (measured:
# dt 30 s over 3 orbits) and the simplex from scratch sometimes too; each result is HiGHS's own
# 'Optimal', so the order changes the time, not the answer.
HIGHS_ATTEMPTS = (None, 'simplex', 'ipm')


def _run(h, what: str) -> np.ndarray | None:
    """HiGHS's optimal point (``HIGHS_ATTEMPTS``), None if it proves the LP infeasible."""
    for solver in HIGHS_ATTEMPTS:
        if solver is not None:
            h.clearSolver()
            h.setOptionValue('solver', solver)
        h.run()
        status = h.getModelStatus()
        if status == highspy.HighsModelStatus.kOptimal:
            h.setOptionValue('solver', 'choose')
            return np.asarray(h.getSolution().col_value)
        if status == highspy.HighsModelStatus.kInfeasible:
            return None
    raise RuntimeError(f'least-violation LP, {what}: HiGHS says {h.modelStatusToString(status)}')


def min_violation(n_rad_s, mass_kg, x0, u_max_N, horizon_s, lower_m, upper_m, dt_s=10.0) -> dict:
    """The least largest excursion [m] outside the position bounds of any manoeuvre that brings
    ``x0`` [m, m/s] to rest at the origin within ``horizon_s`` [s], thrust within ``u_max_N``
    [N] per axis, ZOH at ``dt_s`` [s], positions checked at its samples; then, among the plans
    that achieve it, the least delta-v [m/s]. ``lower_m``, ``upper_m``: (3,) bounds [m], None
    entries unbounded. Zero when some plan keeps every bound.

    HiGHS through highspy (one model, the second stage a hot start from the first; see
    ``HIGHS_ATTEMPTS``). scipy's ``linprog``/``milp`` wrappers of HiGHS stopped with status
    "Not Set" on some of these LPs (dt 10 s over 3 orbits, dt 30 s over 5,400 s).

    Returns {'violation_m', 'delta_v_m_s', 'thrust_N' ((N, 3) that plan), 'position_m' ((N, 3)
    its positions at t = dt .. N dt), 'horizon_s', 'dt_s'}.
    Raises RuntimeError when no plan reaches rest within the horizon (or HiGHS fails).

    Examples
    --------
    The paper's start at 500 km (n = 1.1068e-3 rad/s), 0.2 N on 100 kg, one hour:

    >>> r = min_violation(1.1068e-3, 100.0, [1000.0, 1000.0, 1000.0, 0, 0, 0], [0.2] * 3, 3600.0,
    ...                   [0.0, 0.0, 0.0], [5000.0] * 3, dt_s=60.0)
    >>> round(r['violation_m'])     # dy >= 0 cannot hold at 0.2 N
    441
    """
    model = discretise_cw(n_rad_s, dt_s, mass_kg)
    n_steps = int(round(horizon_s / dt_s))
    lp, a, box_lo, box_hi = _violation_lp(model, np.asarray(u_max_N, dtype=float), n_steps,
                                          list(lower_m), list(upper_m))
    rhs = lp.dynamics_rhs(np.asarray(x0, dtype=float))
    e_col = lp.n_var
    cost = np.zeros(lp.n_var + 1)
    cost[e_col] = 1.0
    h = quiet_highs()
    h.passModel(highs_model(cost, a, np.append(lp.lb, 0.0), np.append(lp.ub, np.inf),
                            np.concatenate((rhs, box_lo)), np.concatenate((rhs, box_hi))))
    first = _run(h, 'least excursion')
    if first is None:
        raise RuntimeError(f'least-violation LP: no rest at the origin within {horizon_s} s')
    e_min = first[e_col]
    h.changeColBounds(e_col, 0.0, e_min * (1.0 + VIOLATION_SLACK) + VIOLATION_SLACK * lp.scale[0])
    cols = np.arange(lp.n_var + 1, dtype=np.int32)
    h.changeColsCost(cols.size, cols, np.append(lp.cost, 0.0))
    x = _run(h, 'least fuel at that excursion')
    if x is None:   # the first stage's optimum keeps it feasible: HiGHS contradicted itself
        raise RuntimeError('least-violation LP, least fuel at that excursion: HiGHS says infeasible')
    x = x[:lp.n_var]
    return {'violation_m': float(e_min / lp.scale[0]), 'delta_v_m_s': lp.delta_v_m_s(x),
            'thrust_N': lp.thrust_N(x), 'position_m': lp.states(x)[:, :3], 'horizon_s': n_steps * dt_s,
            'dt_s': float(dt_s)}
