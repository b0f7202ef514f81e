"""``orbit-gnc topic list|echo|hz|info``: the ros2 topic commands of the same names."""
from __future__ import annotations

import sys
import time


def register(subparsers) -> None:
    p = subparsers.add_parser('topic', help='inspect topics: list, echo, hz, info',
                              description='Inspect the topics of the graph on ROS_DOMAIN_ID '
                                          '(like ros2 topic).')
    sub = p.add_subparsers(dest='topic_command', metavar='VERB')
    p.set_defaults(func=lambda a: (p.print_help(), 0)[1])

    ls = sub.add_parser('list', help='list topics', description='Output a list of available topics.')
    ls.add_argument('-t', '--show-types', action='store_true', help='also show the topic types')
    ls.add_argument('--include-hidden-topics', action='store_true', help='also show hidden topics')
    ls.add_argument('--spin-time', type=float, default=5.0,
                    help='longest discovery wait [s] (default 5; ends earlier once the list is stable)')
    ls.set_defaults(func=cmd_list)

    echo = sub.add_parser('echo', help='print messages of a topic as YAML',
                          description='Output messages from a topic, as YAML documents separated by ---.')
    echo.add_argument('topic_name')
    echo.add_argument('message_type', nargs='?', help='pkg/msg/Type (default: detected)')
    echo.add_argument('--once', action='store_true', help='print the first message and exit')
    echo.add_argument('--field', help='print only this field, e.g. pose.pose.position')
    echo.add_argument('--times', type=int, help='exit after this many messages')
    echo.add_argument('--timeout', type=float, default=10.0,
                      help='give up if the topic is not found within this [s] (default 10)')
    echo.set_defaults(func=cmd_echo)

    hz = sub.add_parser('hz', help='print the publishing rate of a topic',
                        description='Print the average receiving rate of a topic (wall clock).')
    hz.add_argument('topic_name')
    hz.add_argument('--window', '-w', type=int, default=10000, help='samples in the window')
    hz.add_argument('--duration', type=float, help='exit after this many seconds')
    hz.add_argument('--timeout', type=float, default=10.0, help='topic discovery wait [s]')
    hz.set_defaults(func=cmd_hz)

    info = sub.add_parser('info', help='print the type and endpoints of a topic',
                          description='Print the type, publisher and subscription counts of a topic.')
    info.add_argument('topic_name')
    info.add_argument('-v', '--verbose', action='store_true', help='endpoint details and QoS')
    info.add_argument('--timeout', type=float, default=3.0, help='topic discovery wait [s]')
    info.add_argument('--spin-time', type=float, default=1.5,
                      help='endpoint discovery wait after the topic is found [s] (default 1.5)')
    info.set_defaults(func=cmd_info)


def _hidden(name: str) -> bool:
    return any(part.startswith('_') for part in name.split('/') if part)


def cmd_list(args) -> int:
    from orbit_gnc.ros.introspection import spin_until_stable, tool_node

    with tool_node() as node:
        found = spin_until_stable(node, lambda: {(n, tuple(t)) for n, t in node.get_topic_names_and_types()},
                                  args.spin_time)
        for name, types in sorted(found):
            if _hidden(name) and not args.include_hidden_topics:
                continue
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _qos_for(node, topic: str):
    """Reliable if every publisher is reliable, else best effort (ros2 echo's adaptive QoS)."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    pubs = node.get_publishers_info_by_topic(topic)
    reliable = pubs and all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in pubs)
    return QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT)


def _resolve_type(node, topic: str, given: str | None, timeout_s: float) -> str | None:
    from orbit_gnc.ros.introspection import topic_types, wait_for

    if given:
        return given
    types = wait_for(node, lambda: topic_types(node, topic), timeout_s)
    if not types:
        print(f'topic {topic} not found within {timeout_s:g} s (ROS_DOMAIN_ID may differ)', file=sys.stderr)
        return None
    return types[0]


def cmd_echo(args) -> int:
    import rclpy

    from orbit_gnc.ros.introspection import get_field, message_class, to_data, to_yaml, tool_node, wait_for

    with tool_node() as node:
        type_name = _resolve_type(node, args.topic_name, args.message_type, args.timeout)
        if type_name is None:
            return 1
        cls = message_class(type_name)
        wait_for(node, lambda: node.count_publishers(args.topic_name), args.timeout)
        limit = 1 if args.once else args.times
        seen = []

        def on_msg(msg):
            if limit is not None and len(seen) >= limit:
                return
            seen.append(1)
            sys.stdout.write(to_yaml(to_data(get_field(msg, args.field))) + '---\n')
            sys.stdout.flush()

        try:
            get_field(cls(), args.field)
        except ValueError as exc:
            print(exc, file=sys.stderr)
            return 2
        node.create_subscription(cls, args.topic_name, on_msg, _qos_for(node, args.topic_name))
        try:
            while rclpy.ok() and (limit is None or len(seen) < limit):
                rclpy.spin_once(node, timeout_sec=0.1)
        except KeyboardInterrupt:
            pass
    return 0


def cmd_hz(args) -> int:
    import rclpy

    from orbit_gnc.ros.introspection import message_class, tool_node

    with tool_node() as node:
        type_name = _resolve_type(node, args.topic_name, None, args.timeout)
        if type_name is None:
            return 1
        stamps = []
        # Decoded, not raw=True as ros2 topic hz does: measured here, rclpy 7.1.6
        # raw subscriptions delivered some topics twice and others not at all.
        node.create_subscription(message_class(type_name), args.topic_name,
                                 lambda _m: stamps.append(time.monotonic()),
                                 _qos_for(node, args.topic_name))
        start = time.monotonic()
        next_print = start + 1.0
        try:
            while rclpy.ok() and (args.duration is None or time.monotonic() - start < args.duration):
                rclpy.spin_once(node, timeout_sec=0.05)
                if time.monotonic() >= next_print:
                    next_print += 1.0
                    _print_rate(stamps[-args.window:])
        except KeyboardInterrupt:
            pass
    return 0


def _print_rate(stamps) -> None:
    import numpy as np

    if len(stamps) < 2:
        print('no new messages')
        return
    d = np.diff(stamps)
    print(f'average rate: {1.0 / d.mean():.3f}\n\tmin: {d.min():.3f}s max: {d.max():.3f}s '
          f'std dev: {d.std():.5f}s window: {len(stamps)}', flush=True)


def cmd_info(args) -> int:
    from orbit_gnc.ros.introspection import tool_node, topic_types, wait_for

    with tool_node() as node:
        types = wait_for(node, lambda: topic_types(node, args.topic_name), args.timeout)
        if not types:
            print(f"Unknown topic '{args.topic_name}'", file=sys.stderr)
            return 1
        # Endpoints (and their node names) are discovered one by one after
        # the topic itself: give discovery a moment, as ros2cli's spin time does.
        from orbit_gnc.ros.introspection import spin_for
        spin_for(node, args.spin_time)
        pubs = node.get_publishers_info_by_topic(args.topic_name)
        subs = node.get_subscriptions_info_by_topic(args.topic_name)
        print(f"Type: {', '.join(types)}")
        for label, infos in (('Publisher', pubs), ('Subscription', subs)):
            print(f'{label} count: {len(infos)}')
            if args.verbose:
                print()
                for info in infos:
                    _print_endpoint(info)
    return 0


def _print_endpoint(info) -> None:
    q = info.qos_profile
    print(f'Node name: {info.node_name}\nNode namespace: {info.node_namespace}\n'
          f'Topic type: {info.topic_type}\nEndpoint type: {info.endpoint_type.name}\n'
          f"GID: {'.'.join(f'{b:02x}' for b in info.endpoint_gid)}\nQoS profile:\n"
          f'  Reliability: {q.reliability.name}\n  History (Depth): {q.history.name} ({q.depth})\n'
          f'  Durability: {q.durability.name}\n')
