"""Parameters: one-line refusal of invalid start values; allowed run-time changes act on the next step."""
import subprocess

import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry

from orbit_gnc.graph.testing import Observer, bin_path, graph_env, private_domain, start_node, stop
from orbit_gnc.ros.conversions import fill_odometry_pv
from orbit_gnc.ros.params import ParamSpec, descriptor
from orbit_gnc.ros.qos import STATE_QOS


@pytest.fixture(scope='module')
def domain_id():
    with private_domain() as d:
        yield d


def test_param_spec_check_and_descriptor():
    s = ParamSpec('dt_s', 10.0, 'step [s]', lo=0.01, hi=600.0, read_only=True)
    assert s.check(10.0) is None and s.check(5) is None
    assert 'in [0.01, 600]' in s.check(-1.0)
    d = descriptor(s)
    assert d.read_only and d.floating_point_range[0].to_value == 600.0 and d.description == 'step [s]'
    v = ParamSpec('q', [1.0, 1.0, 1.0], 'weights', lo=0.0, length=3)
    assert v.check([1.0, 2.0, 3.0]) is None and v.check([1.0, 2.0]) and v.check([-1.0, 0.0, 0.0])
    c = ParamSpec('mode', 'lockstep', 'mode', choices=('lockstep', 'realtime'))
    assert c.check('realtime') is None and 'lockstep' in c.check('fast')


@pytest.mark.ros
@pytest.mark.parametrize('exe, arg, needles', [
    ('orbit_sim_node', 'control_dt_s:=-5.0', ('control_dt_s', '-5.0', '[0.001, 3600]')),
    ('orbit_sim_node', 'mode:=fast', ('mode', "'fast'", 'lockstep')),
    ('orbit_mpc_node', 'np:=0', ('np', '0', '[1, 2000]')),
    ('orbit_mpc_node', 'r:=[0.1,0.0,0.1]', ('r=', '0.0', '[1e-12')),
    ('attitude_pd_node', 'kp_N_m:=[1.0,2.0]', ('kp_N_m', '3 values')),
])
def test_invalid_start_value_refused_in_one_line(domain_id, exe, arg, needles):
    p = subprocess.run([bin_path(exe), '--ros-args', '-p', arg], env=graph_env(domain_id),
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, p.stderr
    for n in needles:
        assert n in lines[0], lines[0]


def _state(t_s, x_m):
    m = Odometry()
    m.header.frame_id, m.child_frame_id = 'hill', 'chaser'
    fill_odometry_pv(m, (x_m, x_m, x_m), (0.0, 0.0, 0.0), int(t_s * 1e9))
    return m


@pytest.mark.ros
def test_runtime_limit_change_takes_effect_next_step(domain_id, tmp_path):
    env = graph_env(domain_id)
    ctrl = start_node('orbit_mpc_node', {'scenario': 'leo_lqr', 'controller': 'lqr_saturated'},
                      env, tmp_path / 'ctrl.log')
    obs = Observer(domain_id, 'test_params')
    try:
        cmds = []
        obs.record(WrenchStamped, '/orbit/thrust_cmd', callback=None)
        cmds = obs.inbox['/orbit/thrust_cmd']
        pub = obs.node.create_publisher(Odometry, '/orbit/relative_state', STATE_QOS)
        assert obs.spin_until(lambda: pub.get_subscription_count() >= 1 and
                              obs.node.count_publishers('/orbit/thrust_cmd') >= 1, 120)
        assert obs.publish_until(pub, _state(0.0, 1000.0), lambda: len(cmds) >= 1, 60)
        assert abs(cmds[-1].wrench.force.x) == pytest.approx(0.2)

        cli = [bin_path('orbit-gnc'), 'param']
        out = subprocess.run(cli + ['set', '/orbit_mpc_node', 'max_force_N', '[0.05, 0.05, 0.05]'],
                             env=env, capture_output=True, text=True, timeout=120)
        assert 'Set parameter successful' in out.stdout, out.stdout + out.stderr
        assert obs.publish_until(pub, _state(60.0, 1000.0),
                                 lambda: cmds[-1].header.stamp.sec == 60, 60)
        assert abs(cmds[-1].wrench.force.x) == pytest.approx(0.05)

        ro = subprocess.run(cli + ['set', '/orbit_mpc_node', 'np', '20'], env=env,
                            capture_output=True, text=True, timeout=120)
        assert ro.returncode == 1 and 'read-only' in ro.stdout
        bad = subprocess.run(cli + ['set', '/orbit_mpc_node', 'max_force_N', '[-1.0, 0.1, 0.1]'],
                             env=env, capture_output=True, text=True, timeout=120)
        assert bad.returncode == 1 and 'max_force_N' in bad.stdout and '[0, 10000]' in bad.stdout
    finally:
        stop(ctrl)
        obs.close()
