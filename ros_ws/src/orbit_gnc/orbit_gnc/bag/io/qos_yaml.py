"""Offered-QoS profiles in rosbag2's (metadata version 9) YAML form.

rosbag2 stores, per topic, the list of QoS profiles offered by the live
publishers: in each MCAP channel as a YAML *string*
(``offered_qos_profiles``) and in metadata.yaml as the same list. Policy
values are the lower-case rmw names (``keep_last``, ``reliable`` ...);
durations are ``{sec, nsec}`` with rmw's "infinite" = 2**63-1 ns.

This module has no rclpy dependency: profiles are plain dicts, and
:func:`profile_to_dict` duck-types an ``rclpy.qos.QoSProfile``.
"""
from __future__ import annotations

from typing import Any

import yaml

from orbit_gnc.bag.io.yaml_dump import dump_yaml

# Integer codes are those of rmw (and rclpy's enums); index = code.
HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')
RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
LIVELINESS = ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic', 'unknown',
              'best_available')

INFINITE_NS = 2**63 - 1


def _name(table: tuple[str, ...], value: Any) -> str:
    code = int(value)
    return table[code] if 0 <= code < len(table) else 'unknown'


def _duration(value: Any) -> dict[str, int]:
    """``{sec, nsec}`` of an rclpy Duration (or an int of nanoseconds)."""
    ns = int(getattr(value, 'nanoseconds', value))
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def profile_to_dict(profile: Any) -> dict[str, Any]:
    """Convert an rclpy ``QoSProfile`` to rosbag2's v9 dict (key order as rosbag2)."""
    return {
        'history': _name(HISTORY, profile.history),
        'depth': int(profile.depth),
        'reliability': _name(RELIABILITY, profile.reliability),
        'durability': _name(DURABILITY, profile.durability),
        'deadline': _duration(profile.deadline),
        'lifespan': _duration(profile.lifespan),
        'liveliness': _name(LIVELINESS, profile.liveliness),
        'liveliness_lease_duration': _duration(profile.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def dump_profiles(profiles: list[dict[str, Any]]) -> str:
    """Serialise profiles to the YAML string of the MCAP channel metadata."""
    if not profiles:
        return ''
    return dump_yaml(profiles).strip()


def parse_profiles(text: str | list | None) -> list[dict[str, Any]]:
    """Parse the channel string (or metadata.yaml list) back to profile dicts."""
    if not text:
        return []
    items = yaml.safe_load(text) if isinstance(text, str) else text
    return list(items or [])


def code_of(table: tuple[str, ...], value: str | int) -> int:
    """Return the rmw integer code of a policy name (ints pass through)."""
    if isinstance(value, int):
        return value
    try:
        return table.index(str(value).lower())
    except ValueError:
        return table.index('unknown') if 'unknown' in table else 0
