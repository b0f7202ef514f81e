"""End to end with the real node graph: ``orbit-gnc launch ... --bag``.

The lockstep LEO graph (orbit_sim_node + orbit_mpc_node with LQR) is
recorded by mcap_recorder_node; then

* ``bag metrics`` equals the in-process core run of the same scenario
  (bit for bit: float64 survives CDR unchanged);
* replaying the recorded ``/orbit/relative_state`` to a fresh orbit_mpc_node
  gives commands equal to the recorded ``/orbit/thrust_cmd``.
"""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from orbit_gnc.bag.io.bag_reader import open_bag
from orbit_gnc.analysis.series import extract_leo_series

from test_bag_offline import read_all_readers
from test_bag_support import cli_cmd, replay_until_complete, ros_env

pytestmark = pytest.mark.ros
DURATION_S = 1800.0


@pytest.fixture(scope='module')
def graph_bag(tmp_path_factory):
    pytest.importorskip('orbit_gnc.graph.bringup')
    bag = tmp_path_factory.mktemp('graph') / 'lqr'
    env = ros_env()
    res = subprocess.run(cli_cmd('launch', 'leo_lqr', '--duration', str(DURATION_S), '--bag',
                                 str(bag), '--domain-id', env['ROS_DOMAIN_ID']),
                         env=env, capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return bag


def test_graph_bag_interop_and_metrics_equal_in_process(graph_bag):
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.leo.simulation import run_closed_loop
    from orbit_gnc_core.metrics import leo_metrics
    from orbit_gnc_core.scenario import load_scenario
    from orbit_gnc.analysis.bag_metrics import reference_period_s
    counts = read_all_readers(graph_bag)
    assert counts['/orbit/relative_state'] == counts['/orbit/thrust_cmd'] >= DURATION_S / 60
    sc = load_scenario('leo_lqr')
    traj = run_closed_loop(sc, make_position_controller(sc, 'lqr'), duration_s=DURATION_S)
    expected = leo_metrics(traj.t_s, traj.x_hill, traj.u_hill_N, sc['spacecraft']['mass_kg'],
                           sc['thrusters']['max_force_N'], reference_period_s(sc),
                           sc['simulation']['control_dt_s'])
    res = subprocess.run(cli_cmd('bag', 'metrics', str(graph_bag), '--json', '--scenario',
                                 'leo_lqr'), capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    for key, value in expected.items():
        assert got[key] == value, key


def test_replayed_graph_states_drive_controller_to_recorded_commands(graph_bag, tmp_path):
    recorded = extract_leo_series(open_bag(graph_bag))
    stamps = [int(round(t * 1e9)) for t in recorded.t_s]
    replayed = replay_until_complete(graph_bag, tmp_path, stamps, None, rate=None)
    assert set(stamps) <= set(replayed)
    assert np.array_equal(np.array([replayed[k] for k in stamps]), recorded.u_hill_N)
