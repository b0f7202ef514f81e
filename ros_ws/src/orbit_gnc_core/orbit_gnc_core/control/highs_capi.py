"""HiGHS through its public C API (``highs_c_api.h``), called with ctypes and from compiled code.

Why: the fuel MPC re-solves one small LP every step, a hot start of 0 to a few simplex
iterations that takes HiGHS 20-40 us on its own clock. Through highspy (pybind11) each step
also pays for the argument conversions of ``changeRowsBounds``, ``getSolution`` and the info
calls, and the Python around them: the step took 2 to 2.5 times HiGHS's own time
(``docs/leo_frontier.md``). The C API takes pointers, so :mod:`.fuel_fused` can call it from
one compiled function.

What: the library the highspy wheel ships (``highspy/libhighs.so.1``), which highspy's own
extension links to: the same solver, the same results bit for bit. Only the C API's
documented functions and constants are used. Before first use, one check per process
(:func:`library`) compares the library's version with highspy's, the size of ``HighsInt``
with the ``c_int32`` used here, the status codes with highspy's, and solves one LP both ways.
When a check fails, :func:`library` returns None with the reason in :func:`c_api_unavailable`,
and :class:`~.hot_lp.HotLp` goes on with highspy.
"""
from __future__ import annotations

import ctypes
import functools
from importlib import metadata
from pathlib import Path

import numpy as np

from .checked_library import CheckedLibrary

HighsInt = ctypes.c_int32            # checked: Highs_getSizeofHighsInt() == 4
MODEL_STATUS_OPTIMAL = 7             # kHighsModelStatusOptimal (checked against highspy)
MODEL_STATUS_INFEASIBLE = 8          # kHighsModelStatusInfeasible
MODEL_STATUS_ITERATION_LIMIT = 14    # kHighsModelStatusIterationLimit
MATRIX_COLWISE = 1                   # kHighsMatrixFormatColwise
SENSE_MINIMIZE = 1                   # kHighsObjSenseMinimize
BASIS_STATUS_LOWER = 0               # kHighsBasisStatusLower
BASIS_STATUS_BASIC = 1               # kHighsBasisStatusBasic
ITERATIONS_INFO = b'simplex_iteration_count\0'


class _Lib:
    """The C API's functions, typed (``c_void_p`` for a ``Highs*``)."""

    def __init__(self, path: str):
        lib = ctypes.CDLL(path)
        vp, hi, dbl, pd, pi = ctypes.c_void_p, HighsInt, ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p
        self.path = path
        self.sizeof_highs_int = _fn(lib.Highs_getSizeofHighsInt, hi, [vp])
        self.version = tuple(_fn(getattr(lib, f'Highs_version{p}'), hi, [])() for p in ('Major', 'Minor', 'Patch'))
        self.create = _fn(lib.Highs_create, vp, [])
        self.destroy = _fn(lib.Highs_destroy, None, [vp])
        self.set_bool_option = _fn(lib.Highs_setBoolOptionValue, hi, [vp, ctypes.c_char_p, hi])
        self.set_int_option = _fn(lib.Highs_setIntOptionValue, hi, [vp, ctypes.c_char_p, hi])
        self.get_infinity = _fn(lib.Highs_getInfinity, dbl, [vp])
        self.pass_lp = _fn(lib.Highs_passLp, hi, [vp, hi, hi, hi, hi, hi, dbl] + [pd] * 5 + [pi, pi, pd])
        self.change_rows_bounds_by_range = _fn(lib.Highs_changeRowsBoundsByRange, hi, [vp, hi, hi, pd, pd])
        self.run = _fn(lib.Highs_run, hi, [vp])
        self.clear_solver = _fn(lib.Highs_clearSolver, hi, [vp])
        self.get_model_status = _fn(lib.Highs_getModelStatus, hi, [vp])
        self.get_solution = _fn(lib.Highs_getSolution, hi, [vp, pd, pd, pd, pd])
        self.get_run_time = _fn(lib.Highs_getRunTime, dbl, [vp])
        self.get_int_info = _fn(lib.Highs_getIntInfoValue, hi, [vp, ctypes.c_char_p, pi])
        self.get_basis = _fn(lib.Highs_getBasis, hi, [vp, pi, pi])
        self.set_basis = _fn(lib.Highs_setBasis, hi, [vp, pi, pi])

    def address(self, name: str) -> int:
        """The address of the typed function ``name`` (for compiled callers)."""
        return ctypes.cast(getattr(self, name), ctypes.c_void_p).value


def _fn(f, restype, argtypes):
    f.restype, f.argtypes = restype, argtypes
    return f


class CApiLp:
    """One LP ``min cost' x, col_lo <= x <= col_hi, row_lo <= a x <= row_hi`` in a HiGHS
    instance of its own, logging off and one thread (as ``hot_lp.quiet_highs``).

    Infinite bounds may be passed as ``inf``: they are clipped to HiGHS's infinity.
    """

    def __init__(self, lib: _Lib, cost, a, col_lo, col_hi, row_lo, row_hi, iteration_limit: int):
        self._lib = lib
        self.handle = lib.create()
        if not self.handle:
            raise RuntimeError('Highs_create returned NULL')
        lib.set_bool_option(self.handle, b'output_flag', 0)
        lib.set_int_option(self.handle, b'threads', 1)
        lib.set_int_option(self.handle, b'simplex_iteration_limit', int(iteration_limit))
        inf = lib.get_infinity(self.handle)
        a = a.tocsc()
        f64 = functools.partial(np.ascontiguousarray, dtype=np.float64)
        i32 = functools.partial(np.ascontiguousarray, dtype=np.int32)
        cost, col_lo, col_hi = f64(cost), f64(np.maximum(col_lo, -inf)), f64(np.minimum(col_hi, inf))
        row_lo, row_hi = f64(np.maximum(row_lo, -inf)), f64(np.minimum(row_hi, inf))
        start, index, value = i32(a.indptr), i32(a.indices), f64(a.data)
        self.n_row, self.n_col = a.shape
        flag = lib.pass_lp(self.handle, self.n_col, self.n_row, int(value.size), MATRIX_COLWISE,
                           SENSE_MINIMIZE, 0.0, *(v.ctypes.data for v in (cost, col_lo, col_hi, row_lo,
                                                                             row_hi, start, index, value)))
        if flag < 0:
            raise ValueError(f'Highs_passLp refused the LP (status {flag})')
        self._iters = np.zeros(1, dtype=np.int32)
        self.iterations_name = np.frombuffer(ITERATIONS_INFO, dtype=np.uint8).copy()   # for compiled callers

    def set_equal_rows(self, values: np.ndarray) -> None:
        """Rows ``0 .. len(values) - 1`` become equalities ``a_i x = values[i]`` (contiguous float64)."""
        self._lib.change_rows_bounds_by_range(self.handle, 0, values.size - 1, values.ctypes.data,
                                              values.ctypes.data)

    def run(self) -> int:
        """Solve from the last basis; returns HiGHS's call status (-1 error, 0 ok, 1 warning)."""
        return self._lib.run(self.handle)

    def model_status(self) -> int:
        """HiGHS's model status code (:data:`MODEL_STATUS_OPTIMAL`, ...)."""
        return self._lib.get_model_status(self.handle)

    def clear_solver(self) -> None:
        """Forget the basis and the solution: the next solve starts from scratch."""
        self._lib.clear_solver(self.handle)

    def solution(self) -> np.ndarray:
        """The columns' values of the last solve (a new array)."""
        x = np.empty(self.n_col)
        self._lib.get_solution(self.handle, x.ctypes.data, None, None, None)
        return x

    def run_time_s(self) -> float:
        """HiGHS's own run clock [s], summed over this instance's solves."""
        return self._lib.get_run_time(self.handle)

    def iterations(self) -> int:
        """Simplex iterations of the last solve."""
        self._lib.get_int_info(self.handle, ITERATIONS_INFO, self._iters.ctypes.data)
        return int(self._iters[0])

    def basis(self) -> tuple[np.ndarray, np.ndarray]:
        """(column statuses, row statuses) of the last basis (``kHighsBasisStatus*`` codes)."""
        cols, rows = np.empty(self.n_col, dtype=np.int32), np.empty(self.n_row, dtype=np.int32)
        if self._lib.get_basis(self.handle, cols.ctypes.data, rows.ctypes.data) < 0:
            raise RuntimeError('Highs_getBasis failed')
        return cols, rows

    def set_basis(self, cols: np.ndarray, rows: np.ndarray) -> bool:
        """Start the next solve from this basis; False if HiGHS refuses it."""
        cols, rows = np.ascontiguousarray(cols, dtype=np.int32), np.ascontiguousarray(rows, dtype=np.int32)
        return self._lib.set_basis(self.handle, cols.ctypes.data, rows.ctypes.data) >= 0

    def __del__(self):
        handle = getattr(self, 'handle', None)
        if handle:
            self._lib.destroy(handle)
            self.handle = None


def _library_path() -> Path:
    import highspy
    found = sorted(Path(highspy.__file__).parent.glob('libhighs.so*'))
    if not found:
        raise OSError(f'no libhighs.so* beside {highspy.__file__}')
    return found[0]


def _check_version(lib: _Lib) -> str | None:
    want = metadata.version('highspy')
    have = '.'.join(str(v) for v in lib.version)
    if have != want:
        return f'{lib.path} is HiGHS {have}, highspy is {want}'
    if lib.sizeof_highs_int(None) != ctypes.sizeof(HighsInt):
        return f'HighsInt has {lib.sizeof_highs_int(None)} bytes, this mirror {ctypes.sizeof(HighsInt)}'
    import highspy
    codes = {MODEL_STATUS_OPTIMAL: highspy.HighsModelStatus.kOptimal,
             MODEL_STATUS_INFEASIBLE: highspy.HighsModelStatus.kInfeasible,
             MODEL_STATUS_ITERATION_LIMIT: highspy.HighsModelStatus.kIterationLimit,
             BASIS_STATUS_BASIC: highspy.HighsBasisStatus.kBasic,
             BASIS_STATUS_LOWER: highspy.HighsBasisStatus.kLower}
    for code, status in codes.items():
        if int(status) != code:
            return f'highspy {status} is {int(status)}, this mirror {code}'
    return None


def _check_solve(lib: _Lib) -> str | None:
    """One small LP (free and bounded columns, two-sided rows, two right-hand sides) solved
    through the C API and through highspy: the same status, iterations and point, bit for bit."""
    import scipy.sparse as sp

    from .hot_lp import highs_model, quiet_highs

    rng = np.random.default_rng(11)
    a = sp.csc_matrix(np.hstack((rng.normal(size=(4, 6)), np.eye(4))))
    cost = np.concatenate((np.abs(rng.normal(size=6)), np.zeros(4)))
    col_lo, col_hi = np.concatenate((np.zeros(6), np.full(4, -np.inf))), np.concatenate((np.ones(6), np.full(4, np.inf)))
    row_lo, row_hi = np.full(4, -0.5), np.full(4, 0.5)
    py = quiet_highs()
    py.passModel(highs_model(cost, a, col_lo, col_hi, row_lo, row_hi))
    lp = CApiLp(lib, cost, a, col_lo, col_hi, row_lo, row_hi, iteration_limit=10_000)
    rows = np.arange(2, dtype=np.int32)
    for k in range(2):
        rhs = np.ascontiguousarray(rng.normal(scale=0.3, size=2))
        py.changeRowsBounds(2, rows, rhs, rhs)
        lp.set_equal_rows(rhs)
        py.run()
        lp.run()
        same = (int(py.getModelStatus()) == lp.model_status()
                and int(py.getInfoValue('simplex_iteration_count')[1]) == lp.iterations()
                and np.array_equal(np.asarray(py.getSolution().col_value), lp.solution()))
        if not same:
            return f'a test LP solved through the C API differs from highspy (solve {k})'
    return None


def _load():
    lib = _Lib(str(_library_path()))
    why = _check_version(lib) or _check_solve(lib)
    return (None, why) if why is not None else (lib, None)


_CHECKED = CheckedLibrary(_load, (ImportError, OSError, AttributeError, RuntimeError, ValueError,
                                  metadata.PackageNotFoundError))


def library():
    """The checked C API (a ``_Lib``), or None (then :func:`c_api_unavailable` says why)."""
    return _CHECKED.get()


def c_api_unavailable() -> str | None:
    """Why the C API is not used (None when it is, or before :func:`library` was first asked)."""
    return _CHECKED.unavailable()
