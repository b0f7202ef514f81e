"""Helpers for nodes that handle topics of any type as raw CDR (recorder, Foxglove bridge, player)."""
from __future__ import annotations

import importlib
import struct

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


def message_class(type_name: str):
    """The Python class of ``pkg/msg/Type`` (rclpy needs it even for a raw subscription)."""
    pkg, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def stamp_ns(data: bytes) -> int:
    """The first Time after the CDR encapsulation (a header stamp, or a Clock's time) [ns]."""
    e = '<' if bytes(data[:2]) == b'\x00\x01' else '>'
    sec, nanosec = struct.unpack_from(e + 'iI', data, 4)
    return sec * 1_000_000_000 + nanosec


def read_only_descriptor(description: str, ptype: int, *, int_range=None,
                         float_range=None) -> ParameterDescriptor:
    """A read-only parameter descriptor with an optional integer or float range."""
    desc = ParameterDescriptor(description=description, type=ptype, read_only=True)
    if int_range:
        desc.integer_range = [IntegerRange(from_value=int_range[0], to_value=int_range[1], step=1)]
    if float_range:
        desc.floating_point_range = [FloatingPointRange(from_value=float_range[0],
                                                        to_value=float_range[1], step=0.0)]
    return desc
