"""Who may steer the plant, and which expected nodes are alive.

Command authority. Each command topic has one expected source node (by name,
in the plant's namespace). rclpy 7.1.6 hands a subscription callback no
publisher id (its message info holds timestamps and sequence numbers only),
so a sample cannot be attributed to a writer. What DDS does tell is which
writers are matched: a sample can only arrive from a matched writer. So
while any matched writer of a command topic belongs to another node (a
stray publisher, a second graph's controller with another name), every
command on that topic is refused and counted (``rejected_unauthorized``):
the actuator coasts rather than obey a command of unknown origin, and the
intruder is named on /diagnostics. Two endpoints of the expected node name
(a restarted controller whose dead writer DDS has not yet dropped) are
accepted but reported as ``duplicate_sources``; ``orbit-gnc launch``
refuses to share a domain with another graph, which is the case this rule
cannot separate.

A writer DDS has matched before the graph knows its node's name (rmw's
``_NODE_NAME_UNKNOWN_``, for a fraction of a second after a node starts: a
respawned controller, typically) is neither: the topic is ``pending``. Its
commands are held, not judged: kept in order (:class:`HeldCommands`, up to 64 per
controller, beyond which the oldest is counted as ``rejected_held_overflow``)
and each judged in turn once the writer is named, as the expected node's
(checked, counted, offered) or as refused if it turns out to be another.
Refusing them outright coasted up to 3,400 of 10,000 steps of a respawned run
(measured, issue 9). Keeping only the latest left the others uncounted: a NaN
command held behind a valid one was never rejected (found in
``test_nodes_plant.py``, 2026-12-24).

Node watch. The expected nodes (the command sources, the recorder) are
looked up in the graph every ``period_s``; one that disappears is reported
by name until it returns.
"""
from __future__ import annotations

import time

TRUSTED, PENDING, REFUSED = 'trusted', 'pending', 'refused'
UNKNOWN_NODE = '_NODE_NAME_UNKNOWN_'   # rmw's placeholder before the node is discovered


class HeldCommands:
    """Commands held per controller while their topic is PENDING, in arrival order.

    Examples
    --------
    >>> held = HeldCommands(max_per_controller=2)
    >>> [held.hold('mpc', k) for k in range(3)]     # True: the oldest was dropped to make room
    [False, False, True]
    >>> list(held.release(pending={'attitude'}))
    [('mpc', 1), ('mpc', 2)]
    >>> list(held.release(pending=set()))
    []
    """

    def __init__(self, max_per_controller: int = 64):
        self.max_per_controller = int(max_per_controller)
        self._held: dict[str, list] = {}

    def hold(self, name: str, sample) -> bool:
        """Keep ``sample`` for controller ``name``; True if the oldest held one was dropped."""
        held = self._held.setdefault(name, [])
        dropped = len(held) >= self.max_per_controller
        if dropped:
            held.pop(0)
        held.append(sample)
        return dropped

    def release(self, pending):
        """(name, sample) of every held command whose controller is not in ``pending``, oldest
        first per controller; they are no longer held."""
        for name in [n for n in self._held if n not in pending]:
            for sample in self._held.pop(name):
                yield name, sample


class CommandAuthority:
    """Per command topic: the matched writers, and whether all are the expected source.

    Parameters
    ----------
    node : the plant node (graph queries)
    sources : {controller name: (topic, subscription, expected node name, its namespace)}
    """

    def __init__(self, node, sources: dict):
        self.node = node
        self.sources = sources
        self.namespace = node.get_namespace()
        self._count = {name: -1 for name in sources}
        self.status = {name: TRUSTED for name in sources}
        self.intruders: dict[str, set] = {name: set() for name in sources}
        self.duplicates = {name: 0 for name in sources}
        self.held = 0   # commands held while their writer was not yet named (then judged)

    def judge(self, name: str) -> str:
        """TRUSTED when every writer matched on ``name``'s command topic is its expected source,
        REFUSED when one is another named node, PENDING while one is not yet named.

        Cheap when nothing changed (one matched-writer count, ~4 us); the
        graph is consulted only when that count moves, or while PENDING.
        """
        sub = self.sources[name][1]
        count = sub.get_publisher_count()
        if count != self._count[name] or self.status[name] == PENDING:
            self.refresh(name, count)
        return self.status[name]

    def trusted(self, name: str) -> bool:
        return self.status[name] == TRUSTED

    def pending(self) -> list[str]:
        return [name for name, st in self.status.items() if st == PENDING]

    def refresh(self, name: str, count: int | None = None) -> None:
        topic, sub, expected, namespace = self.sources[name]
        self._count[name] = sub.get_publisher_count() if count is None else count
        writers = self.node.get_publishers_info_by_topic(topic)
        key = (expected, namespace)
        own = [w for w in writers if (w.node_name, w.node_namespace) == key]
        others = [w for w in writers if (w.node_name, w.node_namespace) != key]
        named = {_writer_name(w) for w in others if w.node_name != UNKNOWN_NODE}
        self.intruders[name] |= named
        self.status[name] = REFUSED if named else PENDING if others else TRUSTED
        self.duplicates[name] = max(self.duplicates[name], len(own) - 1, 0)

    def refresh_all(self) -> None:
        for name in self.sources:
            self.refresh(name)

    def active_intruders(self) -> list[str]:
        return sorted(n for name, st in self.status.items() if st == REFUSED
                      for n in self.intruders[name])

    def values(self) -> dict:
        return {'intruders': ','.join(sorted(set().union(*self.intruders.values()))) or 'none',
                'duplicate_sources': sum(self.duplicates.values()), 'held_unnamed': self.held}


def _writer_name(w) -> str:
    return f'{w.node_namespace.rstrip("/")}/{w.node_name}'


class NodeWatch:
    """Expected nodes (name, namespace) seen in the graph; those that disappeared after being
    seen are lost."""

    def __init__(self, node, names, period_s: float = 0.5):
        self.node = node
        self.names = [tuple(n) for n in names if n[0]]
        self.period_s = period_s
        self.seen: set[str] = set()
        self.lost: set[str] = set()
        self.ever_lost: set[str] = set()
        self._next = 0.0

    def poll(self, now_s: float | None = None) -> bool:
        """Look at the graph if ``period_s`` has passed; True when it looked."""
        now_s = time.monotonic() if now_s is None else now_s
        if now_s < self._next:
            return False
        self._next = now_s + self.period_s
        if not self.names:
            return True
        present = set(self.node.get_node_names_and_namespaces())
        for name in self.names:
            if name in present:
                self.seen.add(name)
                self.lost.discard(name)
            elif name in self.seen:
                self.lost.add(name)
                self.ever_lost.add(name)
        return True
