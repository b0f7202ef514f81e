"""The result every position controller returns."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class ControlOutput:
    """A thrust command and what produced it.

    Attributes
    ----------
    u_hill_N : (3,) commanded force [N] in Hill axes
    status : 'ok' for a nominal solve, otherwise the fallback taken
        ('soft_constraints', 'shifted_plan', 'zero') or the saturation note
    info : solver details for /diagnostics (solver_status, iterations,
        solve_time_ms, active_constraints, ...)
    """

    u_hill_N: np.ndarray
    status: str = 'ok'
    info: dict = field(default_factory=dict)
