"""A set-up-once OSQP problem with a lean per-step path (update q/l/u, solve).

osqp's Python ``OSQP.update`` and ``OSQP.solve`` rebuild bounds and a
results namespace on every call (~30 us here, as much as the solve of a small
MPC QP). With osqp >= 1.0 the wrapped pybind solver is reachable and takes
the same calls directly; this class uses it when present and the public API
otherwise, so behaviour is the same either way.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp


@dataclass
class QpResult:
    status: str
    x: np.ndarray
    y: np.ndarray
    iterations: int
    run_time_s: float


class OsqpProblem:
    """Sparse QP min 1/2 x'Px + q'x s.t. l <= Ax <= u, set up once."""

    def __init__(self, P, A, l, u, settings: dict):
        self._prob = osqp.OSQP()
        inf = osqp.constant('OSQP_INFTY')
        self.inf = inf
        self._prob.setup(P=P, q=np.zeros(P.shape[0]), A=A, l=np.maximum(l, -inf), u=np.minimum(u, inf),
                         **settings)
        self._raw = getattr(self._prob, '_solver', None)
        if not hasattr(self._raw, 'update_data_vec'):
            self._raw = None

    def update(self, q, l, u, clipped: bool = False) -> None:
        """New linear cost and bounds (infinite bounds allowed; clipped in place to OSQP's infinity).

        ``clipped=True``: the caller has already clipped l, u to +-``self.inf``.
        """
        if not clipped:
            np.maximum(l, -self.inf, out=l)
            np.minimum(u, self.inf, out=u)
        if self._raw is not None:
            self._raw.update_data_vec(q=q, l=l, u=u)
        else:
            self._prob.update(q=q, l=l, u=u)

    def update_settings(self, **settings) -> None:
        self._prob.update_settings(**settings)

    def warm_start(self, x) -> None:
        if self._raw is not None:
            self._raw.warm_start(x, None)
        else:
            self._prob.warm_start(x=x)

    def solve_raw(self) -> tuple:
        """(status, x, y, iterations, run_time_s), without building a result object (hot path)."""
        if self._raw is None:
            res = self._prob.solve(raise_error=False)
            info, x, y = res.info, res.x, res.y
        else:
            self._raw.solve()
            info, sol = self._raw.info, self._raw.solution
            x, y = sol.x, sol.y
        return info.status, x, y, int(info.iter), float(info.run_time)

    def solve(self) -> QpResult:
        return QpResult(*self.solve_raw())
