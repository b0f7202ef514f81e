"""Conversions between numpy arrays / float seconds and standard ROS messages.

Stamps are carried as integer nanoseconds inside the nodes so that lockstep
matching (plant state stamped t_k <-> command stamped t_k) is exact; float
seconds are only derived for the core, which works in seconds.
"""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time

NS_PER_S = 1_000_000_000


def seconds_to_ns(t_s: float) -> int:
    """Round float seconds to integer nanoseconds (the stamp resolution)."""
    return int(round(t_s * NS_PER_S))


def ns_to_stamp(t_ns: int, stamp: Time | None = None) -> Time:
    """Fill (or create) a builtin_interfaces/Time from integer nanoseconds."""
    stamp = Time() if stamp is None else stamp
    stamp.sec, stamp.nanosec = divmod(int(t_ns), NS_PER_S)
    return stamp


def stamp_to_ns(stamp: Time) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_to_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def set_vector3(vec, values) -> None:
    """Write three floats into a geometry_msgs/Vector3 or Point (x, y, z)."""
    vec.x, vec.y, vec.z = float(values[0]), float(values[1]), float(values[2])


def vector3_to_array(vec) -> np.ndarray:
    return np.array((vec.x, vec.y, vec.z))


def fill_odometry_pv(msg, position_m, velocity_m_s, t_ns: int) -> None:
    """Fill a nav_msgs/Odometry with a translational state (pose.position, twist.linear)."""
    ns_to_stamp(t_ns, msg.header.stamp)
    set_vector3(msg.pose.pose.position, position_m)
    set_vector3(msg.twist.twist.linear, velocity_m_s)


def odometry_pv(msg) -> np.ndarray:
    """(6,) [position m, velocity m/s] from a nav_msgs/Odometry."""
    p = msg.pose.pose.position
    v = msg.twist.twist.linear
    return np.array((p.x, p.y, p.z, v.x, v.y, v.z))


def fill_odometry_attitude(msg, q_xyzw, omega_body_rad_s, t_ns: int) -> None:
    """Fill a nav_msgs/Odometry with an attitude (orientation x,y,z,w; twist.angular)."""
    ns_to_stamp(t_ns, msg.header.stamp)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = (float(q) for q in q_xyzw)
    set_vector3(msg.twist.twist.angular, omega_body_rad_s)


def odometry_attitude(msg) -> tuple[np.ndarray, np.ndarray]:
    """(q_xyzw (4,), omega_body_rad_s (3,)) from a nav_msgs/Odometry."""
    o = msg.pose.pose.orientation
    return (np.array((o.x, o.y, o.z, o.w)), vector3_to_array(msg.twist.twist.angular))


def all_finite(values) -> bool:
    return all(math.isfinite(v) for v in values)
