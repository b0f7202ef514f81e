"""The paper-form MPC's hard-QP step as one compiled call: state, bounds, cost, OSQP, clipping.

At Np = 10 OSQP solves the hard QP in about 12 us; the same step through Python calls
(numpy products, the C API through ctypes, the clipping kernel, each a few microseconds)
took 40 us (``docs/leo_mpc_overhead.md``). Here one numba function does the whole step and
calls OSQP's C API itself: ``osqp_update_data_vec``, ``osqp_warm_start`` and ``osqp_solve``
at the addresses :mod:`.osqp_capi` resolved, through :mod:`.ccall`'s indirect calls.

The arithmetic is the uncompiled path's, in the same order: :func:`matvec` for the two
products (the Python path calls the same kernel), :func:`mpc_kernels.load_state`,
``output_bounds`` and ``clipped_moves``. So a fused step and the Python step give the same
command bit for bit (``test_osqp_capi.py``), and so do the node graph and the in-process loop.
"""
from __future__ import annotations

import ctypes

import numpy as np
from numba import carray, njit, types

from .ccall import buffer_address, call1 as _call1, call3 as _call3, call4 as _call4, f64_ptr as _f64_ptr, i32_ptr as _i32_ptr
from .mpc_kernels import clipped_moves, load_state, output_bounds

# codes of hard_step
STEP_SOLVED = 0          # accepted and finite: w_out holds the clipped plan
STEP_NOT_FINITE = 1      # the state is not finite (nothing was solved)
STEP_REJECTED = 2        # OSQP's status not accepted, or a non-finite solution: the caller falls back
STEP_BAD_SHAPE = 3       # x is not a 6-vector or a not a 3-vector (nothing was read)
OSQP_SOLVED, OSQP_SOLVED_INACCURATE = 1, 2     # osqp_status_type (osqp.ext_builtin)
ACTIVE_TOL = 1e-7        # |y| above this: an active constraint (as the Python path counts)

# Entries of the step row (one int64 array, :func:`step_row`): the hard step takes the row
# and the step's arrays, 7 arguments where it took 22; numba's dispatch unboxes each
# argument, about 0.13 us apiece (docs/leo_mpc_overhead.md)
R_UPDATE, R_WARM_START, R_SOLVE, R_HANDLE = 0, 1, 2, 3   # C functions' addresses, OSQPSolver*
R_STATUS, R_ITER, R_RUN_TIME = 4, 5, 6                   # their indices in the info views
R_XD, R_F_KM, R_GQF, R_Y_FREE, R_Y_LO, R_Y_HI = 7, 8, 9, 10, 11, 12     # buffer addresses
R_LOWER, R_UPPER, R_Q, R_WARM, R_SOL_X, R_SOL_Y = 13, 14, 15, 16, 17, 18
R_INFO_I, R_INFO_F, R_INF, R_U_MAX = 19, 20, 21, 22
R_N_D, R_N_Y, R_N_W, R_N_CON, R_N_INFO_I, R_N_INFO_F = 23, 24, 25, 26, 27, 28   # sizes
R_PLAN_0, R_PLAN_1 = 29, 30                              # the two plan buffers (see hard_step)
N_ROW = 31
FLAG_USE_A, FLAG_HAVE_PLAN, FLAG_PLAN_1 = 1, 2, 4        # hard_step's flags


@njit(cache=True)
def matvec(a, x, out):
    """out = a @ x, row by row, left to right (one summation order, compiled or not)."""
    for i in range(a.shape[0]):
        s = 0.0
        for j in range(a.shape[1]):
            s += a[i, j] * x[j]
        out[i] = s


@njit(cache=True)
def shift_plan(plan, out):
    """out = the plan one step on: moves 2..Nc, the last one held (the warm start)."""
    n = plan.shape[0]
    for i in range(n - 3):
        out[i] = plan[i + 3]
    for i in range(n - 3, n):
        out[i] = plan[i]


# One signature, compiled once: numba's dispatch then checks each argument's type (a C-contiguous,
# native, writable float64 vector; the row int64), in C, and raises TypeError for anything else
# instead of compiling for it. The caller converts and calls again. Checking in Python instead
# (``step_vector``'s test: a new shape tuple and flags object per vector) cost 0.4 us a step in the
# closed loop (docs/leo_mpc_overhead.md).
_VEC = types.Array(types.float64, 1, 'C')
HARD_STEP_SIGNATURE = types.Tuple((types.int64, types.int64, types.int64, types.float64, types.int64))(
    types.Array(types.int64, 1, 'C'), _VEC, _VEC, _VEC, types.int64)


@njit(HARD_STEP_SIGNATURE, cache=True)
def hard_step(row, x, a, u_out, flags):
    """One hard-QP step of the paper form; returns (code, status_val, iterations, run_time_s, active).

    row: :func:`step_row` (the C functions, the solver, and the addresses and sizes of the
    buffers the step works in); x, a: the step's state (6,) and disturbance (3,), else
    STEP_BAD_SHAPE; u_out: (3,); flags: FLAG_USE_A |
    FLAG_HAVE_PLAN | FLAG_PLAN_1. The last plan is in plan buffer 1 if FLAG_PLAN_1, else in
    buffer 0; the warm start is it shifted. On STEP_SOLVED the clipped plan is written to the
    *other* buffer (the caller's new plan; the last one is left as it was, for the caller's
    fallback) and u_out holds its first move times u_max [N]. Two buffers in the row rather
    than a plan argument and a new output array: numba unboxes each array argument, about
    0.08 us apiece (docs/leo_mpc_overhead.md). The buffers y_free, lower, upper, q are left as
    the Python path leaves them, for the fallback that follows a rejected step.
    """
    if x.shape[0] != 6 or a.shape[0] != 3 or u_out.shape[0] != 3:
        return STEP_BAD_SHAPE, 0, 0, 0.0, 0
    n_d, n_y, n_w = row[R_N_D], row[R_N_Y], row[R_N_W]
    xd = carray(_f64_ptr(row[R_XD]), (n_d,))
    if not load_state(x, a, (flags & FLAG_USE_A) != 0, xd):
        return STEP_NOT_FINITE, 0, 0, 0.0, 0
    y_free = carray(_f64_ptr(row[R_Y_FREE]), (n_y,))
    matvec(carray(_f64_ptr(row[R_F_KM]), (n_y, n_d)), xd, y_free)
    n_con = row[R_N_CON]
    lower = carray(_f64_ptr(row[R_LOWER]), (n_con,))
    upper = carray(_f64_ptr(row[R_UPPER]), (n_con,))
    output_bounds(carray(_f64_ptr(row[R_Y_LO]), (n_y,)), carray(_f64_ptr(row[R_Y_HI]), (n_y,)), y_free,
                  lower, upper, n_w, carray(_f64_ptr(row[R_INF]), (1,))[0])
    q = carray(_f64_ptr(row[R_Q]), (n_w,))
    matvec(carray(_f64_ptr(row[R_GQF]), (n_w, n_d)), xd, q)
    handle = row[R_HANDLE]
    _call4(row[R_UPDATE], handle, row[R_Q], row[R_LOWER], row[R_UPPER])
    last, new = (R_PLAN_1, R_PLAN_0) if (flags & FLAG_PLAN_1) != 0 else (R_PLAN_0, R_PLAN_1)
    if (flags & FLAG_HAVE_PLAN) != 0:
        shift_plan(carray(_f64_ptr(row[last]), (n_w,)), carray(_f64_ptr(row[R_WARM]), (n_w,)))
        _call3(row[R_WARM_START], handle, row[R_WARM], 0)
    _call1(row[R_SOLVE], handle)
    info_i = carray(_i32_ptr(row[R_INFO_I]), (row[R_N_INFO_I],))
    status = info_i[row[R_STATUS]]
    iters = info_i[row[R_ITER]]
    run_time = carray(_f64_ptr(row[R_INFO_F]), (row[R_N_INFO_F],))[row[R_RUN_TIME]]
    if status != OSQP_SOLVED and status != OSQP_SOLVED_INACCURATE:
        return STEP_REJECTED, status, iters, run_time, 0
    w_out = carray(_f64_ptr(row[new]), (n_w,))
    finite, active = clipped_moves(carray(_f64_ptr(row[R_SOL_X]), (n_w,)),
                                   carray(_f64_ptr(row[R_SOL_Y]), (n_con,)), ACTIVE_TOL, w_out)
    if not finite:
        return STEP_REJECTED, status, iters, run_time, 0
    u_max = carray(_f64_ptr(row[R_U_MAX]), (3,))
    for i in range(3):
        u_out[i] = u_max[i] * w_out[i]
    return STEP_SOLVED, status, iters, run_time, active


def _address(a: np.ndarray, dtype, shape) -> int:
    return buffer_address(a, dtype, shape, 'mpc_fused.step_row')


def step_row(lib, qp, *, xd, f_km, gqf, y_free, y_lo, y_hi, lower, upper, inf, q, warm, u_max, plan_0,
             plan_1) -> np.ndarray:
    """:func:`hard_step`'s row for the checked ``osqp_capi._Lib`` ``lib`` and the
    ``osqp_capi.CApiQp`` ``qp``: int64 entries ``R_*``. It holds the buffers' addresses, so
    the caller keeps every buffer alive (and in place) as long as it uses the row; ``inf``
    is a (1,) array holding OSQP_INFTY, ``u_max`` the (3,) thrust limits [N], ``plan_0`` and
    ``plan_1`` the two plan buffers."""
    n_y, n_d = f_km.shape
    n_w = q.shape[0]
    n_con = n_w + n_y
    f64 = np.float64
    row = np.zeros(N_ROW, dtype=np.int64)
    row[R_UPDATE:R_SOLVE + 1] = [ctypes.cast(f, ctypes.c_void_p).value
                                 for f in (lib.update_data_vec, lib.warm_start, lib.solve)]
    row[R_HANDLE] = qp.handle
    row[R_STATUS], row[R_ITER], row[R_RUN_TIME] = qp.info_index
    for k, a, shape in ((R_XD, xd, (n_d,)), (R_F_KM, f_km, (n_y, n_d)), (R_GQF, gqf, (n_w, n_d)),
                        (R_Y_FREE, y_free, (n_y,)), (R_Y_LO, y_lo, (n_y,)), (R_Y_HI, y_hi, (n_y,)),
                        (R_LOWER, lower, (n_con,)), (R_UPPER, upper, (n_con,)), (R_Q, q, (n_w,)),
                        (R_WARM, warm, (n_w,)), (R_SOL_X, qp.x, (n_w,)), (R_SOL_Y, qp.y, (n_con,)),
                        (R_INFO_F, qp.info_f64, qp.info_f64.shape), (R_INF, inf, (1,)),
                        (R_U_MAX, u_max, (3,)), (R_PLAN_0, plan_0, (n_w,)), (R_PLAN_1, plan_1, (n_w,))):
        row[k] = _address(a, f64, shape)
    row[R_INFO_I] = _address(qp.info_i32, np.int32, qp.info_i32.shape)
    row[R_N_D], row[R_N_Y], row[R_N_W], row[R_N_CON] = n_d, n_y, n_w, n_con
    row[R_N_INFO_I], row[R_N_INFO_F] = qp.info_i32.shape[0], qp.info_f64.shape[0]
    return row
