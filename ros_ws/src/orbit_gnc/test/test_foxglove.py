"""The live view in Foxglove: ``orbit-gnc launch --foxglove`` and ``orbit-gnc bag play --foxglove``.

Watched as the Foxglove app watches it, with a client that speaks the protocol
(``orbit_gnc.foxglove.client``: the WebSocket upgrade with ``foxglove.sdk.v1``,
``advertise``, ``subscribe``, binary message data): every ROS message is decoded
with ``mcap_ros2``'s decoder built from the *advertised* ``ros2msg`` schema, the
scene's messages with protobuf from the advertised ``FileDescriptorSet``.

* a real-time ``leo_mpc`` run (600 s at 50x, recorded): every graph topic is a
  ROS 2 channel; the relative states decode to the run's own trajectory bit for
  bit, log times are the header stamps (sim time); frames and scene are there
  and agree with the trajectory; the layout's topics are served;
* lockstep: the trajectory of a run with ``--foxglove`` (and a client subscribed to
  everything from step 0) equals the one without, bit for bit;
* the recorded bag played with ``--foxglove --clock``: every topic served and
  decoded, and ``/clock`` in simulated time (the headers' time base), not the
  recorder's wall clock;
* a busy or invalid port: one line naming it, exit code 2;
* the scene's geometry (frames, quaternions, the orbit ellipse) and a formation's
  frames per spacecraft, offline.
"""
from __future__ import annotations

import json
import socket
import subprocess
import sys
import threading

import numpy as np
import pytest

from orbit_gnc.foxglove.client import FoxgloveClient
from orbit_gnc.foxglove.server import CHASER_TOPIC, EARTH_TOPIC, TF_TOPIC, parse_port

# 10 steps of 60 s, 12 s of wall clock: a period of 1.2 s leaves a loaded 2-core machine room
# (at 100x, 0.6 s, a late answer coasted one step in 1 of 4 runs here while the client
# subscribed to everything: real time keeps its period, it does not wait for anyone)
LIVE_S, LIVE_RATE = 600.0, 50.0
LOCKSTEP_S = 6000.0                        # 100 lockstep steps
GRAPH_TOPICS = {'/clock', '/diagnostics', '/orbit/relative_state', '/orbit/reference_eci',
                '/orbit/chaser_eci', '/orbit/thrust_cmd', '/orbit/disturbance_accel'}


# -- decoding against the advertised schemas ------------------------------------------------
def ros_decoder(channel):
    """A CDR decoder of ``channel`` built from nothing but its advertised ros2msg schema."""
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory

    assert channel.encoding == 'cdr' and channel.schema_encoding == 'ros2msg', channel
    return DecoderFactory().decoder_for('cdr', Schema(id=1, name=channel.schema_name,
                                                      encoding='ros2msg', data=channel.schema))


def proto_class(channel):
    """The protobuf message class of ``channel``, from its advertised FileDescriptorSet."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    assert channel.encoding == 'protobuf' and channel.schema_encoding == 'protobuf', channel
    fds = descriptor_pb2.FileDescriptorSet.FromString(channel.schema)
    pool = descriptor_pool.DescriptorPool()
    for f in fds.file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(channel.schema_name))


def sdk_decoded(msg):
    """A foxglove-sdk message object as protobuf (through its own schema), to read it back."""
    from orbit_gnc.foxglove.client import Channel

    schema = type(msg).get_schema()
    cls = proto_class(Channel(0, '', 'protobuf', schema.name, schema.encoding, bytes(schema.data)))
    return cls.FromString(msg.encode())


def decoded(client, topic):
    msgs = client.by_topic(topic)
    if not msgs:
        return []
    ch = msgs[0].channel
    dec = proto_class(ch).FromString if ch.encoding == 'protobuf' else ros_decoder(ch)
    return [(m.log_time_ns, dec(m.data)) for m in msgs]


def _stamp(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


# -- fixtures -------------------------------------------------------------------------------
@pytest.fixture(scope='module')
def domain_id():
    pytest.importorskip('rclpy')
    from orbit_gnc.graph.testing import private_domain
    with private_domain() as d:
        yield d


def _watched_run(opts, client_timeout_s=120.0):
    """Run the graph in a thread; a client subscribes to every channel as soon as advertised."""
    from orbit_gnc.graph.bringup import run_graph

    box = {}
    th = threading.Thread(target=lambda: box.setdefault('res', run_graph(opts)), daemon=True)
    th.start()
    client = FoxgloveClient(port=opts.foxglove_port)
    try:
        client.connect(60, give_up=lambda: not th.is_alive())
        client.pump(client_timeout_s, until=lambda: not th.is_alive(), subscribe_new=True)
    except Exception as exc:  # noqa: BLE001 - the server goes away with the run
        box['client_end'] = exc
    th.join(timeout=120)
    client.close()
    return box['res'], client


@pytest.fixture(scope='module')
def live(domain_id, tmp_path_factory):
    """A real-time leo_mpc run served to Foxglove and recorded: (RunResult, client, bag path)."""
    from orbit_gnc.graph.bringup import RunOptions

    tmp = tmp_path_factory.mktemp('live')
    opts = RunOptions('leo_mpc', LIVE_S, rate=LIVE_RATE, domain_id=domain_id, bag=str(tmp / 'bag'),
                      run_dir=str(tmp / 'run'), timeout_s=240)
    opts.foxglove_port = parse_port('0', pick_free=True)
    res, client = _watched_run(opts)
    assert res.returncode == 0, (res.degraded, (res.run_dir / 'logs').as_posix())
    return res, client, tmp / 'bag'


# -- a live run -----------------------------------------------------------------------------
@pytest.mark.ros
def test_live_run_serves_every_topic_as_ros2_channels(live):
    res, client, _bag = live
    advertised = {c.topic: c for c in client.channels.values()}
    assert GRAPH_TOPICS <= set(advertised), sorted(advertised)
    for topic in GRAPH_TOPICS:
        ch = advertised[topic]
        assert (ch.encoding, ch.schema_encoding) == ('cdr', 'ros2msg'), ch
        # A refused subscription (the SDK's advertise/register race, counted) is sent again:
        # every topic must still deliver.
        assert client.by_topic(topic), f'nothing received on {topic} ({client.refused} refused)'
        for _t, msg in decoded(client, topic):   # every message decodes with its advertised schema
            assert msg is not None
    assert advertised['/orbit/relative_state'].schema_name == 'nav_msgs/msg/Odometry'
    assert advertised['/orbit/thrust_cmd'].schema_name == 'geometry_msgs/msg/WrenchStamped'

    # The relative states are the run's own trajectory, bit for bit, on the sim time base.
    traj = {int(round(t * 1e9)): x for t, x in zip(res.result['t_s'], np.asarray(res.result['x_hill']))}
    states = decoded(client, '/orbit/relative_state')
    assert len(states) >= 3
    for log_ns, o in states:
        stamp = _stamp(o.header)
        assert log_ns == stamp                      # log time = header stamp (sim time)
        assert (o.header.frame_id, o.child_frame_id) == ('hill', 'chaser')
        p, v = o.pose.pose.position, o.twist.twist.linear
        if stamp in traj:
            assert np.array_equal([p.x, p.y, p.z, v.x, v.y, v.z], traj[stamp])
    assert sum(_stamp(o.header) in traj for _t, o in states) >= 3
    for _t, c in decoded(client, '/clock'):
        assert 0 <= c.clock.sec <= LIVE_S
    # The server's time is simulated time too.
    assert client.times_ns and max(client.times_ns) <= LIVE_S * 1e9
    assert max(client.times_ns) > 0


@pytest.mark.ros
def test_live_run_scene_frames_agree_with_the_trajectory(live):
    from orbit_gnc.foxglove.scene import EARTH_RADIUS_M

    res, client, _bag = live
    traj = {int(round(t * 1e9)): x for t, x in zip(res.result['t_s'], np.asarray(res.result['x_hill']))}
    tfs = decoded(client, TF_TOPIC)
    assert tfs, 'no frame transforms'
    assert client.by_topic(TF_TOPIC)[0].channel.schema_name == 'foxglove.FrameTransforms'
    positions = [x[:3] for x in traj.values()]
    chasers = matched = 0
    for _t, msg in tfs:
        by_child = {tf.child_frame_id: tf for tf in msg.transforms}
        assert by_child['hill'].parent_frame_id == 'eci'
        r = by_child['hill'].translation
        assert 6.6e6 < np.linalg.norm([r.x, r.y, r.z]) < 7.0e6      # LEO reference radius [m]
        q = by_child['hill'].rotation
        assert np.linalg.norm([q.x, q.y, q.z, q.w]) == pytest.approx(1.0, abs=1e-12)
        if 'chaser' in by_child:
            c = by_child['chaser']
            assert c.parent_frame_id == 'hill'
            # From the ECI states, R^T (r_chaser - r_ref): a state of the trajectory (x_hill),
            # to float64 rounding at 7e6 m (the final state x(t_N) is not in x_hill).
            chasers += 1
            got = [c.translation.x, c.translation.y, c.translation.z]
            matched += any(np.allclose(got, p, rtol=0, atol=1e-6) for p in positions)
    assert chasers and matched >= 0.8 * chasers, (matched, chasers)
    earth = decoded(client, EARTH_TOPIC)[-1][1]
    ents = {e.id: e for e in earth.entities}
    assert ents['earth'].frame_id == 'eci'
    assert ents['earth'].spheres[0].size.x == pytest.approx(2 * EARTH_RADIUS_M)
    orbit = np.array([[p.x, p.y, p.z] for p in ents['reference_orbit'].lines[0].points])
    radius = np.linalg.norm(orbit, axis=1)
    assert len(orbit) > 100 and 6.6e6 < radius.min() and radius.max() < 7.0e6
    scene = decoded(client, CHASER_TOPIC)[-1][1]
    ents = {e.id: e for e in scene.entities}
    assert {'trail', 'chaser'} <= set(ents)
    assert ents['trail'].frame_id == 'hill' and ents['chaser'].frame_id == 'chaser'
    assert len(ents['trail'].lines[0].points) >= 2
    assert ents['chaser'].arrows, 'no thrust arrow'


@pytest.mark.ros
def test_layout_names_only_topics_the_run_serves(live):
    from orbit_gnc.foxglove import layout

    _res, client, _bag = live
    lay = json.loads(layout.path_of('leo').read_text())
    served = client.topics()
    for pid, cfg in lay['configById'].items():
        if pid.startswith('Plot!'):
            for series in cfg['paths']:
                topic = series['value'].split('.', 1)[0]
                assert topic in served, (pid, topic)
        if pid.startswith('3D!'):
            assert set(cfg['topics']) <= served, pid


# -- lockstep unaffected --------------------------------------------------------------------
@pytest.mark.ros
def test_lockstep_trajectory_equal_with_and_without_foxglove(domain_id, tmp_path):
    from orbit_gnc.graph.bringup import RunOptions, run_graph

    plain = run_graph(RunOptions('leo_mpc', LOCKSTEP_S, domain_id=domain_id,
                                 run_dir=str(tmp_path / 'plain'), timeout_s=240))
    # The watched run's plant waits for one reader more on the relative state before step 0:
    # the bridge's, which exists once the client has subscribed (a test device, so that the
    # viewer watches every step; the plant never waits for the bridge otherwise).
    opts = RunOptions('leo_mpc', LOCKSTEP_S, domain_id=domain_id, run_dir=str(tmp_path / 'fox'),
                      timeout_s=240, plant_params={'wait_for_subscribers': 1})
    opts.foxglove_port = parse_port('0', pick_free=True)
    watched, client = _watched_run(opts)
    for r in (plain, watched):
        assert r.returncode == 0, (r.degraded, (r.run_dir / 'logs').as_posix())
        assert r.result['coast_steps'] == 0 and r.result['timeouts'] == 0
    assert watched.result['steps'] == plain.result['steps'] == int(LOCKSTEP_S / 60)
    assert np.array_equal(np.asarray(plain.result['x_hill']), np.asarray(watched.result['x_hill']))
    assert np.array_equal(np.asarray(plain.result['u_hill_N']),
                          np.asarray(watched.result['u_hill_N']))
    assert 'foxglove_bridge_node' in watched.exit_codes
    assert client.by_topic('/orbit/relative_state') and client.by_topic('/orbit/thrust_cmd')
    assert watched.result['publish_waits'] == 0     # best effort: never a back-pressure wait


# -- a bag ----------------------------------------------------------------------------------
@pytest.mark.ros
def test_bag_play_serves_the_bag_and_clock_is_sim_time(live, domain_id):
    from rosgraph_msgs.msg import Clock

    from orbit_gnc.bag.io.bag_reader import open_bag
    from orbit_gnc.graph.testing import Observer, graph_env

    _res, _live_client, bag_path = live
    bag = open_bag(bag_path)
    assert bag.start_ns > 1.0e18   # the recorder's log times: wall clock (~1.8e9 s)
    stamps = sorted({_stamp(m.header) for m in _bag_states(bag)})
    port = parse_port('0', pick_free=True)
    obs = Observer(domain_id, 'clock_observer')
    obs.record(Clock, '/clock')
    try:
        play = subprocess.Popen(
            [sys.executable, '-m', 'orbit_gnc.cli.main', 'bag', 'play', str(bag_path), '--foxglove',
             str(port), '--clock', '50', '--rate', '4', '--wait', '60', '--json'],
            env=graph_env(domain_id), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        client = FoxgloveClient(port=port).connect(60)
        try:
            client.pump(120, until=lambda: play.poll() is not None, subscribe_new=True)
        except Exception:  # noqa: BLE001 - the server stops with the replay
            pass
        client.close()
        out, err = play.communicate(timeout=60)
        obs.spin_until(lambda: False, 1.0)
        clocks = [m.clock.sec * 1_000_000_000 + m.clock.nanosec for m in obs.inbox.get('/clock', [])]
    finally:
        obs.close()
    assert play.returncode == 0, out + err
    assert json.loads(out)['undelivered'] == 0

    # Foxglove: every recorded topic, with the recorded schema, decoded, on the sim time base.
    served = {c.topic: c for c in client.channels.values()}
    assert set(bag.topics) <= set(served)
    for name, t in bag.topics.items():
        assert served[name].schema_name == t.type_name
        assert served[name].schema.decode() == t.channel.schema_text
    states = decoded(client, '/orbit/relative_state')
    assert sorted({_stamp(o.header) for _t, o in states}) == stamps
    assert all(t == _stamp(o.header) for t, o in states)
    assert decoded(client, '/orbit/thrust_cmd') and decoded(client, TF_TOPIC)

    # /clock: the headers' time base (0 .. 600 s), non-decreasing, reaching the last stamp.
    assert clocks, 'no /clock received'
    assert min(clocks) >= stamps[0] and max(clocks) == stamps[-1]
    assert all(b >= a for a, b in zip(clocks, clocks[1:]))
    assert max(clocks) <= LIVE_S * 1e9 < bag.start_ns


def _bag_states(bag):
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory

    t = bag.topics['/orbit/relative_state']
    dec = DecoderFactory().decoder_for('cdr', Schema(id=1, name=t.type_name, encoding='ros2msg',
                                                     data=t.channel.schema_text.encode()))
    return [dec(m.data) for m in bag.messages({'/orbit/relative_state'})]


# -- bad input --------------------------------------------------------------------------------
def _cli(*args):
    return subprocess.run([sys.executable, '-m', 'orbit_gnc.cli.main', *args],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.ros
def test_invalid_or_busy_port_is_one_line_exit_2(tmp_path):
    for bad in ('70000', 'abc'):
        r = _cli('launch', 'leo_mpc', '--foxglove', bad)
        assert r.returncode == 2, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and bad in r.stderr, r.stderr
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        r = _cli('launch', 'leo_mpc', '--foxglove', str(port))
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert str(port) in r.stderr and 'in use' in r.stderr, r.stderr
        r = _cli('bag', 'play', str(tmp_path), '--foxglove', str(port))
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert str(port) in r.stderr and 'in use' in r.stderr, r.stderr


# -- offline: geometry, formation, layouts --------------------------------------------------------
def test_scene_geometry():
    from orbit_gnc.foxglove.scene import (
        hill_matrix, matrix_from_quat, orbit_points, quat_from_matrix, x_to,
    )

    rng = np.random.default_rng(3)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        m = matrix_from_quat(q)
        assert np.allclose(m @ m.T, np.eye(3), atol=1e-12)
        assert np.allclose(matrix_from_quat(quat_from_matrix(m)), m, atol=1e-12)
        d = rng.normal(size=3)
        assert np.allclose(matrix_from_quat(x_to(d)) @ [1, 0, 0], d / np.linalg.norm(d), atol=1e-12)
    r, v = np.array([7.0e6, 0.0, 0.0]), np.array([0.0, 7546.0, 0.0])
    h = hill_matrix(r, v)
    assert np.allclose(h, np.eye(3))                              # x radial, y along-track, z normal
    circ = orbit_points(r, np.array([0.0, np.sqrt(3.986004418e14 / 7.0e6), 0.0]))
    assert np.allclose(np.linalg.norm(circ, axis=1), 7.0e6, rtol=1e-9)
    assert len(orbit_points(r, np.array([0.0, 2e4, 0.0]))) == 0   # escape: no ellipse


def test_formation_scene_has_every_chaser():
    """Four members' topics (``/satN/orbit/...``): frames and entities per spacecraft."""
    pytest.importorskip('nav_msgs')
    from orbit_gnc.foxglove.scene import Scene, hill_matrix
    from orbit_gnc.ros import wire

    scene = Scene()
    r, v = np.array([6.9e6, 1.0e5, 2.0e4]), np.array([-100.0, 7500.0, 300.0])
    feeds = {}
    for n in range(1, 5):
        ns = f'sat{n}'
        for sig, typ in (('reference_eci', 'nav_msgs/msg/Odometry'), ('chaser_eci', 'nav_msgs/msg/Odometry'),
                         ('relative_state', 'nav_msgs/msg/Odometry'),
                         ('thrust_cmd', 'geometry_msgs/msg/WrenchStamped')):
            feeds[ns, sig] = scene.feed_for(ns, sig, typ)
    ref = wire.OdometryEncoder('eci', 'reference')
    cha = wire.OdometryEncoder('eci', 'chaser')
    rel = wire.OdometryEncoder('hill', 'chaser')
    thr = wire.WrenchEncoder('hill')
    rot = hill_matrix(r, v)
    for n in range(1, 5):
        ns, p_hill = f'sat{n}', np.array([100.0 * n, -50.0, 10.0])
        for k in range(3):
            t = 60_000_000_000 * k
            feeds[ns, 'reference_eci'](ref.pv(t, r, v))
            feeds[ns, 'chaser_eci'](cha.pv(t, r + rot @ p_hill, v))
            feeds[ns, 'relative_state'](rel.pv(t, -p_hill, (0, 0, 0)))   # sign ignored: ECI wins
            feeds[ns, 'thrust_cmd'](thr.encode(t, (0.01, 0.0, 0.0)))
    tfs = {tf.child_frame_id: tf for tf in sdk_decoded(scene.transforms(120_000_000_000)).transforms}
    assert {'hill', 'sat1/hill', 'sat4/hill', 'sat1/chaser', 'sat4/chaser'} <= set(tfs)
    for n in range(1, 5):
        c = tfs[f'sat{n}/chaser']
        assert c.parent_frame_id == f'sat{n}/hill'
        assert np.allclose([c.translation.x, c.translation.y, c.translation.z],
                           [100.0 * n, -50.0, 10.0], atol=1e-6)
    ids = {e.id for e in sdk_decoded(scene.chaser_update(120_000_000_000)).entities}
    assert {f'sat{n}/{what}' for n in range(1, 5) for what in ('trail', 'chaser')} <= ids


def test_shipped_layouts_are_the_generated_ones():
    from orbit_gnc.foxglove import layout

    for kind in layout.FILES:
        text = layout.path_of(kind).read_text(encoding='utf-8')
        assert text == layout.text(kind), f'{layout.FILES[kind]} is stale: python -m orbit_gnc.foxglove.layout'
        lay = json.loads(text)
        ids = set()

        def walk(node):
            if isinstance(node, str):
                ids.add(node)
            else:
                walk(node['first'])
                walk(node['second'])
        walk(lay['layout'])
        for tab in lay['configById'].get('Tab!members', {}).get('tabs', []):
            walk(tab['layout'])
        assert ids <= set(lay['configById']), kind
        assert any(i.startswith('3D!') for i in ids) and any(i.startswith('Plot!') for i in ids)
    from orbit_gnc_core.scenario import load_scenario
    assert layout.kind_for(load_scenario('leo_formation')) == 'formation'
    assert layout.kind_for(load_scenario('geo_approach')) == 'geo'
    assert layout.kind_for(load_scenario('leo_mpc')) == 'leo'
