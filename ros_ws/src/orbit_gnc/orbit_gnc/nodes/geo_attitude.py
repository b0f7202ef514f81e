"""attitude_pd_node on a GEO scenario: the PD torque law of paper 001 (eq 28-29) of the core.

Inputs of step k, paired by stamp: /orbit/attitude (q_body_eci, omega_body),
/orbit/chaser_eci (the orbital frame R is the chaser's) and, when the orbital-frame
rate includes the held thrust (eq 12), /orbit/thrust_cmd (LVLH) with
/orbit/reference_eci to rotate it. Output: /orbit/torque_cmd (frame ``body``) stamped t_k.
"""
from __future__ import annotations

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry

from orbit_gnc.ros import topics as T
from orbit_gnc.ros.conversions import odometry_attitude, odometry_pv, set_vector3, stamp_to_ns, \
    vector3_to_array
from orbit_gnc.ros.geo_params import declare_geo_params, attitude_specs
from orbit_gnc.ros.pairing import StampPairer
from orbit_gnc.ros.params import StartupParameterError
from orbit_gnc.ros.qos import COMMAND_QOS, STATE_QOS
from orbit_gnc.ros.rebuild import rebuild_if_dirty


class GeoAttitudeAdapter:
    """Parameters in, ``AttitudePdController`` of the core, WrenchStamped out (on ``node``)."""

    def __init__(self, node, sc: dict):
        self.node, self.sc = node, sc
        case, self.params = declare_geo_params(node, sc, 'attitude_pd_node', attitude_specs,
                                               lambda n, v: setattr(self, 'dirty', True))
        self.law = self._build()
        self.dirty = False
        self.singular_steps = 0
        thrust = self.params.values['orbital_rate_thrust_term']
        self.pairer = StampPairer({'att', 'chaser'} | ({'ref', 'thrust'} if thrust else set()))
        self.cmd = WrenchStamped()
        self.cmd.header.frame_id = T.FRAME_BODY
        self.pub = node.create_publisher(WrenchStamped, T.TORQUE_CMD, COMMAND_QOS)
        node.create_subscription(Odometry, T.ATTITUDE, self._on_attitude, STATE_QOS)
        node.create_subscription(Odometry, T.CHASER_ECI,
                                 lambda m: self._offer(m, 'chaser', odometry_pv(m)), STATE_QOS)
        if thrust:
            node.create_subscription(Odometry, T.REFERENCE_ECI,
                                     lambda m: self._offer(m, 'ref', odometry_pv(m)), STATE_QOS)
            node.create_subscription(WrenchStamped, T.THRUST_CMD,
                                     lambda m: self._offer(m, 'thrust', vector3_to_array(m.wrench.force)),
                                     COMMAND_QOS)

    def _build(self):
        from orbit_gnc_core.attitude.pd_euler import AttitudePdController

        p = self.params.values
        try:
            return AttitudePdController(p['kp_torque_Nm_per_rad'], p['kd_torque_Nms_per_rad'],
                                        p['torque_max_N_m'], p['law'], self.sc['chaser']['mass_kg'],
                                        p['orbital_rate_thrust_term'],
                                        float(self.sc['simulation']['euler_warn_deg']))
        except ValueError as exc:
            raise StartupParameterError(f'attitude_pd_node: {exc}')

    def _on_attitude(self, msg) -> None:
        if stamp_to_ns(msg.header.stamp) == self.pairer.last_done_ns:
            self.pub.publish(self.cmd)  # a resent state: the same torque
            return
        self._offer(msg, 'att', odometry_attitude(msg))

    def _offer(self, msg, key, value) -> None:
        entry = self.pairer.offer(stamp_to_ns(msg.header.stamp), key, value)
        if entry is None:
            return
        rebuild_if_dirty(self, 'law', self._build, self.node.get_logger())
        q, w = entry['att']
        ch = entry['chaser']
        ref = entry.get('ref')
        out = self.law.command(q, w, ch[:3], ch[3:], entry.get('thrust'),
                               None if ref is None else ref[:3], None if ref is None else ref[3:])
        if out.euler_singular:
            self.singular_steps += 1
            self.node.get_logger().warn('3-2-1 Euler angles near theta = +-90 deg: the eq 29 law '
                                        'is near its singularity (law:=quaternion has none)',
                                        throttle_duration_sec=10.0)
        self.cmd.header.stamp = msg.header.stamp
        set_vector3(self.cmd.wrench.torque, out.torque_body_N_m)
        self.pub.publish(self.cmd)
