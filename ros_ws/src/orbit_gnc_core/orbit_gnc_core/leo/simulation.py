"""In-process closed loop: plant, disturbance estimate, controller, ZOH, one control step at a time.

This is the reference the ROS graph must reproduce: same plant, same
controller objects, same order (measure at t_k, command, integrate to t_k+1).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..validation import require_positive


@dataclass
class Trajectory:
    """Closed-loop samples at the control instants t_k.

    t_s (N,), x_hill (N, 6) [m, m/s] measured at t_k, u_hill_N (N, 3) the
    command applied over [t_k, t_k+1) (after plant saturation),
    u_cmd_N (N, 3) what the controller asked, status (N,) str,
    solve_ms (N,) controller wall time, x_final_hill (6,) at the end.
    failure: the plant's state failed (non-finite, inside the Earth) after ``failure['step']``
    steps, where the run stopped (``loop.first_failure``'s record); None if it never did.
    """

    t_s: np.ndarray
    x_hill: np.ndarray
    u_hill_N: np.ndarray
    u_cmd_N: np.ndarray
    status: list
    solve_ms: np.ndarray
    x_final_hill: np.ndarray
    info: list = field(default_factory=list)
    failure: dict | None = None


def run_closed_loop(sc: dict, controller, duration_s: float | None = None, progress=None) -> Trajectory:
    """Simulate ``controller`` on the scenario's plant for ``duration_s`` [s] (default: the scenario's).

    Runs through the mission ports (:func:`orbit_gnc_core.loop.control_step` on the LEO
    plant port), as the node graph does; the controller's feed-forward reads the plant's
    reference orbit.
    """
    from ..loop import control_step, first_failure
    from ..missions import get_mission
    from ..missions.leo.laws import ControllerLaw
    from ..missions.leo.plant import LeoPlantPort

    mission = get_mission('leo')
    plant = LeoPlantPort(sc, {'max_force_N': sc['thrusters']['max_force_N']})
    laws = {'position': ControllerLaw(sc, controller)}
    dt = require_positive('simulation.control_dt_s', sc['simulation']['control_dt_s'])
    duration = require_positive('simulation.duration_s', duration_s or sc['simulation']['duration_s'])
    n_steps = int(round(duration / dt))
    t, xs, us, ucmd, stat, solve, infos = [], [], [], [], [], [], []
    failure = None
    for k in range(n_steps):
        t.append(plant.t_s)
        xs.append(plant.read('relative_state'))
        outputs, applied = control_step(mission, plant, laws, dt)
        out = outputs['position']
        ucmd.append(np.asarray(out.value, dtype=float))
        us.append(applied['position'])
        stat.append(out.status)
        solve.append(out.info.get('solve_time_ms', np.nan))
        infos.append(out.info)
        if progress is not None:
            progress.update(1)
        failure = first_failure([('', plant)], k + 1)
        if failure is not None:   # as the node graph: no step after it would mean anything
            break
    return Trajectory(np.array(t), np.array(xs), np.array(us), np.array(ucmd), stat,
                      np.array(solve), plant.read('relative_state'), infos, failure)
