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

``log_scale=True`` flies the swarm in log10 of the decision vector (bounds spanning
decades, as gains do); the cost function and the result still see the vector itself.
:func:`bound_hits` names the components of a result that sit on a bound of the search
box (what ``orbit-gnc tune`` warns about): an optimum there is the box's, not the problem's.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import math

import numpy as np

from ..validation import ParameterError, require_int_range, require_positive


class PsoBoundWarning(UserWarning):
    """A PSO result sits on a bound of its search box."""


@dataclass
class PsoResult:
    best_x: np.ndarray
    best_cost: float
    history_best_cost: list = field(default_factory=list)
    n_evaluations: int = 0
    # per iteration (0 = the initial swarm): the 10 %, 50 % and 90 % quantiles of the finite
    # costs of that iteration's particles, and how many were not finite (diverged)
    history_quantiles: list = field(default_factory=list)
    history_diverged: list = field(default_factory=list)
    log_scale: bool = False


def bound_hits(x, lower, upper, *, log_scale: bool = False, rel_tol: float = 1e-3,
               names=None) -> list[dict]:
    """Components of ``x`` within ``rel_tol`` of the box width (in the search coordinates:
    log10 when ``log_scale``) of a bound: ``[{'name', 'value', 'bound': 'min'|'max', 'limit'}]``."""
    x, lo, hi = (np.asarray(v, float) for v in (x, lower, upper))
    t = (lambda v: np.log10(v)) if log_scale else (lambda v: v)
    width = t(hi) - t(lo)
    out = []
    for i in range(x.size):
        name = names[i] if names is not None else str(i)
        if t(x[i]) - t(lo[i]) <= rel_tol * width[i]:
            out.append({'name': name, 'value': float(x[i]), 'bound': 'min', 'limit': float(lo[i])})
        elif t(hi[i]) - t(x[i]) <= rel_tol * width[i]:
            out.append({'name': name, 'value': float(x[i]), 'bound': 'max', 'limit': float(hi[i])})
    return out


def _quantiles(cost) -> list:
    c = np.asarray(cost, float)
    c = c[np.isfinite(c)]
    return [float(v) for v in np.quantile(c, (0.1, 0.5, 0.9))] if c.size else [math.inf] * 3


def inertia_weight(n: int, n_max: int) -> float:
    """Eq 32 with the iteration count: w = (n_max - n)/n_max."""
    return (n_max - n) / n_max


def pso_minimize(cost_batch: Callable[[np.ndarray], np.ndarray], lower, upper, *,
                 particles: int = 500, iterations: int = 50, c0: float = 1.0, c1: float = 2.0,
                 c2: float = 2.0, seed: int = 0, velocity_max_fraction: float = 0.5,
                 callback: Callable[[int, float], None] | None = None,
                 log_scale: bool = False) -> PsoResult:
    """Minimise ``cost_batch(X) -> (N,)`` over the box [lower, upper] (X is (N, D)).

    ``log_scale``: the swarm moves in log10 coordinates (needs lower > 0).
    """
    lo = np.asarray(lower, float)
    hi = np.asarray(upper, float)
    if lo.shape != hi.shape or lo.ndim != 1:
        raise ParameterError(f'bounds: lower {lo.shape} and upper {hi.shape} must be equal 1-D shapes')
    if np.any(~np.isfinite(lo)) or np.any(~np.isfinite(hi)) or np.any(lo >= hi):
        raise ParameterError(f'bounds: need finite lower < upper per gain, got {lo.tolist()} / {hi.tolist()}')
    if log_scale:
        if np.any(lo <= 0):
            raise ParameterError(f'bounds: log_scale needs lower > 0 per gain, got {lo.tolist()}')
        user_cost = cost_batch
        lo_x, hi_x = lo, hi
        lo, hi = np.log10(lo), np.log10(hi)

        def to_x(z):   # 10**log10(b) may miss b by an ulp: the box holds in the vector's own terms
            return np.clip(10.0 ** z, lo_x, hi_x)

        def cost_batch(z):
            return user_cost(to_x(z))
    n = require_int_range('particles', particles, 2)
    n_max = require_int_range('iterations', iterations, 1)
    require_positive('velocity_max_fraction', velocity_max_fraction)
    rng = np.random.default_rng(seed)
    d = lo.size
    vmax = velocity_max_fraction * (hi - lo)
    x = lo + rng.random((n, d)) * (hi - lo)
    v = (rng.random((n, d)) - 0.5) * vmax
    cost = _sanitize(cost_batch(x))
    quant, n_div = [_quantiles(cost)], [int(np.sum(~np.isfinite(cost)))]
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
        quant.append(_quantiles(cost))
        n_div.append(int(np.sum(~np.isfinite(cost))))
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
    best = to_x(g) if log_scale else g
    return PsoResult(best, g_cost, hist, evals, quant, n_div, bool(log_scale))


def _sanitize(cost) -> np.ndarray:
    c = np.asarray(cost, float).copy()
    c[~np.isfinite(c)] = np.inf   # NaN and -inf of a broken particle rank last
    return c
