"""In-process lockstep loop of the GEO approach: plant and the two PD laws as separate objects.

Each step: the plant's state at t_k goes to the force law and the attitude law (in
the order and with the values the node graph's messages carry), then the plant
integrates to t_k+1 with both commands held.  This is the reference that
``orbit-gnc launch geo_approach`` must equal; it agrees with the batch kernel
(:func:`~orbit_gnc_core.geo.simulation.simulate_runs`) to round-off of the LVLH
conversions (measured in ``test/test_geo_closed_loop.py``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..attitude.pd_euler import AttitudePdController
from .case import resolve_case
from .control import PdForceController
from .metrics import trajectory_metrics
from .plant import GeoPlant


@dataclass
class GeoClosedLoopResult:
    case: dict
    t_s: np.ndarray               # (N+1,)
    states: np.ndarray            # (N+1, N_STATE) kernel states (layout S_*)
    x_lvlh: np.ndarray            # (N+1, 6) relative state in LVLH [m, m/s]
    force_lvlh_N: np.ndarray      # (N, 3) applied
    torque_body_N_m: np.ndarray   # (N, 3) applied
    metrics: dict
    params: np.ndarray            # kernel parameter row of the plant


def lockstep_commands(pos: PdForceController, att: AttitudePdController, plant: GeoPlant):
    """(force_lvlh_N, torque_body_N_m) for the plant's state at t_k, as the graph computes them."""
    x = plant.relative_state_lvlh()
    r_t, v_t = plant.target_eci()
    q, w = plant.quaternion_xyzw(), plant.omega_body_rad_s()
    r_c, v_c = plant.chaser_eci()
    force = pos.command(x[:3], x[3:], r_t, v_t, q, w).force_lvlh_N
    torque = att.command(q, w, r_c, v_c, force, r_t, v_t).torque_body_N_m
    return force, torque


def run_closed_loop_geo(sc: dict, case: dict | None = None, *, duration_s: float | None = None,
                        dt_s: float | None = None, pos: PdForceController | None = None,
                        att: AttitudePdController | None = None) -> GeoClosedLoopResult:
    """Run one case (defaults: the scenario's ``graph`` section) for ``duration_s`` [s]."""
    case = resolve_case(sc, case)
    dt = float(dt_s if dt_s is not None else sc['simulation']['dt_s'])
    n = int(round((duration_s if duration_s is not None else case['duration_s']) / dt))
    plant = GeoPlant.from_scenario(sc, case)
    pos = pos or PdForceController.from_scenario(sc, case)
    att = att or AttitudePdController.from_scenario(sc, case)
    states, xs, fs, ts = [plant.state()], [plant.relative_state_lvlh()], [], []
    for _ in range(n):
        force, torque = lockstep_commands(pos, att, plant)
        f, tq = plant.step(force, torque, dt)
        fs.append(f)
        ts.append(tq)
        states.append(plant.state())
        xs.append(plant.relative_state_lvlh())
    t = np.arange(n + 1) * dt
    states = np.asarray(states)
    f_arr, t_arr = np.asarray(fs).reshape(n, 3), np.asarray(ts).reshape(n, 3)
    return GeoClosedLoopResult(case, t, states, np.asarray(xs), f_arr, t_arr,
                               trajectory_metrics(sc, plant.p, t, states, f_arr, t_arr), plant.p)
