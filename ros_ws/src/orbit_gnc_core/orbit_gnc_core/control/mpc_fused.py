"""The paper-form MPC's hard-QP step as one compiled call: state, bounds, cost, OSQP, clipping.

At Np = 10 OSQP solves the hard QP in about 12 us; the same step through Python calls
(numpy products, the C API through ctypes, the clipping kernel, each a few microseconds)
took 40 us (``docs/leo_mpc_overhead.md``). Here one numba function does the whole step and
calls OSQP's C API itself: ``osqp_update_data_vec``, ``osqp_warm_start`` and ``osqp_solve``
at the addresses :mod:`.osqp_capi` resolved, through :func:`_call1`/``_call3``/``_call4``
(numba's public ``intrinsic``: an indirect call to a runtime address, so the function
stays cacheable across processes, unlike a ctypes function pointer baked in as a constant).

The arithmetic is the uncompiled path's, in the same order: :func:`matvec` for the two
products (the Python path calls the same kernel), :func:`mpc_kernels.load_state`,
``output_bounds`` and ``clipped_moves``. So a fused step and the Python step give the same
command bit for bit (``test_mpc_fused.py``), and so do the node graph and the in-process loop.
"""
from __future__ import annotations

import ctypes

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from .mpc_kernels import clipped_moves, load_state, output_bounds

# codes of hard_step
STEP_SOLVED = 0          # accepted and finite: w_out holds the clipped plan
STEP_NOT_FINITE = 1      # the state is not finite (nothing was solved)
STEP_REJECTED = 2        # OSQP's status not accepted, or a non-finite solution: the caller falls back
OSQP_SOLVED, OSQP_SOLVED_INACCURATE = 1, 2     # osqp_status_type (osqp.ext_builtin)
ACTIVE_TOL = 1e-7        # |y| above this: an active constraint (as the Python path counts)

_I64 = ir.IntType(64)
_I32 = ir.IntType(32)


def _indirect(n_args):
    """An intrinsic calling an ``int f(void*, ...)`` at a runtime address with ``n_args`` pointers."""
    def typer(typingctx, addr, *args):
        sig = types.int32(types.intp, *([types.intp] * n_args))

        def codegen(context, builder, signature, llargs):
            fnty = ir.FunctionType(_I32, [_I64] * n_args)
            fn = builder.inttoptr(llargs[0], fnty.as_pointer())
            return builder.call(fn, list(llargs[1:]))
        return sig, codegen
    return typer


@intrinsic
def _call1(typingctx, addr, a0):
    return _indirect(1)(typingctx, addr, a0)


@intrinsic
def _call3(typingctx, addr, a0, a1, a2):
    return _indirect(3)(typingctx, addr, a0, a1, a2)


@intrinsic
def _call4(typingctx, addr, a0, a1, a2, a3):
    return _indirect(4)(typingctx, addr, a0, a1, a2, a3)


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


@njit(cache=True)
def hard_step(solver, xd, f_km, gq, y_free, y_lo, y_hi, lower, upper, inf, q, warm, sol_x, sol_y,
              info_i, info_f, x, a, use_a, plan, have_plan, w_out):
    """One hard-QP step of the paper form; returns (code, status_val, iterations, run_time_s, active).

    solver: :func:`solver_row` (the C functions' addresses, the OSQPSolver*, where status_val,
    iter and run_time lie in ``info_i``/``info_f``, int32 and float64 views on its OSQPInfo);
    inf: OSQP_INFTY. The arguments up to ``info_f`` are the same every step (the caller
    keeps them as one tuple); ``x``..``w_out`` are the step's. The buffers y_free, lower, upper, q are left
    as the Python path leaves them, for the fallback that follows a rejected step.
    """
    if not load_state(x, a, use_a, xd):
        return STEP_NOT_FINITE, 0, 0, 0.0, 0
    matvec(f_km, xd, y_free)
    n_w = w_out.shape[0]
    output_bounds(y_lo, y_hi, y_free, lower, upper, n_w, inf)
    matvec(gq, y_free, q)
    handle = solver[3]
    _call4(solver[0], handle, q.ctypes.data, lower.ctypes.data, upper.ctypes.data)
    if have_plan:
        shift_plan(plan, warm)
        _call3(solver[1], handle, warm.ctypes.data, 0)
    _call1(solver[2], handle)
    status = info_i[solver[4]]
    iters = info_i[solver[5]]
    run_time = info_f[solver[6]]
    if status != OSQP_SOLVED and status != OSQP_SOLVED_INACCURATE:
        return STEP_REJECTED, status, iters, run_time, 0
    finite, active = clipped_moves(sol_x, sol_y, ACTIVE_TOL, w_out)
    if not finite:
        return STEP_REJECTED, status, iters, run_time, 0
    return STEP_SOLVED, status, iters, run_time, active


def solver_row(lib, qp) -> np.ndarray:
    """int64 [update_data_vec, warm_start, solve, OSQPSolver*, status_val, iter, run_time]:
    the addresses of a checked ``osqp_capi._Lib``'s functions, ``qp``'s solver, and the
    indices of its info fields in ``qp.info_i32`` / ``qp.info_f64`` (an ``osqp_capi.CApiQp``)."""
    fns = [ctypes.cast(f, ctypes.c_void_p).value for f in (lib.update_data_vec, lib.warm_start, lib.solve)]
    return np.array(fns + [qp.handle, *qp.info_index], dtype=np.int64)
