"""``orbit-gnc param list|get|set``: the ros2 param commands of the same names.

They talk to the standard parameter services every rclpy node offers
(``<node>/list_parameters``, ``get_parameters``, ``set_parameters``,
``describe_parameters``), so they work on any ROS 2 node.
"""
from __future__ import annotations

import sys


def register(subparsers) -> None:
    p = subparsers.add_parser('param', help='inspect and set node parameters: list, get, set',
                              description='Inspect and set parameters of a running node (like ros2 param).')
    sub = p.add_subparsers(dest='param_command', metavar='VERB')
    p.set_defaults(func=lambda a: (p.print_help(), 0)[1])

    ls = sub.add_parser('list', help="list a node's parameters",
                        description='Output the parameter names of a node (of all nodes if none given).')
    ls.add_argument('node_name', nargs='?')
    ls.add_argument('--param-type', action='store_true', help='also print each type')
    ls.add_argument('--timeout', type=float, default=5.0, help='service wait [s]')
    ls.set_defaults(func=cmd_list)

    get = sub.add_parser('get', help='get a parameter value', description='Get a parameter value.')
    get.add_argument('node_name')
    get.add_argument('parameter_name')
    get.add_argument('--hide-type', action='store_true', help='print only the value')
    get.add_argument('--timeout', type=float, default=5.0, help='service wait [s]')
    get.set_defaults(func=cmd_get)

    st = sub.add_parser('set', help='set a parameter value',
                        description='Set a parameter; the value is parsed as YAML (10.0, 3, true, [1.0, 2.0], text).')
    st.add_argument('node_name')
    st.add_argument('parameter_name')
    st.add_argument('value')
    st.add_argument('--timeout', type=float, default=5.0, help='service wait [s]')
    st.set_defaults(func=cmd_set)


def _list_names(node, target: str, timeout_s: float) -> list[str]:
    from rcl_interfaces.srv import ListParameters

    from orbit_gnc.ros.introspection import call_service

    res = call_service(node, ListParameters, f'{target}/list_parameters', ListParameters.Request(), timeout_s)
    return sorted(res.result.names)


def _get(node, target: str, names, timeout_s: float):
    from rcl_interfaces.srv import GetParameters

    from orbit_gnc.ros.introspection import call_service

    return call_service(node, GetParameters, f'{target}/get_parameters',
                        GetParameters.Request(names=list(names)), timeout_s).values


def cmd_list(args) -> int:
    from orbit_gnc.ros.introspection import PARAM_TYPE_NAMES, normalize_node_name, spin_for, tool_node

    with tool_node() as node:
        if args.node_name:
            targets = [normalize_node_name(args.node_name)]
        else:
            spin_for(node, 1.5)
            me = node.get_fully_qualified_name()
            targets = sorted(n for n in node.get_fully_qualified_node_names()
                             if n != me and not n.rsplit('/', 1)[-1].startswith('_'))
        try:
            for target in targets:
                names = _list_names(node, target, args.timeout)
                types = [v.type for v in _get(node, target, names, args.timeout)] if args.param_type else []
                print(f'{target}:')
                for i, name in enumerate(names):
                    extra = f' (type: {PARAM_TYPE_NAMES.get(types[i], "?").lower()})' if types else ''
                    print(f'  {name}{extra}')
        except TimeoutError as exc:
            print(exc, file=sys.stderr)
            return 1
    return 0


def cmd_get(args) -> int:
    from orbit_gnc.ros.introspection import PARAM_TYPE_NAMES, normalize_node_name, \
        parameter_value_to_python, tool_node

    with tool_node() as node:
        try:
            values = _get(node, normalize_node_name(args.node_name), [args.parameter_name], args.timeout)
        except TimeoutError as exc:
            print(exc, file=sys.stderr)
            return 1
    if not values or values[0].type == 0:
        print('Parameter not set.')
        return 1
    value = parameter_value_to_python(values[0])
    text = str(value).lower() if isinstance(value, bool) else str(value)
    print(text if args.hide_type else f'{PARAM_TYPE_NAMES[values[0].type]} value is: {text}')
    return 0


def cmd_set(args) -> int:
    import yaml
    from rcl_interfaces.msg import Parameter
    from rcl_interfaces.srv import SetParameters

    from orbit_gnc.ros.introspection import call_service, normalize_node_name, \
        python_to_parameter_value, tool_node

    try:
        pv = python_to_parameter_value(yaml.safe_load(args.value))
    except (ValueError, yaml.YAMLError) as exc:
        print(f'Setting parameter failed: {exc}', file=sys.stderr)
        return 2
    with tool_node() as node:
        try:
            res = call_service(node, SetParameters, f'{normalize_node_name(args.node_name)}/set_parameters',
                               SetParameters.Request(parameters=[Parameter(name=args.parameter_name, value=pv)]),
                               args.timeout)
        except TimeoutError as exc:
            print(exc, file=sys.stderr)
            return 1
    r = res.results[0]
    if r.successful:
        print('Set parameter successful')
        return 0
    print(f'Setting parameter failed: {r.reason}' if r.reason else 'Setting parameter failed')
    return 1
