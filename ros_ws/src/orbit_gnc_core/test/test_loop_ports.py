"""The in-process loop over the mission ports equals each mission's own reference loop."""
import numpy as np

from orbit_gnc_core.loop import run_loop
from orbit_gnc_core.scenario import load_scenario


def test_leo_port_loop_equals_run_closed_loop():
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.leo.simulation import run_closed_loop

    sc = load_scenario('leo_mpc', {'simulation': {'duration_s': 3000.0}})
    r = run_loop(sc)[0]
    t = run_closed_loop(sc, make_position_controller(sc))
    assert np.array_equal(r.blocks['x_hill'][:-1], t.x_hill)
    assert np.array_equal(r.blocks['x_hill'][-1], t.x_final_hill)
    assert np.array_equal(r.blocks['u_hill_N'], t.u_hill_N)
    assert r.status == t.status


def test_geo_port_loop_equals_run_closed_loop_geo():
    from orbit_gnc_core.geo.closed_loop import run_closed_loop_geo

    sc = load_scenario('geo_approach')
    r = run_loop(sc, duration_s=200.0)[0]
    g = run_closed_loop_geo(sc, duration_s=200.0)
    assert np.array_equal(r.blocks['states'], g.states)
    assert np.array_equal(r.blocks['u_lvlh_N'], g.force_lvlh_N)
    assert np.array_equal(r.blocks['torque_body_N_m'], g.torque_body_N_m)


def test_formation_members_equal_their_single_runs():
    from orbit_gnc_core.formation import members

    sc = load_scenario('leo_formation', {'simulation': {'duration_s': 1200.0}})
    runs = {r.name: r for r in run_loop(sc)}
    assert list(runs) == ['sat1', 'sat2', 'sat3', 'sat4']
    for name, msc in members(sc):
        single = run_loop({k: v for k, v in msc.items()})[0]
        assert np.array_equal(runs[name].blocks['x_hill'], single.blocks['x_hill']), name
        assert np.array_equal(runs[name].blocks['u_hill_N'], single.blocks['u_hill_N']), name
