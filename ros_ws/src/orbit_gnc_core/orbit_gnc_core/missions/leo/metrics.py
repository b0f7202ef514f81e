"""The LEO metrics of a run's trajectory (the plant node's result or the in-process loop)."""
from __future__ import annotations

import numpy as np

from ...constants import earth_constants
from ...metrics import leo_metrics


def orbit_period_s(sc: dict) -> float:
    e = earth_constants(sc.get('constants'))
    a = e.r_eq_m + float(sc['orbit']['altitude_m'])
    return 2.0 * np.pi * np.sqrt(a ** 3 / e.mu_m3_s2)


def run_metrics(sc: dict, result: dict) -> dict:
    """Settle, peak, delta-v, ... of a result with ``t_s``, ``x_hill`` (N+1 rows) and ``u_hill_N``."""
    x = np.asarray(result['x_hill'])[:-1]  # samples at t_k, as run_closed_loop records
    return leo_metrics(np.asarray(result['t_s'])[:-1], x, np.asarray(result['u_hill_N']),
                       sc['spacecraft']['mass_kg'], sc['thrusters']['max_force_N'],
                       orbit_period_s(sc))
