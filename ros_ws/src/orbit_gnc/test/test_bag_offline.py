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

from orbit_gnc.bag.io.bag_reader import open_bag
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.mcap_bag_writer import BagWriter
from orbit_gnc.bag.io.msg_definition import DELIMITER, full_definition
from orbit_gnc.bag.io.qos_yaml import parse_profiles
from orbit_gnc.bag.io.recovery import recover_bag
from orbit_gnc.bag.io.topic_record import TopicRecord
from orbit_gnc.bag.io.type_hash import type_hash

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
    from orbit_gnc_core.scenario import load_scenario, scenario_path
    sc = load_scenario(scenario)
    path = scenario_path(scenario)
    w = BagWriter(folder, scenario={'name': path.stem, 'yaml': path.read_text()})
    traj = _write_trajectory(w, '', sc, kind, duration_s)
    w.close()
    return sc, traj


def _write_trajectory(w: BagWriter, ns: str, sc: dict, kind: str, duration_s: float):
    """Run ``sc`` in process and write its states and commands as ``<ns>/orbit/...`` topics."""
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.leo.simulation import run_closed_loop
    from rclpy.serialization import serialize_message
    traj = run_closed_loop(sc, make_position_controller(sc, kind), duration_s=duration_s)
    si = w.add_topic(TopicRecord(f'{ns}/orbit/relative_state', 'nav_msgs/msg/Odometry', QOS,
                                 type_hash('nav_msgs/msg/Odometry')))
    ti = w.add_topic(TopicRecord(f'{ns}/orbit/thrust_cmd', 'geometry_msgs/msg/WrenchStamped', QOS,
                                 type_hash('geometry_msgs/msg/WrenchStamped')))
    # As a graph run records it: N states with their commands, then the final
    # state x(t_N), which the controller answers too (never applied).
    final_cmd = make_position_controller(sc, kind).command(
        traj.t_s[-1] + sc['simulation']['control_dt_s'], traj.x_final_hill).u_hill_N
    times = list(traj.t_s) + [traj.t_s[-1] + sc['simulation']['control_dt_s']]
    states = list(traj.x_hill) + [traj.x_final_hill]
    cmds = list(traj.u_cmd_N) + [np.asarray(final_cmd, dtype=float)]
    for k, (t, x, u) in enumerate(zip(times, states, cmds)):
        stamp_ns = int(round(t * 1e9))
        o = Odometry()
        o.header.stamp.sec, o.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        o.header.frame_id, o.child_frame_id = 'hill', 'chaser'
        o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = map(float, x[:3])
        o.twist.twist.linear.x, o.twist.twist.linear.y, o.twist.twist.linear.z = map(float, x[3:])
        c = WrenchStamped()
        c.header = o.header
        # What a graph recording holds: the controller's command (the plant saturates it).
        c.wrench.force.x, c.wrench.force.y, c.wrench.force.z = map(float, u)
        w.write(si, 1_700_000_000_000_000_000 + k * 1_000_000, serialize_message(o))
        w.write(ti, 1_700_000_000_000_000_000 + k * 1_000_000 + 500, serialize_message(c))
    return traj


def test_bag_metrics_equal_in_process(tmp_path):
    from orbit_gnc_core.metrics import leo_metrics
    from orbit_gnc.analysis.bag_metrics import bag_metrics, reference_period_s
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


# -- rosbag2 fidelity: schema text and type hashes, and where rosbags differs --------------
ODOMETRY_DEPS_ROSBAG2 = [   # depth first, each definition's dependencies sorted (std::set)
    'geometry_msgs/PoseWithCovariance', 'geometry_msgs/Pose', 'geometry_msgs/Point',
    'geometry_msgs/Quaternion', 'geometry_msgs/TwistWithCovariance', 'geometry_msgs/Twist',
    'geometry_msgs/Vector3', 'std_msgs/Header', 'builtin_interfaces/Time']


def test_schema_text_is_rosbag2s():
    from orbit_gnc.bag.io.interface_files import find_interface_file
    text = full_definition('nav_msgs/msg/Odometry')
    assert [line[5:] for line in text.splitlines() if line.startswith('MSG: ')] \
        == ODOMETRY_DEPS_ROSBAG2
    # every part is its installed .msg file verbatim, as rosbag2 stores it
    parts = text.split(f'\n{DELIMITER}\n')
    assert parts[0] == find_interface_file('nav_msgs/msg/Odometry', '.msg').read_text()
    for part, dep in zip(parts[1:], ODOMETRY_DEPS_ROSBAG2):
        head, _, body = part.partition('\n')
        assert head == f'MSG: {dep}'
        assert body == find_interface_file(dep, '.msg').read_text()
    wrench = full_definition('geometry_msgs/msg/WrenchStamped')
    assert [line[5:] for line in wrench.splitlines() if line.startswith('MSG: ')] == [
        'geometry_msgs/Wrench', 'geometry_msgs/Vector3', 'std_msgs/Header',
        'builtin_interfaces/Time']


def test_rosbags_msgdef_differs_from_rosbag2():
    """rosbags' generate_msgdef is a normalised text: same type, other bytes than rosbag2's."""
    from orbit_gnc.bag.io.decode import _types_from_schema, typestore
    for name in ('nav_msgs/msg/Odometry', 'geometry_msgs/msg/WrenchStamped',
                 'diagnostic_msgs/msg/DiagnosticArray'):
        ours = full_definition(name)
        theirs, _md5 = typestore().generate_msgdef(name, ros_version=2)
        assert theirs != ours
        assert '#' in ours and '#' not in theirs            # rosbags drops every comment
        order = [line[5:] for line in theirs.splitlines() if line.startswith('MSG: ')]
        assert order != [line[5:] for line in ours.splitlines() if line.startswith('MSG: ')]
        # ... but both describe the same fields
        assert _types_from_schema(name, ours) == _types_from_schema(name, theirs)


def _has_char(store, name: str, seen=None) -> bool:
    """True if type ``name`` has a ``char`` field, directly or in a nested type."""
    from rosbags.interfaces import Nodetype
    seen = set() if seen is None else seen
    if name in seen:
        return False
    seen.add(name)
    for _field, (node, arg) in store.fielddefs[name][1]:
        if node in (Nodetype.ARRAY, Nodetype.SEQUENCE):     # look at the element type
            node, arg = arg[0]
        if node == Nodetype.BASE and arg[0] == 'char':
            return True
        if node == Nodetype.NAME and _has_char(store, arg, seen):
            return True
    return False


def test_rosbags_rihs01_differs_for_char():
    """rosbags' hash_rihs01 equals rosidl's hash except where a ``char`` field is involved."""
    import json
    from orbit_gnc.bag.io.decode import typestore
    from orbit_gnc.bag.io.interface_files import share_roots
    store = typestore()
    same, differ = [], []
    for root in share_roots():
        for path in sorted(root.glob('*/msg/*.json')):
            name = f'{path.parent.parent.name}/msg/{path.stem}'
            if name in store.fielddefs and type_hash(name):
                (same if store.hash_rihs01(name) == type_hash(name) else differ).append(name)
    assert len(same) > 100
    for topic_type in {_type(t) for t in TOPICS}:     # the contract topics agree
        assert topic_type in same
    assert 'std_msgs/msg/Char' in differ
    assert all(_has_char(store, name) for name in differ), differ
    assert not any(_has_char(store, name) for name in same)
    # why: rosidl describes ``char`` as uint8 (FIELD_TYPE_UINT8 = 3), rosbags as char (13)
    desc = json.loads(next(r / 'std_msgs/msg/Char.json' for r in share_roots()
                           if (r / 'std_msgs/msg/Char.json').is_file()).read_text())
    fields = desc['type_description_msg']['type_description']['fields']
    assert fields[0]['type']['type_id'] == 3


def test_stale_chunk_is_closed_with_public_api(tmp_path):
    """flush_stale closes the pending chunk (mcap's public Writer.flush): a kill loses nothing
    written before it, and every CRC stays valid."""
    from mcap.reader import make_reader
    from rclpy.serialization import serialize_message
    folder = tmp_path / 'f'
    w = BagWriter(folder, chunk_interval_s=0.0)
    idx = {t: w.add_topic(TopicRecord(t, _type(t), QOS, type_hash(_type(t)))) for t in TOPICS}
    assert not w.flush_stale()                        # nothing pending
    for k in range(3):
        for t, msg in make_messages(k, 0.01).items():
            w.write(idx[t], 1_700_000_000_000_000_000 + k * 1_000_000, serialize_message(msg))
        assert w.flush_stale()
        assert not w.flush_stale()
    # killed here: no summary, but the three closed chunks are on disk
    partial = open_bag(folder / 'f_0.mcap', allow_partial=True)
    assert partial.partial and partial.message_count == 3 * len(TOPICS)
    w.close()
    assert read_all_readers(folder) == {t: 3 for t in TOPICS}
    with (folder / 'f_0.mcap').open('rb') as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert len(chunks) == 3
    assert open_bag(folder).message_count == 3 * len(TOPICS)


# -- several spacecraft (formation): per-spacecraft series and metrics --------------------
FORMATION_YAML = """\
extends: leo_lqr
formation:
  - name: sat1
  - name: sat2
    spacecraft: {mass_kg: 150.0}
    thrusters: {max_force_N: [0.1, 0.15, 0.05]}
    initial_state_hill: {position_m: [-50.0, 300.0, 20.0], velocity_m_s: [0.0, 0.0, 0.0]}
"""


@pytest.fixture(scope='module')
def formation_bag(tmp_path_factory):
    """/sat1/orbit/... and /sat2/orbit/... of two members with other mass and thrust limit,
    one /clock, the formation scenario stored in the bag."""
    from orbit_gnc_core.formation import members
    from orbit_gnc_core.scenario import load_scenario
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    tmp = tmp_path_factory.mktemp('formation')
    (tmp / 'pair.yaml').write_text(FORMATION_YAML)
    crew = dict(members(load_scenario(tmp / 'pair.yaml')))
    folder = tmp / 'bag'
    w = BagWriter(folder, scenario={'name': 'pair', 'yaml': FORMATION_YAML})
    trajs = {name: _write_trajectory(w, f'/{name}', m, 'lqr', 1800.0) for name, m in crew.items()}
    ci = w.add_topic(TopicRecord('/clock', 'rosgraph_msgs/msg/Clock', QOS,
                                 type_hash('rosgraph_msgs/msg/Clock')))
    for k in range(3):
        c = Clock()
        c.clock.sec = 60 * k
        w.write(ci, 1_700_000_000_000_000_000 + k, serialize_message(c))
    w.close()
    return folder, crew, trajs


def test_metrics_per_spacecraft(formation_bag):
    import json
    from orbit_gnc.analysis.bag_metrics import (bag_metrics, bag_metrics_by_spacecraft,
                                                reference_period_s)
    from orbit_gnc.analysis.series import extract_leo_series, spacecraft_of
    from orbit_gnc_core.metrics import leo_metrics
    folder, members, trajs = formation_bag
    bag = open_bag(folder)
    assert [(c.name, c.state_topic, c.thrust_topic) for c in spacecraft_of(bag)] == [
        ('sat1', '/sat1/orbit/relative_state', '/sat1/orbit/thrust_cmd'),
        ('sat2', '/sat2/orbit/relative_state', '/sat2/orbit/thrust_cmd')]
    with pytest.raises(BagError, match='2 spacecraft recorded'):
        extract_leo_series(bag)
    assert np.array_equal(extract_leo_series(bag, 'sat2').x_hill[:-1], trajs['sat2'].x_hill)
    got = bag_metrics_by_spacecraft(bag)
    assert list(got) == ['sat1', 'sat2'] and bag_metrics(bag) == got
    for name, sc in members.items():
        t = trajs[name]
        expected = leo_metrics(t.t_s, t.x_hill, t.u_hill_N, sc['spacecraft']['mass_kg'],
                               sc['thrusters']['max_force_N'], reference_period_s(sc),
                               sc['simulation']['control_dt_s'])
        for key, value in expected.items():
            assert got[name][key] == value, (name, key)   # bit-exact, each with its own limits
        assert got[name]['samples'] == len(t.t_s)
    assert got['sat1']['peak_force_N'] == 0.2 and got['sat2']['peak_force_N'] == 0.15
    assert got['sat1']['delta_v_m_s'] != got['sat2']['delta_v_m_s']
    assert {m['scenario'] for m in got.values()} == {'pair'}
    # the command line: one table row per spacecraft; JSON keyed by spacecraft
    res = _cli('metrics', str(folder))
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].split()[:2] == ['spacecraft', 'controller'] and len(lines) == 4
    assert [line.split()[0] for line in lines[2:]] == ['sat1', 'sat2']
    res = _cli('metrics', '--json', str(folder))
    assert res.returncode == 0 and json.loads(res.stdout) == json.loads(json.dumps(got))
    res = _cli('compare', str(folder), str(folder))
    assert res.returncode == 0, res.stderr
    assert 'spacecraft sat1' in res.stdout and 'spacecraft sat2' in res.stdout


def test_plot_and_export_per_spacecraft(formation_bag, tmp_path, capsys):
    from orbit_gnc.cli.main import main
    folder, _members, trajs = formation_bag
    assert main(['bag', 'plot', str(folder), '--out', str(tmp_path / 'fig')]) == 0
    for name in ('sat1', 'sat2'):
        assert (tmp_path / 'fig' / name / 'position_error.png').stat().st_size > 1000
        assert (tmp_path / 'fig' / name / 'thrust.pdf').is_file()
    assert main(['bag', 'export', str(folder), '--csv', str(tmp_path / 'csv')]) == 0
    capsys.readouterr()
    for name in ('sat1', 'sat2'):
        rows = np.loadtxt(tmp_path / 'csv' / f'leo_samples_{name}.csv', delimiter=',',
                          skiprows=1)
        assert np.array_equal(rows[:-1, 1:7], trajs[name].x_hill)


def test_one_namespaced_spacecraft_is_the_scenario(tmp_path):
    """One spacecraft under a namespace pairs with a plain scenario: the flat result."""
    from orbit_gnc.analysis.bag_metrics import bag_metrics
    from orbit_gnc_core.scenario import load_scenario, scenario_path
    sc = load_scenario('leo_lqr')
    assert not sc.get('formation')
    path = scenario_path('leo_lqr')
    w = BagWriter(tmp_path / 'ns', scenario={'name': path.stem, 'yaml': path.read_text()})
    _write_trajectory(w, '/chaser', sc, 'lqr', 600.0)
    w.close()
    m = bag_metrics(open_bag(tmp_path / 'ns'))
    assert m['scenario'] == 'leo_lqr' and m['samples'] == 10
