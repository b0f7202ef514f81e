"""Closed-loop metrics of the LEO experiment (shared by in-process runs and recorded bags).

All inputs are samples at the control instants with the command held (ZOH)
over each interval, so integrals are exact sums.
"""
from __future__ import annotations

import numpy as np

SETTLE_RADIUS_M = 10.0


def settle_time_s(t_s, x_hill, radius_m: float = SETTLE_RADIUS_M):
    """First time after which |position error| stays below ``radius_m``; None if never."""
    err = np.linalg.norm(np.asarray(x_hill)[:, :3], axis=1)
    outside = np.nonzero(err >= radius_m)[0]
    if outside.size == 0:
        return float(t_s[0])
    last = outside[-1]
    return None if last + 1 >= len(t_s) else float(t_s[last + 1])


def delta_v_m_s(t_s, u_hill_N, mass_kg: float, dt_last_s: float | None = None) -> float:
    """Sum over axes of the integral of |F_i| / m [m/s], commands held between samples."""
    dt = _intervals(t_s, dt_last_s)
    return float(np.sum(np.abs(np.asarray(u_hill_N)) * dt[:, None]) / mass_kg)


def leo_metrics(t_s, x_hill, u_hill_N, mass_kg: float, thrust_max_N, period_s: float,
                dt_last_s: float | None = None) -> dict:
    """The metric set of results.json.

    Parameters
    ----------
    t_s : (N,) sample times [s]; x_hill : (N, 6) Hill state [m, m/s];
    u_hill_N : (N, 3) applied/commanded force held over [t_k, t_k+1) [N];
    mass_kg; thrust_max_N : per-axis limit(s) [N]; period_s : reference orbit period [s].
    """
    t_s = np.asarray(t_s, dtype=float)
    x_hill = np.asarray(x_hill, dtype=float)
    u = np.asarray(u_hill_N, dtype=float)
    limit = np.broadcast_to(np.asarray(thrust_max_N, dtype=float), (3,))
    settle = settle_time_s(t_s, x_hill)
    dt = _intervals(t_s, dt_last_s)
    keep = keep_delta_v_per_orbit(t_s, u, mass_kg, period_s, settle, dt)
    return {
        'settle_time_s': settle,
        'peak_force_N': float(np.max(np.abs(u))) if u.size else 0.0,
        'delta_v_m_s': delta_v_m_s(t_s, u, mass_kg, dt_last_s),
        'min_radial_m': float(np.min(x_hill[:, 0])),
        'thrust_violation_N': float(max(0.0, np.max(np.abs(u) - limit[None, :]))) if u.size else 0.0,
        'keep_delta_v_m_s_per_orbit': keep,
        'final_position_error_m': float(np.linalg.norm(x_hill[-1, :3])),
    }


def keep_delta_v_per_orbit(t_s, u_hill_N, mass_kg, period_s, settle_s, dt_s):
    """Station-keeping delta-v [m/s per orbit] over the last full orbit of the run.

    Counted only when the run settled at least one orbit before its end, so
    the window holds steady-state holding, not the tail of the manoeuvre
    (which would dominate an average taken from the settling instant).
    """
    t_end = float(t_s[-1] + dt_s[-1])
    if settle_s is None or t_end - settle_s < period_s:
        return None
    window = t_s >= t_end - period_s
    span = float(np.sum(dt_s[window]))
    return float(np.sum(np.abs(u_hill_N[window]) * dt_s[window, None]) / mass_kg * (period_s / span))


def _intervals(t_s, dt_last_s):
    t_s = np.asarray(t_s, dtype=float)
    if t_s.size < 2:
        return np.full(t_s.shape, dt_last_s or 0.0)
    dt = np.diff(t_s)
    return np.append(dt, dt_last_s if dt_last_s is not None else dt[-1])
