"""A controller node for any mission: the law's inputs in, one command per step out.

The node asks the scenario's mission for the law of its role (``position`` or
``attitude``) and subscribes to the law's inputs under relative names
(``orbit/relative_state``, ...; an input named as a command topic, e.g. ``thrust_cmd``,
is that command). The inputs of one step are paired by stamp
(:class:`~orbit_gnc.ros.pairing.StampPairer`); once all are in, the law computes
and the command goes out stamped with the step's stamp. A state received twice
(the plant resends when a sample may have been lost) is answered from a cache, so
the law's internal state (warm start, shifted plan) advances exactly once per step.
A state never answered is counted as ``states_skipped`` (:mod:`orbit_gnc.nodes.skips`).
In a formation scenario the node flies the member named by its namespace
(``-r __ns:=/sat1``) or by its ``member`` parameter.
"""
from __future__ import annotations

import time
from collections import Counter, deque

import numpy as np
from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from orbit_gnc.nodes.skips import StateSkips
from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros import wire
from orbit_gnc.ros.flow import flow_publisher
from orbit_gnc.ros.params import ParamSpec, StartupParameterError, given_value
from orbit_gnc.ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, LATEST_STATE_QOS, STATE_QOS
from orbit_gnc.ros.startup import declare_mission_params, load_scenario_param
from orbit_gnc.ros.throttle import ThrottledLog
from orbit_gnc.ros.trace import StepTrace


def _value_of(kind: str):
    """How a law receives a sample of a signal of ``kind``."""
    return {'pv': lambda s: s.pv(), 'attitude': lambda s: s.attitude(),
            'accel': lambda m: np.array([m.accel.linear.x, m.accel.linear.y, m.accel.linear.z])}[kind]


class LawNode(Node):
    """The node of one control ``role`` (see the module docstring)."""

    def __init__(self, node_name: str, role: str):
        super().__init__(node_name)
        self.role = role
        sc, members, self.mission = load_scenario_param(self)
        member, msc = self._member(members)
        self.dirty = False
        self.params, p, self.law_values = declare_mission_params(
            self, self.mission, role, msc, self._on_param, lambda case: [ParamSpec(
                'diagnostics_period_s', 1.0, 'wall-clock period of /diagnostics [s]',
                lo=0.01, hi=3600.0, read_only=True), ParamSpec(
                'state_queue', 'all', 'all: answer every state in order (lockstep); latest: answer '
                'the newest state, skipping (and counting) the ones a late controller missed '
                '(real time: orbit-gnc launch --rate sets it)', choices=('all', 'latest'),
                read_only=True)])
        self.state_qos = LATEST_STATE_QOS if p['state_queue'] == 'latest' else STATE_QOS
        self.status_log = ThrottledLog(self.get_logger(), 10.0)   # per step while a law struggles
        self.malformed_log = ThrottledLog(self.get_logger(), 5.0)
        try:
            self.law = self.mission.build_law(role, msc, self.law_values)
            # Before the inputs are subscribed: the plant starts once it sees them matched,
            # and the first state must not wait on compilation or a first solve.
            self.law.warm_up()
        except ValueError as exc:   # the core's one-line ParameterError
            raise StartupParameterError(f'{node_name}: {exc}')
        self.port = next(c for c in self.mission.commands if c.role == role)
        dt_s, _ = self.mission.timing(msc, self.law_values)
        self.skips = StateSkips(self.get_logger(), dt_s)
        self.trace = StepTrace(node_name)
        self.steps = self.duplicates = self.malformed = 0
        self.status_counts = Counter()
        self.solve_ms = deque(maxlen=500)
        self.last_info, self.note = {}, ''
        self.pending: dict[int, dict] = {}
        self.last_done_ns = None
        self.last_command = None
        self.enc_cmd = wire.WrenchEncoder(self.port.frame)
        self.pub = flow_publisher(self, WrenchStamped, f'orbit/{self.port.topic}', COMMAND_QOS)
        # /diagnostics is absolute, as diagnostic_updater's: one aggregated topic for the graph
        self.pub_diag = flow_publisher(self, diag.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self.single_input = tuple(self.law.inputs) == (self.port.answers,)
        self._subscribe_inputs()
        self.create_timer(p['diagnostics_period_s'], self._publish_diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"{self.mission.name} {role} law ready: inputs {list(self.law.inputs)}")

    def _member(self, members):
        """(member name, member scenario): the only one, or the formation member of this node."""
        if len(members) == 1:
            return members[0]
        given = given_value(self, 'member')
        name = given or self.get_namespace().strip('/').split('/')[-1]
        for member in members:
            if member[0] == name:
                return member
        raise StartupParameterError(
            f"{self.get_name()}: parameter member={name!r} is invalid: allowed one of "
            f"{[m for m, _ in members]} (or run the node under that namespace)")

    def _subscribe_inputs(self) -> None:
        signals = {s.name: s for s in self.mission.signals}
        ports = {c.topic: c for c in self.mission.commands}
        for name in self.law.inputs:
            if name in ports:    # another role's command: its held value
                wire.subscribe(self, WrenchStamped, f'orbit/{ports[name].topic}',
                               lambda m, n=name, f=ports[name].field: self._offer(m.stamp_ns, n, np.array(getattr(m, f))),
                               COMMAND_QOS, on_malformed=lambda e: self._on_malformed(e, 'WrenchStamped'))
                continue
            sig = signals[name]
            value = _value_of(sig.kind)
            if sig.kind == 'accel':
                self.create_subscription(AccelStamped, f'orbit/{name}', lambda m, n=name, v=value: self._offer(
                    m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, n, v(m)), self.state_qos)
            elif name == self.port.answers:
                wire.subscribe(self, Odometry, f'orbit/{name}', lambda s, v=value: self._on_primary(s, v),
                               self.state_qos, on_malformed=lambda e: self._on_malformed(e, 'Odometry'))
            else:
                wire.subscribe(self, Odometry, f'orbit/{name}',
                               lambda s, n=name, v=value: self._offer(s.stamp_ns, n, v(s)),
                               self.state_qos, on_malformed=lambda e: self._on_malformed(e, 'Odometry'))

    def _on_param(self, name, value):
        self.dirty = True   # the law is updated before the next command, never in the callback

    def _on_malformed(self, exc: Exception, what: str = 'input') -> None:
        self.malformed += 1
        self.malformed_log.warn(f'malformed {what} dropped: {exc}')

    def _on_primary(self, sample, value) -> None:
        self.trace.mark('state_in')
        stamp_ns = sample.stamp_ns
        if stamp_ns == self.last_done_ns and self.last_command is not None:
            self.duplicates += 1
            self.pub.publish(self.last_command)
            return
        if self.last_done_ns is not None and stamp_ns < self.last_done_ns:
            self.skips.old(stamp_ns, self.last_done_ns)
            return   # an old state: the plant has moved on
        if self.single_input:   # nothing to pair: answer at once
            self._command(stamp_ns, {self.port.answers: value(sample)})
        else:
            self._offer(stamp_ns, self.port.answers, value(sample))

    def _offer(self, stamp_ns: int, key: str, value) -> None:
        """Keep one input of step ``stamp_ns``; compute once all the law's inputs are in."""
        if self.last_done_ns is not None and stamp_ns <= self.last_done_ns:
            return
        entry = self.pending.setdefault(stamp_ns, {})
        entry[key] = value
        if len(entry) < len(self.law.inputs):
            if len(self.pending) > 64:   # a lost half never completes: drop the oldest
                del self.pending[min(self.pending)]
            return
        for old in [k for k in self.pending if k <= stamp_ns]:
            del self.pending[old]
        self._command(stamp_ns, entry)

    def _command(self, stamp_ns: int, values: dict) -> None:
        if self.dirty:
            self._update_law()
        t0 = time.perf_counter()
        out = self.law.command(stamp_ns * 1e-9, values)
        dt_ms = (time.perf_counter() - t0) * 1e3
        command = (self.enc_cmd.encode(stamp_ns, force=out.value) if self.port.field == 'force'
                   else self.enc_cmd.encode(stamp_ns, torque=out.value))
        self.trace.mark('command_publish')
        self.pub.publish(command)
        self.trace.mark('command_sent')
        self.skips.answered(stamp_ns, self.last_done_ns)
        self.last_done_ns, self.last_command = stamp_ns, command
        self.solve_ms.append(dt_ms)
        self.steps += 1
        self.status_counts[out.status] += 1
        self.last_info = out.info
        if out.status != 'ok':
            self.status_log.warn(f'law status {out.status} at t = {stamp_ns * 1e-9:g} s')
        self.law.idle()   # off the critical path: the plant integrates meanwhile

    def _update_law(self) -> None:
        """Apply run-time parameter changes; a value the law refuses keeps the previous law."""
        self.dirty = False
        values = {k: self.params.values[k] for k in self.law_values}
        try:
            self.law.update(values)
            self.law_values, self.note = values, 'rebuilt with new parameters'
        except (ValueError, SystemExit) as exc:
            self.note = f'rebuild refused, kept previous: {exc}'
            self.get_logger().error(self.note)

    def finish(self) -> None:
        """On shutdown (``orbit_gnc.ros.spin.run``): write the step trace if one was asked for."""
        self.trace.dump()

    def _publish_diagnostics(self) -> None:
        kind = self.law_values.get('controller', self.law_values.get('law', self.mission.name))
        values = {'controller': kind, 'steps': self.steps, 'duplicate_states': self.duplicates,
                  'malformed_states': self.malformed, 'states_skipped': self.skips.count}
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
        message = self.note or (f'{fallbacks} non-nominal steps' if fallbacks else 'nominal')
        if self.skips.count:
            level = diag.WARN
            message = f'{self.skips.count} states skipped; {message}'
        name = self.get_name()
        self.pub_diag.publish(diag.array(self.get_clock().now().to_msg(), [
            diag.status(f'{name}: controller', level, message, values, name)]))
