"""Lockstep bookkeeping of the plant, free of rclpy so it can be unit-tested.

Protocol (docs/ros_interfaces.md): the plant publishes the state stamped t_k,
then waits for one command stamped exactly t_k from every controller the
scenario names; when all are in, it integrates to t_{k+1} and publishes again.
While waiting, it resends the state once after ``resend_period_s`` (a first
message can be lost while DDS endpoints finish matching), and after
``timeout_s`` it gives up on a missing controller: the plant coasts on that
actuator, reports it, and waits only ``lost_wait_s`` per step for it until it
answers again (a restarted controller resumes control on its first answer).
A controller whose node has left the graph (``absent``, from the plant's node
watch) is not waited for at all: the plant coasts on it at full speed, unless a
respawn is expected (``respawn_wait_s`` > 0, set by ``orbit-gnc launch --respawn``):
then simulated time holds for up to that long until the node is back, so a
restarted controller takes over at the step it left, whatever the load on the
machine, instead of finding the run coasted to its end.

A controller whose command topic carries an intruder is waited for as usual: its
answer is refused (``orbit_gnc.ros.authority``) and the step coasts as soon as a
refused command answering it arrives (:meth:`LockstepGate.refused`). So the plant
coasts at the controller's pace, and no backlog of states builds up in the
controller's queue to be answered stale once the intruder has left.
"""
from __future__ import annotations

import math


class LockstepGate:
    """Collects the commands of one step.

    Parameters
    ----------
    controllers : names of the controllers that must answer each step
    timeout_s, lost_wait_s, resend_period_s : wall-clock waits [s]
    respawn_wait_s : wall-clock hold for a controller whose node left the graph, before it
        is coasted on [s]; 0: coast at once
    """

    def __init__(self, controllers, timeout_s: float, lost_wait_s: float, resend_period_s: float,
                 respawn_wait_s: float = 0.0):
        self.controllers = tuple(controllers)
        self.respawn_wait_s = respawn_wait_s
        self.absent_since: dict[str, float] = {}  # node gone from the graph, since [wall s]
        self.timeout_s = timeout_s
        self.lost_wait_s = lost_wait_s
        self.resend_period_s = resend_period_s
        self.lost: set[str] = set()
        self.absent: set[str] = set()  # controllers not waited for (see mark_absent)
        self.pending: set[str] = set()  # command topic has a writer not yet named: wait, as new
        self.pending_ns: int | None = None
        self.received: dict = {}
        self.sent_wall_s = 0.0
        self.resent = False
        self.timeouts = 0
        self.recoveries = 0

    def mark_absent(self, gone, now_s: float) -> None:
        """Controllers whose node has left the graph (``gone``: not waited for, unless a
        respawn may bring it back)."""
        gone = set(gone)
        self.absent_since = {c: self.absent_since.get(c, now_s) for c in gone}
        self.absent = gone

    def holding(self, now_s: float) -> bool:
        """True while a gone controller's respawn is still awaited (time stands still)."""
        return any(now_s - since < self.respawn_wait_s for since in self.absent_since.values())

    def _wait_limit(self, c: str, now_s: float) -> float:
        if c in self.pending:   # its answer may be held until its writer is named
            return self.timeout_s
        if c in self.absent:
            since = self.absent_since.get(c)
            return math.inf if since is not None and now_s - since < self.respawn_wait_s else 0.0
        return self.lost_wait_s if c in self.lost else self.timeout_s

    def begin(self, stamp_ns: int, now_s: float) -> None:
        """Start waiting for the commands answering the state stamped ``stamp_ns``."""
        self.pending_ns = stamp_ns
        self.received = {}
        self.sent_wall_s = now_s
        self.resent = False

    def offer(self, name: str, stamp_ns: int, value) -> str:
        """Offer a valid command; returns 'accepted', 'stale' (older step) or 'future'."""
        if self.pending_ns is None or stamp_ns < self.pending_ns:
            return 'stale'
        if stamp_ns > self.pending_ns:
            return 'future'
        self.received[name] = value
        if name in self.lost:
            self.lost.discard(name)
            self.recoveries += 1
        return 'accepted'

    def refused(self, name: str, stamp_ns: int) -> bool:
        """A refused command (its topic carries an intruder) stamped ``stamp_ns`` arrived on
        ``name``'s topic: if it answers this step, coast that actuator for the step now
        (True), instead of waiting out the timeout or answering ahead of the controller."""
        if self.pending_ns is None or stamp_ns != self.pending_ns or name in self.received:
            return False
        self.received[name] = None
        return True

    def complete(self) -> bool:
        return self.pending_ns is not None and all(c in self.received for c in self.controllers)

    def needs_resend(self, now_s: float) -> bool:
        """True once per step, when the state should be published again."""
        if self.pending_ns is None or self.resent or self.complete():
            return False
        if now_s - self.sent_wall_s >= self.resend_period_s and any(
                c not in self.lost for c in self.controllers if c not in self.received):
            self.resent = True
            return True
        return False

    def expire(self, now_s: float) -> list[str]:
        """Controllers given up on for this step (newly lost or still lost and past lost_wait_s).

        The caller coasts those actuators. Returns [] while still within the waits.
        """
        if self.pending_ns is None or self.complete():
            return []
        waited = now_s - self.sent_wall_s
        missing = [c for c in self.controllers if c not in self.received]
        if not missing:
            return []
        # Wait for the longest applicable wait of any missing controller.
        limit = max(self._wait_limit(c, now_s) for c in missing)
        if waited < limit:
            return []
        newly = [c for c in missing if c not in self.lost]
        self.timeouts += len(newly)
        self.lost.update(missing)
        for c in missing:
            self.received[c] = None  # None: coast this actuator for this step
        return missing
