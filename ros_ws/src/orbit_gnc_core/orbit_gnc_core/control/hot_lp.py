"""One persistent HiGHS model of a :class:`~.fuel_lp.FuelLp`, re-solved from its last basis.

The fuel MPC solves the same LP every step with new dynamics rows' bounds (the measured state
and the disturbance move only the right-hand side). scipy's ``milp`` builds and checks a new
HiGHS model on every call (about 1 ms at N = 10, half the step); here the model is passed once
and each solve changes only those bounds, so HiGHS starts from the previous optimal basis (a
hot start: in station keeping, 0 simplex iterations). highspy is HiGHS's own Python package;
only its public methods are used (``passModel``, ``changeRowsBounds``, ``run``,
``getModelStatus``, ``getSolution``, ``getBasicVariables``, ``getBasisSolve``, ``getRunTime``,
``getInfoValue``).

Where HiGHS would stop after 0 iterations, ``run()`` is not called: the last optimal basis,
through HiGHS's own factorisation of it (``getBasisSolve``, :mod:`.basis_resolve`), gives the
new basic solution, which is optimal whenever it keeps every bound (the cost and the matrix
have not changed). Only when it breaks one does HiGHS run. ``HotResult.from_basis`` says which;
``ORBIT_GNC_FUEL_BASIS=0`` turns it off.

Measured in ``bench/bench_leo.py`` (tables (c) and (e), docs/leo_frontier.md).
"""
from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from dataclasses import dataclass

import highspy
import numpy as np

from .basis_resolve import BasisResolve

_HEADER_LOCK = threading.Lock()
_header_done = False


@contextlib.contextmanager
def _stdout_silenced():
    """Point file descriptor 1 at /dev/null for the duration (C++ writes bypass sys.stdout)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, 'wb') as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def quiet_highs() -> highspy.Highs:
    """A ``highspy.Highs`` with logging off and one thread.

    Why the redirect: highspy's constructor registers its callbacks, a HiGHS call that prints the
    licence header (once per process) before any option can be set, and ``output_flag`` only
    silences what comes after (HiGHS issue #1702). So the first construction in a process runs
    with stdout pointed at /dev/null. One thread: the MPC runs beside the plant and the recorder
    on a small machine, and a single-threaded simplex is deterministic.
    """
    global _header_done
    with _HEADER_LOCK:
        if _header_done:
            h = highspy.Highs()
        else:
            with _stdout_silenced():
                h = highspy.Highs()
            _header_done = True
    h.setOptionValue('output_flag', False)
    h.setOptionValue('threads', 1)
    return h


@dataclass(frozen=True)
class HotResult:
    """One solve. ``status``: 0 optimal, 2 infeasible, 1 anything else (as scipy's ``milp``)."""
    status: int
    x: np.ndarray | None
    message: str
    own_ms: float          # HiGHS's own run clock (getRunTime) over this solve [ms]
    run_call_ms: float     # wall time of the run() call into the library [ms]
    iterations: int        # simplex iterations of this solve
    from_basis: bool = False   # the last optimal basis's solution, HiGHS not called (0, 0, 0 above)


_STATUS = {highspy.HighsModelStatus.kOptimal: 0, highspy.HighsModelStatus.kInfeasible: 2}


def highs_model(cost, a, col_lo, col_hi, row_lo, row_hi) -> highspy.HighsLp:
    """The LP min cost' x, col_lo <= x <= col_hi, row_lo <= a x <= row_hi (``a`` sparse; inf
    entries: unbounded) as a HiGHS model."""
    a = a.tocsc()
    inf = highspy.kHighsInf
    model = highspy.HighsLp()
    model.num_col_, model.num_row_ = a.shape[1], a.shape[0]
    model.col_cost_ = np.asarray(cost, dtype=float)
    model.col_lower_, model.col_upper_ = np.maximum(col_lo, -inf), np.minimum(col_hi, inf)
    model.row_lower_, model.row_upper_ = np.maximum(row_lo, -inf), np.minimum(row_hi, inf)
    model.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    model.a_matrix_.start_, model.a_matrix_.index_, model.a_matrix_.value_ = a.indptr, a.indices, a.data
    return model


def highs_lp(lp, row_lo, row_hi, feasibility: bool = False) -> highspy.HighsLp:
    """``lp`` (a :class:`~.fuel_lp.FuelLp`) as a HiGHS model with rows ``row_lo <= A x <= row_hi``;
    ``feasibility``: zero cost."""
    return highs_model(np.zeros(lp.n_var) if feasibility else lp.cost, lp.A, lp.lb, lp.ub, row_lo, row_hi)


class HotLp:
    """The LP ``lp`` held in one HiGHS model; ``feasibility``: zero cost (any feasible point).

    Examples
    --------
    >>> from orbit_gnc_core.control.cw_model import discretise_cw
    >>> from orbit_gnc_core.control.fuel_lp import FuelLp
    >>> lp = FuelLp(discretise_cw(1.1e-3, 60.0, 100.0), [0.2] * 3, 50, [0.0, None, None])
    >>> hot = HotLp(lp)
    >>> res = hot.solve([1000.0, 1000.0, 1000.0, 0, 0, 0])
    >>> bool(res.status == 0 and abs(lp.delta_v_m_s(res.x) - lp.delta_v_m_s(lp.solve(
    ...     [1000.0, 1000.0, 1000.0, 0, 0, 0]).x)) < 1e-9)
    True
    """

    def __init__(self, lp, feasibility: bool = False, reuse_basis: bool | None = None):
        self.lp = lp
        self._h = quiet_highs()
        self._h.passModel(highs_lp(lp, lp.row_lo, lp.row_hi, feasibility))
        self._rows = np.arange(6 * lp.n, dtype=np.int32)
        self._rhs = np.empty(6 * lp.n)
        # None: on unless ORBIT_GNC_FUEL_BASIS=0 (benchmarks and the tests that compare)
        self.reuse_basis = (os.environ.get('ORBIT_GNC_FUEL_BASIS', '1') != '0' if reuse_basis is None
                            else bool(reuse_basis))
        self._optimal = None      # (x, rhs) of HiGHS's last run when optimal
        self._basis = None        # its basis as a BasisResolve, once asked for
        self.basis_solves = 0     # solves answered from it

    def _last_basis(self):
        """HiGHS's last optimal basis as a :class:`BasisResolve` (built at the first solve after
        the run that found it: a plan used once never pays for it); None without one."""
        if self._basis is None and self._optimal is not None:
            h, lp = self._h, self.lp
            status, basic = h.getBasicVariables()
            if status != highspy.HighsStatus.kOk:
                self._optimal = None
                return None
            self._basis = BasisResolve(lp.A, lp.lb, lp.ub, lp.row_lo, lp.row_hi, *self._optimal, basic,
                                       lambda b: h.getBasisSolve(b)[1], 6 * lp.n)
        return self._basis

    def solve(self, x0, d=None) -> HotResult:
        """Solve from measured state ``x0`` [m, m/s] with disturbance ``d`` [m/s^2] held."""
        h = self._h
        rhs = self.lp.dynamics_rhs(x0, d, out=self._rhs)
        basis = self._last_basis() if self.reuse_basis else None
        if basis is not None:
            x = basis.solve(rhs)
            if x is not None:
                self.basis_solves += 1
                return HotResult(0, x, 'Optimal', 0.0, 0.0, 0, True)
        h.changeRowsBounds(rhs.size, self._rows, rhs, rhs)
        own0 = h.getRunTime()
        t0 = time.perf_counter()
        h.run()
        call_ms = 1e3 * (time.perf_counter() - t0)
        own_ms = 1e3 * (h.getRunTime() - own0)
        model_status = h.getModelStatus()
        status = _STATUS.get(model_status, 1)
        x = np.asarray(h.getSolution().col_value) if status == 0 else None
        # The basis is tried at the next solve only when it has held one step already (HiGHS
        # kept it, 0 iterations): where it changes each step, trying it costs more than it saves.
        iterations = int(h.getInfoValue('simplex_iteration_count')[1])
        stable = x is not None and iterations == 0
        self._optimal, self._basis = ((x, rhs.copy()) if stable else None), None
        return HotResult(status, x, h.modelStatusToString(model_status), own_ms, call_ms, iterations)
