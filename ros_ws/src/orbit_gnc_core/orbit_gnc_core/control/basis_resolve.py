"""An LP re-solved from its last optimal basis when only some equality rows' right-hand side moves.

The fuel MPC re-solves one LP each step in which only the dynamics rows' right-hand side moves
(the measured state, the disturbance). The cost and the matrix stay, so the last optimal basis
stays dual feasible, and if its basic solution for the new right-hand side is primal feasible,
it is optimal: the simplex method would stop there after 0 iterations. In station keeping
HiGHS does exactly that, but each ``run()`` costs about 0.1-0.2 ms around its 0.04 ms of
solving (``docs/leo_frontier.md``). This module computes that basic solution from the
solver's own factorisation of the basis (textbook revised simplex: Chvatal, *Linear
Programming*, ch. 7; Nocedal & Wright, *Numerical Optimization*, 2nd ed., sec. 13.3).

Unknowns are the columns x and the row activities r = A x. With the basic columns B_c and
basic rows B_r, and HiGHS's basis matrix B = [A[:, B_c], I[:, B_r]] acting on z = [x_B; -r_B],
a change d of the moving rows' right-hand side moves the nonbasic moving rows' activities by
d, the nonbasic columns not at all, and the basic variables by

    dz = B^-1 (I[:, N_moving] d_N)        (x_B += dz_c, r_B -= dz_r)

from the optimal solution the solver returned. The new point is optimal when every basic
column and row keeps its bounds (within :data:`TOL`); otherwise :meth:`BasisResolve.solve`
returns None and the caller asks the solver.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

TOL = 1e-9   # a basic value may pass its bound by this much [LP units: m, m/s, normalised thrust]


class BasisResolve:
    """New optimal points of ``l_r <= A x <= u_r, l_c <= x <= u_c`` from one optimal basis.

    Parameters
    ----------
    a : (m, n) constraint matrix (sparse)
    col_lo, col_hi, row_lo, row_hi : the bounds; rows ``0 .. n_moving - 1`` are equalities
        whose right-hand side :meth:`solve` takes (their bounds here are ignored)
    x : (n,) the optimal point the basis gave for the right-hand side ``rhs``
    rhs : (n_moving,) the moving rows' right-hand side of ``x``
    basic : the basic variables, in the basis matrix's order: index j >= 0 the column j,
        j < 0 the row -1 - j (HiGHS's ``getBasicVariables``)
    basis_solve : b -> B^-1 b for that basis (HiGHS's ``getBasisSolve``), B = [A_Bc, I_Br]
    """

    def __init__(self, a, col_lo, col_hi, row_lo, row_hi, x, rhs, basic, basis_solve: Callable,
                 n_moving: int):
        basic = np.asarray(basic, dtype=np.int64)
        m = a.shape[0]
        if basic.size != m:
            raise ValueError(f'a basis holds {m} basic variables, this one {basic.size}')
        self._is_col = basic >= 0
        self._bc = basic[self._is_col]
        self._br = -1 - basic[~self._is_col]
        self._solve = basis_solve
        self._x = np.array(x, dtype=float)
        self._rhs = np.array(rhs, dtype=float)
        self._r_b = np.asarray(a @ self._x)[self._br]
        nonbasic = np.ones(n_moving, dtype=bool)
        moving_b = self._br < n_moving
        nonbasic[self._br[moving_b]] = False
        self._moving_nb = np.flatnonzero(nonbasic)
        self._moving_b = np.flatnonzero(moving_b)             # positions in the r_B part
        self._moving_b_rows = self._br[moving_b]
        self._lo_c, self._hi_c = col_lo[self._bc], col_hi[self._bc]
        self._lo_r, self._hi_r = row_lo[self._br].copy(), row_hi[self._br].copy()
        self._m = m

    def solve(self, rhs: np.ndarray) -> np.ndarray | None:
        """The optimal x (a new array) for the moving rows' right-hand side ``rhs``; None
        when the basis does not keep every bound there (the caller then asks the solver)."""
        b = np.zeros(self._m)
        b[self._moving_nb] = rhs[self._moving_nb] - self._rhs[self._moving_nb]
        dz = np.asarray(self._solve(b))
        x_b = self._x[self._bc] + dz[self._is_col]
        r_b = self._r_b - dz[~self._is_col]
        lo_r, hi_r = self._lo_r, self._hi_r
        lo_r[self._moving_b] = hi_r[self._moving_b] = rhs[self._moving_b_rows]
        if not (np.all(x_b >= self._lo_c - TOL) and np.all(x_b <= self._hi_c + TOL)
                and np.all(r_b >= lo_r - TOL) and np.all(r_b <= hi_r + TOL)):
            return None
        x = self._x.copy()
        x[self._bc] = x_b
        return x
