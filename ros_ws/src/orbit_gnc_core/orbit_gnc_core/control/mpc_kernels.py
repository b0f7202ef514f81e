"""Compiled (numba) element-wise steps of the MPC's per-step path.

Each replaces a handful of small numpy calls (~1-3 us of dispatch each, more
when a lockstep node wakes with cold caches) by one call, with the same
element-wise arithmetic, so results are unchanged bit for bit. The two
matrix products stay numpy (same BLAS summation order as before).
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def load_state(x, a, use_a, xd) -> bool:
    """xd = [x; a], with a = 0 unless ``use_a`` and finite; False if x is not finite."""
    for i in range(6):
        if not math.isfinite(x[i]):
            return False
        xd[i] = x[i]
    finite_a = use_a
    for i in range(3):
        if not math.isfinite(a[i]):
            finite_a = False
    for i in range(3):
        xd[6 + i] = a[i] if finite_a else 0.0
    return True


@njit(cache=True)
def output_bounds(y_lo, y_hi, y_free, lower, upper, n_w, inf):
    """Rows n_w.. of the QP bounds: y_lo - y_free <= G w <= y_hi - y_free, clipped to +-inf."""
    for i in range(y_free.shape[0]):
        lower[n_w + i] = max(y_lo[i] - y_free[i], -inf)
        upper[n_w + i] = min(y_hi[i] - y_free[i], inf)


@njit(cache=True)
def clipped_moves(w, y, tol, w_out):
    """w clipped to [-1, 1] into ``w_out``; returns (all of w finite, active constraints |y| > tol)."""
    finite = True
    for i in range(w.shape[0]):
        v = w[i]
        if not math.isfinite(v):
            finite = False
        w_out[i] = min(max(v, -1.0), 1.0)
    active = 0
    for i in range(y.shape[0]):
        if abs(y[i]) > tol:
            active += 1
    return finite, active
