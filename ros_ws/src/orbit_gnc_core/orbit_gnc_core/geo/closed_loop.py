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
from .scenario import limit_si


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


def run_closed_loop_geo(sc: dict, case: dict | None = None, *, duration_s: float | None = None,
                        dt_s: float | None = None, pos: PdForceController | None = None,
                        att: AttitudePdController | None = None) -> GeoClosedLoopResult:
    """Run one case (defaults: the scenario's ``graph`` section) for ``duration_s`` [s].

    Through the mission ports (:func:`orbit_gnc_core.loop.control_step` on the GEO plant
    port with the two laws), as the node graph does; ``pos``/``att`` replace the case's laws.
    """
    from ..missions.geo.laws import GeoAttitudeLaw, GeoPositionLaw
    from ..missions.geo.plant import GeoPlantPort

    case = resolve_case(sc, case)
    dt = float(dt_s if dt_s is not None else sc['simulation']['dt_s'])
    n = int(round((duration_s if duration_s is not None else case['duration_s']) / dt))
    lim = sc['limits']
    plant = GeoPlantPort(sc, case, {'max_force_N': limit_si(lim.get('thrust_max_N')),
                                    'max_torque_N_m': limit_si(lim.get('torque_max_Nm'))})
    laws = {'position': GeoPositionLaw(sc, {}, pos or PdForceController.from_scenario(sc, case)),
            'attitude': GeoAttitudeLaw(sc, {}, att or AttitudePdController.from_scenario(sc, case))}
    return _port_loop(sc, case, plant, laws, n, dt)


def run_rows_through_ports(sc: dict, y0, params, *, duration_s: float,
                           dt_s: float) -> GeoClosedLoopResult:
    """One batch-kernel case (a PSO particle, a campaign case: state and parameter rows)
    flown through the mission ports, as :func:`run_closed_loop_geo` flies a scenario case.

    The reference that holds the batch port (``MISSION.batch``) equal to the per-step ports.
    """
    from ..attitude.pd_euler import AttitudePdController
    from ..missions.geo.laws import GeoAttitudeLaw, GeoPositionLaw
    from ..missions.geo.plant import GeoPlantPort
    from .scenario import mu_si

    dt = float(dt_s)
    n = int(round(float(duration_s) / dt))
    plant = GeoPlantPort.from_rows(y0, params, mu_si(sc))
    warn = float(sc['simulation']['euler_warn_deg'])
    laws = {'position': GeoPositionLaw(sc, {}, PdForceController.from_row(params)),
            'attitude': GeoAttitudeLaw(sc, {}, AttitudePdController.from_row(params, warn))}
    return _port_loop(sc, None, plant, laws, n, dt)


def _port_loop(sc, case, plant, laws, n: int, dt: float) -> GeoClosedLoopResult:
    from ..loop import control_step
    from ..missions import get_mission

    mission = get_mission('geo')
    states, xs, fs, ts = [plant.plant.state()], [plant.read('relative_state')], [], []
    for _ in range(n):
        _, applied = control_step(mission, plant, laws, dt)
        fs.append(applied['position'])
        ts.append(applied['attitude'])
        states.append(plant.plant.state())
        xs.append(plant.read('relative_state'))
    t = np.arange(n + 1) * dt
    states = np.asarray(states)
    f_arr, t_arr = np.asarray(fs).reshape(n, 3), np.asarray(ts).reshape(n, 3)
    p = plant.plant.p
    return GeoClosedLoopResult(case, t, states, np.asarray(xs), f_arr, t_arr,
                               trajectory_metrics(sc, p, t, states, f_arr, t_arr), p)
