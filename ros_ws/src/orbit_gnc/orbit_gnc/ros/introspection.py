"""Helpers of the inspection tools (orbit-gnc topic/node/param), ros2cli look-alikes.

Only public rclpy graph and service APIs are used, so what the tools show is
what the real ros2cli would show on a full ROS install.
"""
from __future__ import annotations

import array
import importlib
import os
import time
from contextlib import contextmanager

import numpy as np
import yaml


@contextmanager
def tool_node(spin_s: float = 0.0):
    """An rclpy context plus one hidden node (leading '_': ros2cli hides such names)."""
    from orbit_gnc.graph.domain import apply_discovery_defaults

    apply_discovery_defaults()
    import rclpy

    rclpy.init(args=[])
    node = rclpy.create_node(f'_orbit_gnc_cli_{os.getpid()}', start_parameter_services=False)
    try:
        if spin_s > 0:
            spin_for(node, spin_s)
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def spin_for(node, seconds: float) -> None:
    import rclpy

    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=min(0.05, max(0.0, end - time.monotonic())))


def spin_until_stable(node, snapshot, max_s: float, settle_s: float = 2.0, min_s: float = 2.5):
    """Spin until ``snapshot()`` is non-empty and unchanged for ``settle_s`` (or ``max_s``).

    Without ros2cli's daemon every call discovers the graph afresh; a fixed
    short wait returned partial lists: measured here, a busy node's name can
    take 1.6 s to show up while its topics are already listed.
    """
    start = time.monotonic()
    last, since = snapshot(), start
    while time.monotonic() - start < max_s:
        spin_for(node, 0.1)
        now_value, now = snapshot(), time.monotonic()
        if now_value != last:
            last, since = now_value, now
        elif last and now - since >= settle_s and now - start >= min_s:
            break
    return last


def wait_for(node, predicate, timeout_s: float):
    """Spin until ``predicate()`` is truthy (returned) or the timeout passes (None)."""
    import rclpy

    end = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value or time.monotonic() >= end:
            return value or None
        rclpy.spin_once(node, timeout_sec=0.05)


def message_class(type_name: str):
    """``pkg/msg/Type`` (or ``pkg/Type``) -> the Python message class."""
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3:
        raise ValueError(f'message type {type_name!r} is invalid: expected pkg/msg/Type')
    return getattr(importlib.import_module(f'{parts[0]}.{parts[1]}'), parts[2])


def topic_types(node, topic: str) -> list[str]:
    return next((t for n, t in node.get_topic_names_and_types() if n == topic), [])


def to_data(value):
    """A message (or field) as plain YAML-able data, fields in definition order."""
    if hasattr(value, 'get_fields_and_field_types'):
        return {f: to_data(getattr(value, f)) for f in value.get_fields_and_field_types()}
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        return [to_data(v) for v in value]
    if isinstance(value, bytes):
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, np.generic):
        return value.item()
    return value


def get_field(msg, path: str | None):
    """``a.b.c`` of a message (ros2 topic echo --field)."""
    if not path:
        return msg
    for part in path.split('.'):
        if not hasattr(msg, part):
            raise ValueError(f"--field {path!r} is invalid: no field {part!r}")
        msg = getattr(msg, part)
    return msg


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(dict, lambda d, data: d.represent_mapping(
    'tag:yaml.org,2002:map', data.items()))


def to_yaml(data) -> str:
    """Block-style YAML, keys in message order (as ros2 topic echo prints)."""
    if not isinstance(data, (dict, list)):
        return yaml.dump(data, Dumper=_Dumper, default_flow_style=False).replace('\n...\n', '\n')
    return yaml.dump(data, Dumper=_Dumper, default_flow_style=False, sort_keys=False)


# -- parameters ------------------------------------------------------------
_PARAM_FIELDS = {1: 'bool_value', 2: 'integer_value', 3: 'double_value', 4: 'string_value',
                 5: 'byte_array_value', 6: 'bool_array_value', 7: 'integer_array_value',
                 8: 'double_array_value', 9: 'string_array_value'}
PARAM_TYPE_NAMES = {0: 'Not set', 1: 'Boolean', 2: 'Integer', 3: 'Double', 4: 'String',
                    5: 'Byte array', 6: 'Boolean array', 7: 'Integer array', 8: 'Double array',
                    9: 'String array'}


def parameter_value_to_python(pv):
    f = _PARAM_FIELDS.get(pv.type)
    return None if f is None else to_data(getattr(pv, f))


def python_to_parameter_value(value):
    """A python value (from YAML parsing of the command line) -> rcl_interfaces ParameterValue."""
    from rcl_interfaces.msg import ParameterValue

    pv = ParameterValue()
    if isinstance(value, bool):
        pv.type, pv.bool_value = 1, value
    elif isinstance(value, int):
        pv.type, pv.integer_value = 2, value
    elif isinstance(value, float):
        pv.type, pv.double_value = 3, value
    elif isinstance(value, str):
        pv.type, pv.string_value = 4, value
    elif isinstance(value, list) and value and all(isinstance(v, bool) for v in value):
        pv.type, pv.bool_array_value = 6, value
    elif isinstance(value, list) and value and all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        pv.type, pv.integer_array_value = 7, value
    elif isinstance(value, list) and value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        pv.type, pv.double_array_value = 8, [float(v) for v in value]
    elif isinstance(value, list) and all(isinstance(v, str) for v in value):
        pv.type, pv.string_array_value = 9, value
    else:
        raise ValueError(f'value {value!r} is invalid: not a ROS parameter type')
    return pv


def call_service(node, srv_type, name: str, request, timeout_s: float):
    """Call a service and wait for the answer; raises TimeoutError with a one-line reason."""
    import rclpy

    client = node.create_client(srv_type, name)
    try:
        if not client.wait_for_service(timeout_sec=timeout_s):
            raise TimeoutError(f'service {name} not available within {timeout_s:g} s')
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=timeout_s)
        if not future.done():
            raise TimeoutError(f'service {name} did not answer within {timeout_s:g} s')
        return future.result()
    finally:
        node.destroy_client(client)


def normalize_node_name(name: str) -> str:
    return name if name.startswith('/') else '/' + name
