"""orbit_mpc_node on a GEO scenario: the PD force law (paper 001, eq 26-27) of the core.

Inputs of step k, paired by stamp: /orbit/relative_state (LVLH), /orbit/reference_eci
(the target's ECI state: the law acts per ECI axis) and, with the lever-arm coupling,
/orbit/attitude. Output: /orbit/thrust_cmd (frame ``lvlh``) stamped t_k. A resent
state is answered from the cache. A state never answered (older than the last
answer, or a stamp gap of more than one ``simulation.dt_s``: a step whose inputs
never all came) is counted as ``states_skipped`` on /diagnostics.
"""
from __future__ import annotations

import time

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType

from orbit_gnc.nodes.skips import StateSkips
from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros import topics as T
from orbit_gnc.ros import wire
from orbit_gnc.ros.geo_params import declare_geo_params, position_specs
from orbit_gnc.ros.pairing import StampPairer
from orbit_gnc.ros.params import StartupParameterError
from orbit_gnc.ros.flow import flow_publisher
from orbit_gnc.ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, STATE_QOS
from orbit_gnc.ros.rebuild import rebuild_if_dirty


class GeoPositionAdapter:
    """Parameters in, ``PdForceController`` of the core, WrenchStamped out (on ``node``)."""

    def __init__(self, node, sc: dict):
        self.node, self.sc = node, sc
        case, self.params = declare_geo_params(node, sc, 'orbit_mpc_node', position_specs,
                                               lambda n, v: setattr(self, 'dirty', True))
        self.law = self._build()
        self.dirty = False
        self.steps = self.duplicates = 0
        self.skips = StateSkips(node.get_logger(), sc['simulation']['dt_s'])
        self.solve_ms = []
        self.note = ''
        keys = {'x', 'ref'} | ({'att'} if self.law.needs_attitude else set())
        self.pairer = StampPairer(keys)
        self.enc_cmd = wire.WrenchEncoder(T.FRAME_LVLH)
        self.pub = flow_publisher(node, WrenchStamped, T.THRUST_CMD, COMMAND_QOS)
        self.pub_diag = flow_publisher(node, diag.DiagnosticArray, T.DIAGNOSTICS, DIAGNOSTICS_QOS)
        wire.subscribe(node, Odometry, T.RELATIVE_STATE, self._on_state, STATE_QOS)
        wire.subscribe(node, Odometry, T.REFERENCE_ECI, lambda m: self._offer(m, 'ref', m.pv()),
                       STATE_QOS)
        if self.law.needs_attitude:
            wire.subscribe(node, Odometry, T.ATTITUDE, lambda m: self._offer(m, 'att', m.attitude()),
                           STATE_QOS)
        node.create_timer(self.params.values['diagnostics_period_s'], self._diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        node.get_logger().info(f"GEO PD force law ready (coupling {case['coupling']})")

    def _build(self):
        from orbit_gnc_core.geo.control import PdForceController

        p = self.params.values
        try:
            return PdForceController(p['pd_kp_force_N_per_m'], p['pd_kd_force_N_s_per_m'],
                                     p['thrust_max_N'], p['coupling'],
                                     self.sc['chaser']['lever_arm_body_m'])
        except ValueError as exc:
            raise StartupParameterError(f'orbit_mpc_node: {exc}')

    def _on_state(self, sample: wire.OdometrySample) -> None:
        if sample.stamp_ns == self.pairer.last_done_ns:
            self.duplicates += 1
            self.pub.publish(self.enc_cmd.last)
            return
        last = self.pairer.last_done_ns
        if last is not None and sample.stamp_ns < last:
            self.skips.old(sample.stamp_ns, last)
            return
        self._offer(sample, 'x', sample.pv())

    def _offer(self, sample, key, value) -> None:
        last = self.pairer.last_done_ns
        entry = self.pairer.offer(sample.stamp_ns, key, value)
        if entry is None:
            return
        self.skips.answered(sample.stamp_ns, last)
        note = rebuild_if_dirty(self, 'law', self._build)
        if note is not None:
            self.note = note
        t0 = time.perf_counter()
        x, ref = entry['x'], entry['ref']
        q, w = entry.get('att', (None, None))
        out = self.law.command(x[:3], x[3:], ref[:3], ref[3:], q, w)
        self.solve_ms.append((time.perf_counter() - t0) * 1e3)
        self.pub.publish(self.enc_cmd.encode(sample.stamp_ns, out.force_lvlh_N))
        self.steps += 1

    def _diagnostics(self) -> None:
        values = {'controller': 'pd', 'steps': self.steps, 'duplicate_states': self.duplicates,
                  'states_skipped': self.skips.count, 'fallbacks': 0}
        if self.solve_ms:
            ms = np.asarray(self.solve_ms[-500:])
            values.update(step_ms_median=float(np.median(ms)), step_ms_p99=float(np.percentile(ms, 99)))
        self.pub_diag.publish(diag.array(self.node.get_clock().now().to_msg(), [
            diag.status('orbit_mpc_node: controller', diag.WARN if self.skips.count else diag.OK,
                        (f'{self.skips.count} states skipped; ' if self.skips.count else '')
                        + (self.note or 'nominal'), values,
                        'orbit_mpc_node')]))
