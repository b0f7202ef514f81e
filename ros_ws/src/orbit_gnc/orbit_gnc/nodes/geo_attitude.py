"""attitude_pd_node on a GEO scenario: the PD torque law of paper 001 (eq 28-29) of the core.

Inputs of step k, paired by stamp: /orbit/attitude (q_body_eci, omega_body),
/orbit/chaser_eci (the orbital frame R is the chaser's) and, when the orbital-frame
rate includes the held thrust (eq 12), /orbit/thrust_cmd (LVLH) with
/orbit/reference_eci to rotate it. Output: /orbit/torque_cmd (frame ``body``) stamped t_k.
/diagnostics (status ``attitude_pd_node: controller``): steps, duplicate states,
``states_skipped`` (older than the last answer, or a stamp gap of more than one
``simulation.dt_s``: a step whose inputs never all came) and Euler-singular steps.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType

from orbit_gnc.nodes.skips import StateSkips
from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros import topics as T
from orbit_gnc.ros import wire
from orbit_gnc.ros.geo_params import declare_geo_params, attitude_specs
from orbit_gnc.ros.pairing import StampPairer
from orbit_gnc.ros.params import StartupParameterError
from orbit_gnc.ros.flow import flow_publisher
from orbit_gnc.ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, STATE_QOS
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
        self.steps = self.duplicates = 0
        self.skips = StateSkips(node.get_logger(), sc['simulation']['dt_s'])
        thrust = self.params.values['orbital_rate_thrust_term']
        self.pairer = StampPairer({'att', 'chaser'} | ({'ref', 'thrust'} if thrust else set()))
        self.enc_cmd = wire.WrenchEncoder(T.FRAME_BODY)
        self.pub = flow_publisher(node, WrenchStamped, T.TORQUE_CMD, COMMAND_QOS)
        self.pub_diag = flow_publisher(node, diag.DiagnosticArray, T.DIAGNOSTICS, DIAGNOSTICS_QOS)
        wire.subscribe(node, Odometry, T.ATTITUDE, self._on_attitude, STATE_QOS)
        wire.subscribe(node, Odometry, T.CHASER_ECI, lambda m: self._offer(m, 'chaser', m.pv()),
                       STATE_QOS)
        if thrust:
            wire.subscribe(node, Odometry, T.REFERENCE_ECI, lambda m: self._offer(m, 'ref', m.pv()),
                           STATE_QOS)
            wire.subscribe(node, WrenchStamped, T.THRUST_CMD,
                           lambda m: self._offer(m, 'thrust', np.array(m.force)), COMMAND_QOS)
        node.create_timer(1.0, self._diagnostics, clock=Clock(clock_type=ClockType.STEADY_TIME))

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
        last = self.pairer.last_done_ns
        if sample.stamp_ns == last:
            self.duplicates += 1
            self.pub.publish(self.enc_cmd.last)  # a resent state: the same torque
            return
        if last is not None and sample.stamp_ns < last:
            self.skips.old(sample.stamp_ns, last)
            return
        self._offer(sample, 'att', sample.attitude())

    def _offer(self, sample, key, value) -> None:
        last = self.pairer.last_done_ns
        entry = self.pairer.offer(sample.stamp_ns, key, value)
        if entry is None:
            return
        self.skips.answered(sample.stamp_ns, last)
        self.steps += 1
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

    def _diagnostics(self) -> None:
        values = {'law': self.params.values['law'], 'steps': self.steps,
                  'duplicate_states': self.duplicates, 'states_skipped': self.skips.count,
                  'euler_singular_steps': self.singular_steps}
        level = diag.WARN if self.skips.count else diag.OK
        message = f'{self.skips.count} states skipped' if self.skips.count else 'nominal'
        self.pub_diag.publish(diag.array(self.node.get_clock().now().to_msg(), [
            diag.status('attitude_pd_node: controller', level, message, values,
                        'attitude_pd_node')]))
