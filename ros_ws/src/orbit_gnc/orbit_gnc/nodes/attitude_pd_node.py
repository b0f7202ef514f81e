"""attitude_pd_node: attitude controller. Odometry (attitude) in, WrenchStamped torque out.

On a LEO scenario the law is the core's quaternion-error PD
(``orbit_gnc_core.attitude.quaternion_pd``); on a GEO scenario it is paper
001's PD (eq 28-29, 3-2-1 Euler angles to the orbital frame) or its
quaternion-error variant (:mod:`orbit_gnc.nodes.geo_attitude`). The commanded attitude is a parameter; gains, limits and
the command may change at run time (used from the next state on).
/diagnostics (status ``attitude_pd_node: controller``, every 1 s of wall clock):
steps, duplicate states and ``states_skipped``: attitudes never received (a stamp
gap of more than one ``control_dt_s``; this node answers every stamp it gets).
"""
from __future__ import annotations

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from orbit_gnc.nodes.skips import StateSkips
from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros import topics as T
from orbit_gnc.ros import wire
from orbit_gnc.ros.params import ParamSpec, ParameterTable, StartupParameterError
from orbit_gnc.ros.flow import flow_publisher
from orbit_gnc.ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, STATE_QOS
from orbit_gnc.ros.rebuild import rebuild_if_dirty
from orbit_gnc.ros.spin import run
from orbit_gnc.ros.startup import is_geo, load_scenario_param


def param_specs(sc: dict) -> list[ParamSpec]:
    att = sc.get('attitude', {}).get('controller', {})
    return [
        ParamSpec('scenario', sc['name'], 'scenario name or YAML path', read_only=True),
        ParamSpec('q_cmd', [float(x) for x in att.get('q_cmd', [0.0, 0.0, 0.0, 1.0])],
                  'commanded attitude quaternion (x, y, z, w), body from ECI', lo=-1.0, hi=1.0, length=4),
        ParamSpec('kp_N_m', [float(x) for x in att.get('kp_N_m', [0.05] * 3)],
                  'proportional gain [N m per unit quaternion error]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('kd_N_m_s', [float(x) for x in att.get('kd_N_m_s', [0.5] * 3)],
                  'derivative gain [N m s/rad]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('torque_max_N_m', [float(x) for x in att.get('torque_max_N_m', [0.01] * 3)],
                  'per-axis torque limit [N m]', lo=0.0, hi=1.0e3, length=3),
    ]


class AttitudePdNode(Node):
    """Thin adapter around QuaternionPdController."""

    def __init__(self):
        super().__init__('attitude_pd_node')
        self.sc = load_scenario_param(self)
        if is_geo(self.sc):  # paper 001's PD torque law (eq 28-29), or the quaternion-error PD
            from orbit_gnc.nodes.geo_attitude import GeoAttitudeAdapter

            self.geo = GeoAttitudeAdapter(self, self.sc)
            return
        self.params = ParameterTable(self, param_specs(self.sc), on_change=self._on_param)
        self.params.declare()
        self.law = self._build()
        self.dirty = False
        self.last_stamp_ns = None
        self.steps = self.duplicates = 0
        self.skips = StateSkips(self.get_logger(), self.sc['simulation']['control_dt_s'])
        self.enc_cmd = wire.WrenchEncoder(T.FRAME_BODY)
        self.pub = flow_publisher(self, WrenchStamped, T.TORQUE_CMD, COMMAND_QOS)
        self.pub_diag = flow_publisher(self, diag.DiagnosticArray, T.DIAGNOSTICS, DIAGNOSTICS_QOS)
        self.sub = wire.subscribe(self, Odometry, T.ATTITUDE, self._on_attitude, STATE_QOS)
        self.create_timer(1.0, self._publish_diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _build(self):
        from orbit_gnc_core.attitude.quaternion_pd import QuaternionPdController

        p = self.params.values
        try:
            return QuaternionPdController(p['kp_N_m'], p['kd_N_m_s'], p['torque_max_N_m'], p['q_cmd'])
        except ValueError as exc:
            raise StartupParameterError(f'attitude_pd_node: {exc}')

    def _on_param(self, name, value):
        self.dirty = True

    def _on_attitude(self, sample: wire.OdometrySample) -> None:
        stamp_ns = sample.stamp_ns
        if stamp_ns != self.last_stamp_ns:  # a resent state is answered with the same torque
            rebuild_if_dirty(self, 'law', self._build, self.get_logger())
            q, omega = sample.attitude()
            self.enc_cmd.encode(stamp_ns, torque=self.law.command(q, omega))
            if self.last_stamp_ns is None or stamp_ns > self.last_stamp_ns:
                self.skips.answered(stamp_ns, self.last_stamp_ns)  # (an older one is answered too)
            self.last_stamp_ns = stamp_ns
            self.steps += 1
        else:
            self.duplicates += 1
        self.pub.publish(self.enc_cmd.last)

    def _publish_diagnostics(self) -> None:
        values = {'steps': self.steps, 'duplicate_states': self.duplicates,
                  'states_skipped': self.skips.count}
        level = diag.WARN if self.skips.count else diag.OK
        message = f'{self.skips.count} states skipped' if self.skips.count else 'nominal'
        self.pub_diag.publish(diag.array(self.get_clock().now().to_msg(), [
            diag.status('attitude_pd_node: controller', level, message, values,
                        'attitude_pd_node')]))


def main(args=None) -> int:
    return run(AttitudePdNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
