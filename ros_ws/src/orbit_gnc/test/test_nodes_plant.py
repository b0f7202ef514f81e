"""orbit_sim_node alone, driven by a fake controller in the test process:
malformed / NaN / Inf / wrong-frame / stale commands are rejected and counted, the plant saturates."""

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from orbit_gnc.graph.testing import Observer, graph_env, private_domain, start_node, stop
from orbit_gnc.ros.conversions import ns_to_stamp, stamp_to_ns
from orbit_gnc.ros.diagnostics import values_of
from orbit_gnc.ros.qos import COMMAND_QOS
from orbit_gnc.ros.trajectory_log import load_result

STEPS = 10


@pytest.fixture(scope='module')
def domain_id():
    with private_domain() as d:
        yield d


def _cmd(stamp, force, frame='hill'):
    m = WrenchStamped()
    m.header.stamp = stamp
    m.header.frame_id = frame
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = force
    return m


@pytest.mark.ros
def test_plant_rejects_bad_commands_and_saturates(domain_id, tmp_path):
    obs = Observer(domain_id)
    pub = obs.node.create_publisher(WrenchStamped, '/orbit/thrust_cmd', COMMAND_QOS)
    answered = set()

    def answer(state):
        t_ns = stamp_to_ns(state.header.stamp)
        if t_ns in answered:
            return  # a resent state
        answered.add(t_ns)
        s = state.header.stamp
        good = serialize_message(_cmd(s, (0.1, 0.0, 0.0)))
        pub.publish(good[:40])                       # truncated bytes
        pub.publish(b'\x00\x07' + good[2:])           # not plain CDR
        pub.publish(_cmd(s, (float('nan'), 0.0, 0.0)))
        pub.publish(_cmd(s, (float('inf'), 0.0, 0.0)))
        pub.publish(_cmd(s, (0.1, 0.0, 0.0), frame='body'))
        if t_ns > 0:
            pub.publish(_cmd(ns_to_stamp(t_ns - 60_000_000_000), (0.1, 0.0, 0.0)))
        pub.publish(_cmd(s, (1.0e3, -1.0e3, 0.05)))  # valid, far beyond the 0.2 N limit

    obs.record(Odometry, '/orbit/relative_state', callback=answer)
    obs.record(DiagnosticArray, '/diagnostics')
    obs.record(Clock, '/clock')
    result = tmp_path / 'result.json'
    plant = start_node('orbit_sim_node', {
        'scenario': 'leo_mpc', 'duration_s': 60.0 * STEPS, 'command_timeout_s': 60.0,
        'result_path': str(result), 'position_source': obs.node.get_name()},
        graph_env(domain_id), tmp_path / 'plant.log')
    try:
        assert obs.spin_until(lambda: plant.poll() is not None, 120), (tmp_path / 'plant.log').read_text()
        assert plant.returncode == 0
        r = load_result(result)
        c = r['commands']['position']
        assert r['steps'] == STEPS and r['coast_steps'] == 0
        assert c['rejected_malformed'] >= 2 * STEPS
        assert c['rejected_nan'] >= STEPS and c['rejected_inf'] >= STEPS
        assert c['rejected_wrong_frame'] >= STEPS and c['rejected_stale'] >= STEPS - 1
        assert c['accepted'] == STEPS
        assert all(list(u) == [0.2, -0.2, 0.05] for u in r["u_hill_N"])
        # Reported on /diagnostics too (the plant publishes a last status at the end).
        diag = obs.spin_until(lambda: [v for m in obs.inbox['/diagnostics']
                                       if (v := values_of(m, 'orbit_sim_node: plant'))
                                       and v['step'] == str(STEPS)], 30)
        assert diag and int(diag[-1]['position_rejected_nan']) >= STEPS
        # /clock carries simulated time, one tick per state published.
        clocks = [stamp_to_ns(m.clock) for m in obs.inbox['/clock']]
        assert clocks and clocks == sorted(clocks) and clocks[-1] == 60_000_000_000 * STEPS  # t_0 .. t_N
    finally:
        stop(plant)
        obs.close()


@pytest.mark.ros
def test_realtime_stale_command_coasts_and_warns(domain_id, tmp_path):
    """Real time, ZOH: a controller that stops answering is timed out, the plant coasts and warns."""
    obs = Observer(domain_id, 'test_rt')
    pub = obs.node.create_publisher(WrenchStamped, '/orbit/thrust_cmd', COMMAND_QOS)
    count = []

    def answer(state):
        count.append(1)
        if len(count) <= 5:
            pub.publish(_cmd(state.header.stamp, (0.1, 0.0, 0.0)))

    obs.record(Odometry, '/orbit/relative_state', callback=answer)
    obs.record(DiagnosticArray, '/diagnostics')
    result = tmp_path / 'rt.json'
    plant = start_node('orbit_sim_node', {
        'scenario': 'leo_mpc', 'mode': 'realtime', 'rate_factor': 600.0, 'duration_s': 1800.0,
        'stale_timeout_s': 120.0, 'diagnostics_period_s': 0.2, 'result_path': str(result),
        'position_source': obs.node.get_name()},
        graph_env(domain_id), tmp_path / 'plant.log')
    try:
        warn = obs.spin_until(lambda: [m for m in obs.inbox['/diagnostics'] for s in m.status
                                       if s.name == 'orbit_sim_node: plant' and s.level == b'\x01'
                                       and 'lost' in s.message], 120)
        assert warn, (tmp_path / 'plant.log').read_text()
        assert obs.spin_until(lambda: plant.poll() is not None, 120)
        r = load_result(result)
        assert r['mode'] == 'realtime' and r['steps'] == 30
        # ZOH: the 5 answers are applied, then held while fresh (<= 2 steps), then coast.
        applied = [u[0] for u in r['u_hill_N']]
        assert 0.1 in applied and applied[-1] == 0.0
        assert r['coast_steps'] >= 20 and r['timeouts'] >= 1
        assert len(r['step_period_wall_s']) == 29
    finally:
        stop(plant)
        obs.close()


@pytest.mark.ros
def test_realtime_clock_starts_without_a_controller_that_never_answers(domain_id, tmp_path):
    """Real time waits for the first answers, but not for ever: after command_timeout_s the
    plant names the silent controller, starts its clock and coasts every step on it."""
    obs = Observer(domain_id, 'test_rt_silent')
    obs.node.create_publisher(WrenchStamped, '/orbit/thrust_cmd', COMMAND_QOS)   # matched, silent
    states = []
    obs.record(Odometry, '/orbit/relative_state', callback=lambda s: states.append(stamp_to_ns(s.header.stamp)))
    result = tmp_path / 'rt_silent.json'
    log = tmp_path / 'plant.log'
    plant = start_node('orbit_sim_node', {
        'scenario': 'leo_mpc', 'mode': 'realtime', 'rate_factor': 600.0, 'duration_s': 600.0,
        'command_timeout_s': 1.0, 'resend_period_s': 0.2, 'result_path': str(result),
        'position_source': obs.node.get_name()}, graph_env(domain_id), log)
    try:
        assert obs.spin_until(lambda: plant.poll() is not None, 120), log.read_text()
        r = load_result(result)
        assert r['mode'] == 'realtime' and r['steps'] == 10 and r['coast_steps'] == 10
        text = log.read_text()
        assert "no first command from ['position'] within 1 s" in text, text
        assert states.count(0) >= 2, states[:5]     # t_0 was resent while the plant waited
    finally:
        stop(plant)
        obs.close()
