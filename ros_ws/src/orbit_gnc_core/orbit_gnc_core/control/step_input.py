"""A controller step's input vectors, taken as they come: one check per step, microseconds each.

The MPCs run every control step, and their own solver time can be 10 us (``docs/leo_mpc_overhead.md``),
so the input handling is measured too: ``np.asarray(...).reshape`` and ``np.all(np.isfinite(...))``
cost 0.4-1.1 us each on a 6-vector, these 0.1-0.2 us.
"""
from __future__ import annotations

import math

import numpy as np

_F64 = np.dtype(np.float64)


def step_vector(v, n: int) -> np.ndarray:
    """``v`` as a C-contiguous float64 (n,) array: itself when it is one (the per-step case), else
    converted. The dtype is compared with ``==``: the plant's compiled frames return float64 arrays
    whose dtype is another instance than ``np.dtype(np.float64)``, so ``is`` sent every step to the
    conversion (0.28 us a vector, against 0.03 us for the comparison)."""
    if type(v) is np.ndarray and v.dtype == _F64 and v.shape == (n,) and v.flags.c_contiguous:
        return v
    return np.ascontiguousarray(v, dtype=np.float64).reshape(n)


def all_finite(v: np.ndarray) -> bool:
    """Every entry of the small vector ``v`` finite. Its sum is finite when they are, unless it
    overflows (entries near 1e308): then each entry decides.

    >>> all_finite(np.array([1.0, -2.0])), all_finite(np.array([1e308, 1e308])), all_finite(np.array([np.inf, 0.0]))
    (True, True, False)
    """
    values = v.tolist()
    return math.isfinite(sum(values)) or all(math.isfinite(e) for e in values)
