"""orbit-gnc topic/node/param against a running graph (ros2cli look-alikes)."""
import subprocess

import pytest
import yaml

from orbit_gnc.graph.testing import bin_path, graph_env, private_domain, start_node, stop, wait_until


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    """Plant in real time (10 steps per wall second) + MPC node, for the whole module."""
    tmp = tmp_path_factory.mktemp('inspect')
    with private_domain() as d:
        env = graph_env(d)
        ctrl = start_node('orbit_mpc_node', {'scenario': 'leo_lqr', 'use_sim_time': True}, env,
                          tmp / 'ctrl.log')
        plant = start_node('orbit_sim_node', {'scenario': 'leo_lqr', 'mode': 'realtime',
                                              'rate_factor': 600.0, 'duration_s': 1.0e7}, env,
                           tmp / 'plant.log')
        log = tmp / 'plant.log'
        assert wait_until(lambda: 'stepping' in log.read_text(), 120), log.read_text()
        yield env
        stop(plant)
        stop(ctrl)


def _cli(env, *args, timeout=120):
    p = subprocess.run([bin_path('orbit-gnc'), *args], env=env, capture_output=True, text=True,
                       timeout=timeout)
    assert p.returncode == 0, p.stderr
    return p.stdout


@pytest.mark.ros
def test_node_list(graph):
    names = wait_until(lambda: (out := _cli(graph, 'node', 'list')) and
                       {'/orbit_sim_node', '/orbit_mpc_node'} <= set(out.split()) and out, 60)
    assert names and not any(n.startswith('/_') for n in names.split())


@pytest.mark.ros
def test_topic_list_with_types(graph):
    want = ('/orbit/relative_state [nav_msgs/msg/Odometry]', '/clock [rosgraph_msgs/msg/Clock]',
                 '/orbit/thrust_cmd [geometry_msgs/msg/WrenchStamped]',
                 '/orbit/disturbance_accel [geometry_msgs/msg/AccelStamped]',
                 '/diagnostics [diagnostic_msgs/msg/DiagnosticArray]')
    # Discovery without a daemon can be partial on a loaded machine: ask again.
    out = wait_until(lambda: (o := _cli(graph, 'topic', 'list', '-t')) and
                     all(w in o.splitlines() for w in want) and o, 60, poll_s=0.5)
    assert out


@pytest.mark.ros
def test_topic_echo_once_field_yaml(graph):
    out = _cli(graph, 'topic', 'echo', '/orbit/relative_state', '--once', '--field', 'pose.pose.position')
    doc = yaml.safe_load(out.split('---')[0])
    assert set(doc) == {'x', 'y', 'z'} and all(isinstance(v, float) for v in doc.values())
    full = yaml.safe_load(_cli(graph, 'topic', 'echo', '/orbit/thrust_cmd', '--once').split('---')[0])
    assert full['header']['frame_id'] == 'hill' and set(full['wrench']) == {'force', 'torque'}


@pytest.mark.ros
def test_topic_hz_and_info(graph):
    out = _cli(graph, 'topic', 'hz', '/orbit/relative_state', '--duration', '3.5')
    assert 'average rate:' in out
    info = wait_until(lambda: (o := _cli(graph, 'topic', 'info', '/orbit/relative_state')) and
                      'Publisher count: 1' in o and o, 60, poll_s=0.5)
    assert info and 'Type: nav_msgs/msg/Odometry' in info
    verbose = wait_until(lambda: (o := _cli(graph, 'topic', 'info', '/orbit/thrust_cmd', '-v')) and
                         'Node name: orbit_mpc_node' in o and o, 60, poll_s=0.5)
    assert verbose and 'Reliability: RELIABLE' in verbose


@pytest.mark.ros
def test_param_list_get_set(graph):
    out = _cli(graph, 'param', 'list', '/orbit_sim_node')
    assert '  control_dt_s' in out and '  mode' in out
    assert _cli(graph, 'param', 'get', '/orbit_sim_node', 'mode').strip() == 'String value is: realtime'
    assert _cli(graph, 'param', 'get', '/orbit_sim_node', 'control_dt_s', '--hide-type').strip() == '60.0'
    assert 'Set parameter successful' in _cli(graph, 'param', 'set', '/orbit_sim_node', 'max_force_N',
                                              '[0.1, 0.1, 0.1]')
    assert _cli(graph, 'param', 'get', '/orbit_mpc_node', 'use_sim_time').strip() == 'Boolean value is: true'
