"""A plant state that leaves physics ends the run, named (``Plant.failure``, ``loop.first_failure``).

The check itself (``state_check``): non-finite numbers, and a position inside the WGS-84
ellipsoid. The LEO crash case: a chaser started 450 km below a 500 km reference, diving at
1 km/s, meets the ground within the hour; the in-process loop stops at that step and says so.
"""
import math

import numpy as np
import pytest

from orbit_gnc_core.constants import R_EARTH_M, R_EARTH_POLAR_M
from orbit_gnc_core.geo.plant import GeoPlant
from orbit_gnc_core.leo.plant import LeoPlant
from orbit_gnc_core.loop import failure_line, run_loop
from orbit_gnc_core.scenario import load_scenario
from orbit_gnc_core.state_check import position_failure, vector_failure

CRASH = {'position_m': [-450e3, 0.0, 0.0], 'velocity_m_s': [-1000.0, 0.0, 0.0]}


def crash_scenario(name='leo_lqr'):
    sc = load_scenario(name)
    sc['initial_state_hill'] = dict(CRASH)
    return sc


def test_position_failure_follows_the_ellipsoid():
    assert position_failure(np.array([R_EARTH_M + 1.0, 0.0, 0.0]), 'chaser') is None
    assert 'below the Earth surface' in position_failure(np.array([R_EARTH_M - 1.0, 0.0, 0.0]), 'chaser')
    # 10 km below the equatorial radius is still above ground over a pole (polar radius 6,356.8 km)
    assert position_failure(np.array([0.0, 0.0, R_EARTH_M - 10e3]), 'chaser') is None
    assert position_failure(np.array([0.0, 0.0, R_EARTH_POLAR_M - 1.0]), 'x').startswith('x below')
    # at 45 deg geocentric latitude the surface is between the two radii
    r_45 = R_EARTH_M * R_EARTH_POLAR_M / math.hypot(R_EARTH_POLAR_M, R_EARTH_M) * math.sqrt(2.0)
    for r, under in ((r_45 + 1.0, False), (r_45 - 1.0, True)):
        p = r / math.sqrt(2.0) * np.array([1.0, 0.0, 1.0])
        assert (position_failure(p, 'c') is not None) == under, r
    assert position_failure(np.array([0.0, np.inf, 0.0]), 'ref') == 'ref position not finite'
    assert vector_failure(np.array([1.0, np.nan]), 'state') == 'state not finite'
    assert vector_failure(np.zeros(3), 'state') is None


def test_leo_plant_names_a_non_finite_state():
    sc = load_scenario('leo')
    plant = LeoPlant.from_scenario(sc)
    assert plant.failure() is None
    bad = np.vstack((np.concatenate(plant.chaser_eci()), np.concatenate(plant.reference_eci())))
    bad[0, 4] = np.nan
    broken = LeoPlant(plant.force_model, bad, 100.0, [0.2] * 3)
    assert broken.failure() == 'ECI state not finite'


def test_geo_plant_names_a_non_finite_state():
    sc = load_scenario('geo_approach')
    plant = GeoPlant.from_scenario(sc)
    assert plant.failure() is None
    y = plant.state().copy()
    y[-1] = np.nan
    broken = GeoPlant(y, plant.p, plant.mu_m3_s2, 1.0, 1.0)
    assert broken.failure() == 'state not finite'


@pytest.mark.parametrize('name', ['leo_lqr', 'leo_mpc'])
def test_loop_stops_at_the_step_where_the_chaser_meets_the_ground(name):
    sc = crash_scenario(name)
    run = run_loop(sc, duration_s=3600.0)[0]
    f = run.failure
    assert f is not None and f['member'] == ''
    n = f['step']
    assert 1 <= n < 60                          # stopped before the planned 60 steps
    assert len(run.t_s) == n + 1 and run.blocks['u_hill_N'].shape == (n, 3)
    assert f['t_s'] == run.t_s[-1] == 60.0 * n
    assert 'chaser below the Earth surface' in f['reason']
    assert failure_line(f).startswith(f'plant state failed at step {n} (t = {60 * n:g} s): chaser below')
    # independently: the same plant stepped by hand with the logged commands is above the
    # ground after n - 1 steps and below it after n
    plant = LeoPlant.from_scenario(sc)
    for k in range(n):
        assert position_failure(plant.chaser_eci()[0], 'chaser') is None, k
        plant.step(run.blocks['u_hill_N'][k], 60.0)
    assert position_failure(plant.chaser_eci()[0], 'chaser') is not None
    assert np.array_equal(plant.relative_state_hill(), run.blocks['x_hill'][-1])


def test_a_nominal_run_has_no_failure():
    run = run_loop(load_scenario('leo_lqr'), duration_s=600.0)[0]
    assert run.failure is None and len(run.t_s) == 11


def test_the_experiment_loops_stop_there_too():
    """run_closed_loop (the experiments) and leo_robustness.run_case stop at the same step as
    the mission loop, with the same record, on the same trajectory."""
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.experiments.leo_robustness import run_case
    from orbit_gnc_core.leo.simulation import run_closed_loop

    sc = crash_scenario('leo_lqr')
    sc['simulation']['duration_s'] = 3600.0
    ref = run_loop(sc)[0]
    for traj in (run_closed_loop(sc, make_position_controller(sc)),
                 run_case(sc, make_position_controller(sc))):
        assert traj.failure == ref.failure
        n = ref.failure['step']
        assert len(traj.t_s) == n and np.array_equal(traj.x_hill, ref.blocks['x_hill'][:n])
        assert np.array_equal(traj.x_final_hill, ref.blocks['x_hill'][n])


# The state the chaser drifted to while an intruder made the plant coast 3,700 steps from rest
# (bench/fault_matrix.py intruder_valid on leo_mpc, 2026-12-22): 11.8 km along-track, drifting.
AFTER_COAST = {'position_m': [-122.200268, 11789.4930, -2.84603097],
               'velocity_m_s': [1.17815847e-02, 1.70730924e-01, 1.51133457e-03]}


def test_after_a_long_coast_the_papers_mpc_crashes_and_the_stable_and_fuel_mpcs_converge():
    """The paper's MPC cannot recover from 12 km: it lowers the chaser into the ground, and the
    run stops there, named. The stable form and the fuel MPC bring it back (docs/leo_stable_mpc.md)."""
    out = {}
    for name in ('leo_mpc', 'leo_mpc_stable', 'leo_mpc_fuel'):
        sc = load_scenario(name)
        sc['initial_state_hill'] = dict(AFTER_COAST)
        out[name] = run_loop(sc, duration_s=60.0 * 4000)[0]
    crash = out['leo_mpc'].failure
    assert crash is not None and crash['step'] < 2000 and 'below the Earth surface' in crash['reason']
    for name in ('leo_mpc_stable', 'leo_mpc_fuel'):
        run = out[name]
        assert run.failure is None and len(run.t_s) == 4001
        assert np.linalg.norm(run.blocks['x_hill'][-1, :3]) < 10.0, name
