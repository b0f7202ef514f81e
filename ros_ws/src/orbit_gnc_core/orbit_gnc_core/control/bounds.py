"""Physical limits of the manoeuvre on the CW model, by linear programming (HiGHS via scipy).

- Minimum time: the shortest N dt for which some |u_i| <= u_max nulls x0
  exactly, found by bisection on LP feasibility.
- Minimum fuel: min sum |u| dt / m (L1, i.e. delta-v summed over axes, the
  metric of results.json) over a stated horizon, same limits.
- The time-fuel frontier: the minimum fuel for each manoeuvre time from the
  minimum time on. It is non-increasing in the time (a manoeuvre that ends
  early can wait at the origin, an equilibrium, for free).
All ignore disturbances; with ``radial_min_m`` (eq 17's no-altitude-loss
bound dx >= radial_min_m, at every LP sample) they bound what a controller that
keeps it can do, without it what any controller can do with these thrusters.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .cw_model import discretise_cw
from .fuel_lp import FuelLp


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


def _min_fuel(model, x0, n_steps, u_max_N, radial_min_m):
    """Minimum delta-v [m/s] over exactly ``n_steps`` steps, or None if infeasible."""
    if radial_min_m is None:
        res = _fuel_lp(model, x0, n_steps, u_max_N)
        return float(res.fun * model.dt_s / model.mass_kg) if res.status == 0 else None
    lp = FuelLp(model, u_max_N, n_steps, [radial_min_m, None, None], soft=False)
    res = lp.solve(x0, method='ipm' if n_steps > 400 else 'simplex')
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
