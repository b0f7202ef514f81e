"""Physical limits of the manoeuvre on the CW model, by linear programming (HiGHS via scipy).

- Minimum time: the shortest N dt for which some |u_i| <= u_max nulls x0
  exactly, found by bisection on LP feasibility.
- Minimum fuel: min sum |u| dt / m (L1, i.e. delta-v summed over axes, the
  metric of results.json) over a stated horizon, same limits.
Both ignore disturbances and output bounds: they bound what any controller
can do with these thrusters.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .cw_model import discretise_cw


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


def min_time_s(n_rad_s, mass_kg, x0, u_max_N, dt_s=10.0, n_max=2000) -> float:
    """Shortest time [s] (resolution ``dt_s``) to bring ``x0`` to rest at the origin."""
    model = discretise_cw(n_rad_s, dt_s, mass_kg)
    x0 = np.asarray(x0, dtype=float)
    u_max_N = np.asarray(u_max_N, dtype=float)
    lo, hi = 1, 1
    while not _fuel_lp(model, x0, hi, u_max_N).status == 0:
        lo, hi = hi, hi * 2
        if hi > n_max:
            raise RuntimeError(f'no feasible manoeuvre within {n_max * dt_s} s')
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _fuel_lp(model, x0, mid, u_max_N).status == 0:
            hi = mid
        else:
            lo = mid
    return hi * dt_s


def min_delta_v_m_s(n_rad_s, mass_kg, x0, u_max_N, horizon_s, dt_s=10.0) -> float:
    """Minimum sum over axes of integral |F_i|/m dt [m/s] to null ``x0`` within ``horizon_s``."""
    model = discretise_cw(n_rad_s, dt_s, mass_kg)
    n_steps = int(round(horizon_s / dt_s))
    res = _fuel_lp(model, np.asarray(x0, dtype=float), n_steps, np.asarray(u_max_N, dtype=float))
    if res.status != 0:
        raise RuntimeError(f'minimum-fuel LP infeasible over {horizon_s} s: {res.message}')
    return float(res.fun * dt_s / mass_kg)
