"""In-process closed loop: plant, disturbance estimate, controller, ZOH, one control step at a time.

This is the reference the ROS graph must reproduce: same plant, same
controller objects, same order (measure at t_k, command, integrate to t_k+1).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..validation import require_positive
from .disturbance import DisturbanceModel
from .plant import LeoPlant


@dataclass
class Trajectory:
    """Closed-loop samples at the control instants t_k.

    t_s (N,), x_hill (N, 6) [m, m/s] measured at t_k, u_hill_N (N, 3) the
    command applied over [t_k, t_k+1) (after plant saturation),
    u_cmd_N (N, 3) what the controller asked, status (N,) str,
    solve_ms (N,) controller wall time, x_final_hill (6,) at the end.
    """

    t_s: np.ndarray
    x_hill: np.ndarray
    u_hill_N: np.ndarray
    u_cmd_N: np.ndarray
    status: list
    solve_ms: np.ndarray
    x_final_hill: np.ndarray
    info: list = field(default_factory=list)


def run_closed_loop(sc: dict, controller, duration_s: float | None = None, progress=None) -> Trajectory:
    """Simulate ``controller`` on the scenario's plant for ``duration_s`` [s] (default: the scenario's)."""
    plant = LeoPlant.from_scenario(sc)
    dist = DisturbanceModel(plant.force_model)
    dt = require_positive('simulation.control_dt_s', sc['simulation']['control_dt_s'])
    duration = require_positive('simulation.duration_s', duration_s or sc['simulation']['duration_s'])
    n_steps = int(round(duration / dt))
    t, xs, us, ucmd, stat, solve, infos = [], [], [], [], [], [], []
    for _ in range(n_steps):
        x = plant.relative_state_hill()
        r_ref, v_ref = plant.reference_eci()
        out = controller.command(plant.t_s, x, dist.hill_accel(r_ref, v_ref, x))
        applied = plant.saturate(out.u_hill_N)
        t.append(plant.t_s)
        xs.append(x)
        ucmd.append(np.asarray(out.u_hill_N, dtype=float))
        us.append(applied)
        stat.append(out.status)
        solve.append(out.info.get('solve_time_ms', np.nan))
        infos.append(out.info)
        plant.step(applied, dt)
        if progress is not None:
            progress.update(1)
    return Trajectory(np.array(t), np.array(xs), np.array(us), np.array(ucmd), stat,
                      np.array(solve), plant.relative_state_hill(), infos)
