"""The hot-path CDR codec against rclpy's own (de)serialisation and rosbags' (big endian)."""
import math
import random

import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message

from orbit_gnc.ros import wire

# Frame ids of every length mod 8 move the doubles to every alignment case.
FRAMES = [('', ''), ('hill', 'chaser'), ('a', 'bb'), ('abc', 'x' * 5), ('lvlh', 'body'), ('e' * 7, 'f' * 6),
          ('eci', 'reference'), ('ü', 'ß')]


def _values(rng, n):
    return tuple(rng.uniform(-1e7, 1e7) for _ in range(n))


@pytest.mark.parametrize('frame,child', FRAMES)
def test_encoded_odometry_reads_back_with_rclpy(frame, child):
    rng = random.Random(len(frame) * 31 + len(child))
    enc = wire.OdometryEncoder(frame, child)
    t_ns = rng.randrange(0, 2**31) * 10**9 + rng.randrange(0, 10**9)
    p, v = _values(rng, 3), _values(rng, 3)
    m = deserialize_message(enc.pv(t_ns, p, v), Odometry)
    assert (m.header.frame_id, m.child_frame_id) == (frame, child)
    assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == t_ns
    pos, lin = m.pose.pose.position, m.twist.twist.linear
    assert (pos.x, pos.y, pos.z) == p and (lin.x, lin.y, lin.z) == v
    assert list(m.pose.covariance) == [0.0] * 36 and list(m.twist.covariance) == [0.0] * 36
    q, w = (0.1, -0.2, 0.3, math.sqrt(1 - 0.14)), _values(rng, 3)
    m = deserialize_message(enc.attitude(t_ns, q, w), Odometry)
    o, ang = m.pose.pose.orientation, m.twist.twist.angular
    assert (o.x, o.y, o.z, o.w) == q and (ang.x, ang.y, ang.z) == w


@pytest.mark.parametrize('frame,child', FRAMES)
def test_decoded_odometry_equals_what_rclpy_serialised(frame, child):
    rng = random.Random(7 + len(frame))
    m = Odometry()
    m.header.frame_id, m.child_frame_id = frame, child
    m.header.stamp.sec, m.header.stamp.nanosec = 1234, 987654321
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = _values(rng, 3)
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = _values(rng, 4)
    m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z = _values(rng, 3)
    m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z = _values(rng, 3)
    m.pose.covariance = [float(i) for i in range(36)]  # must not leak into the fields read
    s = wire.decode_odometry(serialize_message(m))
    assert s.stamp_ns == 1234 * 10**9 + 987654321 and (s.frame_id, s.child_frame_id) == (frame, child)
    assert s.position == (m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z)
    assert s.orientation_xyzw == (o.x, o.y, o.z, o.w)
    assert s.linear == (m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z)
    assert s.angular == (m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z)
    assert s.pv().tolist() == list(s.position + s.linear)


@pytest.mark.parametrize('frame', [f for f, _ in FRAMES])
def test_wrench_both_ways(frame):
    enc = wire.WrenchEncoder(frame)
    m = deserialize_message(enc.encode(5 * 10**9 + 7, (1.5, -2.0, 3.0), (4.0, 5.0, -6.0)), WrenchStamped)
    assert m.header.frame_id == frame and (m.header.stamp.sec, m.header.stamp.nanosec) == (5, 7)
    assert (m.wrench.force.x, m.wrench.force.y, m.wrench.force.z) == (1.5, -2.0, 3.0)
    assert (m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z) == (4.0, 5.0, -6.0)
    assert enc.last == enc.encode(5 * 10**9 + 7, (1.5, -2.0, 3.0), (4.0, 5.0, -6.0))
    s = wire.decode_wrench(serialize_message(m))
    assert s == wire.WrenchSample(5 * 10**9 + 7, frame, (1.5, -2.0, 3.0), (4.0, 5.0, -6.0))


def test_big_endian_cdr_is_read():
    from orbit_gnc.bag.io.decode import typestore

    ts = typestore()
    Wrench = ts.types['geometry_msgs/msg/WrenchStamped']
    Header, Time = ts.types['std_msgs/msg/Header'], ts.types['builtin_interfaces/msg/Time']
    Vec, Wr = ts.types['geometry_msgs/msg/Vector3'], ts.types['geometry_msgs/msg/Wrench']
    msg = Wrench(Header(Time(3, 4), 'hill'), Wr(Vec(1.0, 2.0, 3.0), Vec(-1.0, -2.0, -3.0)))
    be = bytes(ts.serialize_cdr(msg, 'geometry_msgs/msg/WrenchStamped', little_endian=False))
    assert be[:2] == b'\x00\x00'
    assert wire.decode_wrench(be) == wire.WrenchSample(3 * 10**9 + 4, 'hill', (1.0, 2.0, 3.0),
                                                       (-1.0, -2.0, -3.0))


def test_every_truncation_and_corruption_is_a_wire_error():
    odom = wire.OdometryEncoder('hill', 'chaser').pv(1, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    wrench = wire.WrenchEncoder('hill').encode(1, (1.0, 2.0, 3.0))
    for buf, decode in ((odom, wire.decode_odometry), (wrench, wire.decode_wrench)):
        for n in range(len(buf)):
            with pytest.raises(wire.WireError):
                decode(buf[:n])
        with pytest.raises(wire.WireError, match='encapsulation 0007'):
            decode(b'\x00\x07' + buf[2:])
        huge = bytearray(buf)
        huge[12:16] = (10**6).to_bytes(4, 'little')  # frame_id length beyond the message
        with pytest.raises(wire.WireError, match='string length 1000000'):
            decode(bytes(huge))
        late = bytearray(buf)
        late[8:12] = (10**9).to_bytes(4, 'little')
        with pytest.raises(wire.WireError, match='nanosec=1000000000'):
            decode(bytes(late))


def test_clock_bytes_read_back_with_rclpy():
    from rosgraph_msgs.msg import Clock

    m = deserialize_message(wire.clock_bytes(123 * 10**9 + 456), Clock)
    assert (m.clock.sec, m.clock.nanosec) == (123, 456)



def _pad_ranges(buf: bytes, n_strings: int) -> list:
    """(start, end) of the alignment bytes after each string of a stamped message."""
    off, out = 12, []
    for i in range(n_strings):
        _, end = wire._string(buf, off, '<')
        off = wire._align(end, 4 if i + 1 < n_strings else 8)
        out.append((end, off))
    return out


@pytest.mark.parametrize('frame,child', FRAMES)
def test_encoders_zero_their_padding(frame, child, monkeypatch):
    """rclpy leaves CDR padding as it found the memory; the encoders must not, or a lockstep
    bag is not the same bytes every run (found when two runs' commands differed in byte 24).
    The serialiser is made to leave 0xAA in every padding byte, as a dirty heap would."""
    import rclpy.serialization as ser

    real = ser.serialize_message

    def dirty(msg):
        buf = bytearray(real(msg))
        for a, b in _pad_ranges(buf, 2 if isinstance(msg, Odometry) else 1):
            buf[a:b] = b'\xaa' * (b - a)
        return bytes(buf)

    monkeypatch.setattr(ser, 'serialize_message', dirty)
    odom = wire.OdometryEncoder(frame, child).pv(5, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    wrench = wire.WrenchEncoder(frame).encode(5, (1.0, 2.0, 3.0))
    for buf, n in ((odom, 2), (wrench, 1)):
        assert all(set(buf[a:b]) <= {0} for a, b in _pad_ranges(buf, n)), buf.hex()
