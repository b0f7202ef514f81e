"""Fixed-step RK4 (lockstep runs, batch/vectorised) and an adaptive DOP853 reference.

Both integrate ``y' = f(t, y)`` with any extra input (thrust) held constant
over the interval: zero-order hold, as a real thruster command is.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

Rhs = Callable[[float, np.ndarray], np.ndarray]


def rk4_step(f: Rhs, t: float, y: np.ndarray, h: float) -> np.ndarray:
    """One classical Runge-Kutta 4 step of size ``h`` [s].

    ``y`` may carry a leading batch axis: ``f`` is then expected to be
    vectorised over it (used by the PSO batch simulations).
    """
    k1 = f(t, y)
    k2 = f(t + 0.5 * h, y + 0.5 * h * k1)
    k3 = f(t + 0.5 * h, y + 0.5 * h * k2)
    k4 = f(t + h, y + h * k3)
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4_propagate(f: Rhs, t0: float, y0: np.ndarray, duration: float, h_max: float) -> np.ndarray:
    """Integrate over ``duration`` [s] with equal RK4 substeps no longer than ``h_max`` [s]."""
    if duration <= 0.0:
        return np.array(y0, dtype=float)
    n = max(1, int(np.ceil(duration / h_max - 1e-9)))
    h = duration / n
    y = np.array(y0, dtype=float)
    for i in range(n):
        y = rk4_step(f, t0 + i * h, y, h)
    return y


def dop853_propagate(f: Rhs, t0: float, y0: np.ndarray, duration: float,
                     rtol: float = 1e-12, atol: float = 1e-6) -> np.ndarray:
    """Adaptive DOP853 reference solution over ``duration`` [s] (scipy.integrate.solve_ivp)."""
    sol = solve_ivp(f, (t0, t0 + duration), np.asarray(y0, dtype=float), method='DOP853',
                    rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f'DOP853 failed: {sol.message}')
    return sol.y[:, -1]
