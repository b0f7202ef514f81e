"""A set-up-once OSQP problem, re-solved each step: update q/l/u, warm start, solve.

Two interfaces to the same C solver, with the same calls, so the iterates and the results
are the same bit for bit (``test_osqp_capi.py``):

- ``c_api`` (used when :func:`osqp_capi.c_api` passes its checks): OSQP's public C API
  through ctypes, a few microseconds a step (module :mod:`.osqp_capi`, why and how);
- ``python``: osqp's public Python interface (``osqp.OSQP``: ``setup``, ``update``,
  ``warm_start``, ``solve(raise_error=False)``), whose ``update`` clips into new arrays and
  whose ``solve`` builds a namespace with every info field: 15-30 us a step around a 12 us
  solve at Np = 10 (``docs/leo_mpc_overhead.md``).

``interface`` says which one a problem uses; ``ORBIT_GNC_OSQP_INTERFACE=python`` forces the
Python one (benchmarks, and the tests that compare the two).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from . import osqp_capi

INTERFACES = ('c_api', 'python')


@dataclass
class QpResult:
    status: str
    x: np.ndarray
    y: np.ndarray
    iterations: int
    run_time_s: float


def _vec(v) -> np.ndarray:
    """``v`` as a contiguous float64 array (itself when it already is one)."""
    if type(v) is np.ndarray and v.dtype == np.float64 and v.flags.c_contiguous:
        return v
    return np.ascontiguousarray(v, dtype=np.float64)


def _prepared(P, A, l, u, inf):
    """What ``osqp.OSQP.setup`` makes of its input before its C call: P upper triangular CSC,
    A CSC, sorted indices, l and u clipped to +-OSQP_INFTY."""
    P, A = sp.csc_matrix(P), sp.csc_matrix(A)
    if sp.tril(P, -1).data.size > 0:
        P = sp.triu(P, format='csc')
    P.sort_indices()
    A.sort_indices()
    return P, A, np.maximum(_vec(l), -inf), np.minimum(_vec(u), inf)


class OsqpProblem:
    """Sparse QP min 1/2 x'Px + q'x s.t. l <= Ax <= u, set up once.

    ``interface``: None picks the C API when available (``c_api``), else ``python``;
    the environment variable ``ORBIT_GNC_OSQP_INTERFACE`` overrides None.
    """

    def __init__(self, P, A, l, u, settings: dict, interface: str | None = None):
        inf = osqp.constant('OSQP_INFTY')
        self.inf = inf
        want = interface or os.environ.get('ORBIT_GNC_OSQP_INTERFACE') or 'c_api'
        if want not in INTERFACES:
            raise ValueError(f'OSQP interface {want!r} is invalid: allowed {list(INTERFACES)}')
        lib = osqp_capi.c_api() if want == 'c_api' else None
        P, A, l, u = _prepared(P, A, l, u, inf)
        q = np.zeros(P.shape[0])
        if lib is not None:
            self.interface = 'c_api'
            self._c = osqp_capi.CApiQp(lib, P, q, A, l, u, settings)
        else:
            self.interface = 'python'
            self._c = None
            self._prob = osqp.OSQP()
            self._prob.setup(P=P, q=q, A=A, l=l, u=u, **settings)

    @property
    def c_api_problem(self):
        """The :class:`osqp_capi.CApiQp` behind a ``c_api`` problem (None for ``python``)."""
        return self._c

    def update(self, q, l, u, clipped: bool = False) -> None:
        """New linear cost and bounds; infinite bounds allowed unless ``clipped`` says the
        caller has already clipped l, u to +-``self.inf`` (as ``OSQP.update`` clips them)."""
        if self._c is None:
            self._prob.update(q=q, l=l, u=u)
            return
        if not clipped:
            l, u = np.maximum(l, -self.inf), np.minimum(u, self.inf)
        self._c.update(_vec(q), _vec(l), _vec(u))

    def update_settings(self, **settings) -> None:
        if self._c is None:
            self._prob.update_settings(**settings)
        else:
            self._c.update_settings(**settings)

    def warm_start(self, x) -> None:
        if self._c is None:
            self._prob.warm_start(x=x)
        else:
            self._c.warm_start(_vec(x))

    def solve_raw(self) -> tuple:
        """(status, x, y, iterations, run_time_s) of a solve; a failed solve is a status, not an error."""
        c = self._c
        if c is None:
            res = self._prob.solve(raise_error=False)
            info = res.info
            return info.status, res.x, res.y, int(info.iter), float(info.run_time)
        c.solve()
        info = c.info
        return info.status.decode(), c.x.copy(), c.y.copy(), info.iter, info.run_time

    def solve(self) -> QpResult:
        return QpResult(*self.solve_raw())
