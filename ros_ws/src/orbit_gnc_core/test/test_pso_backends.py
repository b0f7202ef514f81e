"""Scale-out: Dask LocalCluster and process pool give the serial result bit for bit."""
import numpy as np
import pytest

from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.pso.backends import Evaluator
from orbit_gnc_core.pso.campaign import run_campaign, run_case
from orbit_gnc_core.pso.objective import gains_to_ros_params, make_problem, paper_gains_vector
from orbit_gnc_core.pso.optimizer import pso_minimize


@pytest.fixture(scope='module')
def prob():
    return make_problem(load_geo_scenario(), duration_s=300.0)


def _run(ev, prob):
    return pso_minimize(ev, prob.lower, prob.upper, particles=12, iterations=3, seed=5)


def test_paper_gains_finite_cost_and_ros_params(prob):
    sc = load_geo_scenario()
    c = prob(paper_gains_vector(sc)[None])
    assert np.isfinite(c[0]) and c[0] > 0
    d = gains_to_ros_params(paper_gains_vector(sc), 'per_km')
    assert d['orbit_mpc_node']['ros__parameters']['pd_kp_force_N_per_m'][0] == pytest.approx(3.5922e-3)
    assert set(d) == {'/**', 'orbit_mpc_node', 'attitude_pd_node'}


def test_dask_local_cluster_identical_to_serial(prob):
    pytest.importorskip('distributed')
    serial = _run(prob, prob)
    with Evaluator(prob, backend='dask', workers=2) as ev:
        dsk = _run(ev, prob)
    np.testing.assert_array_equal(serial.best_x, dsk.best_x)
    assert serial.history_best_cost == dsk.history_best_cost


def test_chunked_serial_identical(prob):
    serial = _run(prob, prob)
    with Evaluator(prob, backend='serial', chunks=5) as ev:
        chunked = _run(ev, prob)
    np.testing.assert_array_equal(serial.best_x, chunked.best_x)


def test_campaign_case_rerun_alone_matches():
    sc = load_geo_scenario()
    res = run_campaign(sc, cases=6, seed=3, duration_s=300.0)
    assert len(set(res['seeds'])) == 6
    k = 4
    np.testing.assert_array_equal(run_case(sc, res['seeds'][k], duration_s=300.0), res['metrics'][k])
    assert res['stats']['cases'] == 6
    # dispersion really changes the outcome
    assert np.std(res['metrics'][:, 2]) > 0
