"""orbit_mpc_node: position controller (MPC, LQR or PD from the core) as a ROS node.

On a GEO scenario the node runs the PD force law of paper 001 instead
(:mod:`orbit_gnc.nodes.geo_position`).

Subscribes the relative state (nav_msgs/Odometry, Hill frame). With
disturbance feed-forward, the controller's own J2 + drag model needs the
reference ephemeris: by default the node propagates it on board from the
scenario (``ephemeris:=own``, bit for bit the plant's reference, see
``orbit_gnc_core.leo.ephemeris``), or it subscribes ``/orbit/reference_eci``
and pairs it with the state by stamp (``ephemeris:=topic``). It answers each
state with one thrust command (geometry_msgs/WrenchStamped, frame ``hill``)
stamped with the state's stamp, and reports the solver on /diagnostics.
A state received twice (the plant resends when a sample may have been lost)
is answered from a cache, so the controller's internal state (warm start,
shifted plan) advances exactly once per step and runs stay deterministic.
A state never answered (older than the last answer, or a stamp gap of more
than one ``control_dt_s``) is counted as ``states_skipped`` on /diagnostics
with a throttled warning (:mod:`orbit_gnc.nodes.skips`).
"""
from __future__ import annotations

import time
from collections import Counter, deque

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from orbit_gnc.nodes.skips import StateSkips
from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros import topics as T
from orbit_gnc.ros import wire
from orbit_gnc.ros.pairing import StampPairer
from orbit_gnc.ros.params import ParamSpec, ParameterTable, StartupParameterError
from orbit_gnc.ros.flow import flow_publisher
from orbit_gnc.ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, STATE_QOS
from orbit_gnc.ros.rebuild import rebuild_if_dirty
from orbit_gnc.ros.spin import run
from orbit_gnc.ros.startup import is_geo, load_scenario_param
from orbit_gnc.ros.trace import StepTrace

KINDS = ('mpc', 'lqr', 'lqr_saturated', 'pd')
# Node parameter -> scenario key it overrides (the core reads the scenario).
SCENARIO_KEYS = {
    'q': 'controller.mpc.q', 'r': 'controller.mpc.r',
    'np': 'controller.mpc.np', 'nc': 'controller.mpc.nc',
    'max_force_N': 'thrusters.max_force_N',
    'kp_N_per_m': 'controller.pd.kp_N_per_m', 'kd_N_s_per_m': 'controller.pd.kd_N_s_per_m',
}


def param_specs(sc: dict) -> list[ParamSpec]:
    c = sc['controller']
    mpc, pd = c.get('mpc', {}), c.get('pd', {})
    return [
        ParamSpec('scenario', sc['name'], 'scenario name or YAML path', read_only=True),
        ParamSpec('controller', c.get('kind', 'mpc'), 'position control law', choices=KINDS,
                  read_only=True),
        ParamSpec('q', [float(x) for x in mpc.get('q', [1.0] * 3)],
                  'output (position) weight, diagonal [1/m^2]', lo=0.0, hi=1.0e12, length=3),
        ParamSpec('r', [float(x) for x in mpc.get('r', [1.0] * 3)],
                  'input weight, diagonal [1/N^2]', lo=1.0e-12, hi=1.0e12, length=3),
        ParamSpec('np', int(mpc.get('np', 10)), 'MPC prediction horizon [steps]', lo=1, hi=2000,
                  read_only=True),
        ParamSpec('nc', int(mpc.get('nc', 4)), 'MPC control horizon [steps], <= np', lo=1, hi=2000,
                  read_only=True),
        ParamSpec('max_force_N', [float(x) for x in sc['thrusters']['max_force_N']],
                  'per-axis thrust bound of the controller [N]', lo=0.0, hi=1.0e4, length=3),
        ParamSpec('kp_N_per_m', [float(x) for x in pd.get('kp_N_per_m', [0.0] * 3)],
                  'PD proportional gain [N/m]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('kd_N_s_per_m', [float(x) for x in pd.get('kd_N_s_per_m', [0.0] * 3)],
                  'PD derivative gain [N s/m]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('ephemeris', 'own', 'feed-forward reference ephemeris: own (propagated on board '
                  'from the scenario, one message per step) or topic (/orbit/reference_eci)',
                  choices=('own', 'topic'), read_only=True),
        ParamSpec('diagnostics_period_s', 1.0, 'wall-clock period of /diagnostics [s]',
                  lo=0.01, hi=3600.0, read_only=True),
    ]


class OrbitMpcNode(Node):
    """Thin adapter: Odometry in, ``controller.command`` of the core, WrenchStamped out."""

    def __init__(self):
        super().__init__('orbit_mpc_node')
        self.base_sc = load_scenario_param(self)
        if is_geo(self.base_sc):  # the GEO approach: the PD force law of paper 001
            from orbit_gnc.nodes.geo_position import GeoPositionAdapter

            self.geo = GeoPositionAdapter(self, self.base_sc)
            return
        self.params = ParameterTable(self, param_specs(self.base_sc), on_change=self._on_param)
        self.params.declare()
        try:
            self.controller = self._build()
        except ValueError as exc:  # the core's one-line ParameterError
            raise StartupParameterError(f'orbit_mpc_node: {exc}')
        self.dirty = False
        self.last_stamp_ns = None
        self.enc_cmd = wire.WrenchEncoder(T.FRAME_HILL)
        self.trace = StepTrace('orbit_mpc_node')
        self.status_counts = Counter()
        self.solve_ms = deque(maxlen=500)
        self.last_info = {}
        self.steps = 0
        self.duplicates = 0
        self.malformed = 0
        self.skips = StateSkips(self.get_logger(), self.base_sc['simulation']['control_dt_s'])
        self.rebuild_note = ''
        # Feed-forward needs the reference ephemeris: propagated on board (own, the
        # default: one message per step) or taken from /orbit/reference_eci (topic).
        self.dist_model = None
        self.ephemeris = None
        self.pairer = StampPairer(('x', 'ref'))
        if getattr(self.controller, 'feedforward', False):
            from orbit_gnc_core.leo.disturbance import DisturbanceModel
            self.dist_model = DisturbanceModel.from_scenario(self.base_sc)
            if self.params.values['ephemeris'] == 'own':
                from orbit_gnc_core.leo.ephemeris import ReferenceEphemeris
                self.ephemeris = ReferenceEphemeris(self.base_sc)
            else:
                self.sub_ref = wire.subscribe(self, Odometry, T.REFERENCE_ECI, self._on_reference,
                                              STATE_QOS, on_malformed=self._on_malformed)
        # Warm up before the state subscription exists: the plant starts stepping
        # once it sees it matched, and the first state must not wait on compilation.
        self._warm_up()
        self.pub = flow_publisher(self, WrenchStamped, T.THRUST_CMD, COMMAND_QOS)
        self.pub_diag = flow_publisher(self, diag.DiagnosticArray, T.DIAGNOSTICS, DIAGNOSTICS_QOS)
        self.sub = wire.subscribe(self, Odometry, T.RELATIVE_STATE, self._on_state, STATE_QOS,
                                  on_malformed=self._on_malformed)
        self.create_timer(self.params.values['diagnostics_period_s'], self._publish_diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"controller {self.params.values['controller']} ready")

    def _warm_up(self) -> None:
        """One throw-away step on twins of the controller and ephemeris, before the graph runs.

        The first call pays numba's cache load and OSQP's first solve (measured:
        a 180 ms step 0 over DDS); a twin keeps the real controller's warm start
        and plan untouched, so runs stay deterministic.
        """
        init = self.base_sc['initial_state_hill']
        x = np.concatenate((init['position_m'], init['velocity_m_s'])).astype(float)
        a_dist = None
        if self.dist_model is not None:
            from orbit_gnc_core.leo.ephemeris import ReferenceEphemeris
            twin_ephemeris = ReferenceEphemeris(self.base_sc)
            a_dist = self.dist_model.hill_accel(*twin_ephemeris.state_at(0.0), x)
            twin_ephemeris.prefetch_next()
        self._build().command(0.0, x, a_dist)

    def _scenario(self) -> dict:
        from orbit_gnc_core.scenario import set_dotted

        sc = self.base_sc
        for name, key in SCENARIO_KEYS.items():
            sc = set_dotted(sc, key, self.params.values[name])
        return sc

    def _build(self):
        from orbit_gnc_core.control.factory import make_position_controller

        return make_position_controller(self._scenario(), self.params.values['controller'])

    def _on_param(self, name, value):
        # Weights and limits: the controller is rebuilt (set up once) before the next step.
        self.dirty = True

    def _on_malformed(self, exc: Exception) -> None:
        self.malformed += 1
        self.get_logger().warn(f'malformed state dropped: {exc}', throttle_duration_sec=5.0)

    def _on_reference(self, sample: wire.OdometrySample) -> None:
        self._pair(sample.stamp_ns, 'ref', sample.pv())

    def _on_state(self, sample: wire.OdometrySample) -> None:
        self.trace.mark('state_in')
        stamp_ns = sample.stamp_ns
        if stamp_ns == self.last_stamp_ns:
            self.duplicates += 1
            self.pub.publish(self.enc_cmd.last)
            return
        if self.last_stamp_ns is not None and stamp_ns < self.last_stamp_ns:
            self.skips.old(stamp_ns, self.last_stamp_ns)
            return  # an old state: the plant has moved on
        x = sample.pv()
        if self.dist_model is None:
            self._command(stamp_ns, x, None)
        elif self.ephemeris is not None:
            r_ref, v_ref = self.ephemeris.state_at(stamp_ns * 1e-9)
            self._command(stamp_ns, x, self.dist_model.hill_accel(r_ref, v_ref, x))
            # Off the critical path (the plant integrates meanwhile): the next step's reference.
            self.ephemeris.prefetch_next()
        else:
            self._pair(stamp_ns, 'x', x)

    def _pair(self, stamp_ns, key, value) -> None:
        """Compute once both halves of step k are in (DDS orders per topic only)."""
        entry = self.pairer.offer(stamp_ns, key, value)
        if entry is not None:
            ref = entry['ref']
            a_dist = self.dist_model.hill_accel(ref[:3], ref[3:], entry['x'])
            self._command(stamp_ns, entry['x'], a_dist)

    def _command(self, stamp_ns, x, a_dist) -> None:
        note = rebuild_if_dirty(self, 'controller', self._build, self.get_logger())
        if note is not None:
            self.rebuild_note = note
        t0 = time.perf_counter()
        out = self.controller.command(stamp_ns * 1e-9, x, a_dist)
        dt_ms = (time.perf_counter() - t0) * 1e3
        command = self.enc_cmd.encode(stamp_ns, out.u_hill_N)
        self.trace.mark('command_publish')
        self.pub.publish(command)
        self.trace.mark('command_sent')
        self.skips.answered(stamp_ns, self.last_stamp_ns)
        self.solve_ms.append(dt_ms)
        self.last_stamp_ns = stamp_ns
        self.steps += 1
        self.status_counts[out.status] += 1
        self.last_info = out.info

    def finish(self) -> None:
        """On shutdown (``orbit_gnc.ros.spin.run``): write the step trace if one was asked for."""
        trace = getattr(self, 'trace', None)
        if trace is not None:
            trace.dump()

    def _publish_diagnostics(self) -> None:
        values = {'controller': self.params.values['controller'], 'steps': self.steps,
                  'duplicate_states': self.duplicates, 'malformed_states': self.malformed,
                  'states_skipped': self.skips.count}
        if self.solve_ms:
            ms = np.asarray(self.solve_ms)
            values.update(step_ms_median=float(np.median(ms)), step_ms_p99=float(np.percentile(ms, 99)))
        values.update({f'status_{k}': v for k, v in sorted(self.status_counts.items())})
        for k, v in self.last_info.items():
            if isinstance(v, (int, float, str, bool, np.integer, np.floating)):
                values[k] = v
        fallbacks = sum(v for k, v in self.status_counts.items() if k != 'ok')
        values['fallbacks'] = fallbacks
        level = diag.WARN if (fallbacks and self.status_counts.get('ok', 0) == 0) else diag.OK
        message = self.rebuild_note or (f'{fallbacks} non-nominal steps' if fallbacks else 'nominal')
        if self.skips.count:
            level = diag.WARN
            message = f'{self.skips.count} states skipped; {message}'
        self.pub_diag.publish(diag.array(self.get_clock().now().to_msg(), [
            diag.status('orbit_mpc_node: controller', level, message, values, 'orbit_mpc_node')]))


def main(args=None) -> int:
    return run(OrbitMpcNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
