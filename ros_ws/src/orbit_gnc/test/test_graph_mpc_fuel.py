"""The fuel-optimal MPC over DDS: ``leo_mpc_fuel`` as a graph equals the in-process loop.

``controller.kind: mpc_fuel`` reaches the graph only through the mission's parameter list
(its kinds come from ``control.factory.CONTROLLER_KINDS``); nothing in the nodes names it.
The graph run (plant node + position law node, lockstep) must equal
``orbit_gnc_core.loop.run_loop`` of the same scenario bit for bit: the law plans its deadline
from the same state and time, and HiGHS is deterministic.
"""
import numpy as np
import pytest

from orbit_gnc.graph.bringup import RunOptions, run_graph
from orbit_gnc.graph.testing import private_domain

STEPS = 20
DURATION_S = STEPS * 60.0   # 20 steps of the scenario's 60 s


@pytest.fixture(scope='module')
def graph_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('mpc_fuel')
    with private_domain() as d:
        res = run_graph(RunOptions('leo_mpc_fuel', DURATION_S, domain_id=d, run_dir=str(tmp / 'run'),
                                   timeout_s=300))
    return res


@pytest.mark.ros
def test_fuel_mpc_graph_runs_and_equals_in_process_loop(graph_run):
    from orbit_gnc_core.loop import run_loop

    res = graph_run
    assert res.returncode == 0, (res.run_dir / 'logs').as_posix()
    assert res.scenario['controller']['kind'] == 'mpc_fuel'
    assert res.result['steps'] == STEPS and res.result['coast_steps'] == 0
    ref = run_loop(res.scenario)[0]
    x = np.asarray(res.result['x_hill'])
    u = np.asarray(res.result['u_hill_N'])
    assert x.shape == (STEPS + 1, 6) and u.shape == (STEPS, 3)
    assert np.array_equal(x, ref.blocks['x_hill'])
    assert np.array_equal(u, ref.blocks['u_hill_N'])
    # it is manoeuvring: full thrust on some axis early, never beyond the limit
    assert np.max(np.abs(u)) <= 0.2 + 1e-12 and np.max(np.abs(u[0])) > 0.1
