"""How the plant node advances time: lockstep or real time, each owning its bookkeeping.

Both hand the node ``{controller name: vector or None}`` for the step (None: coast
that actuator) and count what they had to coast; the node integrates and publishes.

* :class:`LockstepStepping`: one step per complete set of commands answering the
  state's stamp (:class:`~orbit_gnc.ros.lockstep.LockstepGate`: resend, timeout,
  lost controllers, absent nodes).
* :class:`RealtimeStepping`: a wall-clock timer at ``rate_factor``; the latest
  command of each controller is held (ZOH) until it is older than ``stale_timeout_s``.
"""
from __future__ import annotations

import time

from orbit_gnc.ros.conversions import seconds_to_ns
from orbit_gnc.ros.lockstep import LockstepGate
from orbit_gnc.ros.throttle import ThrottledLog


class LockstepStepping:
    """Lockstep: wait for every controller's answer to the state stamped t_k."""

    lockstep = True

    def __init__(self, controllers, p: dict):
        self.gate = LockstepGate(controllers, p['command_timeout_s'], p['lost_wait_s'],
                                 p['resend_period_s'], p['respawn_wait_s'])

    def begin(self, t_s: float, now_s: float) -> None:
        self.gate.begin(seconds_to_ns(t_s), now_s)

    def offer(self, name: str, stamp_ns: int, value, t_s: float) -> str:
        """'accepted', 'stale' or 'future'."""
        return self.gate.offer(name, stamp_ns, value)

    def refused(self, name: str, stamp_ns: int) -> bool:
        """A refused command answered this step: coast it now (``LockstepGate.refused``)."""
        return self.gate.refused(name, stamp_ns)

    def ready(self) -> bool:
        return self.gate.complete()

    def commands(self, t_s: float) -> dict:
        return dict(self.gate.received)


class RealtimeStepping:
    """Real time: hold each controller's latest command; coast on a stale or missing one."""

    lockstep = False

    def __init__(self, controllers, p: dict, logger, clock=time.monotonic):
        self.gate = LockstepGate(controllers, p['command_timeout_s'], p['lost_wait_s'],
                                 p['resend_period_s'])   # its counters: /diagnostics reads alike
        self.stale_timeout_s = p['stale_timeout_s']
        self.latest: dict = {}   # name -> (stamp_ns, vector)
        self.logger = logger
        self.steps = 0
        self.still_stale = ThrottledLog(logger, 5.0, clock)   # checked every step while one lags

    def begin(self, t_s: float, now_s: float) -> None:
        pass

    def offer(self, name: str, stamp_ns: int, value, t_s: float) -> str:
        if stamp_ns > seconds_to_ns(t_s):
            return 'future'
        prev = self.latest.get(name)
        if prev is not None and stamp_ns < prev[0]:
            return 'stale'
        self.latest[name] = (stamp_ns, value)
        return 'accepted'

    def refused(self, name: str, stamp_ns: int) -> bool:
        return False   # the timer steps; a refused command leaves the held one in place

    def missing(self) -> list:
        """The controllers that have not answered yet (none accepted from them)."""
        return [name for name in self.gate.controllers if name not in self.latest]

    def ready(self) -> bool:
        return False   # the timer steps, not the commands

    def commands(self, t_s: float) -> dict:
        """The held commands at t_s; a stale or missing one coasts (counted as lost, once)."""
        t_ns, stale_ns = seconds_to_ns(t_s), seconds_to_ns(self.stale_timeout_s)
        out = {}
        for name in self.gate.controllers:
            cmd = self.latest.get(name)
            if cmd is None or t_ns - cmd[0] > stale_ns:
                out[name] = None
                if self.steps > 0 and name not in self.gate.lost:
                    self.gate.lost.add(name)
                    self.gate.timeouts += 1
                    why = 'missing' if cmd is None else 'stale: ' + self._lag(cmd[0], t_ns, t_s)
                    self.logger.warn(f'{name} command {why}: coasting')
                elif cmd is not None and name in self.gate.lost and self.still_stale.ready():
                    # a controller that answers, but too late, says so while it lasts, not only once
                    self.logger.warn(f'{name} command still stale: {self._lag(cmd[0], t_ns, t_s)}: coasting')
            else:
                out[name] = cmd[1]
                if name in self.gate.lost:
                    self.gate.lost.discard(name)
                    self.gate.recoveries += 1
        self.steps += 1
        return out

    def _lag(self, stamp_ns: int, t_ns: int, t_s: float) -> str:
        return (f'its latest answers t = {stamp_ns * 1e-9:g} s, {(t_ns - stamp_ns) * 1e-9:g} s behind '
                f't = {t_s:g} s (stale_timeout_s {self.stale_timeout_s:g})')
