"""A set-up-once OSQP problem, re-solved each step: update q/l/u, warm start, solve.

Only osqp's public interface (``osqp.OSQP``: ``setup``, ``update``, ``warm_start``,
``update_settings``, ``solve(raise_error=False)``): the same calls into the same C solver
as the wrapper's private ``_solver`` object, so the iterates, and the results, are
the same bit for bit. ``OSQP.update`` clips l, u to +-``OSQP_INFTY`` itself.

The public calls cost more than the wrapped solver's own methods: ``update`` clips into
new arrays, ``solve`` builds a results namespace with every info field and certificate
(measured with bench/bench_leo.py on the 2-core VM: 15 to 30 us per MPC step, which at
Np = 10 doubles the step, 0.017 -> 0.033 to 0.044 ms; at Np = 160, 1.1 ms, it is noise).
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

    def update(self, q, l, u, clipped: bool = False) -> None:
        """New linear cost and bounds; infinite bounds allowed.

        ``OSQP.update`` clips l, u to +-``self.inf`` into copies (the arrays passed are not
        modified), whether or not the caller has done so already (``clipped``, kept for
        callers that pre-clip, changes nothing).
        """
        self._prob.update(q=q, l=l, u=u)

    def update_settings(self, **settings) -> None:
        self._prob.update_settings(**settings)

    def warm_start(self, x) -> None:
        self._prob.warm_start(x=x)

    def solve_raw(self) -> tuple:
        """(status, x, y, iterations, run_time_s) of a solve; a failed solve is a status, not an error."""
        res = self._prob.solve(raise_error=False)
        info = res.info
        return info.status, res.x, res.y, int(info.iter), float(info.run_time)

    def solve(self) -> QpResult:
        return QpResult(*self.solve_raw())
