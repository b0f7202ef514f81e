"""attitude_pd_node: attitude in, body-frame torque out, answered once per stamp."""
import math

import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message

from orbit_gnc.graph.testing import Observer, graph_env, private_domain, start_node, stop
from orbit_gnc.ros.conversions import fill_odometry_attitude
from orbit_gnc.ros.qos import STATE_QOS


def test_quaternion_pd_law_restores():
    from orbit_gnc_core.attitude.quaternion_pd import QuaternionPdController

    law = QuaternionPdController([1.0] * 3, [10.0] * 3, [0.5] * 3)
    half = math.radians(10.0) / 2
    tau = law.command([math.sin(half), 0.0, 0.0, math.cos(half)], [0.0, 0.0, 0.0])
    assert tau[0] < 0 and tau[1] == 0 and tau[2] == 0            # pushes back
    tau_neg = law.command([-math.sin(half), 0.0, 0.0, -math.cos(half)], [0.0, 0.0, 0.0])
    assert tau_neg[0] == pytest.approx(tau[0])                   # q and -q: same attitude
    assert law.command([0, 0, 0, 1], [0.0, 0.0, 100.0])[2] == -0.5  # saturated


@pytest.mark.ros
def test_attitude_node_answers_torque_in_body_frame(tmp_path):
    with private_domain() as d:
        node = start_node('attitude_pd_node', {'kp_N_m': [1.0, 1.0, 1.0], 'torque_max_N_m': [0.5] * 3},
                          graph_env(d), tmp_path / 'att.log')
        obs = Observer(d, 'test_att')
        try:
            obs.record(WrenchStamped, '/orbit/torque_cmd')
            got = obs.inbox['/orbit/torque_cmd']
            pub = obs.node.create_publisher(Odometry, '/orbit/attitude', STATE_QOS)
            assert obs.spin_until(lambda: pub.get_subscription_count() >= 1 and
                                  obs.node.count_publishers('/orbit/torque_cmd') >= 1, 120)
            m = Odometry()
            m.header.frame_id, m.child_frame_id = 'eci', 'body'
            half = math.radians(10.0) / 2
            fill_odometry_attitude(m, (0.0, math.sin(half), 0.0, math.cos(half)), (0.0, 0.0, 0.0), 60 * 10**9)
            # Malformed bytes first, from a writer of their own: dropped and logged, the node
            # keeps serving. (A reliable KEEP_ALL stream is in order per writer: an empty
            # sample that the reader can never take would hold back later ones on that writer.)
            junk_pub = obs.node.create_publisher(Odometry, '/orbit/attitude', 10)
            assert obs.spin_until(lambda: junk_pub.get_subscription_count() >= 1, 60)
            for junk in (b'\x00\x01\x00\x00garbage', serialize_message(m)[:100], b''):
                junk_pub.publish(junk)
            # Resent until two answers are in; a resent state must get the same answer.
            assert obs.publish_until(pub, m, lambda: len(got) >= 2, 60), (tmp_path / 'att.log').read_text()
            c = got[0]
            assert c.header.frame_id == 'body' and c.header.stamp.sec == 60
            assert c.wrench.torque.y < 0 and c.wrench.force.x == 0.0
            assert got[1].wrench.torque.y == c.wrench.torque.y
            assert node.poll() is None and 'malformed Odometry dropped' in (tmp_path / 'att.log').read_text()
        finally:
            stop(node)
            obs.close()
