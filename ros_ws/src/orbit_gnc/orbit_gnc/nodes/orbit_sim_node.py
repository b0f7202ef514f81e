"""orbit_sim_node: the plant. Owns simulated time, publishes /clock and the states.

A thin adapter around ``orbit_gnc_core.leo.plant.LeoPlant`` (LEO scenarios) or
``orbit_gnc_core.geo.plant.GeoPlant`` (GEO: relative translation in the
target's ``lvlh`` frame + attitude, torque from attitude_pd_node): parameters
in, core object, messages out. Stepping is lockstep (default; see
``orbit_gnc.ros.lockstep``) or real time (wall-clock timer at ``rate_factor``,
zero-order hold on the latest command, coast on a stale one).
"""
from __future__ import annotations

import copy
import json
import time
from pathlib import Path

import numpy as np
from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg

from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros import topics as T
from orbit_gnc.ros import wire
from orbit_gnc.ros.commands import CommandChecker
from orbit_gnc.ros.authority import CommandAuthority, NodeWatch
from orbit_gnc.ros.conversions import ns_to_stamp, seconds_to_ns, set_vector3
from orbit_gnc.ros.flow import FlowControl, FlowPublisher
from orbit_gnc.ros.lockstep import LockstepGate
from orbit_gnc.ros.params import ParamSpec, ParameterTable, StartupParameterError
from orbit_gnc.ros.qos import CLOCK_QOS, COMMAND_QOS, DIAGNOSTICS_QOS, STATE_QOS
from orbit_gnc.ros.spin import run
from orbit_gnc.ros.startup import is_geo, load_scenario_param
from orbit_gnc.ros.trace import StepTrace
from orbit_gnc.ros.trajectory_log import TrajectoryLog

# Which topic each controller kind reads and which command it answers with.
CONTROLLERS = {
    'position': dict(cmd_topic=T.THRUST_CMD, frame=T.FRAME_HILL, field='force'),
    'attitude': dict(cmd_topic=T.TORQUE_CMD, frame=T.FRAME_BODY, field='torque'),
}


# Steps coasted per 20 ms poll while a controller's node is absent (~10,000 steps/s).
COAST_BURST_STEPS = 200


def param_specs(sc: dict, case: dict | None = None) -> list[ParamSpec]:
    """The plant's parameters; ``case`` (GEO, ``orbit_gnc_core.geo.case``) swaps in its model."""
    sim = sc['simulation']
    if case is None:
        dt, duration = float(sim['control_dt_s']), float(sim['duration_s'])
        ctrl = ['position'] + (['attitude'] if 'attitude' in sc else [])
        limits = [ParamSpec('max_force_N', [float(f) for f in sc['thrusters']['max_force_N']],
                            'per-axis thrust limit applied by the plant [N], Hill axes', lo=0.0,
                            hi=1.0e4, length=3)]
    else:
        from orbit_gnc.ros.geo_params import plant_specs

        dt, duration = float(sim['dt_s']), case['duration_s']
        ctrl = ['position', 'attitude']
        limits = plant_specs(sc, case)
    return limits + [
        ParamSpec('scenario', sc['name'], 'scenario name or YAML path', read_only=True),
        ParamSpec('mode', 'lockstep', 'lockstep: wait for every controller each step; '
                  'realtime: wall-clock timer with zero-order hold', choices=('lockstep', 'realtime'),
                  read_only=True),
        ParamSpec('rate_factor', 1.0, 'realtime mode: simulated seconds per wall second',
                  lo=0.01, hi=100000.0),
        ParamSpec('duration_s', duration, 'simulated run length [s]',
                  lo=0.0, hi=1.0e8, read_only=True),
        ParamSpec('control_dt_s', dt, 'control step (ZOH) [s]', lo=1.0e-3, hi=3600.0, read_only=True),
        ParamSpec('controllers', ctrl, 'controllers the plant waits for each lockstep step',
                  choices=tuple(CONTROLLERS), read_only=True),
        ParamSpec('command_timeout_s', 5.0, 'lockstep: wall-clock wait for a command before the '
                  'plant coasts and declares the controller lost [s]', lo=1.0e-3, hi=600.0),
        ParamSpec('lost_wait_s', 0.2, 'lockstep: wall-clock wait per step for a lost controller [s]',
                  lo=0.0, hi=600.0),
        ParamSpec('resend_period_s', 0.5, 'lockstep: wall-clock wait before the state is sent once '
                  'more (first samples may be lost while endpoints match) [s]', lo=1.0e-3, hi=600.0),
        ParamSpec('stale_timeout_s', 2.0 * dt, 'realtime: a command older than this (sim time) '
                  'is dropped and the plant coasts [s]', lo=0.0, hi=1.0e6),
        ParamSpec('wait_for_subscribers', 0, 'extra subscribers of the relative state to wait for '
                  'before the first step', lo=0, hi=64, read_only=True),
        ParamSpec('record_node', '', "the recorder's node name: the plant starts only once it has "
                  'matched every topic of the graph, and lockstep never runs ahead of it '
                  "(empty: no recorder)", read_only=True),
        ParamSpec('position_source', 'orbit_mpc_node', 'the only node whose thrust commands are '
                  'obeyed (others are refused, counted and reported)', read_only=True),
        ParamSpec('attitude_source', 'attitude_pd_node', 'the only node whose torque commands are '
                  'obeyed', read_only=True),
        ParamSpec('publish_max_wait_s', 60.0, 'lockstep: longest wall-clock wait for a slow reader '
                  '(the recorder) before a sample counts as dropped [s]', lo=0.0, hi=3600.0,
                  read_only=True),
        ParamSpec('discovery_timeout_s', 60.0, 'give up if the graph is not complete after this [s]',
                  lo=0.1, hi=3600.0, read_only=True),
        ParamSpec('publish_chaser_eci', True, 'publish /orbit/chaser_eci (the reference ECI state '
                  'is always published: feed-forward controllers need it)'),
        ParamSpec('publish_disturbance', True, 'publish /orbit/disturbance_accel'),
        ParamSpec('diagnostics_period_s', 1.0, 'wall-clock period of /diagnostics [s]',
                  lo=0.01, hi=3600.0, read_only=True),
        ParamSpec('result_path', '', 'if set, write the run summary (JSON) there and stream the '
                  'trajectory beside it (<result_path>.f64, orbit_gnc.ros.trajectory_log)',
                  read_only=True),
    ]


class OrbitSimNode(Node):
    """The plant node (see module docstring)."""

    def __init__(self):
        super().__init__('orbit_sim_node')
        self.sc = load_scenario_param(self)
        self.geo = is_geo(self.sc)
        case = None
        if self.geo:
            from orbit_gnc.ros.geo_params import node_case

            try:
                case = node_case(self, self.sc)
            except ValueError as exc:
                raise StartupParameterError(f'orbit_sim_node: {exc}')
        self.params = ParameterTable(self, param_specs(self.sc, case), on_change=self._on_param)
        p = self.params.declare()
        self.frame_rel = T.FRAME_LVLH if self.geo else T.FRAME_HILL
        if self.geo:
            from orbit_gnc_core.geo.plant import GeoPlant

            case.update(coupling=p['coupling'], attitude_case=p['attitude_case'])
            self.plant = GeoPlant.from_scenario(self.sc, case)
            self.plant.max_torque_N_m = np.array(p['max_torque_N_m'])
        else:
            from orbit_gnc_core.leo.plant import LeoPlant

            self.plant = LeoPlant.from_scenario(self.sc)
        self.plant.max_force_N = np.array(p['max_force_N'])
        # One throw-away step on a copy: the core's propagator compiles (numba)
        # on first use, ~0.1-0.2 s that would otherwise make the first
        # real-time step late (measured: 185 ms instead of 100 ms at 1x).
        self._plant_step(copy.deepcopy(self.plant), np.zeros(3), np.zeros(3), p['control_dt_s'])
        self.dt_s = p['control_dt_s']
        # LEO: the reference half of the next step is integrated while controllers compute.
        self._prepare_step = getattr(self.plant, 'prepare_step', lambda dt_s: None)
        self.n_steps = int(round(p['duration_s'] / self.dt_s))
        self.k = 0
        self.controllers = list(p['controllers'])
        self.done_future = Future()
        self.exit_code = 0
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)

        # Lockstep waits for a slow reader (never runs ahead of the record); real time drops
        # and counts (orbit_gnc.ros.flow).
        self.flow = FlowControl(p['mode'] == 'lockstep', p['publish_max_wait_s'])

        def publisher(msg_type, topic, qos):
            return FlowPublisher(self, self.create_publisher(msg_type, topic, qos), self.flow)

        self.pub_clock = publisher(ClockMsg, T.CLOCK, CLOCK_QOS)
        self.pub_rel = publisher(Odometry, T.RELATIVE_STATE, STATE_QOS)
        self.pub_att = publisher(Odometry, T.ATTITUDE, STATE_QOS)
        self.pub_chaser = publisher(Odometry, T.CHASER_ECI, STATE_QOS)
        self.pub_ref = publisher(Odometry, T.REFERENCE_ECI, STATE_QOS)
        self.pub_dist = publisher(AccelStamped, T.DISTURBANCE, STATE_QOS)
        self.pub_diag = publisher(diag.DiagnosticArray, T.DIAGNOSTICS, DIAGNOSTICS_QOS)
        # The lockstep states go out as CDR bytes (orbit_gnc.ros.wire): no Python message tree.
        self.enc_rel = wire.OdometryEncoder(self.frame_rel, T.FRAME_CHASER)
        self.enc_att = wire.OdometryEncoder(T.FRAME_ECI, 'body')
        self.enc_chaser = wire.OdometryEncoder(T.FRAME_ECI, T.FRAME_CHASER)
        self.enc_ref = wire.OdometryEncoder(T.FRAME_ECI, T.FRAME_REFERENCE)
        self.msg_dist = AccelStamped()
        self.msg_dist.header.frame_id = self.frame_rel
        self._refresh_readers()

        self.trace = StepTrace('orbit_sim_node')
        self.checkers = {}
        self.subs = {}
        self.latest = {}  # realtime: name -> (stamp_ns, vector)
        for name in self.controllers:
            spec = CONTROLLERS[name]
            frame = T.FRAME_LVLH if (self.geo and name == 'position') else spec['frame']
            self.checkers[name] = CommandChecker(frame, spec['field'])
            self.subs[name] = wire.subscribe(
                self, WrenchStamped, spec['cmd_topic'], lambda m, n=name: self._on_command(n, m),
                COMMAND_QOS, on_malformed=lambda exc, n=name: self._on_malformed(n, exc))
        self.gate = LockstepGate(self.controllers, p['command_timeout_s'], p['lost_wait_s'],
                                 p['resend_period_s'])
        self.source_of = {'position': p['position_source'], 'attitude': p['attitude_source']}
        self.authority = CommandAuthority(self, {
            n: (CONTROLLERS[n]['cmd_topic'], self.subs[n], self.source_of[n]) for n in self.controllers})
        self.watch = NodeWatch(self, [self.source_of[n] for n in self.controllers] + [p['record_node']])

        self.x_now = self._relative_state().tolist()
        self.traj = self._open_trajectory(p['result_path'])
        self.unacked_topics = []
        self.run_state = 'running'
        self.warn_lost_logged = False
        self.coast_steps = 0
        self.started = False
        self.start_wall_s = self._now()
        self.warn = ''
        self.poll_timer = self.create_timer(0.02, self._poll, clock=self.wall)
        self.diag_timer = self.create_timer(p['diagnostics_period_s'], self._publish_diagnostics,
                                            clock=self.wall)
        self.step_timer = None
        self.get_logger().info(
            f"scenario {self.sc['name']}: {self.n_steps} steps of {self.dt_s:g} s, mode {p['mode']}, "
            f"controllers {self.controllers}")

    # -- helpers ------------------------------------------------------------
    @staticmethod
    def _now() -> float:
        # time.monotonic: rclpy's Clock.now() costs ~100 us a call here.
        return time.monotonic()

    def _relative_state(self) -> np.ndarray:
        return self.plant.relative_state_lvlh() if self.geo else self.plant.relative_state_hill()

    def _plant_step(self, plant, force, torque, dt_s):
        """Step a plant with held commands; returns (applied force, applied torque or None)."""
        if self.geo:
            return plant.step(force, torque, dt_s)
        return plant.step(force, dt_s), None

    def _on_param(self, name, value):
        # Allowed run-time changes are read on the next step.
        if name == 'max_force_N':
            self.plant.max_force_N = np.array(value)
        elif name == 'max_torque_N_m':
            self.plant.max_torque_N_m = np.array(value)
        elif name in ('command_timeout_s', 'lost_wait_s', 'resend_period_s'):
            setattr(self.gate, {'command_timeout_s': 'timeout_s'}.get(name, name), value)
        elif name == 'rate_factor' and self.step_timer is not None:
            self.step_timer.timer_period_ns = int(self.dt_s / value * 1e9)

    def _graph_ready(self) -> bool:
        """All named controllers matched both ways, plus any extra subscribers (recorder)."""
        for name in self.controllers:
            if self.subs[name].get_publisher_count() < 1:
                return False
        reads_rel = sum(1 for c in self.controllers if c == 'position')
        if self.pub_rel.get_subscription_count() < reads_rel + self.params.values['wait_for_subscribers']:
            return False
        # Every reader the graph shows on the lockstep topics must be matched
        # (a feed-forward controller also reads the reference ephemeris).
        pairs = [(self.pub_rel, T.RELATIVE_STATE), (self.pub_ref, T.REFERENCE_ECI)]
        if self.geo:  # the GEO controllers also read the attitude and the chaser's orbit
            pairs += [(self.pub_att, T.ATTITUDE), (self.pub_chaser, T.CHASER_ECI)]
        for pub, topic in pairs:
            if pub.get_subscription_count() < self.count_subscribers(topic):
                return False
        if 'attitude' not in self.controllers or self.pub_att.get_subscription_count() >= 1:
            return self._recorder_ready()
        return False

    def _recorder_ready(self) -> bool:
        """The recorder (``record_node``) has matched every topic of the graph it will record.

        Every plant topic and every command topic must list the recorder among
        its subscriptions, and each plant writer must have matched all the
        readers the graph shows (so the first samples reach the record too).
        """
        rec = self.params.values['record_node']
        if not rec:
            return True
        ns = self.get_namespace()
        topics = [pub.topic_name for pub in self._all_publishers()]
        topics += [CONTROLLERS[c]['cmd_topic'] for c in self.controllers]
        for topic in topics:
            if not any((s.node_name, s.node_namespace) == (rec, ns)
                       for s in self.get_subscriptions_info_by_topic(topic)):
                return False
        return all(pub.get_subscription_count() >= self.count_subscribers(pub.topic_name)
                   for pub in self._all_publishers())

    def _all_publishers(self):
        return (self.pub_rel, self.pub_ref, self.pub_att, self.pub_chaser, self.pub_dist,
                self.pub_clock, self.pub_diag)

    def _open_trajectory(self, path: str):
        """Row 0 of the streamed trajectory (None without ``result_path``)."""
        if not path:
            return None
        blocks = [('t_s', 1), ('x_lvlh' if self.geo else 'x_hill', 6),
                  ('u_lvlh_N' if self.geo else 'u_hill_N', 3)]
        if self.geo:
            blocks += [('torque_body_N_m', 3), ('states', self.plant.state().size)]
        blocks.append(('wall_s', 1))
        log = TrajectoryLog(Path(path).with_suffix('.f64'), blocks)
        nan3 = (float('nan'),) * 3
        extra = (nan3, self.plant.state().tolist()) if self.geo else ()
        log.append((0.0,), self.x_now, nan3, *extra, (self._now(),))
        return log

    # -- publishing ---------------------------------------------------------
    def _refresh_readers(self) -> None:
        """Cache the reader count of each optional topic (~4 us a query; refreshed every poll)."""
        self.readers = {pub: pub.get_subscription_count() > 0 for pub in (
            self.pub_ref, self.pub_att, self.pub_chaser, self.pub_dist)}

    def _publish_state(self, essential_only: bool = False) -> None:
        """Publish the state at t_k: what the controllers need first, then the rest.

        The lockstep critical path is plant -> controller -> plant, so the topics
        controllers wait for go out first; the others (and /clock) then overlap
        with the controllers' computation. Topics nobody reads are skipped
        (``essential_only``, a resend, publishes every lockstep input regardless).
        """
        t_ns = seconds_to_ns(self.plant.t_s)
        readers = self.readers
        # The relative state first: every position controller waits for it. The
        # others a controller may pair with it (by stamp) follow at once.
        x = self.x_now
        state = self.enc_rel.pv(t_ns, x[:3], x[3:])
        self.trace.mark('state_publish')
        self.pub_rel.publish(state)
        self.trace.mark('state_sent')
        if essential_only or readers[self.pub_ref]:
            self.pub_ref.publish(self.enc_ref.pv(t_ns, *self.plant.reference_eci()))
        if essential_only or readers[self.pub_att]:
            if self.geo:
                q, w = self.plant.quaternion_xyzw(), self.plant.omega_body_rad_s()
            else:  # the LEO core has no attitude model: attitude is held (identity, at rest)
                q, w = (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0)
            self.pub_att.publish(self.enc_att.attitude(t_ns, q, w))
        if self.geo and (essential_only or readers[self.pub_chaser]):
            # GEO: the attitude law needs the chaser's orbit (its orbital frame)
            self.pub_chaser.publish(self.enc_chaser.pv(t_ns, *self.plant.chaser_eci()))
        if essential_only:
            return
        # /clock after the state: a use_sim_time controller would otherwise handle
        # the Clock message on the critical path before the state it must answer.
        self.pub_clock.publish(wire.clock_bytes(t_ns))
        p = self.params.values
        if not self.geo and p['publish_chaser_eci'] and readers[self.pub_chaser]:
            self.pub_chaser.publish(self.enc_chaser.pv(t_ns, *self.plant.chaser_eci()))
        if p['publish_disturbance'] and readers[self.pub_dist]:
            ns_to_stamp(t_ns, self.msg_dist.header.stamp)
            set_vector3(self.msg_dist.accel.linear, self.plant.disturbance_lvlh() if self.geo
                        else self.plant.disturbance_hill())
            self.pub_dist.publish(self.msg_dist)

    def _publish_diagnostics(self) -> None:
        values = {'step': self.k, 't_s': self.plant.t_s, 'coast_steps': self.coast_steps,
                  'timeouts': self.gate.timeouts, 'recoveries': self.gate.recoveries,
                  'lost_controllers': ','.join(sorted(self.gate.lost)) or 'none',
                  'applied_thrust_N': ' '.join(f'{u:.6g}' for u in self.plant.last_applied_N),
                  'dt_s': self.dt_s, 'n_steps': self.n_steps, 'run_state': self.run_state,
                  'publish_waits': self.flow.waits, 'dropped_messages': self.flow.dropped,
                  'lost_nodes': ','.join(sorted(self.watch.lost)) or 'none',
                  **self.authority.values()}
        for name, chk in self.checkers.items():
            values.update({f'{name}_{k}': v for k, v in chk.counts().items()})
        rejected = sum(sum(c.rejected.values()) for c in self.checkers.values())
        intruders = self.authority.active_intruders()
        problem = self.gate.lost or self.warn or intruders or self.watch.lost or self.flow.dropped
        level = diag.WARN if problem else diag.OK
        message = self.warn or (f'{rejected} commands rejected' if rejected else 'nominal')
        if self.flow.dropped:
            message = f'{self.flow.dropped} samples dropped (a reader too slow): {self.flow.dropped_by_topic}'
        if self.watch.lost:
            message = f"node lost: {','.join(sorted(self.watch.lost))}"
        if intruders:
            message = f"commands refused: unexpected publisher {','.join(intruders)}"
        if self.gate.lost:
            lost = sorted(self.gate.lost)
            message = (f"controller lost: {','.join(lost)} "
                       f"({','.join(self.source_of[c] for c in lost)}); coasting")
        self.pub_diag.publish(diag.array(ns_to_stamp(seconds_to_ns(self.plant.t_s)), [
            diag.status('orbit_sim_node: plant', level, message, values, 'orbit_sim_node')]))

    # -- stepping -----------------------------------------------------------
    def _poll(self) -> None:
        now = self._now()
        self._refresh_readers()
        if self.watch.poll(now):  # every period_s: who is alive, who writes commands
            self.authority.refresh_all()
            # Not waited for: a controller whose node is gone, or whose topic carries an
            # intruder (its commands are refused anyway).
            self.gate.absent = {c for c in self.controllers if self.source_of[c] in self.watch.lost
                                or not self.authority.trusted[c]}
        if self.watch.lost and not self.warn_lost_logged:
            self.get_logger().warn(f'node lost: {sorted(self.watch.lost)}')
        self.warn_lost_logged = bool(self.watch.lost)
        if not self.started:
            if self._graph_ready():
                self._start()
            elif now - self.start_wall_s > self.params.values['discovery_timeout_s']:
                self.get_logger().error('graph incomplete: controllers not discovered; giving up')
                self.exit_code = 3
                self._finish_run()
            return
        if self.step_timer is not None:
            return
        if self.gate.needs_resend(now):
            self._publish_state(essential_only=True)
        # A controller whose node is gone is not waited for: coast a slice of steps at once
        # (bounded, so the graph is looked at again and a respawned node is seen).
        for _ in range(COAST_BURST_STEPS if self.gate.absent else 1):
            lost = self.gate.expire(self._now())
            if not lost or self.done_future.done():
                break
            self.get_logger().warn(f'no command from {lost}: coasting', throttle_duration_sec=5.0)
            self._advance()

    def _start(self) -> None:
        self.started = True
        self._refresh_readers()
        self.stepping_since_s = self._now()
        self.get_logger().info('graph complete: stepping')
        self._publish_state()
        if self.params.values['mode'] == 'lockstep':
            self.gate.begin(seconds_to_ns(self.plant.t_s), self._now())
            self._prepare_step(self.dt_s)
        else:
            period = self.dt_s / self.params.values['rate_factor']
            self.step_timer = self.create_timer(period, self._realtime_tick, clock=self.wall)

    def _on_malformed(self, name: str, exc: Exception) -> None:
        self.checkers[name].reject('malformed')
        self.warn = f'rejected {name} command: malformed ({exc})'

    def _on_command(self, name: str, sample) -> None:
        self.trace.mark('command_in')
        chk = self.checkers[name]
        if not self.authority.allows(name):
            chk.reject('unauthorized')
            self.warn = f'rejected {name} command: unexpected publisher'
            return
        stamp_ns, value, reason = chk.check(sample)
        if reason is not None:
            self.warn = f'rejected {name} command: {reason}'
            return
        if self.step_timer is not None or self.params.values['mode'] == 'realtime':
            now_ns = seconds_to_ns(self.plant.t_s)
            if stamp_ns > now_ns:
                chk.reject('future')
                return
            prev = self.latest.get(name)
            if prev is not None and stamp_ns < prev[0]:
                chk.reject('stale')
                return
            chk.accepted += 1
            self.latest[name] = (stamp_ns, value)
            return
        verdict = self.gate.offer(name, stamp_ns, value)
        if verdict != 'accepted':
            chk.reject(verdict)
            return
        chk.accepted += 1
        if self.gate.complete():
            self._advance()

    def _advance(self) -> None:
        """Integrate one control step with the commands gathered, then publish or finish."""
        u = self.gate.received.get('position')
        if u is None:
            self.coast_steps += 1
            u = np.zeros(3)
        tq = self.gate.received.get('attitude')
        self._step(u, np.zeros(3) if tq is None else tq)
        if self.k >= self.n_steps:
            self._finish_run()
            return
        self._publish_state()
        self.gate.begin(seconds_to_ns(self.plant.t_s), self._now())
        self._prepare_step(self.dt_s)

    def _step(self, u, torque=None) -> None:
        self.trace.mark('step_start')
        applied, applied_torque = self._plant_step(self.plant, u, torque, self.dt_s)
        self.k += 1
        self.x_now = self._relative_state().tolist()
        if self.traj is not None:
            extra = (applied_torque.tolist(), self.plant.state().tolist()) if self.geo else ()
            self.traj.append((self.plant.t_s,), self.x_now, applied.tolist(), *extra,
                             (self._now(),))

    def _realtime_tick(self) -> None:
        t_ns = seconds_to_ns(self.plant.t_s)
        stale_ns = seconds_to_ns(self.params.values['stale_timeout_s'])
        cmd = self.latest.get('position')
        if cmd is None or t_ns - cmd[0] > stale_ns:
            u = np.zeros(3)
            self.coast_steps += 1
            if self.k > 0 and 'position' not in self.gate.lost:
                # Same bookkeeping as a lockstep timeout, so /diagnostics reads alike.
                self.gate.lost.add('position')
                self.gate.timeouts += 1
                self.get_logger().warn('position command stale or missing: coasting')
        else:
            u = cmd[1]
            if 'position' in self.gate.lost:
                self.gate.lost.discard('position')
                self.gate.recoveries += 1
        tq = self.latest.get('attitude')
        self._step(u, np.zeros(3) if tq is None or t_ns - tq[0] > stale_ns else tq[1])
        if self.k >= self.n_steps:
            self._finish_run()
            return
        self._publish_state()

    def _finish_run(self) -> None:
        if self.done_future.done():
            return
        if self.step_timer is not None:
            self.step_timer.cancel()
        self.stepping_wall_s = self._now() - getattr(self, 'stepping_since_s', self._now())
        if self.started:
            # The final state t_N too (recorded; a controller's answer to it is ignored).
            self._publish_state()
        self.run_state = 'complete'  # the final report: bag verify takes N from it
        self._publish_diagnostics()
        self._wait_acknowledged()
        self.trace.dump()
        if self.traj is not None:
            self.traj.close()
            self._write_result(self.params.values['result_path'])
        self.get_logger().info(f'run complete: {self.k} steps, t = {self.plant.t_s:g} s')
        self.done_future.set_result(self.k)

    def finish(self) -> None:
        """Stopped by a signal before the end: keep the trajectory so far and its summary."""
        if self.done_future.done():
            return
        self.run_state = 'interrupted'
        self._publish_diagnostics()
        self._wait_acknowledged(budget_s=3.0)  # within the launcher's 5 s grace
        if self.traj is None:
            return
        self.stepping_wall_s = self._now() - getattr(self, 'stepping_since_s', self._now())
        self.traj.close()
        self._write_result(self.params.values['result_path'])

    def _wait_acknowledged(self, budget_s: float | None = None) -> None:
        """Let every reader acknowledge what was published before the process exits.

        Unacknowledged reliable samples die with the writer. Acks ride on the
        writer's heartbeats (up to seconds apart), so the wait is bounded: 10 s
        in all with a recorder (the record must be complete), 2 s without.
        """
        from rclpy.duration import Duration
        if budget_s is None:
            budget_s = 10.0 if self.params.values['record_node'] else 2.0
        deadline = self._now() + budget_s
        for pub in self._all_publishers():
            left = max(deadline - self._now(), 0.0)
            if not pub.wait_for_all_acked(Duration(seconds=left)):
                self.unacked_topics.append(pub.topic_name)
        if self.unacked_topics:
            self.get_logger().warn(f'not all samples acknowledged on {self.unacked_topics} '
                                   f'within {budget_s:g} s')

    def _write_result(self, path: str) -> None:
        result = {
            'scenario': self.sc['name'], 'mode': self.params.values['mode'],
            'dt_s': self.dt_s, 'steps': self.k, 'n_steps': self.n_steps,
            'coast_steps': self.coast_steps, 'timeouts': self.gate.timeouts,
            'recoveries': self.gate.recoveries,
            'commands': {n: c.counts() for n, c in self.checkers.items()},
            'stepping_wall_s': self.stepping_wall_s,
            'publish_waits': self.flow.waits, 'dropped_messages': self.flow.dropped,
            'dropped_by_topic': self.flow.dropped_by_topic, 'unacked_topics': self.unacked_topics,
            'lost_nodes': sorted(self.watch.ever_lost), **self.authority.values(),
            'per_step_blocks': ['u_lvlh_N', 'torque_body_N_m'] if self.geo else ['u_hill_N'],
            **self.traj.layout(),
        }
        if self.geo:  # the kernel parameters, for the metrics
            result['params'] = self.plant.p.tolist()
        with open(path, 'w', encoding='utf-8') as fh:
            json.dump(result, fh)


def main(args=None) -> int:
    return run(OrbitSimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
