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

Node watch. The expected nodes (the command sources, the recorder) are
looked up in the graph every ``period_s``; one that disappears is reported
by name until it returns.
"""
from __future__ import annotations

import time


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
        self.trusted = {name: True for name in sources}
        self.intruders: dict[str, set] = {name: set() for name in sources}
        self.duplicates = {name: 0 for name in sources}

    def allows(self, name: str) -> bool:
        """True when every writer matched on ``name``'s command topic is its expected source.

        Cheap when nothing changed (one matched-writer count, ~4 us); the
        graph is consulted only when that count moves.
        """
        sub = self.sources[name][1]
        count = sub.get_publisher_count()
        if count != self._count[name]:
            self.refresh(name, count)
        return self.trusted[name]

    def refresh(self, name: str, count: int | None = None) -> None:
        topic, sub, expected, namespace = self.sources[name]
        self._count[name] = sub.get_publisher_count() if count is None else count
        writers = self.node.get_publishers_info_by_topic(topic)
        key = (expected, namespace)
        own = [w for w in writers if (w.node_name, w.node_namespace) == key]
        others = {_writer_name(w) for w in writers if (w.node_name, w.node_namespace) != key}
        self.intruders[name] |= others
        self.trusted[name] = not others
        self.duplicates[name] = max(self.duplicates[name], len(own) - 1, 0)

    def refresh_all(self) -> None:
        for name in self.sources:
            self.refresh(name)

    def active_intruders(self) -> list[str]:
        return sorted(n for name, ok in self.trusted.items() if not ok
                      for n in self.intruders[name])

    def values(self) -> dict:
        return {'intruders': ','.join(sorted(set().union(*self.intruders.values()))) or 'none',
                'duplicate_sources': sum(self.duplicates.values())}


def _writer_name(w) -> str:
    if w.node_name == '_NODE_NAME_UNKNOWN_':  # rmw's placeholder before the node is discovered
        return '(a node not yet named)'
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
