"""Fidelity: torque-free tumble against Basilisk's rigid-body spacecraft (within 1e-6 deg after 500 s)."""
import numpy as np
import pytest

from orbit_gnc_core.attitude.quaternion import dcm_from_quat
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.geo.simulation import initial_state, param_row, simulate_arrays, spec_from_scenario


def _basilisk_tumble(inertia, q_bi, w_bi, t_end, dt):
    from Basilisk.simulation import spacecraft
    from Basilisk.utilities import RigidBodyKinematics as rbk
    from Basilisk.utilities import SimulationBaseClass, macros
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess('p')
    proc.addTask(sim.CreateNewTask('t', macros.sec2nano(dt)))
    sc = spacecraft.Spacecraft()
    sc.hub.mHub = 1082.578
    sc.hub.IHubPntBc_B = np.diag(inertia).tolist()
    sigma0 = q_bi[:3] / (1.0 + q_bi[3])    # MRP of [BN] from the Sidi quaternion (q4 >= 0)
    sc.hub.sigma_BNInit = [[v] for v in sigma0]
    sc.hub.omega_BN_BInit = [[v] for v in w_bi]
    sc.hub.r_CN_NInit = [[42164.16e3], [0.0], [0.0]]
    sc.hub.v_CN_NInit = [[0.0], [3074.0], [0.0]]
    sim.AddModelToTask('t', sc)
    rec = sc.scStateOutMsg.recorder()
    sim.AddModelToTask('t', rec)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(t_end))
    sim.ExecuteSimulation()
    return np.array(rbk.MRP2C(rec.sigma_BN[-1]))


@pytest.mark.slow
def test_torque_free_tumble_matches_basilisk_to_1e_6_deg():
    pytest.importorskip('Basilisk')
    sc = load_geo_scenario()
    spec = spec_from_scenario(sc, 'tumble', gains='decoupled', gain_unit='per_m', coupling='none',
                              attitude_case='tumbling', attitude_control='off')
    y0 = initial_state(sc, spec)
    p = param_row(sc, spec)
    p[0:6] = 0.0   # no force either: pure torque-free rigid body
    dt, t_end = 0.01, 500.0
    y, _, _ = simulate_arrays(y0[None], p[None], mu=3.986012e14, dt_s=dt, duration_s=t_end,
                              record_every=10**9)
    a_ours = dcm_from_quat(y[0, 12:16])
    a_bsk = _basilisk_tumble(sc['chaser']['inertia_kg_m2'], y0[12:16], y0[16:19], t_end, dt)
    err = a_ours @ a_bsk.T
    angle_deg = np.degrees(np.arccos(np.clip((np.trace(err) - 1.0) / 2.0, -1.0, 1.0)))
    # arccos loses precision near 0: use the skew part as well
    skew = np.array([err[1, 2] - err[2, 1], err[2, 0] - err[0, 2], err[0, 1] - err[1, 0]]) / 2.0
    angle_deg = max(angle_deg, np.degrees(np.arcsin(min(1.0, np.linalg.norm(skew)))))
    print(f'Basilisk vs ours after {t_end} s: {angle_deg:.3e} deg')
    assert np.degrees(np.linalg.norm(y0[16:19])) > 2.0   # it really tumbles
    assert angle_deg < 1e-6
