"""Up-front input checks that raise one-line, actionable errors.

Each error names the parameter, the bad value and what is allowed, so a user
can fix a scenario file or a ``-p name:=value`` without reading code.
"""
from __future__ import annotations

import math

import numpy as np


class ParameterError(ValueError):
    """A parameter value outside its allowed range (one-line message)."""


def require_positive(name: str, value: float) -> float:
    """Return ``value`` as float if finite and > 0, else raise ParameterError."""
    v = _finite(name, value)
    if v <= 0.0:
        raise ParameterError(f'{name}={value!r} is invalid: must be > 0')
    return v


def require_nonnegative(name: str, value: float) -> float:
    v = _finite(name, value)
    if v < 0.0:
        raise ParameterError(f'{name}={value!r} is invalid: must be >= 0')
    return v


def require_int_range(name: str, value, lo: int, hi: int | None = None) -> int:
    """Return ``value`` as int if lo <= value <= hi (hi None = unbounded)."""
    if isinstance(value, bool) or not float(value).is_integer():
        raise ParameterError(f'{name}={value!r} is invalid: must be an integer')
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        allowed = f'[{lo}, {hi}]' if hi is not None else f'>= {lo}'
        raise ParameterError(f'{name}={value!r} is invalid: allowed {allowed}')
    return v


def require_choice(name: str, value, choices) -> str:
    if value not in choices:
        raise ParameterError(f'{name}={value!r} is invalid: allowed {sorted(choices)}')
    return value


def require_vector(name: str, value, length: int) -> np.ndarray:
    """Return a finite float vector of the given length."""
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size == 1 and length > 1:
        arr = np.full(length, float(arr[0]))
    if arr.size != length:
        raise ParameterError(
            f'{name}={list(np.atleast_1d(value))!r} is invalid: needs {length} values')
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f'{name}={arr.tolist()!r} is invalid: values must be finite')
    return arr


def require_gains(name: str, value, length: int = 3) -> np.ndarray:
    """Finite, non-negative gain vector (controller gains; a negative gain destabilises)."""
    arr = require_vector(name, value, length)
    if np.any(arr < 0):
        raise ParameterError(f'{name}={arr.tolist()} is invalid: must be >= 0')
    return arr


def require_weight_matrix(name: str, value, size: int, *, positive: bool) -> np.ndarray:
    """Accept a diagonal (vector) or full square weight matrix; check symmetry and sign.

    ``positive=True`` demands positive definite (R); else positive semidefinite (Q).
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim <= 1:
        arr = np.diag(require_vector(name, arr, size))
    if arr.shape != (size, size):
        raise ParameterError(f'{name} has shape {arr.shape}: needs ({size}, {size}) or {size} diagonal values')
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f'{name} is invalid: values must be finite')
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(arr).max())):
        raise ParameterError(f'{name}={arr.tolist()!r} is invalid: must be symmetric')
    eig_min = float(np.linalg.eigvalsh(arr).min())
    if positive and eig_min <= 0.0:
        raise ParameterError(f'{name}={np.diag(arr).tolist()!r} is invalid: must be positive definite (min eigenvalue {eig_min:g})')
    if not positive and eig_min < -1e-12:
        raise ParameterError(f'{name}={np.diag(arr).tolist()!r} is invalid: must be positive semidefinite, no negative weights (min eigenvalue {eig_min:g})')
    return arr


def require_bounds(name: str, lower, upper, length: int) -> tuple[np.ndarray, np.ndarray]:
    """Return (lower, upper) vectors; None entries mean unbounded (-inf / +inf)."""
    lo = _optional_vector(f'{name}.min', lower, length, -math.inf)
    hi = _optional_vector(f'{name}.max', upper, length, math.inf)
    bad = np.nonzero(lo > hi)[0]
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f'{name}[{i}]: min={lo[i]:g} > max={hi[i]:g} is invalid: need min <= max')
    return lo, hi


def _optional_vector(name, value, length, default):
    if value is None:
        return np.full(length, default)
    seq = value if isinstance(value, (list, tuple, np.ndarray)) else [value] * length
    if len(seq) != length:
        raise ParameterError(f'{name}={list(seq)!r} is invalid: needs {length} values')
    out = np.array([default if v is None else float(v) for v in seq])
    if np.any(np.isnan(out)):
        raise ParameterError(f'{name}={list(seq)!r} is invalid: NaN not allowed')
    return out


def _finite(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f'{name}={value!r} is invalid: must be a number') from None
    if not math.isfinite(v):
        raise ParameterError(f'{name}={value!r} is invalid: must be finite')
    return v
