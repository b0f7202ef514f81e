"""Calls from numba-compiled code into C functions at runtime addresses.

The compiled solver steps (:mod:`.mpc_fused` into OSQP, :mod:`.fuel_fused` into HiGHS) call the
solvers' public C APIs at the addresses :mod:`.osqp_capi` and :mod:`.highs_capi` resolved. They
do it through numba's public ``intrinsic``: an indirect call to an address passed as an int, so
the compiled function stays cacheable across processes (a ctypes function pointer would be baked
in as a constant). Each intrinsic has one C signature, named after it: ``p`` a pointer (any
``intp`` address), ``i`` a 32-bit int, the result ``int32`` unless the name says ``f64``.
"""
from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

_I64 = ir.IntType(64)
_I32 = ir.IntType(32)
_F64 = ir.DoubleType()


def _indirect(ret, arg_kinds):
    """The typer of an intrinsic calling ``ret f(args)`` at the address in its first argument;
    ``arg_kinds``: 'p' (a pointer, passed as a 64-bit int) or 'i' (a 32-bit int, truncated)."""
    ll_args = [_I64 if k == 'p' else _I32 for k in arg_kinds]
    ll_ret, nb_ret = (_F64, types.float64) if ret == 'f64' else (_I32, types.int32)

    def typer(typingctx, addr, *args):
        sig = nb_ret(types.intp, *([types.intp] * len(arg_kinds)))

        def codegen(context, builder, signature, llargs):
            fn = builder.inttoptr(llargs[0], ir.FunctionType(ll_ret, ll_args).as_pointer())
            values = [v if k == 'p' else builder.trunc(v, _I32) for v, k in zip(llargs[1:], arg_kinds)]
            return builder.call(fn, values)
        return sig, codegen
    return typer


@intrinsic
def call1(typingctx, addr, a0):
    """int32 f(void*)."""
    return _indirect('i32', 'p')(typingctx, addr, a0)


@intrinsic
def call3(typingctx, addr, a0, a1, a2):
    """int32 f(void*, void*, void*)."""
    return _indirect('i32', 'ppp')(typingctx, addr, a0, a1, a2)


@intrinsic
def call4(typingctx, addr, a0, a1, a2, a3):
    """int32 f(void*, void*, void*, void*)."""
    return _indirect('i32', 'pppp')(typingctx, addr, a0, a1, a2, a3)


@intrinsic
def call5(typingctx, addr, a0, a1, a2, a3, a4):
    """int32 f(void*, void*, void*, void*, void*)."""
    return _indirect('i32', 'ppppp')(typingctx, addr, a0, a1, a2, a3, a4)


@intrinsic
def call_piipp(typingctx, addr, a0, a1, a2, a3, a4):
    """int32 f(void*, int32, int32, void*, void*)."""
    return _indirect('i32', 'piipp')(typingctx, addr, a0, a1, a2, a3, a4)


@intrinsic
def call1_f64(typingctx, addr, a0):
    """double f(void*)."""
    return _indirect('f64', 'p')(typingctx, addr, a0)


@intrinsic
def f64_ptr(typingctx, addr):
    """The float64 pointer at the address ``addr`` (an int): numba.carray's argument."""
    def codegen(context, builder, signature, llargs):
        return builder.inttoptr(llargs[0], _F64.as_pointer())
    return types.CPointer(types.float64)(types.intp), codegen


@intrinsic
def i32_ptr(typingctx, addr):
    """The int32 pointer at the address ``addr`` (an int)."""
    def codegen(context, builder, signature, llargs):
        return builder.inttoptr(llargs[0], _I32.as_pointer())
    return types.CPointer(types.int32)(types.intp), codegen


def buffer_address(a: np.ndarray, dtype, shape, who: str) -> int:
    """The data address of ``a`` for a compiled step's row, checked: the kernel views the buffer
    as C-contiguous ``dtype`` of ``shape`` (``who`` names the row builder in the error)."""
    if a.dtype != dtype or a.shape != shape or not a.flags.c_contiguous:
        raise ValueError(f'{who}: a buffer is {a.dtype} {a.shape} (contiguous {a.flags.c_contiguous}); '
                         f'needs {np.dtype(dtype)} {shape}, C-contiguous')
    return a.ctypes.data
