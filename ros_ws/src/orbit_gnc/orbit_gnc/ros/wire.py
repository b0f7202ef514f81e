"""Hot-path codec: nav_msgs/Odometry and geometry_msgs/WrenchStamped as CDR bytes.

Why: a lockstep step crosses DDS twice, and rclpy turns every message into a
tree of Python objects. Measured here, ``deserialize_message`` of an Odometry
costs ~39 us, and a ping-pong of Odometry/WrenchStamped between two processes
runs at ~3,000 round trips/s with typed subscriptions against ~5,200 with
raw (serialized) ones (``bench/bench_wire.py``). So the nodes subscribe with
``raw=True`` and publish bytes, and this module reads and writes the few
fields they use with ``struct`` at offsets fixed by the CDR rules.

Nothing changes on the wire: the bytes are the standard types' XCDR1
serialisation (encapsulation header, then 4-byte aligned strings and 8-byte
aligned doubles, alignment counted from the end of the header), the same as
rclpy and Fast DDS produce, so ``ros2 topic echo``, rosbag2 and typed
subscribers read them. ``test/test_wire.py`` holds both directions to rclpy's
own ``serialize_message`` / ``deserialize_message``.

A message that cannot be parsed raises :class:`WireError`; :func:`subscribe`
turns that into a counted, logged rejection instead of a crashed node.
"""
from __future__ import annotations

import struct
from typing import Callable, NamedTuple

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry

from orbit_gnc.ros.throttle import ThrottledLog

# Encapsulation identifiers (RTPS 2.3, 10.5): plain CDR, big / little endian.
_CDR_BE, _CDR_LE = b'\x00\x00', b'\x00\x01'
_HEADER = 4       # bytes of the encapsulation header; alignment counts from here
_POSE_TO_TWIST = 7 * 8 + 36 * 8   # Pose (7 doubles) + covariance (36 doubles) [bytes]
_ODOMETRY_BODY = _POSE_TO_TWIST + 6 * 8 + 36 * 8  # ... + Twist (6) + covariance (36) [bytes]


class WireError(ValueError):
    """A message whose bytes are not a valid CDR serialisation of its type."""


class OdometrySample(NamedTuple):
    """The fields of a nav_msgs/Odometry the graph uses (covariances are not read)."""
    stamp_ns: int
    frame_id: str
    child_frame_id: str
    position: tuple          # pose.pose.position x, y, z
    orientation_xyzw: tuple  # pose.pose.orientation x, y, z, w
    linear: tuple            # twist.twist.linear x, y, z
    angular: tuple           # twist.twist.angular x, y, z

    def pv(self) -> np.ndarray:
        """(6,) [position, linear velocity], e.g. [m, m/s] for a translational state."""
        return np.array(self.position + self.linear)

    def attitude(self) -> tuple[np.ndarray, np.ndarray]:
        """(q_xyzw (4,), omega_body_rad_s (3,))."""
        return np.array(self.orientation_xyzw), np.array(self.angular)


class WrenchSample(NamedTuple):
    """A geometry_msgs/WrenchStamped: stamp, frame, force [N] and torque [N m]."""
    stamp_ns: int
    frame_id: str
    force: tuple
    torque: tuple


def _align(offset: int, n: int) -> int:
    """Round a buffer offset up to a multiple of ``n`` counted from the end of the header."""
    return _HEADER + (offset - _HEADER + n - 1) // n * n


def _endian(buf: bytes) -> str:
    if len(buf) < _HEADER + 12:
        raise WireError(f'message of {len(buf)} bytes is too short for a stamped message')
    kind = bytes(buf[:2])
    if kind == _CDR_LE:
        return '<'
    if kind == _CDR_BE:
        return '>'
    raise WireError(f'encapsulation {kind.hex()} is not supported: expected plain CDR (0000 or 0001)')


def _string(buf: bytes, offset: int, e: str) -> tuple[str, int]:
    """A CDR string at ``offset`` (aligned to 4): (text, offset after it)."""
    offset = _align(offset, 4)
    if offset + 4 > len(buf):
        raise WireError('message truncated inside a string length')
    (n,) = struct.unpack_from(e + 'I', buf, offset)
    end = offset + 4 + n
    if n < 1 or end > len(buf) or buf[end - 1] != 0:
        raise WireError(f'string length {n} at byte {offset} is invalid for a {len(buf)}-byte message')
    try:
        return bytes(buf[offset + 4:end - 1]).decode('utf-8'), end
    except UnicodeDecodeError as exc:
        raise WireError(f'string at byte {offset} is not UTF-8: {exc}') from None


def _stamp_ns(buf: bytes, e: str) -> int:
    sec, nanosec = struct.unpack_from(e + 'iI', buf, _HEADER)
    if nanosec >= 1_000_000_000:
        raise WireError(f'stamp nanosec={nanosec} is invalid: must be < 1e9')
    return sec * 1_000_000_000 + nanosec


def _doubles(buf: bytes, offset: int, count: int, e: str) -> tuple:
    if offset + 8 * count > len(buf):
        raise WireError(f'message truncated: {len(buf)} bytes, needs {offset + 8 * count}')
    return struct.unpack_from(f'{e}{count}d', buf, offset)


def decode_odometry(buf: bytes) -> OdometrySample:
    """Parse a serialized nav_msgs/Odometry (see module docstring)."""
    e = _endian(buf)
    stamp_ns = _stamp_ns(buf, e)
    frame_id, off = _string(buf, _HEADER + 8, e)
    child, off = _string(buf, off, e)
    pose = _align(off, 8)
    p = _doubles(buf, pose, 7, e)
    twist = _doubles(buf, pose + _POSE_TO_TWIST, 6, e)
    if len(buf) < pose + _ODOMETRY_BODY:  # the covariances must be there too
        raise WireError(f'message truncated: {len(buf)} bytes is too short for an Odometry')
    return OdometrySample(stamp_ns, frame_id, child, p[:3], p[3:], twist[:3], twist[3:])


def decode_wrench(buf: bytes) -> WrenchSample:
    """Parse a serialized geometry_msgs/WrenchStamped."""
    e = _endian(buf)
    stamp_ns = _stamp_ns(buf, e)
    frame_id, off = _string(buf, _HEADER + 8, e)
    w = _doubles(buf, _align(off, 8), 6, e)
    return WrenchSample(stamp_ns, frame_id, w[:3], w[3:])


def _template(msg) -> tuple[bytearray, int]:
    """rclpy's serialisation of ``msg`` (the reference layout) and its first double's offset.

    The alignment padding after each string is zeroed: rclpy's serialiser leaves it as it
    found the memory, so two processes would otherwise publish (and record) different bytes
    for the same message, and a lockstep bag would not be the same from run to run.
    """
    from rclpy.serialization import serialize_message

    buf = bytearray(serialize_message(msg))
    if bytes(buf[:2]) != _CDR_LE:
        raise WireError(f'rclpy serialised with encapsulation {bytes(buf[:2]).hex()}, expected 0001')
    off = _HEADER + 8
    n_strings = 2 if isinstance(msg, Odometry) else 1
    for i in range(n_strings):
        _, end = _string(buf, off, '<')
        off = _align(end, 4 if i + 1 < n_strings else 8)   # the next string's length, or a double
        buf[end:off] = bytes(off - end)
    return buf, off


def _split_ns(t_ns: int) -> tuple[int, int]:
    return divmod(int(t_ns), 1_000_000_000)


class OdometryEncoder:
    """Serialized nav_msgs/Odometry with fixed frame ids; covariances stay zero.

    Examples
    --------
    >>> enc = OdometryEncoder('hill', 'chaser')
    >>> s = decode_odometry(enc.pv(60_000_000_000, (1.0, 2.0, 3.0), (0.1, 0.2, 0.3)))
    >>> s.stamp_ns, s.frame_id, s.position
    (60000000000, 'hill', (1.0, 2.0, 3.0))
    """

    def __init__(self, frame_id: str, child_frame_id: str):
        msg = Odometry()
        msg.header.frame_id, msg.child_frame_id = frame_id, child_frame_id
        msg.pose.pose.orientation.w = 1.0
        self._buf, self._pose = _template(msg)
        self._twist = self._pose + _POSE_TO_TWIST

    def pv(self, t_ns: int, position, velocity) -> bytes:
        """Stamp ``t_ns`` [ns]; pose.position and twist.linear (e.g. [m], [m/s])."""
        struct.pack_into('<iI', self._buf, _HEADER, *_split_ns(t_ns))
        struct.pack_into('<3d', self._buf, self._pose, *position[:3])
        struct.pack_into('<3d', self._buf, self._twist, *velocity[:3])
        return bytes(self._buf)

    def attitude(self, t_ns: int, q_xyzw, omega_body_rad_s) -> bytes:
        """Stamp ``t_ns`` [ns]; pose.orientation (x, y, z, w) and twist.angular [rad/s]."""
        struct.pack_into('<iI', self._buf, _HEADER, *_split_ns(t_ns))
        struct.pack_into('<4d', self._buf, self._pose + 24, *q_xyzw[:4])
        struct.pack_into('<3d', self._buf, self._twist + 24, *omega_body_rad_s[:3])
        return bytes(self._buf)


class WrenchEncoder:
    """Serialized geometry_msgs/WrenchStamped with a fixed frame id.

    ``encode(t_ns, force_N, torque_N_m)``; a part left out is zero.
    """

    def __init__(self, frame_id: str):
        msg = WrenchStamped()
        msg.header.frame_id = frame_id
        self._buf, self._wrench = _template(msg)
        self.last = bytes(self._buf)

    def encode(self, t_ns: int, force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0)) -> bytes:
        struct.pack_into('<iI', self._buf, _HEADER, *_split_ns(t_ns))
        struct.pack_into('<3d3d', self._buf, self._wrench, *force[:3], *torque[:3])
        self.last = bytes(self._buf)
        return self.last


def clock_bytes(t_ns: int) -> bytes:
    """Serialized rosgraph_msgs/Clock (one builtin_interfaces/Time) at ``t_ns`` [ns]."""
    return _CDR_LE + b'\x00\x00' + struct.pack('<iI', *_split_ns(t_ns))


DECODERS = {Odometry: decode_odometry, WrenchStamped: decode_wrench}


def subscribe(node, msg_type, topic: str, callback: Callable, qos,
              on_malformed: Callable[[WireError], None] | None = None):
    """A raw subscription that hands ``callback`` the decoded sample (see module docstring).

    A malformed message goes to ``on_malformed`` (default: a throttled warning),
    never up the executor.
    """
    decode = DECODERS[msg_type]
    log = ThrottledLog(node.get_logger(), 5.0)   # a flood of bad messages arrives per message

    def report(exc: WireError) -> None:
        log.warn(f'{topic}: malformed {msg_type.__name__} dropped: {exc}')

    on_bad = on_malformed or report

    def on_raw(buf: bytes) -> None:
        try:
            sample = decode(buf)
        except (WireError, struct.error) as exc:
            on_bad(exc if isinstance(exc, WireError) else WireError(str(exc)))
            return
        callback(sample)

    return node.create_subscription(msg_type, topic, on_raw, qos, raw=True)
