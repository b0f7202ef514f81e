"""Bag writer, readers, recovery, analysis and bad input, without DDS.

Messages are serialised with rclpy's CDR serializer (no node, no DDS), so
these run in a few seconds and on any machine.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from orbit_gnc.bag.bag_reader import open_bag
from orbit_gnc.bag.errors import BagError
from orbit_gnc.bag.mcap_bag_writer import BagWriter
from orbit_gnc.bag.msg_definition import DELIMITER, full_definition
from orbit_gnc.bag.qos_yaml import parse_profiles
from orbit_gnc.bag.recovery import recover_bag
from orbit_gnc.bag.topic_record import TopicRecord
from orbit_gnc.bag.type_hash import type_hash

from test_bag_support import TOPICS, make_messages

QOS = [{'history': 'unknown', 'depth': 0, 'reliability': 'reliable', 'durability': 'volatile',
        'deadline': {'sec': 9223372036, 'nsec': 854775807},
        'lifespan': {'sec': 9223372036, 'nsec': 854775807}, 'liveliness': 'automatic',
        'liveliness_lease_duration': {'sec': 9223372036, 'nsec': 854775807},
        'avoid_ros_namespace_conventions': False}]


def _type(topic: str) -> str:
    mod, cls = TOPICS[topic]
    return f"{mod.split('.')[0]}/msg/{cls}"


def write_bag(folder: Path, steps: int, *, close: bool = True, **kw) -> BagWriter:
    """Write ``steps`` frames of the five contract topics with a synthetic clock."""
    from rclpy.serialization import serialize_message
    w = BagWriter(folder, scenario={'name': 'leo_lqr', 'yaml': 'extends: leo_lqr\n'}, **kw)
    idx = {t: w.add_topic(TopicRecord(t, _type(t), QOS, type_hash(_type(t)))) for t in TOPICS}
    for k in range(steps):
        for t, msg in make_messages(k, 0.01).items():
            w.write(idx[t], 1_700_000_000_000_000_000 + k * 1_000_000, serialize_message(msg))
    if close:
        w.close()
    return w


def read_all_readers(folder: Path) -> dict[str, int]:
    """Decode every message with rosbags (dir + file readers) and mcap_ros2; return counts."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    counts: dict[str, int] = {}
    with Reader(folder) as r:
        for conn, _t, raw in r.messages():
            store.deserialize_cdr(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    file_counts: dict[str, int] = {}
    ros2_counts: dict[str, int] = {}
    for path in sorted(folder.glob('*.mcap')):
        with Reader(path) as r:
            for conn, _t, raw in r.messages():
                store.deserialize_cdr(raw, conn.msgtype)
                file_counts[conn.topic] = file_counts.get(conn.topic, 0) + 1
        with path.open('rb') as f:
            for _s, ch, _m, decoded in make_reader(
                    f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
                assert decoded is not None
                ros2_counts[ch.topic] = ros2_counts.get(ch.topic, 0) + 1
    assert counts == file_counts == ros2_counts
    return counts


def test_schema_text_is_complete_and_delimited():
    text = full_definition('nav_msgs/msg/Odometry')
    names = [line[5:] for line in text.splitlines() if line.startswith('MSG: ')]
    assert names == sorted(set(names), key=names.index)   # each once
    for dep in ('std_msgs/Header', 'builtin_interfaces/Time', 'geometry_msgs/Pose',
                'geometry_msgs/Point', 'geometry_msgs/Quaternion', 'geometry_msgs/Twist',
                'geometry_msgs/Vector3', 'geometry_msgs/PoseWithCovariance',
                'geometry_msgs/TwistWithCovariance'):
        assert f'\n{DELIMITER}\nMSG: {dep}\n' in text
    assert type_hash('nav_msgs/msg/Odometry').startswith('RIHS01_')


def test_bag_opens_in_all_readers_with_exact_counts(tmp_path):
    folder = tmp_path / 'run'
    write_bag(folder, 300)
    assert read_all_readers(folder) == {t: 300 for t in TOPICS}
    meta = yaml.safe_load((folder / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    assert meta['relative_file_paths'] == ['run_0.mcap'] and meta['message_count'] == 1500
    bag = open_bag(folder)
    for entry in meta['topics_with_message_count']:
        tm = entry['topic_metadata']
        ch = bag.topics[tm['name']]
        # metadata.yaml QoS == channel QoS (rosbags pairs them; a mismatch reads nothing)
        assert tm['offered_qos_profiles'] == parse_profiles(ch.qos_text)
        assert tm['type_description_hash'] == ch.type_hash
    from mcap.reader import make_reader
    with (folder / 'run_0.mcap').open('rb') as f:
        reader = make_reader(f)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary.chunk_indexes and all(c.compression == 'zstd'
                                             for c in summary.chunk_indexes)
        assert all(s.encoding == 'ros2msg' for s in summary.schemas.values())
        assert all(c.message_encoding == 'cdr' for c in summary.channels.values())
        names = {m.name for m in reader.iter_metadata()}
    assert {'rosbag2', 'orbit_gnc_scenario'} <= names


def test_split_by_size_and_duration(tmp_path):
    write_bag(tmp_path / 's', 400, max_bag_size_bytes=40_000, chunk_size_bytes=16_000)
    files = sorted((tmp_path / 's').glob('*.mcap'))
    assert len(files) >= 2
    assert read_all_readers(tmp_path / 's') == {t: 400 for t in TOPICS}
    write_bag(tmp_path / 'd', 400, max_bag_duration_s=0.1)   # 1 ms per frame -> 4 files
    assert len(list((tmp_path / 'd').glob('*.mcap'))) == 4
    assert read_all_readers(tmp_path / 'd') == {t: 400 for t in TOPICS}


def test_truncated_bag_reads_to_last_chunk_and_recovers(tmp_path):
    folder = tmp_path / 'k'
    w = write_bag(folder, 2000, close=False, chunk_size_bytes=32_000)
    # Simulate SIGKILL: the process dies with the last chunk in memory, no
    # summary, no metadata.yaml. Tear a few bytes off too.
    path = folder / 'k_0.mcap'
    w._stream.close()
    size = path.stat().st_size
    with path.open('r+b') as f:
        f.truncate(size - 7)
    with pytest.raises(BagError, match='truncated'):
        open_bag(folder)
    partial = open_bag(folder, allow_partial=True)
    assert 0 < partial.message_count < 10_000
    rep = recover_bag(folder)
    assert rep.rebuilt == ['k_0.mcap'] and rep.message_count == partial.message_count
    counts = read_all_readers(folder)
    assert sum(counts.values()) == partial.message_count
    # the surviving prefix is complete per frame order: counts differ by at most one
    assert max(counts.values()) - min(counts.values()) <= 1


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'orbit_gnc.cli.main', 'bag', *args],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize('content,needle', [
    (b'', 'empty file'),
    (b'hello, not a bag\n' * 4, 'not an MCAP file'),
])
def test_bad_input_is_one_line(tmp_path, content, needle):
    path = tmp_path / 'x.mcap'
    path.write_bytes(content)
    for sub in (['info', str(path)], ['metrics', str(path)], ['play', str(path)],
                ['export', str(path), '--csv', str(tmp_path / 'c')]):
        res = _cli(*sub)
        assert res.returncode != 0
        assert needle in res.stderr and len(res.stderr.strip().splitlines()) == 1
        assert 'Traceback' not in res.stderr


def test_wrong_profile_and_truncated_cli(tmp_path):
    from mcap.writer import Writer
    path = tmp_path / 'other.mcap'
    with path.open('wb') as f:
        w = Writer(f)
        w.start(profile='ros1', library='x')
        w.finish()
    res = _cli('info', str(path))
    assert res.returncode == 1 and "profile is 'ros1'" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    folder = tmp_path / 'b'
    write_bag(folder, 200)
    mcap = folder / 'b_0.mcap'
    mcap.write_bytes(mcap.read_bytes()[:-200])
    res = _cli('metrics', str(folder))
    assert res.returncode == 1 and 'truncated' in res.stderr and 'Traceback' not in res.stderr
    assert _cli('recover', str(folder)).returncode == 0
    assert _cli('info', str(folder)).returncode == 0
    assert _cli('info', str(tmp_path / 'missing')).returncode == 1


def _trajectory_bag(folder: Path, scenario: str, kind: str, duration_s: float):
    """In-process closed loop written as a bag of contract messages (state + command)."""
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.leo.simulation import run_closed_loop
    from orbit_gnc_core.scenario import load_scenario, scenario_path
    from rclpy.serialization import serialize_message
    sc = load_scenario(scenario)
    traj = run_closed_loop(sc, make_position_controller(sc, kind), duration_s=duration_s)
    path = scenario_path(scenario)
    w = BagWriter(folder, scenario={'name': path.stem, 'yaml': path.read_text()})
    si = w.add_topic(TopicRecord('/orbit/relative_state', 'nav_msgs/msg/Odometry', QOS,
                                 type_hash('nav_msgs/msg/Odometry')))
    ti = w.add_topic(TopicRecord('/orbit/thrust_cmd', 'geometry_msgs/msg/WrenchStamped', QOS,
                                 type_hash('geometry_msgs/msg/WrenchStamped')))
    # As a graph run records it: N states with their commands, then the final
    # state x(t_N), which the controller answers too (never applied).
    final_cmd = make_position_controller(sc, kind).command(
        traj.t_s[-1] + sc['simulation']['control_dt_s'], traj.x_final_hill).u_hill_N
    times = list(traj.t_s) + [traj.t_s[-1] + sc['simulation']['control_dt_s']]
    states = list(traj.x_hill) + [traj.x_final_hill]
    cmds = list(traj.u_cmd_N) + [np.asarray(final_cmd, dtype=float)]
    for k, (t, x, u) in enumerate(zip(times, states, cmds)):
        ns = int(round(t * 1e9))
        o = Odometry()
        o.header.stamp.sec, o.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        o.header.frame_id, o.child_frame_id = 'hill', 'chaser'
        o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = map(float, x[:3])
        o.twist.twist.linear.x, o.twist.twist.linear.y, o.twist.twist.linear.z = map(float, x[3:])
        c = WrenchStamped()
        c.header = o.header
        # What a graph recording holds: the controller's command (the plant saturates it).
        c.wrench.force.x, c.wrench.force.y, c.wrench.force.z = map(float, u)
        w.write(si, 1_700_000_000_000_000_000 + k * 1_000_000, serialize_message(o))
        w.write(ti, 1_700_000_000_000_000_000 + k * 1_000_000 + 500, serialize_message(c))
    w.close()
    return sc, traj


def test_bag_metrics_equal_in_process(tmp_path):
    from orbit_gnc_core.metrics import leo_metrics
    from orbit_gnc.bag.bag_metrics import bag_metrics, reference_period_s
    sc, traj = _trajectory_bag(tmp_path / 'lqr', 'leo_lqr', 'lqr', 3000.0)
    expected = leo_metrics(traj.t_s, traj.x_hill, traj.u_hill_N, sc['spacecraft']['mass_kg'],
                           sc['thrusters']['max_force_N'], reference_period_s(sc),
                           sc['simulation']['control_dt_s'])
    got = bag_metrics(open_bag(tmp_path / 'lqr'))
    for key, value in expected.items():
        assert got[key] == value, key   # bit-exact: float64 survives CDR unchanged


def test_analysis_commands(tmp_path):
    _trajectory_bag(tmp_path / 'a', 'leo_lqr', 'lqr', 1800.0)
    _trajectory_bag(tmp_path / 'b', 'leo_mpc', 'mpc', 1800.0)
    res = _cli('metrics', str(tmp_path / 'a'), '--json')
    assert res.returncode == 0, res.stderr
    import json
    assert 'delta_v_m_s' in json.loads(res.stdout)
    res = _cli('compare', str(tmp_path / 'a'), str(tmp_path / 'b'))
    assert res.returncode == 0 and 'delta-v [m/s]' in res.stdout, res.stderr
    res = _cli('plot', str(tmp_path / 'a'), '--out', str(tmp_path / 'fig'))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / 'fig' / 'position_error.png').stat().st_size > 1000
    assert (tmp_path / 'fig' / 'thrust.pdf').is_file()
    res = _cli('export', str(tmp_path / 'a'), '--csv', str(tmp_path / 'csv'))
    assert res.returncode == 0, res.stderr
    samples = np.loadtxt(tmp_path / 'csv' / 'leo_samples.csv', delimiter=',', skiprows=1)
    assert samples.shape[1] == 10
    res = _cli('info', str(tmp_path / 'a'))
    assert res.returncode == 0 and '/orbit/relative_state' in res.stdout
    assert 'Scenario:' in res.stdout
