"""``orbit-gnc node list``: the ros2 node command of the same name."""
from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser('node', help='inspect nodes: list',
                              description='Inspect the nodes of the graph on ROS_DOMAIN_ID (like ros2 node).')
    sub = p.add_subparsers(dest='node_command', metavar='VERB')
    p.set_defaults(func=lambda a: (p.print_help(), 0)[1])
    ls = sub.add_parser('list', help='list nodes', description='Output a list of available nodes.')
    ls.add_argument('-a', '--all', action='store_true', help='also show hidden nodes')
    ls.add_argument('-c', '--count-nodes', action='store_true', help='only print the number of nodes')
    ls.add_argument('--spin-time', type=float, default=5.0,
                    help='longest discovery wait [s] (default 5; ends earlier once the list is stable)')
    ls.set_defaults(func=cmd_list)


def cmd_list(args) -> int:
    from orbit_gnc.ros.introspection import tool_node

    from orbit_gnc.ros.introspection import spin_until_stable

    with tool_node() as node:
        me = node.get_fully_qualified_name()
        names = sorted(spin_until_stable(node, lambda: {
            n for n in node.get_fully_qualified_node_names()
            if n != me and (args.all or not n.rsplit('/', 1)[-1].startswith('_'))}, args.spin_time))
    if args.count_nodes:
        print(len(names))
    else:
        for n in names:
            print(n)
    return 0
