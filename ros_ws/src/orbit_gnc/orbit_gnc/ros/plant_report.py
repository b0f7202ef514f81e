"""What the plant node checks before stepping and reports while and after it steps.

* :func:`graph_ready`: every controller matched both ways, every law input matched,
  and the recorder (``record_node``) subscribed to every plant and command topic.
* :func:`plant_diagnostics`: the /diagnostics status (counters, lost nodes, intruders,
  drops; the most serious problem as its message).
* :func:`run_summary`: the run's summary for ``result.json``.

They read the plant node's public attributes; the node stays a class, its callbacks
and ``main()``.
"""
from __future__ import annotations

from orbit_gnc.ros import diagnostics as diag
from orbit_gnc.ros.conversions import ns_to_stamp, seconds_to_ns
from orbit_gnc_core.loop import failure_line


def node_path(name: str, namespace: str) -> str:
    """A node's name as the console shows it: ``orbit_mpc_node`` or ``/sat1/orbit_mpc_node``."""
    ns = namespace.rstrip('/')
    return f'{ns}/{name}' if ns else name


def graph_ready(node) -> bool:
    """Every controller matched both ways, every law input matched, and the recorder."""
    extra = node.params.values['wait_for_subscribers']
    for v in node.vehicles:
        if any(v.subs[c].get_publisher_count() < 1 for c in v.ports):
            return False
        needed = {'relative_state': extra}
        for port in v.ports.values():
            needed[port.answers] = needed.get(port.answers, 0) + 1
        if any(v.pubs[sig].get_subscription_count() < n for sig, n in needed.items()):
            return False
        for sig in v.essential:   # every reader the graph shows on a law input must be matched
            pub = v.pubs[sig.name]
            if pub.get_subscription_count() < node.count_subscribers(pub.topic_name):
                return False
    return recorder_ready(node)


def recorder_ready(node) -> bool:
    """The recorder (``record_node``) has matched every plant and command topic, and each
    plant writer every reader the graph shows (so the first samples reach the record too)."""
    rec = node.params.values['record_node']
    if not rec:
        return True
    ns = node.get_namespace()
    publishers = node.all_publishers()
    topics = [pub.topic_name for pub in publishers]
    topics += [v.subs[c].topic_name for v in node.vehicles for c in v.controllers]
    for topic in topics:
        if not any((s.node_name, s.node_namespace) == (rec, ns)
                   for s in node.get_subscriptions_info_by_topic(topic)):
            return False
    return all(pub.get_subscription_count() >= node.count_subscribers(pub.topic_name)
               for pub in publishers)


def plant_diagnostics(node) -> diag.DiagnosticArray:
    """The plant's /diagnostics array now."""
    gate, t_s = node.gate, node.vehicles[0].plant.t_s
    values = {'step': node.k, 't_s': t_s, 'coast_steps': node.coast_steps,
              'timeouts': gate.timeouts, 'recoveries': gate.recoveries,
              'lost_controllers': ','.join(sorted(gate.lost)) or 'none',
              'dt_s': node.dt_s, 'n_steps': node.n_steps, 'run_state': node.run_state,
              'publish_waits': node.flow.waits, 'dropped_messages': node.flow.dropped,
              'lost_nodes': ','.join(sorted(node_path(*n) for n in node.watch.lost)) or 'none',
              'mission': node.mission.name, 'spacecraft': len(node.vehicles),
              'state_failure': 'none' if node.failure is None else node.failure['reason'],
              **node.authority.values()}
    for v in node.vehicles:
        prefix = f'{v.member}/' if v.member else ''
        values[f'{prefix}applied_thrust_N'] = ' '.join(f'{u:.6g}' for u in v.plant.applied_summary())
    for name, chk in node.checkers.items():
        values.update({f'{name}_{k}': n for k, n in chk.counts().items()})
    level, message = _message(node)
    return diag.array(ns_to_stamp(seconds_to_ns(t_s)), [
        diag.status('orbit_sim_node: plant', level, message, values, 'orbit_sim_node')])


def _message(node) -> tuple[int, str]:
    """The level and the most serious problem (later lines override earlier ones)."""
    gate, flow, watch = node.gate, node.flow, node.watch
    rejected = sum(sum(c.rejected.values()) for c in node.checkers.values())
    intruders = node.authority.active_intruders()
    problem = gate.lost or node.warn or intruders or watch.lost or flow.dropped
    message = node.warn or (f'{rejected} commands rejected' if rejected else 'nominal')
    if flow.dropped:
        message = f'{flow.dropped} samples dropped (a reader too slow): {flow.dropped_by_topic}'
    if watch.lost:
        message = f"node lost: {','.join(sorted(node_path(*n) for n in watch.lost))}"
    if intruders:
        message = f"commands refused: unexpected publisher {','.join(intruders)}"
    if gate.lost:
        lost = sorted(gate.lost)
        message = (f"controller lost: {','.join(lost)} "
                   f"({','.join(node_path(*node.source_of[c]) for c in lost)}); coasting")
    if node.failure is not None:
        return diag.ERROR, failure_line(node.failure)
    return (diag.WARN if problem else diag.OK), message



def run_summary(node) -> dict:
    """The run's summary (``result.json`` beside the trajectory layouts)."""
    gate, flow = node.gate, node.flow
    return {
        'scenario': node.sc['name'], 'mission': node.mission.name,
        'mode': node.params.values['mode'], 'dt_s': node.dt_s, 'steps': node.k,
        'n_steps': node.n_steps, 'coast_steps': node.coast_steps, 'timeouts': gate.timeouts,
        'recoveries': gate.recoveries,
        'commands': {n: c.counts() for n, c in node.checkers.items()},
        'stepping_wall_s': node.stepping_wall_s,
        'publish_waits': flow.waits, 'dropped_messages': flow.dropped,
        'dropped_by_topic': flow.dropped_by_topic,
        'unacked_topics': getattr(node, 'unacked_topics', []),
        'lost_nodes': sorted(node_path(*n) for n in node.watch.ever_lost), **node.authority.values(),
        'failure': node.failure,
    }
