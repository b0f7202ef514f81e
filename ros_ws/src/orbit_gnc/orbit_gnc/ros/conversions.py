"""Conversions between numpy arrays / integer nanoseconds and standard ROS messages.

(The nodes' hot path reads and writes CDR bytes directly: ``orbit_gnc.ros.wire``.)

Stamps are carried as integer nanoseconds inside the nodes so that lockstep
matching (plant state stamped t_k <-> command stamped t_k) is exact; float
seconds are only derived for the core, which works in seconds.
"""
from __future__ import annotations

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


def set_vector3(vec, values) -> None:
    """Write three floats into a geometry_msgs/Vector3 or Point (x, y, z)."""
    vec.x, vec.y, vec.z = float(values[0]), float(values[1]), float(values[2])


def fill_odometry_pv(msg, position_m, velocity_m_s, t_ns: int) -> None:
    """Fill a nav_msgs/Odometry with a translational state (pose.position, twist.linear)."""
    ns_to_stamp(t_ns, msg.header.stamp)
    set_vector3(msg.pose.pose.position, position_m)
    set_vector3(msg.twist.twist.linear, velocity_m_s)


def fill_odometry_attitude(msg, q_xyzw, omega_body_rad_s, t_ns: int) -> None:
    """Fill a nav_msgs/Odometry with an attitude (orientation x,y,z,w; twist.angular)."""
    ns_to_stamp(t_ns, msg.header.stamp)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = (float(q) for q in q_xyzw)
    set_vector3(msg.twist.twist.angular, omega_body_rad_s)
