"""OSQP through its public C API (``osqp_api_functions.h``, OSQP 1.x), called with ctypes.

Why: an MPC step at Np = 10 is a 12 us OSQP solve, and the Python interface's ``update`` +
``warm_start`` + ``solve`` add 15-30 us around it (clipped copies, a results namespace with
every info field; ``docs/leo_mpc_overhead.md``). The C API takes pointers and returns a flag.

What: the same library, the same calls. The functions are the C symbols the ``osqp`` wheel's
own extension (``osqp.ext_builtin``) exports, the ones its Python interface calls, so the
iterates and results are the same bit for bit (checked once per process, :func:`c_api`, and
by ``test_osqp_capi.py``). Only public things are used: the C API's functions and the public
structs of ``osqp_api_types.h`` mirrored below, and the Python module's public constants.

The mirror is checked before use, so that another wheel cannot be misread silently: the
settings' field names and default values against the Python interface's ``OSQPSettings``,
the info's field names against its ``OSQPInfo``, and one QP solved both ways. When a check
fails (or the symbols are absent), :func:`c_api` returns None with the reason in
:func:`c_api_unavailable`, and ``OsqpProblem`` uses the Python interface.
"""
from __future__ import annotations

import ctypes
import functools

import numpy as np

from .checked_library import CheckedLibrary

_int = ctypes.c_int          # OSQPInt without OSQP_USE_LONG (checked: ext.OSQP_USE_LONG == 0)
_float = ctypes.c_double     # OSQPFloat without OSQP_USE_FLOAT
_pf = ctypes.POINTER(_float)
_pi = ctypes.POINTER(_int)


class CscMatrix(ctypes.Structure):
    _fields_ = [('m', _int), ('n', _int), ('p', _pi), ('i', _pi), ('x', _pf),
                ('nzmax', _int), ('nz', _int), ('owned', _int)]


class Settings(ctypes.Structure):
    # osqp_api_types.h, OSQPSettings, in order (enums are int)
    _fields_ = [('device', _int), ('linsys_solver', ctypes.c_int),
                ('allocate_solution', _int), ('verbose', _int), ('profiler_level', _int),
                ('warm_starting', _int), ('scaling', _int), ('polishing', _int),
                ('rho', _float), ('rho_is_vec', _int), ('sigma', _float), ('alpha', _float),
                ('cg_max_iter', _int), ('cg_tol_reduction', _int), ('cg_tol_fraction', _float),
                ('cg_precond', ctypes.c_int),
                ('adaptive_rho', _int), ('adaptive_rho_interval', _int),
                ('adaptive_rho_fraction', _float), ('adaptive_rho_tolerance', _float),
                ('max_iter', _int), ('eps_abs', _float), ('eps_rel', _float),
                ('eps_prim_inf', _float), ('eps_dual_inf', _float), ('scaled_termination', _int),
                ('check_termination', _int), ('check_dualgap', _int), ('time_limit', _float),
                ('delta', _float), ('polish_refine_iter', _int)]


class Info(ctypes.Structure):
    _fields_ = [('status', ctypes.c_char * 32), ('status_val', _int), ('status_polish', _int),
                ('obj_val', _float), ('dual_obj_val', _float), ('prim_res', _float),
                ('dual_res', _float), ('duality_gap', _float), ('iter', _int),
                ('rho_updates', _int), ('rho_estimate', _float), ('setup_time', _float),
                ('solve_time', _float), ('update_time', _float), ('polish_time', _float),
                ('run_time', _float), ('primdual_int', _float), ('rel_kkt_error', _float)]


class Solution(ctypes.Structure):
    _fields_ = [('x', _pf), ('y', _pf), ('prim_inf_cert', _pf), ('dual_inf_cert', _pf)]


class Solver(ctypes.Structure):
    _fields_ = [('settings', ctypes.POINTER(Settings)), ('solution', ctypes.POINTER(Solution)),
                ('info', ctypes.POINTER(Info)), ('work', ctypes.c_void_p)]


# Settings the Python interface does not expose (it leaves them at their defaults too).
_NOT_IN_PYTHON = {'allocate_solution', 'profiler_level'}
_ENUMS = {'linsys_solver', 'cg_precond'}
_PAD_BYTES = 4096   # the settings buffer given to the library: room for fields a mirror lacks


class _Lib:
    """The C API's functions, typed (``c_size_t`` for a solver pointer: one register, as in C)."""

    def __init__(self, path: str):
        lib = ctypes.CDLL(path)
        sz, vp = ctypes.c_size_t, ctypes.c_void_p
        self.set_default_settings = _fn(lib.osqp_set_default_settings, None, [vp])
        self.setup = _fn(lib.osqp_setup, _int, [ctypes.POINTER(ctypes.POINTER(Solver)),
                                                 ctypes.POINTER(CscMatrix), vp,
                                                 ctypes.POINTER(CscMatrix), vp, vp, _int, _int, vp])
        self.solve = _fn(lib.osqp_solve, _int, [sz])
        self.warm_start = _fn(lib.osqp_warm_start, _int, [sz, vp, vp])
        self.update_data_vec = _fn(lib.osqp_update_data_vec, _int, [sz, vp, vp, vp])
        self.update_rho = _fn(lib.osqp_update_rho, _int, [sz, _float])
        self.update_settings = _fn(lib.osqp_update_settings, _int, [sz, vp])
        self.cleanup = _fn(lib.osqp_cleanup, _int, [sz])


def _fn(f, restype, argtypes):
    f.restype, f.argtypes = restype, argtypes
    return f


def _csc(mat, keep: list) -> CscMatrix:
    """An OSQPCscMatrix over ``mat``'s arrays (kept alive in ``keep`` until the setup returns)."""
    p = np.ascontiguousarray(mat.indptr, dtype=np.int32)
    i = np.ascontiguousarray(mat.indices, dtype=np.int32)
    x = np.ascontiguousarray(mat.data, dtype=np.float64)
    keep += [p, i, x]
    m, n = mat.shape
    return CscMatrix(m, n, p.ctypes.data_as(_pi), i.ctypes.data_as(_pi), x.ctypes.data_as(_pf),
                     int(x.size), -1, 0)


class CApiQp:
    """One OSQP problem set up and solved through the C API (see module docstring).

    ``setup`` takes what ``osqp.OSQP.setup`` takes after its own checks (P upper triangular
    CSC with sorted indices, A CSC, l and u already clipped to +-OSQP_INFTY) and applies the
    settings as it does (defaults, then the given fields, then ``rho`` by ``osqp_update_rho``).
    Vectors passed to :meth:`update` and :meth:`warm_start` must be float64 and contiguous.
    """

    def __init__(self, lib: _Lib, P, q, A, l, u, settings: dict):
        self._lib = lib
        buf = (ctypes.c_char * _PAD_BYTES)()
        lib.set_default_settings(ctypes.addressof(buf))
        self._settings_buf = buf
        _apply(Settings.from_buffer(buf), settings)
        keep = []
        p_csc, a_csc = _csc(P, keep), _csc(A, keep)
        q, l, u = (np.ascontiguousarray(v, dtype=np.float64) for v in (q, l, u))
        solver = ctypes.POINTER(Solver)()
        flag = lib.setup(ctypes.byref(solver), ctypes.byref(p_csc), q.ctypes.data,
                         ctypes.byref(a_csc), l.ctypes.data, u.ctypes.data, A.shape[0], P.shape[0],
                         ctypes.addressof(buf))
        if flag != 0 or not solver:
            raise RuntimeError(f'osqp_setup failed with error flag {flag}')
        self._solver_ptr = solver   # the OSQPSolver* osqp_setup gave (ours to free)
        self.handle = ctypes.cast(solver, ctypes.c_void_p).value
        if 'rho' in settings:
            lib.update_rho(self.handle, float(settings['rho']))
        self.n, self.m = P.shape[0], A.shape[0]
        sol = solver.contents.solution.contents
        # Views on the solver's own solution vectors: overwritten by each solve (copy to keep).
        self.x = np.ctypeslib.as_array(sol.x, shape=(self.n,))
        self.y = np.ctypeslib.as_array(sol.y, shape=(self.m,))
        self.info = solver.contents.info.contents
        # The same OSQPInfo as int32 and float64 arrays, and where status_val, iter and
        # run_time lie in them (for compiled code that reads them: mpc_fused).
        addr, size = ctypes.addressof(self.info), ctypes.sizeof(Info)
        self.info_i32 = np.ctypeslib.as_array((ctypes.c_int32 * (size // 4)).from_address(addr))
        self.info_f64 = np.ctypeslib.as_array((ctypes.c_double * (size // 8)).from_address(addr))
        self.status_names: dict = {}   # status_val -> OSQP's string, as the solves meet them
        self.info_index = np.array([Info.status_val.offset // 4, Info.iter.offset // 4,
                                    Info.run_time.offset // 8], dtype=np.int64)

    def status_name(self, status_val: int) -> str:
        """OSQP's status string of ``status_val`` (the last solve's, read once per value)."""
        name = self.status_names.get(status_val)
        if name is None:
            name = self.info.status.decode()
            if self.info.status_val == status_val:
                self.status_names[status_val] = name
        return name

    def update_settings(self, **settings) -> None:
        """Change settings after setup, as ``osqp.OSQP.update_settings`` does (``rho`` by
        ``osqp_update_rho``; the others by ``osqp_update_settings``)."""
        if 'rho' in settings:
            self._lib.update_rho(self.handle, float(settings['rho']))
        rest = {k: v for k, v in settings.items() if k != 'rho'}
        if rest:
            _apply(Settings.from_buffer(self._settings_buf), rest)
            flag = self._lib.update_settings(self.handle, ctypes.addressof(self._settings_buf))
            if flag != 0:
                raise ValueError(f'osqp_update_settings refused {rest} (error flag {flag})')

    def update(self, q, l, u) -> None:
        """New q, l, u (contiguous float64; l, u within +-OSQP_INFTY).

        Data OSQP refuses (l > u somewhere) raises ValueError; the Python interface prints
        OSQP's error line and goes on with the old data."""
        flag = self._lib.update_data_vec(self.handle, q.ctypes.data, l.ctypes.data, u.ctypes.data)
        if flag != 0:
            raise ValueError(f'osqp_update_data_vec refused the data (error flag {flag}: '
                             'l > u in some row?)')

    def warm_start(self, x) -> None:
        self._lib.warm_start(self.handle, x.ctypes.data, None)

    def solve(self) -> int:
        """Solve; returns the C error flag (the status is in ``info``)."""
        return self._lib.solve(self.handle)

    def __del__(self):
        handle = getattr(self, 'handle', None)
        if handle:
            self._lib.cleanup(handle)
            self.handle = None


def _apply(s: Settings, settings: dict) -> None:
    """Set the named fields of ``s`` (``rho`` is left to ``osqp_update_rho``)."""
    for name, value in settings.items():
        if name == 'rho':
            continue
        if name not in _settable():
            raise ValueError(f'OSQP setting {name!r} is not one of {sorted(_settable())}')
        setattr(s, name, value)


@functools.lru_cache(maxsize=1)
def _settable() -> frozenset:
    return frozenset(name for name, _ in Settings._fields_) - {'device', 'allocate_solution'}


def _check_mirror(lib: _Lib, ext) -> str | None:
    """None when the mirrored structs match what the Python interface shows; else why not."""
    if int(ext.OSQP_USE_LONG) != 0 or int(ext.OSQP_USE_FLOAT) != 0:
        return f'osqp built with OSQP_USE_LONG={ext.OSQP_USE_LONG}, OSQP_USE_FLOAT={ext.OSQP_USE_FLOAT}'
    py_settings = ext.OSQPSettings()
    ext.osqp_set_default_settings(py_settings)
    names = {k for k in ext.OSQPSettings.__dict__ if not k.startswith('_')}
    ours = {name for name, _ in Settings._fields_}
    if names != ours - _NOT_IN_PYTHON:
        return f'OSQPSettings fields differ: {sorted(names ^ (ours - _NOT_IN_PYTHON))}'
    buf = (ctypes.c_char * _PAD_BYTES)()
    lib.set_default_settings(ctypes.addressof(buf))
    s = Settings.from_buffer(buf)
    for name in sorted(names):
        want = getattr(py_settings, name)
        want = int(want) if name in _ENUMS else want
        if getattr(s, name) != want:
            return f'OSQPSettings.{name}: C {getattr(s, name)!r} against Python {want!r}'
    info_names = {k for k in ext.OSQPInfo.__dict__ if not k.startswith('_')}
    if info_names != {name for name, _ in Info._fields_}:
        return f'OSQPInfo fields differ: {sorted(info_names ^ {n for n, _ in Info._fields_})}'
    return None


def _check_solve(lib: _Lib) -> str | None:
    """One small QP (an active bound, warm started, a second solve) both ways, bit for bit."""
    import osqp
    import scipy.sparse as sp

    rng = np.random.default_rng(7)
    m_half = rng.normal(size=(6, 6))
    P = sp.csc_matrix(np.triu(m_half @ m_half.T + np.eye(6)))
    A = sp.csc_matrix(np.vstack((np.eye(6), rng.normal(size=(4, 6)))))
    l, u = -0.3 * np.ones(10), 0.3 * np.ones(10)
    settings = {'eps_abs': 1e-8, 'eps_rel': 1e-8, 'verbose': False, 'check_termination': 5}
    py = osqp.OSQP()
    py.setup(P=P, q=np.zeros(6), A=A, l=l, u=u, **settings)
    qp = CApiQp(lib, P, np.zeros(6), A, l, u, settings)
    for k in range(2):
        q = rng.normal(size=6)
        py.update(q=q, l=l, u=u)
        qp.update(q, l, u)
        x0 = np.full(6, 0.1 * k)
        py.warm_start(x=x0)
        qp.warm_start(x0)
        res = py.solve(raise_error=False)
        qp.solve()
        same = (np.array_equal(res.x, qp.x) and np.array_equal(res.y, qp.y)
                and res.info.iter == qp.info.iter and res.info.status_val == qp.info.status_val)
        if not same:
            return f'a test QP solved through the C API differs from the Python interface (solve {k})'
    return None


def _load():
    import osqp.ext_builtin as ext
    lib = _Lib(ext.__file__)
    why = _check_mirror(lib, ext) or _check_solve(lib)
    return (None, why) if why is not None else (lib, None)


_CHECKED = CheckedLibrary(_load, (ImportError, OSError, AttributeError, RuntimeError, ValueError))


def c_api():
    """The checked C API (a ``_Lib``), or None (then :func:`c_api_unavailable` says why)."""
    return _CHECKED.get()


def c_api_unavailable() -> str | None:
    """Why the C API is not used (None when it is, or before :func:`c_api` was first asked)."""
    return _CHECKED.unavailable()
