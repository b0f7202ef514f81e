"""The fuel MPC's LP step as one compiled call: right-hand side, HiGHS's hot start, the plan's summary.

Each step of the fuel MPC changes only the dynamics rows' right-hand side of its LP
(:mod:`.fuel_lp`) and re-solves from the last basis. Here one numba function forms that
right-hand side from the measured state and the disturbance, calls HiGHS's C API
(``Highs_changeRowsBoundsByRange``, ``Highs_run``, ``Highs_getModelStatus``,
``Highs_getSolution``, ``Highs_getRunTime``, ``Highs_getIntInfoValue``) at the addresses
:mod:`.highs_capi` resolved, and reads from the solution what the controller reports: the
first thrust, the terminal miss, the largest slack and the planned delta-v.

The right-hand side is :func:`dynamics_rhs`, the kernel that ``FuelLp.dynamics_rhs`` also uses,
so the compiled step and the Python step pose the same LP bit for bit, and HiGHS returns the
same point (``test_hot_lp.py``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import carray, njit

from .ccall import buffer_address, call1, call1_f64, call3, call5, call_piipp, f64_ptr, i32_ptr
from .highs_capi import MODEL_STATUS_OPTIMAL

# Entries of the step row (one int64 array, :func:`step_row`).
R_SET_ROWS, R_RUN, R_STATUS, R_SOLUTION, R_RUN_TIME, R_INT_INFO = 0, 1, 2, 3, 4, 5   # C functions
R_HANDLE = 6                                                   # the Highs*
R_RHS, R_A, R_BD, R_SCALE, R_COST, R_U_MAX = 7, 8, 9, 10, 11, 12   # buffer addresses
R_ITER_NAME, R_ITER_OUT = 13, 14                               # "simplex_iteration_count", its int32
R_N, R_N_VAR, R_OFF_S, R_OFF_E = 15, 16, 17, 18                # sizes and offsets (fuel_lp layout)
N_ROW = 19


@njit(cache=True)
def dynamics_rhs(a, bd, scale, x0, d, out):
    """out (6 N,) = the dynamics rows' right-hand side: Bd d in every block, plus A (scale x0)
    in the first (row by row, left to right: one summation order, compiled or not)."""
    n_blocks = out.shape[0] // 6
    for i in range(6):
        s = 0.0
        for j in range(3):
            s += bd[i, j] * d[j]
        for k in range(n_blocks):
            out[6 * k + i] = s
    for i in range(6):
        s = 0.0
        for j in range(6):
            s += a[i, j] * (scale[j] * x0[j])
        out[i] += s


@njit(cache=True)
def _clip(u, limit):
    """``u`` within +-limit; a NaN stays NaN (for the caller's finiteness check)."""
    if math.isfinite(u):
        return min(max(u, -limit), limit)
    return u


@njit(cache=True)
def plan_summary(x, n, off_s, off_e, cost, scale, u_max):
    """(u0, u1, u2 [N], terminal miss [m], [m/s], largest slack [m], planned delta-v [m/s]) of
    the soft LP's solution ``x`` (``FuelLp.first_thrust_N`` clipped to +-u_max where finite: HiGHS
    keeps the thrust variables' bounds to its tolerance; ``terminal_miss``, ``max_slack_m``,
    ``delta_v_m_s``)."""
    u0 = _clip((x[0] - x[3 * n]) * u_max[0], u_max[0])
    u1 = _clip((x[1] - x[3 * n + 1]) * u_max[1], u_max[1])
    u2 = _clip((x[2] - x[3 * n + 2]) * u_max[2], u_max[2])
    miss_pos, miss_vel = 0.0, 0.0
    for i in range(6):
        e = abs(x[off_e + i] - x[off_e + 6 + i]) / scale[i]
        if i < 3:
            miss_pos = max(miss_pos, e)
        else:
            miss_vel = max(miss_vel, e)
    slack = 0.0
    for i in range(off_s, off_e):
        slack = max(slack, x[i])
    dv = 0.0
    for i in range(6 * n):
        dv += cost[i] * abs(x[i])
    return u0, u1, u2, miss_pos, miss_vel, slack / scale[0], dv


@njit(cache=True)
def lp_step(row, x0, d, x_out):
    """One hot solve of the soft LP from state ``x0`` [m, m/s] and disturbance ``d`` [m/s^2].

    Returns (model_status, HiGHS's own time [s], simplex iterations, and, when the status is
    optimal, :func:`plan_summary`'s tuple of seven values, else zeros). ``x_out`` (n_var,) receives
    the solution when optimal.
    """
    n, n_var = row[R_N], row[R_N_VAR]
    rhs = carray(f64_ptr(row[R_RHS]), (6 * n,))
    dynamics_rhs(carray(f64_ptr(row[R_A]), (6, 6)), carray(f64_ptr(row[R_BD]), (6, 3)),
                 carray(f64_ptr(row[R_SCALE]), (6,)), x0, d, rhs)
    h = row[R_HANDLE]
    call_piipp(row[R_SET_ROWS], h, 0, 6 * n - 1, row[R_RHS], row[R_RHS])
    t0 = call1_f64(row[R_RUN_TIME], h)
    call1(row[R_RUN], h)
    own_s = call1_f64(row[R_RUN_TIME], h) - t0
    status = call1(row[R_STATUS], h)
    call3(row[R_INT_INFO], h, row[R_ITER_NAME], row[R_ITER_OUT])
    iters = carray(i32_ptr(row[R_ITER_OUT]), (1,))[0]
    if status != MODEL_STATUS_OPTIMAL:
        return status, own_s, iters, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    call5(row[R_SOLUTION], h, x_out.ctypes.data, 0, 0, 0)
    return status, own_s, iters, plan_summary(
        x_out, n, row[R_OFF_S], row[R_OFF_E], carray(f64_ptr(row[R_COST]), (n_var,)),
        carray(f64_ptr(row[R_SCALE]), (6,)), carray(f64_ptr(row[R_U_MAX]), (3,)))


def _address(a: np.ndarray, dtype, shape) -> int:
    return buffer_address(a, dtype, shape, 'fuel_fused.step_row')


def step_row(lib, capi_lp, lp, rhs, iter_out) -> tuple[np.ndarray, tuple]:
    """:func:`lp_step`'s row for the checked ``highs_capi._Lib`` ``lib``, the ``CApiLp``
    ``capi_lp`` holding the soft ``FuelLp`` ``lp``, the (6 N,) right-hand side buffer ``rhs`` and
    the (1,) int32 ``iter_out``; returns (row, the arrays it points into: keep them alive)."""
    n = lp.n
    a, bd, scale = (np.ascontiguousarray(v, dtype=np.float64) for v in (lp.a, lp.bd, lp.scale))
    cost, u_max = np.ascontiguousarray(lp.cost), np.ascontiguousarray(lp.u_max_N)
    row = np.zeros(N_ROW, dtype=np.int64)
    names = ('change_rows_bounds_by_range', 'run', 'get_model_status', 'get_solution', 'get_run_time',
             'get_int_info')
    row[R_SET_ROWS:R_INT_INFO + 1] = [lib.address(name) for name in names]
    row[R_HANDLE] = capi_lp.handle
    for k, arr, shape in ((R_RHS, rhs, (6 * n,)), (R_A, a, (6, 6)), (R_BD, bd, (6, 3)), (R_SCALE, scale, (6,)),
                          (R_COST, cost, (lp.n_var,)), (R_U_MAX, u_max, (3,))):
        row[k] = _address(arr, np.float64, shape)
    row[R_ITER_NAME] = _address(capi_lp.iterations_name, np.uint8, capi_lp.iterations_name.shape)
    row[R_ITER_OUT] = _address(iter_out, np.int32, (1,))
    row[R_N], row[R_N_VAR], row[R_OFF_S], row[R_OFF_E] = n, lp.n_var, lp.off_s, lp.off_e
    return row, (a, bd, scale, cost, u_max, rhs, iter_out, capi_lp.iterations_name)
