"""Global-best particle swarm optimisation with constriction and a linearly falling inertia.

Paper 001 eq 30-32, table 1:
``v <- c0 [w v + c1 r1 (p_i - x) + c2 r2 (g - x)]``, ``x <- x + v`` (eq 30-31),
``w = (n_max - n)/n_max`` for iteration n = 0 .. n_max-1.  The print writes
``w = (N - n)/N`` with N = 500 the particle count: with n <= 50 that keeps w >= 0.9 and
never contracts, so the iteration count is used (falls from 1 to 1/n_max).

Positions are clipped to the bounds (the velocity component that hit a bound is
zeroed) and velocities to ``v_max = velocity_max_fraction (ub - lb)``.  Costs may be
``inf`` (diverged particles): they never become a personal or global best.
All random numbers come from one ``numpy.random.default_rng(seed)`` stream drawn in a
fixed order, so a run is reproducible and independent of how the evaluation is split.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..validation import ParameterError, require_int_range, require_positive


@dataclass
class PsoResult:
    best_x: np.ndarray
    best_cost: float
    history_best_cost: list = field(default_factory=list)
    n_evaluations: int = 0


def inertia_weight(n: int, n_max: int) -> float:
    """Eq 32 with the iteration count: w = (n_max - n)/n_max."""
    return (n_max - n) / n_max


def pso_minimize(cost_batch: Callable[[np.ndarray], np.ndarray], lower, upper, *,
                 particles: int = 500, iterations: int = 50, c0: float = 1.0, c1: float = 2.0,
                 c2: float = 2.0, seed: int = 0, velocity_max_fraction: float = 0.5,
                 callback: Callable[[int, float], None] | None = None) -> PsoResult:
    """Minimise ``cost_batch(X) -> (N,)`` over the box [lower, upper] (X is (N, D))."""
    lo = np.asarray(lower, float)
    hi = np.asarray(upper, float)
    if lo.shape != hi.shape or lo.ndim != 1:
        raise ParameterError(f'bounds: lower {lo.shape} and upper {hi.shape} must be equal 1-D shapes')
    if np.any(~np.isfinite(lo)) or np.any(~np.isfinite(hi)) or np.any(lo >= hi):
        raise ParameterError(f'bounds: need finite lower < upper per gain, got {lo.tolist()} / {hi.tolist()}')
    n = require_int_range('particles', particles, 2)
    n_max = require_int_range('iterations', iterations, 1)
    require_positive('velocity_max_fraction', velocity_max_fraction)
    rng = np.random.default_rng(seed)
    d = lo.size
    vmax = velocity_max_fraction * (hi - lo)
    x = lo + rng.random((n, d)) * (hi - lo)
    v = (rng.random((n, d)) - 0.5) * vmax
    cost = _sanitize(cost_batch(x))
    p, p_cost = x.copy(), cost.copy()
    g_idx = int(np.argmin(p_cost))
    g, g_cost = p[g_idx].copy(), float(p_cost[g_idx])
    hist = [g_cost]
    if callback:
        callback(0, g_cost)
    evals = n
    for it in range(n_max):
        w = inertia_weight(it, n_max)
        r1 = rng.random((n, d))
        r2 = rng.random((n, d))
        v = c0 * (w * v + c1 * r1 * (p - x) + c2 * r2 * (g - x))
        v = np.clip(v, -vmax, vmax)
        x = x + v
        hit = (x < lo) | (x > hi)
        x = np.clip(x, lo, hi)
        v[hit] = 0.0
        cost = _sanitize(cost_batch(x))
        evals += n
        better = cost < p_cost
        p[better] = x[better]
        p_cost[better] = cost[better]
        g_idx = int(np.argmin(p_cost))
        if p_cost[g_idx] < g_cost:
            g, g_cost = p[g_idx].copy(), float(p_cost[g_idx])
        hist.append(g_cost)
        if callback:
            callback(it + 1, g_cost)
    return PsoResult(g, g_cost, hist, evals)


def _sanitize(cost) -> np.ndarray:
    c = np.asarray(cost, float).copy()
    c[~np.isfinite(c)] = np.inf   # NaN and -inf of a broken particle rank last
    return c
