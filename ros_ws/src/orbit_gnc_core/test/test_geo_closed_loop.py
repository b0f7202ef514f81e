"""The GEO lockstep loop (plant + PD force + PD torque as objects) against the batch kernel."""
import math
import warnings

import numpy as np
import pytest

from orbit_gnc_core.attitude.pd_euler import AttitudePdController
from orbit_gnc_core.geo.case import case_spec, resolve_case
from orbit_gnc_core.geo.closed_loop import run_closed_loop_geo
from orbit_gnc_core.geo.control import PdForceController
from orbit_gnc_core.geo.orbit import from_lvlh, to_lvlh
from orbit_gnc_core.geo.plant import GeoPlant
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.geo.simulation import simulate_runs
from orbit_gnc_core.validation import ParameterError

DURATION_S = 1200.0


@pytest.fixture(scope='module')
def sc():
    return load_geo_scenario('geo_approach')


@pytest.mark.parametrize('coupling,start,law', [
    ('none', 'calm', 'euler321'), ('paper', 'calm', 'euler321'), ('paper', 'calm', 'quaternion'),
    ('lever_arm', 'calm', 'euler321'), ('lever_arm', 'tumbling', 'euler321'),
    ('lever_arm', 'tumbling', 'quaternion'), ('lever_arm', 'calm', 'off')])
def test_lockstep_loop_equals_batch_kernel(sc, coupling, start, law):
    case = resolve_case(sc, dict(coupling=coupling, attitude_case=start, attitude_control=law,
                                 duration_s=DURATION_S))
    cl = run_closed_loop_geo(sc, case)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        batch = simulate_runs(sc, [case_spec(sc, case)], duration_s=DURATION_S)
    y, yc = batch.y_final[0], cl.states[-1]
    # measured: <= 1.4e-14 relative (the LVLH round trips of rho and F are the only difference)
    assert np.linalg.norm(yc[:6] - y[:6]) <= 1e-11 * np.linalg.norm(y[:6])
    assert np.linalg.norm(yc[12:19] - y[12:19]) <= 1e-11 * np.linalg.norm(y[12:19])
    km = batch.metric_dict(0)
    assert cl.metrics.keys() == km.keys()
    for k, v in km.items():
        if v is None or isinstance(v, bool):
            assert cl.metrics[k] == v, k
        else:
            assert cl.metrics[k] == pytest.approx(v, rel=1e-9, abs=1e-9), k
    assert not km['diverged'] and km['approach_time_s'] is not None


def test_lvlh_round_trip(sc):
    plant = GeoPlant.from_scenario(sc)
    x = plant.relative_state_lvlh()
    r_t, v_t = plant.target_eci()
    rho, rho_dot = from_lvlh(x[:3], x[3:], r_t, v_t)
    assert np.allclose(np.concatenate([rho, rho_dot]), plant.relative_state_eci(), rtol=1e-14, atol=1e-12)
    back = np.concatenate(to_lvlh(rho, rho_dot, r_t, v_t))
    assert np.allclose(back, x, rtol=1e-14, atol=1e-12)


def test_plant_clips_and_holds_commands(sc):
    plant = GeoPlant.from_scenario(sc)
    plant.max_force_N, plant.max_torque_N_m = 10.0, 0.5
    cmd = np.array([100.0, -3.0, -50.0])
    held_eci = np.clip(plant.force_lvlh_to_eci(cmd), -10.0, 10.0)   # per ECI axis, as the kernel
    expected = plant.force_eci_to_lvlh(held_eci)                   # in the frame at step start
    f, tq = plant.step(cmd, [0.0, 2.0, -0.1], 1.0)
    assert np.max(np.abs(held_eci)) == 10.0 and np.linalg.norm(f) < np.linalg.norm(cmd)
    assert np.allclose(f, expected, rtol=1e-14, atol=1e-12) and tq.tolist() == [0.0, 0.5, -0.1]
    assert plant.t_s == 1.0
    assert math.isclose(np.linalg.norm(plant.quaternion_xyzw()), 1.0, rel_tol=1e-15)


def test_force_law_pulls_in_and_torque_law_restores(sc):
    pos = PdForceController([1.0] * 3, [0.0] * 3)
    plant = GeoPlant.from_scenario(sc)
    x = plant.relative_state_lvlh()
    r_t, v_t = plant.target_eci()
    out = pos.command(x[:3], np.zeros(3), r_t, v_t)
    # rho = R_T - R_C and rho'' gets -F/m: F along rho (pulls the chaser to the target)
    assert out.force_lvlh_N @ x[:3] > 0
    assert np.allclose(out.force_lvlh_N, x[:3], rtol=1e-12)
    att = AttitudePdController.from_scenario(sc)
    r_c, v_c = plant.chaser_eci()
    o = att.command(plant.quaternion_xyzw(), plant.omega_body_rad_s(), r_c, v_c)
    assert np.allclose(np.degrees(o.euler321_rad), [0.5, 0.5, 0.5], atol=1e-9)  # table 4 calm start
    assert np.all(o.torque_body_N_m < 0) and not o.euler_singular


def test_bad_values_are_one_line_errors(sc):
    with pytest.raises(ParameterError, match='kp_force_N_per_m'):
        PdForceController([-1.0, 0, 0], [0.0] * 3)
    with pytest.raises(ParameterError, match='law'):
        AttitudePdController([1.0] * 3, [1.0] * 3, law='euler123')
    with pytest.raises(ParameterError, match='case.coupling'):
        resolve_case(sc, {'coupling': 'weird'})
    with pytest.raises(ParameterError, match='lever_arm'):
        PdForceController([1.0] * 3, [1.0] * 3, coupling='lever_arm').command(
            np.ones(3), np.zeros(3), np.array([4.2e7, 0, 0]), np.array([0, 3075.0, 0]))
