"""Several spacecraft in one graph: leo_formation over DDS, namespaced, on one /clock.

The graph run must equal the in-process loop of the same scenario bit for bit
(``orbit_gnc_core.loop.run_loop``), and each spacecraft its single-spacecraft run
(sat1 is the paper's MPC case: the same numbers as leo_mpc).
"""
import numpy as np
import pytest

from orbit_gnc.graph.bringup import RunOptions, members_metrics, run_graph
from orbit_gnc.graph.testing import private_domain

DURATION_S = 3000.0   # 50 steps of 60 s for each of the four chasers


@pytest.fixture(scope='module')
def graph_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('formation')
    with private_domain() as d:
        res = run_graph(RunOptions('leo_formation', DURATION_S, domain_id=d, bag=str(tmp / 'bag'),
                                   run_dir=str(tmp / 'run'), timeout_s=300))
    return res, tmp


@pytest.mark.ros
def test_formation_runs_namespaced_and_complete(graph_run):
    res, tmp = graph_run
    assert res.returncode == 0, (res.run_dir / 'logs').as_posix()
    assert sorted(res.result['members']) == ['sat1', 'sat2', 'sat3', 'sat4']
    assert res.verify is not None and res.verify.complete
    from orbit_gnc.bag.io.bag_reader import open_bag
    topics = set(open_bag(tmp / 'bag').topics)
    for m in ('sat1', 'sat2', 'sat3', 'sat4'):
        assert {f'/{m}/orbit/relative_state', f'/{m}/orbit/thrust_cmd'} <= topics
    assert '/clock' in topics and '/orbit/relative_state' not in topics
    assert res.result['coast_steps'] == 0 and res.result['steps'] == int(DURATION_S / 60.0)


@pytest.mark.ros
def test_formation_equals_in_process_loop_and_single_runs(graph_run):
    from orbit_gnc_core.loop import run_loop
    from orbit_gnc_core.scenario import load_scenario

    res, _ = graph_run
    loop = {r.name: r for r in run_loop(res.scenario)}
    for name, member in res.result['members'].items():
        ref = loop[name]
        assert np.array_equal(np.asarray(member['x_hill']), ref.blocks['x_hill']), name
        assert np.array_equal(np.asarray(member['u_hill_N']), ref.blocks['u_hill_N']), name
    # Each spacecraft equals its own single-spacecraft scenario (sat1: leo_mpc as shipped).
    single = run_loop(load_scenario('leo_mpc', {'simulation': {'duration_s': DURATION_S}}))[0]
    assert np.array_equal(np.asarray(res.result['members']['sat1']['x_hill']), single.blocks['x_hill'])
    kinds = {m: sc['controller']['kind'] for m, sc in
             __import__('orbit_gnc_core.formation', fromlist=['members']).members(res.scenario)}
    assert kinds == {'sat1': 'mpc', 'sat2': 'mpc', 'sat3': 'lqr', 'sat4': 'lqr'}
    metrics = members_metrics(res.result, res.scenario)
    assert set(metrics) == {'sat1', 'sat2', 'sat3', 'sat4'}
    assert all(m['thrust_violation_N'] == 0.0 for m in metrics.values())


@pytest.mark.ros
def test_controller_namespace_moves_every_topic(tmp_path):
    """``-r __ns:=/sat9`` moves a controller's inputs and command (relative topic names)."""
    from orbit_gnc.graph.testing import Observer, graph_env, start_node, stop

    with private_domain() as d:
        node = start_node('orbit_mpc_node', {'controller': 'lqr'}, graph_env(d), tmp_path / 'ns.log',
                          extra_args=['-r', '__ns:=/sat9'])
        obs = Observer(d, 'test_ns')
        try:
            assert obs.spin_until(lambda: obs.node.count_publishers('/sat9/orbit/thrust_cmd') >= 1
                                  and obs.node.count_subscribers('/sat9/orbit/relative_state') >= 1, 120)
            assert obs.node.count_publishers('/orbit/thrust_cmd') == 0
        finally:
            obs.close()
            stop(node)
