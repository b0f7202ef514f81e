"""One persistent HiGHS model of a :class:`~.fuel_lp.FuelLp`, re-solved from its last basis.

The fuel MPC solves the same LP every step with new dynamics rows' bounds (the measured state
and the disturbance move only the right-hand side). scipy's ``milp`` builds and checks a new
HiGHS model on every call (about 1 ms at N = 10, half the step); here the model is passed once
and each solve changes only those bounds, so HiGHS starts from the previous optimal basis (a
hot start: in station keeping, 0 simplex iterations).

Two interfaces to the same library (``ORBIT_GNC_HIGHS_INTERFACE``, :func:`interface`): HiGHS's C
API (:mod:`.highs_capi`; the fuel MPC's step is then one compiled call, :mod:`.fuel_fused`), the
default, and highspy, HiGHS's own Python package (public methods only: ``passModel``,
``changeRowsBounds``, ``run``, ``getModelStatus``, ``getSolution``, ``getRunTime``,
``getInfoValue``), used when the C API's check fails. Both give the same points bit for bit
(``test_hot_lp.py``).

Measured in ``bench/bench_leo.py`` (tables (c) and (d), docs/leo_frontier.md).
"""
from __future__ import annotations

import contextlib
import functools
import os
import sys
import threading
import time
from typing import NamedTuple

import highspy
import numpy as np

from . import fuel_fused, highs_capi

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


class HotResult(NamedTuple):
    """One solve. ``status``: 0 optimal, 2 infeasible, 1 anything else (as scipy's ``milp``).
    (A named tuple: made every step, three times faster to build than a frozen dataclass.)"""
    status: int
    x: np.ndarray | None
    message: str
    own_ms: float          # HiGHS's own run clock (getRunTime) over this solve [ms]
    run_call_ms: float     # wall time of the call into the library [ms]
    iterations: int        # simplex iterations of this solve
    restarted: bool = False    # the hot start hit the iteration limit and was solved again from scratch


_STATUS = {int(highspy.HighsModelStatus.kOptimal): 0, int(highspy.HighsModelStatus.kInfeasible): 2}
_ITERATION_LIMIT = int(highspy.HighsModelStatus.kIterationLimit)


def iteration_limit(n_rows: int, n_cols: int) -> int:
    """Simplex iterations allowed to one solve: 4 per row and column, at least 5,000 (the fuel
    MPC's LPs take 0 to about 900). HiGHS 1.15.1, hot started on an infeasible bisection LP of
    ``mpc_fuel_eq17_all`` (N = 60: 360 rows, 720 columns), took 6.9 million iterations, 65 s, to
    say so; solved again from scratch it takes a few hundred (docs/leo_frontier.md)."""
    return max(5_000, 4 * (n_rows + n_cols))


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


class _HighspyLp:
    """The LP in a ``highspy.Highs`` (the fallback when the C API is not used; the same methods as
    :class:`~.highs_capi.CApiLp`)."""

    def __init__(self, cost, a, col_lo, col_hi, row_lo, row_hi, iteration_limit: int):
        self._h = quiet_highs()
        self._h.setOptionValue('simplex_iteration_limit', int(iteration_limit))
        self._h.passModel(highs_model(cost, a, col_lo, col_hi, row_lo, row_hi))
        self._rows = {}

    def set_equal_rows(self, values):
        rows = self._rows.get(values.size)
        if rows is None:
            rows = self._rows[values.size] = np.arange(values.size, dtype=np.int32)
        self._h.changeRowsBounds(values.size, rows, values, values)

    def run(self):
        return int(self._h.run())

    def model_status(self) -> int:
        return int(self._h.getModelStatus())

    def clear_solver(self) -> None:
        self._h.clearSolver()

    def solution(self):
        return np.asarray(self._h.getSolution().col_value)

    def run_time_s(self) -> float:
        return self._h.getRunTime()

    def iterations(self) -> int:
        return int(self._h.getInfoValue('simplex_iteration_count')[1])

    def basis(self):
        b = self._h.getBasis()
        return (np.array([int(v) for v in b.col_status], dtype=np.int32),
                np.array([int(v) for v in b.row_status], dtype=np.int32))

    def set_basis(self, cols, rows) -> bool:
        b = highspy.HighsBasis()
        b.col_status = [highspy.HighsBasisStatus(int(v)) for v in cols]
        b.row_status = [highspy.HighsBasisStatus(int(v)) for v in rows]
        b.valid = True
        return self._h.setBasis(b) != highspy.HighsStatus.kError


def interface() -> str:
    """'c_api' (HiGHS's C API, :mod:`.highs_capi`, the fuel MPC's step compiled whole:
    :mod:`.fuel_fused`) or 'python' (highspy): ``ORBIT_GNC_HIGHS_INTERFACE`` chooses, c_api by
    default when its check passes."""
    if os.environ.get('ORBIT_GNC_HIGHS_INTERFACE', 'c_api') == 'python':
        return 'python'
    return 'c_api' if highs_capi.library() is not None else 'python'


@functools.lru_cache(maxsize=None)
def status_message(code: int) -> str:
    """HiGHS's text for the model status ``code`` ('Optimal', 'Infeasible', ...)."""
    return quiet_highs().modelStatusToString(highspy.HighsModelStatus(code))


def shifted_basis(lp, prev, cols, rows):
    """``prev``'s basis (HiGHS's column and row statuses) moved one step on, as a basis of ``lp``;
    None unless ``prev`` is ``lp`` one step longer (the same model, form and sides).

    The first step's columns (w+_0, w-_0, z_1, its slacks unless they are the plan's peak slacks)
    and rows (its dynamics and bound rows) are left out. A basis needs one basic variable per
    row, and the first step may have held one or two more basic columns than rows (a first move
    off its bounds). Then that many rows' logicals are made basic, the last steps' first. With
    one too few, the last basic moves are set to their lower bound. HiGHS replaces any column that leaves the basis matrix singular.
    """
    m, n = prev.n, lp.n
    if not (lp.soft and prev.soft and m == n + 1 and prev.model is lp.model and prev.sides == lp.sides
            and prev.bound_slack == lp.bound_slack and np.array_equal(prev.u_max_N, lp.u_max_N)):
        return None
    ns = len(prev.sides)
    first_slack = prev.off_s if lp.bound_slack == 'peak' else prev.off_s + ns   # peak: shared by all steps
    c = np.concatenate((cols[3:3 * m], cols[3 * m + 3:6 * m], cols[prev.off_z + 6:prev.off_s],
                        cols[first_slack:prev.off_e], cols[prev.off_e:]))
    r = np.concatenate((rows[6:6 * m], rows[6 * m:6 * m + 6], rows[6 * m + 6 + ns:]))
    if c.size != lp.n_var or r.size != lp.row_lo.size:
        return None
    basic = highs_capi.BASIS_STATUS_BASIC
    deficit = r.size - int(np.count_nonzero(c == basic) + np.count_nonzero(r == basic))
    if deficit > 0:
        r[np.flatnonzero(r != basic)[::-1][:deficit]] = basic
    elif deficit < 0:
        c[np.flatnonzero(c[:6 * n] == basic)[::-1][:-deficit]] = highs_capi.BASIS_STATUS_LOWER
    return c, r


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

    def __init__(self, lp, feasibility: bool = False):
        self.lp = lp
        self.interface = interface()
        cost = np.zeros(lp.n_var) if feasibility else lp.cost
        args = (cost, lp.A, lp.lb, lp.ub, lp.row_lo, lp.row_hi, iteration_limit(*lp.A.shape))
        lib = highs_capi.library() if self.interface == 'c_api' else None
        self._lp = highs_capi.CApiLp(lib, *args) if lib is not None else _HighspyLp(*args)
        self._rhs = np.empty(6 * lp.n)
        self.optimal = False      # the last solve was optimal (its basis is one to start from)
        self._row = self._keep = None
        if lib is not None and lp.soft and not feasibility:
            self._iter_out = np.zeros(1, dtype=np.int32)
            self._row, self._keep = fuel_fused.step_row(lib, self._lp, lp, self._rhs, self._iter_out)

    def solve(self, x0, d=None) -> HotResult:
        """Solve from measured state ``x0`` [m, m/s] with disturbance ``d`` [m/s^2] held."""
        hl = self._lp
        hl.set_equal_rows(self.lp.dynamics_rhs(x0, d, out=self._rhs))
        own0 = hl.run_time_s()
        t0 = time.perf_counter()
        hl.run()
        code, iterations = hl.model_status(), hl.iterations()
        return self._finish(code, iterations, own0, t0)

    def _finish(self, code: int, iterations: int, own0_s: float, t0: float) -> HotResult:
        """The result of the run that ended with ``code`` after ``iterations`` (HiGHS's clock
        read ``own0_s`` and the wall clock ``t0`` before it). A stalled hot start (the iteration
        limit) is solved once more, from scratch, first: the rows are already set."""
        hl = self._lp
        restarted = code == _ITERATION_LIMIT
        if restarted:
            hl.clear_solver()
            hl.run()
            code = hl.model_status()
            iterations += hl.iterations()
        call_ms = 1e3 * (time.perf_counter() - t0)
        own_ms = 1e3 * (hl.run_time_s() - own0_s)
        return self._result(code, hl.solution, own_ms, call_ms, iterations, restarted)

    def _result(self, code: int, solution, own_ms: float, call_ms: float, iterations: int,
                restarted: bool = False) -> HotResult:
        """The HotResult of a run that ended with model status ``code`` (``solution()``: its
        point, read only when optimal); notes whether its basis is one to start from."""
        status = _STATUS.get(code, 1)
        self.optimal = status == 0
        return HotResult(status, solution() if status == 0 else None, status_message(code), own_ms, call_ms,
                         iterations, restarted)

    def start_from(self, prev: 'HotLp') -> bool:
        """Start the next solve from ``prev``'s last basis moved one step on, when ``prev`` holds
        the same LP one step longer (the manoeuvre's countdown: N + 1, then N). The plan of N + 1
        steps, flown one step, is a plan of N steps: its basis, less the first step's columns and
        rows, is a basis of the shorter LP, and HiGHS starts there instead of from scratch
        (measured: 0 simplex iterations, not 138, at N = 50; docs/leo_frontier.md). False, and
        the next solve starts as before, when it does not apply or HiGHS refuses the basis."""
        if not prev.optimal:
            return False
        shifted = shifted_basis(self.lp, prev.lp, *prev._lp.basis())
        return shifted is not None and self._lp.set_basis(*shifted)

    def _summary(self, res: HotResult):
        lp = self.lp
        if res.status != 0:
            return None
        return fuel_fused.plan_summary(res.x, lp.n, lp.off_s, lp.off_e, lp.cost, lp.scale, lp.u_max_N)

    def solve_summary(self, x0, d) -> tuple[HotResult, tuple | None]:
        """:meth:`solve` of the soft LP from ``x0`` (6,) and ``d`` (3,) (float64 arrays), and
        ``fuel_fused.plan_summary`` of its solution (None unless optimal). With the C API it is
        one compiled call (:func:`.fuel_fused.lp_step`), ``run_call_ms`` then its wall time."""
        if self._row is None:
            res = self.solve(x0, d)
            return res, self._summary(res)
        x = np.empty(self.lp.n_var)
        t0 = time.perf_counter()
        code, own_s, iterations, summary = fuel_fused.lp_step(self._row, x0, d, x)
        if code == _ITERATION_LIMIT:     # a stalled hot start: solved again from scratch (_finish)
            res = self._finish(code, iterations, self._lp.run_time_s() - own_s, t0)
            return res, self._summary(res)
        res = self._result(code, lambda: x, 1e3 * own_s, 1e3 * (time.perf_counter() - t0), iterations)
        return res, (summary if res.status == 0 else None)
