"""orbit_sim_node: the plant. Owns simulated time, publishes /clock and every spacecraft's signals.

A thin adapter around the scenario's mission plant (``orbit_gnc_core.missions``):
parameters in, one core plant per spacecraft (:class:`orbit_gnc.ros.vehicle.Vehicle`),
signals out under relative names (``orbit/relative_state``; ``sat1/orbit/...`` for a
formation member), commands in. Stepping is lockstep (default) or real time
(:mod:`orbit_gnc.ros.stepping`). Faults are counted and reported on /diagnostics:
lost controllers and nodes, intruders (:mod:`orbit_gnc.ros.authority`), rejected
commands, publish waits and dropped samples (:mod:`orbit_gnc.ros.flow`). A plant state
that fails (``Plant.failure``: non-finite, below the Earth's surface) ends the run at that
step, named on /diagnostics (ERROR) and in the summary, as the in-process loop ends it.
"""
from __future__ import annotations

import time

from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg

from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros import wire
from orbit_gnc.ros.authority import PENDING, REFUSED, CommandAuthority, HeldCommands, NodeWatch
from orbit_gnc.ros.composition import composed_recorder
from orbit_gnc.ros.conversions import seconds_to_ns
from orbit_gnc.ros.flow import FlowControl, FlowPublisher
from orbit_gnc.ros.plant_params import plant_node_specs
from orbit_gnc.ros.plant_report import graph_ready, node_path, plant_diagnostics, run_summary
from orbit_gnc.ros.plant_run import PlantRecord, finish_wait
from orbit_gnc.ros.qos import CLOCK_QOS, DIAGNOSTICS_QOS
from orbit_gnc.ros.spin import run
from orbit_gnc.ros.startup import declare_mission_params, load_scenario_param
from orbit_gnc.ros.stepping import LockstepStepping, RealtimeStepping
from orbit_gnc.ros.throttle import ThrottledLog
from orbit_gnc.ros.trace import StepTrace
from orbit_gnc.ros.vehicle import Vehicle
from orbit_gnc_core.loop import failure_line, first_failure

# Steps coasted per 20 ms poll while a controller's node is absent (~10,000 steps/s).
COAST_BURST_STEPS = 200


class OrbitSimNode(Node):
    """The plant node (see module docstring)."""

    def __init__(self):
        super().__init__('orbit_sim_node')
        self.sc, self.members, self.mission = load_scenario_param(self)
        self.params, p, plant_values = declare_mission_params(
            self, self.mission, 'plant', self.members[0][1], self._on_param,
            lambda case: plant_node_specs(*self.mission.timing(self.sc, case),
                                          self.mission.roles(self.sc)))
        self.dt_s = p['control_dt_s']
        self.n_steps = int(round(p['duration_s'] / self.dt_s))
        self.k = 0
        self.done_future = Future()
        self.exit_code = 0
        self.flow = FlowControl(p['mode'] == 'lockstep', p['publish_max_wait_s'])
        self.pub_clock = self._publisher(ClockMsg, '/clock', CLOCK_QOS)   # one time base for all
        self.pub_diag = self._publisher(diag.DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self.vehicles = []
        for member, msc in self.members:
            plant = self.mission.build_plant(msc, {**plant_values, **self._member_limits(msc)})
            plant.warm_up(self.dt_s)   # numba compiles now, not on the first (timed) step
            self.vehicles.append(Vehicle(self, member, plant, self.flow, p['controllers'],
                                         self._on_command, self._on_malformed))
        self.named_plants = [(v.member, v.plant) for v in self.vehicles]   # asked after each step
        self.controllers = [c for v in self.vehicles for c in v.controllers]
        self.vehicle_of = {c: v for v in self.vehicles for c in v.controllers}
        self.checkers = {c: v.checkers[c] for v in self.vehicles for c in v.controllers}
        self.quiet = set(p['quiet_signals']) - {''}
        self.trace = StepTrace('orbit_sim_node')
        self.coast_log = ThrottledLog(self.get_logger(), 5.0)   # per coasted step
        self.refused_log = ThrottledLog(self.get_logger(), 5.0)   # per step refused to an intruder
        self.stepping = (LockstepStepping(self.controllers, p) if p['mode'] == 'lockstep'
                         else RealtimeStepping(self.controllers, p, self.get_logger()))
        self.gate = self.stepping.gate
        ns = self.get_namespace().rstrip('/')
        self.source_of = {c: (p[f'{v.role_of(c)}_source'], f'{ns}/{v.member}' if v.member else
                              (ns or '/')) for c, v in self.vehicle_of.items()}
        self.authority = CommandAuthority(self, {
            c: (v.subs[c].topic_name, v.subs[c], *self.source_of[c]) for c, v in self.vehicle_of.items()})
        self.deferred = HeldCommands()   # commands held, in order, while their writer is not yet named
        self.watch = NodeWatch(self, list(set(self.source_of.values())) + [(p['record_node'], ns or '/')])
        self.record = PlantRecord(p['result_path'], self.vehicles, self._now)
        self.run_state = 'running'
        self.failure = None   # the run's failure record (loop.first_failure) once a state fails
        self.warn_lost_logged = False
        self.coast_steps = 0
        self.started = False
        self.arming_since_s = None   # real time: waiting for the first answers since [wall s] (_arm)
        self.start_wall_s = self._now()
        self.warn = ''
        self._refresh_readers()
        self.create_timer(0.02, self._poll, clock=self.wall_clock())
        self.create_timer(p['diagnostics_period_s'], self._publish_diagnostics, clock=self.wall_clock())
        self.step_timer = None
        self.get_logger().info(
            f"scenario {self.sc['name']} ({self.mission.name}, {len(self.vehicles)} spacecraft): "
            f"{self.n_steps} steps of {self.dt_s:g} s, mode {p['mode']}, controllers {self.controllers}")

    # -- helpers ------------------------------------------------------------
    @staticmethod
    def _now() -> float:
        return time.monotonic()   # rclpy's Clock.now() costs ~100 us a call here

    @staticmethod
    def wall_clock():
        from rclpy.clock import Clock, ClockType
        return Clock(clock_type=ClockType.STEADY_TIME)

    def _publisher(self, msg_type, topic, qos):
        return FlowPublisher(self, self.create_publisher(msg_type, topic, qos), self.flow)

    def _member_limits(self, msc: dict) -> dict:
        """A formation member's own plant limits (its scenario), unless given to the node."""
        if len(self.members) == 1:
            return {}
        specs = self.mission.params('plant', msc, self.params.values)
        return {s.name: s.default for s in specs if s.name not in self.params.given}

    def _on_param(self, name, value):
        for v in self.vehicles:
            v.plant.set_param(name, value)   # limits: used from the next step
        if name in ('command_timeout_s', 'lost_wait_s', 'resend_period_s'):
            setattr(self.gate, {'command_timeout_s': 'timeout_s'}.get(name, name), value)
        elif name == 'rate_factor' and self.step_timer is not None:
            self.step_timer.timer_period_ns = int(self.dt_s / value * 1e9)

    def all_publishers(self):
        return [pub for v in self.vehicles for pub in v.publishers()] + [self.pub_clock, self.pub_diag]

    # -- start-up -----------------------------------------------------------
    def _graph_ready(self) -> bool:
        return graph_ready(self)

    def _start(self) -> None:
        self.started = True
        self._refresh_readers()
        self.stepping_since_s = self._now()
        self.get_logger().info('graph complete: stepping')
        self._publish_state()
        if self.stepping.lockstep:
            self._begin_step()
        else:
            # Real time starts once every controller has answered t_0 (_arm): a controller still
            # warming up would otherwise cost the first steps, counted as coasted.
            self.arming_since_s = self.arm_sent_s = self._now()

    def _arm(self, now: float) -> None:
        """Real time: start the clock when every controller has answered the state at t_0, or
        after ``command_timeout_s`` (then the missing ones are named and the run coasts on
        them); meanwhile resend that state every ``resend_period_s``."""
        p = self.params.values
        missing = self.stepping.missing()
        if missing and now - self.arming_since_s < p['command_timeout_s']:
            if now - self.arm_sent_s >= p['resend_period_s']:
                self._publish_state(essential_only=True)
                self.arm_sent_s = now
            return
        if missing:
            self.get_logger().warn(f'no first command from {missing} within {p["command_timeout_s"]:g} s: '
                                   'starting the clock, coasting on them')
        self.arming_since_s = None
        self.step_timer = self.create_timer(self.dt_s / p['rate_factor'], self._realtime_tick,
                                            clock=self.wall_clock())

    # -- publishing ---------------------------------------------------------
    def _refresh_readers(self) -> None:
        """Cache which optional topics have readers (~4 us a query; refreshed every poll)."""
        self.readers = {pub: pub.get_subscription_count() > 0
                        for v in self.vehicles for pub in v.publishers()}

    def _publish_state(self, essential_only: bool = False) -> None:
        """Publish every spacecraft's signals at t_k: the laws' inputs first, then the rest.

        The lockstep critical path is plant -> controller -> plant, so what a
        controller waits for goes out first; /clock and the other signals then
        overlap with the controllers' computation. Topics nobody reads are skipped
        (``essential_only``, a resend, publishes every law input regardless).
        """
        t_ns = seconds_to_ns(self.vehicles[0].plant.t_s)
        readers = self.readers
        for v in self.vehicles:
            for sig in v.essential:
                if sig.name == 'relative_state':
                    self.trace.mark('state_publish')
                    v.publish(sig, t_ns)
                    self.trace.mark('state_sent')
                elif essential_only or readers[v.pubs[sig.name]]:
                    v.publish(sig, t_ns)
        if essential_only:
            return
        # /clock after the states: a use_sim_time controller would otherwise handle
        # the Clock message on the critical path before the state it must answer.
        self.pub_clock.publish(wire.clock_bytes(t_ns))
        for v in self.vehicles:
            for sig in v.optional:
                if sig.name not in self.quiet and readers[v.pubs[sig.name]]:
                    v.publish(sig, t_ns)

    def _publish_diagnostics(self) -> None:
        self.pub_diag.publish(plant_diagnostics(self))
        self.record.progress(self.k, self.n_steps, self.dt_s)   # the launcher's progress bar

    # -- stepping -----------------------------------------------------------
    def _poll(self) -> None:
        now = self._now()
        self._refresh_readers()
        if self.watch.poll(now):  # every period_s: who is alive, who writes commands
            self.authority.refresh_all()
            # Not waited for: a controller whose node is gone. One whose topic carries an
            # intruder is: its refused answer paces the coasting (_on_command).
            self.gate.mark_absent(
                gone=[c for c in self.controllers if self.source_of[c] in self.watch.lost], now_s=now)
        self._judge_deferred()
        if self.watch.lost and not self.warn_lost_logged:
            self.get_logger().warn(f'node lost: {sorted(node_path(*n) for n in self.watch.lost)}')
        self.warn_lost_logged = bool(self.watch.lost)
        if not self.started:
            if self._graph_ready():
                self._start()
            elif now - self.start_wall_s > self.params.values['discovery_timeout_s']:
                self.get_logger().error('graph incomplete: controllers not discovered; giving up')
                self.exit_code = 3
                self._finish_run()
            return
        if self.arming_since_s is not None:
            self._arm(now)
        if not self.stepping.lockstep:
            return
        if self.gate.needs_resend(now):
            self._publish_state(essential_only=True)
        # A controller whose node is gone is not waited for: coast a slice of steps at once
        # (bounded, so the graph is looked at again and a respawned node is seen).
        for _ in range(COAST_BURST_STEPS if self.gate.absent else 1):
            lost = self.gate.expire(self._now())
            if not lost or self.done_future.done():
                break
            self.coast_log.warn(f'no command from {lost}: coasting')
            self._advance()

    def _on_malformed(self, name: str, exc: Exception) -> None:
        self.checkers[name].reject('malformed')
        self.warn = f'rejected {name} command: malformed ({exc})'

    def _judge_deferred(self) -> None:
        """Offer or refuse the commands held while their topic had a writer not yet named."""
        self.gate.pending = set(self.authority.pending())
        for name, sample in self.deferred.release(self.gate.pending):   # each, in the order it came
            self._on_command(name, sample)

    def _on_command(self, name: str, sample) -> None:
        if self.done_future.done():
            return   # the run has ended (its record is closed); a late command changes nothing
        self.trace.mark('command_in')
        chk = self.checkers[name]
        verdict = self.authority.judge(name)
        if verdict == PENDING:   # a writer not yet named: judged once it is (_judge_deferred)
            if self.deferred.hold(name, sample):   # the oldest held one made room
                chk.reject('held_overflow')
            self.gate.pending.add(name)
            self.authority.held += 1
            return
        if verdict == REFUSED:
            chk.reject('unauthorized')
            self.warn = f'rejected {name} command: unexpected publisher'
            if self.stepping.refused(name, sample.stamp_ns):   # this step's answer: coast it now
                if self.refused_log.ready():
                    self.get_logger().warn(f'{name} command refused (unexpected publisher '
                                           f'{self.authority.active_intruders()}): coasting')
                if self.stepping.ready():
                    self._advance()
            return
        stamp_ns, value, reason = chk.check(sample)
        if reason is not None:
            self.warn = f'rejected {name} command: {reason}'
            return
        verdict = self.stepping.offer(name, stamp_ns, value, self.vehicles[0].plant.t_s)
        if verdict != 'accepted':
            chk.reject(verdict)
            return
        chk.accepted += 1
        if self.arming_since_s is not None:
            self._arm(self._now())   # real time: the clock starts at the last first answer
        if self.stepping.ready():
            self._advance()

    def _begin_step(self) -> None:
        self.stepping.begin(self.vehicles[0].plant.t_s, self._now())
        for v in self.vehicles:
            v.plant.prepare_step(self.dt_s)   # e.g. a reference orbit, while controllers compute

    def _advance(self) -> None:
        """Integrate one control step with the commands gathered, then publish or finish."""
        self._step(self.stepping.commands(self.vehicles[0].plant.t_s))
        if self.k >= self.n_steps or self.failure is not None:
            self._finish_run()
            return
        self._publish_state()
        self._begin_step()

    def _realtime_tick(self) -> None:
        if self.done_future.done():
            return
        self._step(self.stepping.commands(self.vehicles[0].plant.t_s))
        if self.k >= self.n_steps or self.failure is not None:
            self._finish_run()
            return
        self._publish_state()

    def _step(self, commands: dict) -> None:
        """One control step of every spacecraft; a missing command (None) coasts that actuator."""
        self.trace.mark('step_start')
        if any(commands.get(c) is None for c in self.controllers):
            self.coast_steps += 1
        for v in self.vehicles:
            held = {v.role_of(c): commands[c] for c in v.controllers if commands.get(c) is not None}
            applied = v.plant.step(held, self.dt_s)
            self.record.append(v, applied)
        self.k += 1
        self.failure = first_failure(self.named_plants, self.k)
        if self.failure is not None:
            self.get_logger().error(failure_line(self.failure))

    # -- the end --------------------------------------------------------------
    def _finish_run(self) -> None:
        if self.done_future.done():
            return
        if self.step_timer is not None:
            self.step_timer.cancel()
        self.stepping_wall_s = self._now() - getattr(self, 'stepping_since_s', self._now())
        if self.started:
            # The final state t_N too (recorded; a controller's answer to it is ignored).
            self._publish_state()
        # The final report: bag verify takes N from it ('failed': the run stopped at step k).
        self.run_state = 'complete' if self.failure is None else 'failed'
        self._publish_diagnostics()
        finish_wait(self, 10.0 if self.params.values['record_node'] else 2.0)
        self.trace.dump()
        self.record.close(run_summary(self))
        self.get_logger().info(f'run complete: {self.k} steps, t = {self.vehicles[0].plant.t_s:g} s')
        self.done_future.set_result(self.k)

    def finish(self) -> None:
        """Stopped by a signal before the end: keep the trajectory so far and its summary."""
        if self.done_future.done():
            return
        self.run_state = 'interrupted'
        self._publish_diagnostics()
        finish_wait(self, 3.0)  # within the launcher's 5 s grace
        self.stepping_wall_s = self._now() - getattr(self, 'stepping_since_s', self._now())
        self.record.close(run_summary(self))
        # Ended: a command still queued (a composed recorder drains the executor after this)
        # must not step a plant whose record is closed.
        self.done_future.set_result(self.k)



def main(args=None) -> int:
    return run(OrbitSimNode, args, startup_errors=(BagError,), companions=composed_recorder)


if __name__ == '__main__':
    raise SystemExit(main())
