"""attitude_pd_node on a GEO scenario: the PD torque law of paper 001 (eq 28-29) of the core.

Inputs of step k, paired by stamp: /orbit/attitude (q_body_eci, omega_body),
/orbit/chaser_eci (the orbital frame R is the chaser's) and, when the orbital-frame
rate includes the held thrust (eq 12), /orbit/thrust_cmd (LVLH) with
/orbit/reference_eci to rotate it. Output: /orbit/torque_cmd (frame ``body``) stamped t_k.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry

from orbit_gnc.ros import topics as T
from orbit_gnc.ros import wire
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
        self.enc_cmd = wire.WrenchEncoder(T.FRAME_BODY)
        self.pub = node.create_publisher(WrenchStamped, T.TORQUE_CMD, COMMAND_QOS)
        wire.subscribe(node, Odometry, T.ATTITUDE, self._on_attitude, STATE_QOS)
        wire.subscribe(node, Odometry, T.CHASER_ECI, lambda m: self._offer(m, 'chaser', m.pv()),
                       STATE_QOS)
        if thrust:
            wire.subscribe(node, Odometry, T.REFERENCE_ECI, lambda m: self._offer(m, 'ref', m.pv()),
                           STATE_QOS)
            wire.subscribe(node, WrenchStamped, T.THRUST_CMD,
                           lambda m: self._offer(m, 'thrust', np.array(m.force)), COMMAND_QOS)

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

    def _on_attitude(self, sample: wire.OdometrySample) -> None:
        if sample.stamp_ns == self.pairer.last_done_ns:
            self.pub.publish(self.enc_cmd.last)  # a resent state: the same torque
            return
        self._offer(sample, 'att', sample.attitude())

    def _offer(self, sample, key, value) -> None:
        entry = self.pairer.offer(sample.stamp_ns, key, value)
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
        self.pub.publish(self.enc_cmd.encode(sample.stamp_ns, torque=out.torque_body_N_m))
