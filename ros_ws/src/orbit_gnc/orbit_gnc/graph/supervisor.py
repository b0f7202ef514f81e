"""The launcher as a flight executive: notice a dead node, report it, restart it, judge the run.

A node that dies mid-run is reported by name (with how it died) and the run
goes on: the plant coasts on that actuator (``orbit_gnc.ros.lockstep``), a
dead recorder leaves a bag that is recovered and verified afterwards.
``respawnable`` controllers are restarted with the same command line, as ROS
launch's ``respawn``, and resume control on their first answer. A node that
refuses its parameters (exit code 2) ends the run with its one-line error.
The plant's own end (or death) ends the watch.
"""
from __future__ import annotations

import signal
import time

from orbit_gnc.graph import stop

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_DEGRADED = 0, 1, 2, 3


def describe_exit(rc: int) -> str:
    if rc < 0:
        try:
            return f'killed by {signal.Signals(-rc).name}'
        except ValueError:
            return f'killed by signal {-rc}'
    return f'exited with code {rc}'


class Supervisor:
    """Watch the processes of a :class:`~orbit_gnc.graph.processes.ProcessGroup`.

    Parameters
    ----------
    group : the running processes
    plant : the node whose exit ends the run
    respawnable : names restarted when they die
    max_respawns : restarts per node before it is left dead
    on_event : called with each event line as it happens (console)
    """

    def __init__(self, group, plant: str, respawnable=(), max_respawns: int = 3, on_event=None,
                 progress=None):
        self.group = group
        self.progress = progress      # (file the plant writes 'k n dt_s' to, callback) or None
        self._next_progress = 0.0
        self.plant = plant
        self.respawnable = set(respawnable)
        self.max_respawns = max_respawns
        self.on_event = on_event
        self.events: list[str] = []
        self.lost: set[str] = set()
        self.restarts: dict[str, int] = {}
        self.startup_error: str | None = None
        self.plant_rc: int | None = None
        self._handled: set[int] = set()

    def event(self, line: str) -> None:
        self.events.append(line)
        if self.on_event is not None:
            self.on_event(line)

    def watch(self, timeout_s: float | None = None, poll_s: float = 0.05) -> None:
        """Return when the plant has exited, a node refused its parameters, or on timeout."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while deadline is None or time.monotonic() < deadline:
            stop.check()
            self._report_progress()
            for node in list(self.group.nodes):
                rc = node.proc.poll()
                if rc is None or node.proc.pid in self._handled:
                    continue
                self._handled.add(node.proc.pid)
                if node.name == self.plant:
                    self.plant_rc = rc
                    if rc != 0:
                        self.event(f'{node.name} {describe_exit(rc)}: the run has no plant')
                    return
                if self._on_death(node, rc):
                    return
            time.sleep(poll_s)
        self.event(f'timeout: the plant did not finish within {timeout_s:g} s')

    def _report_progress(self) -> None:
        """Every 0.5 s: the plant's step count (its progress file) to the callback."""
        now = time.monotonic()
        if self.progress is None or now < self._next_progress:
            return
        self._next_progress = now + 0.5
        path, callback = self.progress
        try:
            k, n, dt_s = path.read_text().split()
            callback(int(k), int(n), float(dt_s))
        except (OSError, ValueError):
            pass   # not written yet, or caught mid-write: the next poll reads it

    def _on_death(self, node, rc: int) -> bool:
        """Handle one dead non-plant node; True when the run must end."""
        if rc == EXIT_BAD_INPUT:
            line = self.group.tail(node.name, 1).strip() or 'invalid parameter'
            self.startup_error = f'{node.name}: {line}'
            self.event(self.startup_error)
            return True
        self.lost.add(node.name)
        why = ''
        if rc > 0:  # a node that ended itself says why in its last log line
            last = self.group.tail(node.name, 1).strip()
            why = f': {last}' if last else ''
        self.event(f'{node.name} {describe_exit(rc)}{why} (log: {node.log_path}); the run goes on')
        n = self.restarts.get(node.name, 0)
        if node.name in self.respawnable and n < self.max_respawns:
            self.restarts[node.name] = n + 1
            self.group.restart(node)
            self.event(f'{node.name} respawned ({n + 1} of {self.max_respawns})')
        return False


def finish_record(bag: str, recorder_died: bool, event) -> object:
    """Recover a bag whose recorder died, then verify it; returns the VerifyReport (or None)."""
    from orbit_gnc.bag.io.errors import BagError
    from orbit_gnc.bag.io.recovery import recover_bag
    from orbit_gnc.bag.io.verify import verify_bag

    try:
        if recorder_died:
            rep = recover_bag(bag)
            event(f'bag {bag}: recovered after the recorder died ({rep.message_count} messages)')
        report = verify_bag(bag)
    except (BagError, OSError) as exc:
        event(f'bag {bag}: unreadable: {exc}')
        return None
    first = report.format().splitlines()
    event(f'bag verify: {first[0] if first else "?"}' if report.complete
          else 'bag verify: INCOMPLETE\n' + '\n'.join('  ' + ln for ln in first))
    return report


def judge(res, sup: Supervisor, recorded: bool = False) -> tuple[int, list[str]]:
    """(exit code, reasons the run is degraded) of a finished run."""
    if sup.startup_error is not None:
        return EXIT_BAD_INPUT, [sup.startup_error]
    r = res.result
    if r is not None and r.get('failure') and sup.plant_rc in (0, None):
        from orbit_gnc_core.loop import failure_line
        return EXIT_FAILED, [failure_line(r['failure'])]
    if r is None or sup.plant_rc not in (0, None) or r.get('steps', 0) < r.get('n_steps', 0):
        return EXIT_FAILED, ['the plant did not complete the run']
    why = []
    if sup.lost:
        why.append(f"nodes lost: {', '.join(sorted(sup.lost))}")
    if r.get('lost_nodes'):
        why.append(f"plant saw nodes vanish: {', '.join(r['lost_nodes'])}")
    if r.get('coast_steps'):
        why.append(f"{r['coast_steps']} steps coasted")
    if r.get('dropped_messages'):
        why.append(f"{r['dropped_messages']} messages dropped {r.get('dropped_by_topic')}")
    if r.get('intruders', 'none') != 'none':
        why.append(f"unexpected command publishers: {r['intruders']}")
    unauthorized = sum(c.get('rejected_unauthorized', 0) for c in r.get('commands', {}).values())
    if unauthorized:
        why.append(f'{unauthorized} commands refused from unexpected publishers')
    if res.verify is not None and not res.verify.complete:
        why.append('bag incomplete (bag verify)')
    elif res.verify is None and recorded:
        why.append('bag unreadable')
    if recorded and r.get('unacked_topics'):  # without a recorder only the ignored answer to t_N
        why.append(f"samples not acknowledged at the end on {r['unacked_topics']}")
    return (EXIT_DEGRADED if why else EXIT_OK), why
