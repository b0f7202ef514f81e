"""Bag integrity (issue 9): CRCs on every read, `bag recover` of corrupted files,
bad metadata.yaml, `bag verify`, and a quiet exit when stdout is a closed pipe.

Most cases use a small bag written in-process (rclpy's CDR serializer, no DDS)
with many small chunks, so that a corrupted chunk sits between intact ones;
one module fixture records a real graph run (marked ``ros``). Gap cases are
built by rewriting a good bag with the ``mcap`` writer leaving messages out,
corruption cases by flipping bits inside a chunk's compressed bytes.
"""
from __future__ import annotations

import io
import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from orbit_gnc.bag.io.bag_reader import open_bag
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.mcap_bag_writer import BagWriter
from orbit_gnc.bag.io.recovery import recover_bag
from orbit_gnc.bag.io.topic_record import TopicRecord
from orbit_gnc.bag.io.type_hash import type_hash
from orbit_gnc.bag.io.verify import verify_bag

EXE = str(Path(sys.executable).parent / 'orbit-gnc')
QOS = [{'history': 'unknown', 'depth': 0, 'reliability': 'reliable', 'durability': 'volatile'}]
STEPS, DT_S = 20, 60
T0_NS = 1_700_000_000_000_000_000


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'orbit_gnc.cli.main', 'bag', *args],
                          capture_output=True, text=True, timeout=120)


def _type_name(cls) -> str:
    return f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}'


def _write_synthetic(folder: Path, steps: int = STEPS, members=('',)) -> Path:
    """A lockstep-like LEO bag: 6 plant topics k = 0..N, 2 controller topics k = 0..N-1,
    a final plant /diagnostics status (step, dt_s, n_steps), small chunks. With
    ``members`` (formation namespaces such as ``/sat1``), each ``/orbit/...`` topic once
    per member, one /clock and /diagnostics."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import AccelStamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from orbit_gnc_core.scenario import scenario_path
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    topics = [('/orbit/relative_state', Odometry), ('/orbit/reference_eci', Odometry),
              ('/orbit/chaser_eci', Odometry), ('/orbit/attitude', Odometry),
              ('/orbit/disturbance_accel', AccelStamped), ('/clock', Clock),
              ('/orbit/thrust_cmd', WrenchStamped), ('/orbit/torque_cmd', WrenchStamped),
              ('/diagnostics', DiagnosticArray)]
    topics = [(f'{ns}{t}' if t.startswith('/orbit/') else t, c)
              for ns in members for t, c in topics if ns == members[0] or t.startswith('/orbit/')]
    topics.sort(key=lambda tc: tc[0] == '/diagnostics')   # /diagnostics last, as written below
    w = BagWriter(folder, chunk_size_bytes=2500,
                  scenario={'name': 'leo_mpc', 'yaml': scenario_path('leo_mpc').read_text()})
    idx = {t: w.add_topic(TopicRecord(t, _type_name(c), QOS, type_hash(_type_name(c))))
           for t, c in topics}
    rnd = random.Random(7)
    for k in range(steps + 1):
        for t, cls in topics[:-1]:
            if cls is WrenchStamped and k == steps:
                continue
            m = cls()
            stamp = m.clock if cls is Clock else m.header.stamp
            stamp.sec = k * DT_S
            if cls is Odometry:
                m.pose.pose.position.x = rnd.uniform(-1e3, 1e3)
                m.twist.twist.linear.y = rnd.uniform(-1.0, 1.0)
            elif cls is WrenchStamped:
                m.wrench.force.x = rnd.uniform(-0.2, 0.2)
            w.write(idx[t], T0_NS + k * 1_000_000 + idx[t], serialize_message(m))
    diag = DiagnosticArray()
    diag.status = [DiagnosticStatus(name='orbit_sim_node: plant', values=[
        KeyValue(key='step', value=str(steps)), KeyValue(key='t_s', value=str(steps * DT_S)),
        KeyValue(key='dt_s', value=str(DT_S)), KeyValue(key='n_steps', value=str(steps)),
        KeyValue(key='run_state', value='complete')])]
    w.write(idx['/diagnostics'], T0_NS + (steps + 1) * 1_000_000, serialize_message(diag))
    w.close()
    return folder


def rewrite(src: Path, dst: Path, keep=lambda topic, msg: True, extra=(),
            chunk_size: int = 2500) -> Path:
    """Copy the bag ``src`` to ``dst/dst_0.mcap`` with the mcap writer, keeping only the
    messages where ``keep(topic, message)``; ``extra``: (topic, message) to append."""
    dst.mkdir(parents=True)
    out = dst / f'{dst.name}_0.mcap'
    with next(src.glob('*.mcap')).open('rb') as f, out.open('wb') as g:
        reader = make_reader(f)
        summary = reader.get_summary()
        w = Writer(g, chunk_size=chunk_size, compression=CompressionType.ZSTD,
                   enable_data_crcs=True)
        w.start(profile='ros2', library='test rewrite')
        sids = {i: w.register_schema(s.name, s.encoding, s.data)
                for i, s in summary.schemas.items()}
        cids = {c.topic: w.register_channel(c.topic, c.message_encoding, sids[c.schema_id],
                                            dict(c.metadata)) for c in summary.channels.values()}
        for md in reader.iter_metadata():
            if md.name != 'rosbag2':
                w.add_metadata(md.name, dict(md.metadata))
        for _s, ch, m in reader.iter_messages(log_time_order=True):
            if keep(ch.topic, m):
                w.add_message(cids[ch.topic], m.log_time, m.data, m.publish_time, m.sequence)
        for topic, m in extra:
            w.add_message(cids[topic], m.log_time, m.data, m.publish_time, m.sequence)
        w.finish()
    return dst


def chunk_indexes(path: Path):
    with path.open('rb') as f:
        return make_reader(f).get_summary().chunk_indexes


def flip_in_chunk(path: Path, number: int, bit: int = 2) -> int:
    """Flip one bit in the middle of chunk ``number``'s compressed data; return its offset."""
    ci = chunk_indexes(path)[number]
    data_start = ci.chunk_start_offset + ci.chunk_length - ci.compressed_size
    pos = data_start + ci.compressed_size // 2
    raw = bytearray(path.read_bytes())
    raw[pos] ^= 1 << bit
    path.write_bytes(bytes(raw))
    return ci.chunk_start_offset


def _content(bag_path: Path):
    bag = open_bag(bag_path)
    return ([(m.topic, m.log_time_ns, m.publish_time_ns, m.data) for m in bag.messages()],
            bag.metadata_record('orbit_gnc_scenario'),
            sorted((t.name, t.type_name, t.qos_text, t.count) for t in bag.topics.values()))


@pytest.fixture(scope='module')
def synth(tmp_path_factory) -> Path:
    return _write_synthetic(tmp_path_factory.mktemp('synth') / 'syn')


@pytest.fixture
def synth_copy(synth, tmp_path) -> Path:
    dst = tmp_path / 'syn'
    shutil.copytree(synth, dst)
    return dst


@pytest.fixture(scope='module')
def graph_bag(tmp_path_factory) -> Path:
    bag = tmp_path_factory.mktemp('graph') / 'run'
    res = subprocess.run([EXE, 'launch', 'leo_mpc', '--duration', '600', '--bag', str(bag)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    return bag


# -- verify ------------------------------------------------------------------

def test_verify_complete_synthetic(synth):
    rep = verify_bag(synth)
    assert rep.complete and rep.exit_code == 0, rep.format()
    assert rep.n_steps == STEPS and rep.dt_s == DT_S
    assert 'diagnostics' in rep.grid_source
    assert rep.crc_kinds == ['chunks', 'data section', 'summary']
    by = {t.topic: t for t in rep.topics}
    assert by['/orbit/relative_state'].stamps == STEPS + 1
    assert by['/orbit/thrust_cmd'].stamps == STEPS and not by['/orbit/thrust_cmd'].answers_final
    assert by['/diagnostics'].kind == 'other'
    text = rep.format()
    assert text.splitlines()[0].startswith(f'{synth}: complete')
    assert '/orbit/torque_cmd' in text and 't = 0 .. 1200 s' in text


@pytest.mark.ros
def test_verify_graph_run_complete_and_cli(graph_bag):
    rep = verify_bag(graph_bag)
    assert rep.complete, rep.format()
    assert rep.n_steps == 10 and rep.dt_s == 60.0
    res = _cli('verify', str(graph_bag))
    assert res.returncode == 0 and 'complete' in res.stdout.splitlines()[0], res.stdout


@pytest.mark.ros
def test_verify_graph_run_gap_in_commands(graph_bag, tmp_path):
    def keep(topic, m):
        if topic != '/orbit/thrust_cmd':
            return True
        sec = int.from_bytes(m.data[4:8], 'little', signed=True)
        return not 120 <= sec <= 240
    bad = rewrite(graph_bag, tmp_path / 'gap', keep)
    rep = verify_bag(bad)
    assert not rep.complete and not rep.corrupt and rep.exit_code == 3
    assert '/orbit/thrust_cmd: missing 3 stamps, t = 120 .. 240 s' in rep.lines, rep.format()
    res = _cli('verify', str(bad))
    assert res.returncode == 3 and '/orbit/thrust_cmd: missing 3 stamps' in res.stdout


def test_verify_formation_members(tmp_path):
    """Each member's /<ns>/orbit/... topics are checked on the plant's grid; one /clock."""
    bag = _write_synthetic(tmp_path / 'f', members=('/sat1', '/sat2'))
    rep = verify_bag(bag)
    assert rep.complete and rep.exit_code == 0, rep.format()
    by = {t.topic: t for t in rep.topics}
    assert {'/sat1/orbit/relative_state', '/sat2/orbit/thrust_cmd', '/clock'} <= set(by)
    assert by['/sat2/orbit/relative_state'].kind == 'plant'
    assert by['/sat2/orbit/relative_state'].stamps == STEPS + 1
    assert by['/sat1/orbit/thrust_cmd'].kind == 'control'
    assert by['/sat1/orbit/thrust_cmd'].stamps == STEPS
    assert '/orbit/relative_state' not in by
    gap = rewrite(bag, tmp_path / 'g', keep=lambda topic, m: not (
        topic == '/sat2/orbit/thrust_cmd' and (m.log_time - T0_NS) // 1_000_000 == 5))
    rep = verify_bag(gap)
    assert rep.exit_code == 3, rep.format()
    assert rep.lines == ['/sat2/orbit/thrust_cmd: missing 1 stamp, t = 300 s']


def test_verify_gaps_and_duplicates(synth, tmp_path):
    dup = []

    def keep(topic, m):
        sec = int.from_bytes(m.data[4:8], 'little', signed=True)
        if topic == '/orbit/relative_state' and sec == 300:
            dup.append((topic, m))          # resent state: same stamp twice
        if topic == '/clock' and sec == 1200:
            return False                    # last plant stamp t_N
        return not (topic == '/orbit/torque_cmd' and 60 <= sec <= 600)
    bad = rewrite(synth, tmp_path / 'g', keep)
    rep = verify_bag(bad)   # rewrite appends nothing yet: check gaps first
    assert rep.exit_code == 3, rep.format()
    assert rep.lines == ['/clock: missing 1 stamp, t = 1200 s',
                         '/orbit/torque_cmd: missing 10 stamps, t = 60 .. 600 s']
    shutil.rmtree(bad)
    ok = rewrite(synth, tmp_path / 'g', extra=dup)
    rep = verify_bag(ok)
    assert rep.complete, rep.format()
    assert {t.topic: t.duplicates for t in rep.topics}['/orbit/relative_state'] == 1
    assert '1 duplicate' in rep.format()


def test_verify_grid_fallbacks(synth, tmp_path):
    # no /diagnostics: N and dt from the stored scenario (leo_mpc: its own duration)
    nod = rewrite(synth, tmp_path / 'nod', lambda t, m: t != '/diagnostics')
    rep = verify_bag(nod)
    assert 'scenario' in rep.grid_source and rep.dt_s == 60.0
    # neither: median stamp spacing and the last state's step
    bare = tmp_path / 'bare'
    bare.mkdir()
    src = next(nod.glob('*.mcap'))
    with src.open('rb') as f, (bare / 'bare_0.mcap').open('wb') as g:
        reader = make_reader(f)
        summary = reader.get_summary()
        w = Writer(g, enable_data_crcs=True)
        w.start(profile='ros2', library='x')
        sids = {i: w.register_schema(s.name, s.encoding, s.data)
                for i, s in summary.schemas.items()}
        cids = {c.id: w.register_channel(c.topic, c.message_encoding, sids[c.schema_id],
                                         dict(c.metadata)) for c in summary.channels.values()}
        for _s, ch, m in reader.iter_messages():
            w.add_message(cids[ch.id], m.log_time, m.data, m.publish_time, m.sequence)
        w.finish()
    rep = verify_bag(bare)
    assert rep.complete, rep.format()
    assert 'median' in rep.grid_source and rep.n_steps == STEPS and rep.dt_s == 60.0


def test_verify_bad_argument_and_not_mcap(tmp_path):
    assert _cli('verify', str(tmp_path / 'missing')).returncode == 2
    junk = tmp_path / 'x.mcap'
    junk.write_bytes(b'not a bag at all\n' * 3)
    res = _cli('verify', str(junk))
    assert res.returncode == 1 and 'not an MCAP file' in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


# -- CRCs on every read ------------------------------------------------------

def test_chunk_flip_is_one_line_error_everywhere(synth_copy, tmp_path):
    path = next(synth_copy.glob('*.mcap'))
    assert len(chunk_indexes(path)) >= 6
    offset = flip_in_chunk(path, 3)
    with pytest.raises(BagError, match=rf'chunk 3 at byte {offset} \(log time [0-9.]+ \.\. '
                                       r'[0-9.]+ s, \d+ messages\): CRC mismatch'):
        open_bag(synth_copy)
    for sub in (['info', str(synth_copy)], ['info', '--no-sizes', str(synth_copy)],
                ['metrics', str(synth_copy)], ['export', str(synth_copy), '--csv',
                                               str(tmp_path / 'csv')],
                ['plot', str(synth_copy), '--out', str(tmp_path / 'fig')],
                ['compare', str(synth_copy), str(synth_copy)], ['play', str(synth_copy)]):
        res = _cli(*sub)
        assert res.returncode == 1, (sub, res.stdout, res.stderr)
        assert len(res.stderr.strip().splitlines()) == 1 and 'Traceback' not in res.stderr
        assert str(path) in res.stderr and f'chunk 3 at byte {offset}' in res.stderr, sub
    res = _cli('verify', str(synth_copy))
    assert res.returncode == 1 and f'chunk 3 at byte {offset}' in res.stdout
    assert 'CORRUPT' in res.stdout.splitlines()[0]


def test_chunk_crc_checked_without_data_crc(synth, tmp_path):
    """A bag from an older writer (no data-section CRC): chunk CRCs still catch a flip
    when the messages are read (reader API: open_bag / Bag.messages)."""
    old = tmp_path / 'old'
    old.mkdir()
    src = next(synth.glob('*.mcap'))
    with src.open('rb') as f, (old / 'old_0.mcap').open('wb') as g:
        reader = make_reader(f)
        summary = reader.get_summary()
        w = Writer(g, chunk_size=2500, enable_data_crcs=False)
        w.start(profile='ros2', library='old')
        sids = {i: w.register_schema(s.name, s.encoding, s.data)
                for i, s in summary.schemas.items()}
        cids = {c.id: w.register_channel(c.topic, c.message_encoding, sids[c.schema_id],
                                         dict(c.metadata)) for c in summary.channels.values()}
        for _s, ch, m in reader.iter_messages():
            w.add_message(cids[ch.id], m.log_time, m.data, m.publish_time, m.sequence)
        w.finish()
    path = old / 'old_0.mcap'
    offset = flip_in_chunk(path, 2)
    bag = open_bag(old)                         # summary CRC fine, data CRC absent
    with pytest.raises(BagError, match=f'chunk 2 at byte {offset}'):
        list(bag.messages())
    rep = verify_bag(old)
    assert rep.corrupt and any(f'chunk 2 at byte {offset}' in line for line in rep.lines)


def test_no_single_bit_flip_changes_data_silently(synth, tmp_path):
    """Flip one bit at 150 random places of the file (chunks, indexes, metadata, summary,
    footer): every read either fails with a one-line BagError or returns the same data."""
    src = next(synth.glob('*.mcap'))
    good = src.read_bytes()
    expected = _content(synth)
    rnd = random.Random(2024)
    work = tmp_path / 'f'
    shutil.copytree(synth, work)
    target = work / src.name
    silent, caught = [], 0
    for _ in range(150):
        pos, bit = rnd.randrange(len(good)), rnd.randrange(8)
        raw = bytearray(good)
        raw[pos] ^= 1 << bit
        target.write_bytes(bytes(raw))
        try:
            got = _content(work)
        except BagError as exc:
            assert '\n' not in str(exc)
            caught += 1
            continue
        if got != expected:
            silent.append(pos)
    assert silent == [], f'silently changed data after flips at {silent}'
    assert caught > 140


# -- recover -----------------------------------------------------------------

def test_recover_salvages_intact_chunks_and_names_the_dropped_one(synth_copy):
    path = next(synth_copy.glob('*.mcap'))
    before = open_bag(synth_copy).message_count
    chunks = chunk_indexes(path)
    offset = flip_in_chunk(path, 4)
    rep = recover_bag(synth_copy)
    assert rep.rebuilt == [path.name] and rep.intact == []
    assert len(rep.dropped) == 1, rep.dropped
    line = rep.dropped[0]
    assert line.startswith(f'{path.name}: chunk 4 at byte {offset} (log time ')
    lost = int(line.split(' messages)')[0].rsplit(', ', 1)[1])
    assert lost > 0 and rep.message_count == before - lost
    assert (synth_copy / f'{path.name}.broken').is_file()
    # every other chunk survived: readable, CRC-valid, gaps only where chunk 4 was
    assert len(chunks) >= 6
    vr = verify_bag(synth_copy)
    assert not vr.corrupt and vr.exit_code == 3, vr.format()
    assert open_bag(synth_copy).message_count == before - lost
    res = _cli('recover', str(synth_copy))
    assert res.returncode == 0 and 'intact' in res.stdout and 'dropped' not in res.stdout


def test_recover_cli_names_dropped_chunk_and_never_calls_it_intact(synth_copy):
    path = next(synth_copy.glob('*.mcap'))
    offset = flip_in_chunk(path, 1)
    res = _cli('recover', str(synth_copy))
    assert res.returncode == 0, res.stderr
    assert "intact none" in res.stdout
    assert f'dropped {path.name}: chunk 1 at byte {offset}' in res.stdout


def test_recover_summary_only_damage_keeps_every_message(synth_copy):
    path = next(synth_copy.glob('*.mcap'))
    before = open_bag(synth_copy).message_count
    raw = bytearray(path.read_bytes())
    raw[-60] ^= 0x10            # inside the summary section (summary offsets)
    path.write_bytes(bytes(raw))
    with pytest.raises(BagError, match='summary section CRC mismatch'):
        open_bag(synth_copy)
    rep = recover_bag(synth_copy)
    assert rep.rebuilt == [path.name] and rep.message_count == before
    assert verify_bag(synth_copy).complete


# -- metadata.yaml -----------------------------------------------------------

@pytest.mark.parametrize('content,why', [
    (bytes(range(256)) * 4, 'not UTF-8'),
    (b'rosbag2_bagfile_information: [unclosed\n', 'not valid YAML'),
    (b'- just\n- a list\n', "no 'rosbag2_bagfile_information'"),
    (b'rosbag2_bagfile_information:\n  relative_file_paths: [gone_0.mcap]\n', 'missing file'),
])
def test_bad_metadata_yaml_falls_back_with_one_line(synth_copy, content, why):
    meta = synth_copy / 'metadata.yaml'
    meta.write_bytes(content)
    for sub in ('info', 'metrics'):
        res = _cli(sub, str(synth_copy))
        assert res.returncode == 0, res.stderr
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and str(meta) in lines[0] and why in lines[0], lines
    res = _cli('verify', str(synth_copy))
    assert res.returncode == 1 and why in res.stdout
    res = _cli('recover', str(synth_copy))
    assert res.returncode == 0 and 'intact' in res.stdout
    assert _cli('verify', str(synth_copy)).returncode == 0


# -- closed stdout -----------------------------------------------------------

def test_closed_pipe_exits_quietly(synth):
    read_end, write_end = os.pipe()
    os.close(read_end)                      # like `| head` that already finished
    try:
        res = subprocess.run([EXE, 'bag', 'info', str(synth)], stdout=write_end,
                             stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(write_end)
    assert res.returncode == 141 and res.stderr == '', res.stderr


def test_broken_pipe_in_process(synth, monkeypatch):
    from orbit_gnc.cli import main as cli_main

    class Closed(io.TextIOBase):
        def write(self, _s):
            raise BrokenPipeError(32, 'Broken pipe')

        def flush(self):
            raise BrokenPipeError(32, 'Broken pipe')

        def fileno(self):
            raise io.UnsupportedOperation('fileno')
    monkeypatch.setattr(sys, 'stdout', Closed())
    assert cli_main.main(['bag', 'verify', str(synth)]) == cli_main.EXIT_BROKEN_PIPE


def _stamp_s(data: bytes) -> float:
    import struct
    sec, nsec = struct.unpack_from('<iI', data, 4)
    return sec + nsec * 1e-9


def test_verify_record_cut_before_the_final_report(synth, tmp_path):
    """A recorder killed mid-run: its last plant report is not final; N is what was planned."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from mcap.records import Message
    from rclpy.serialization import serialize_message

    diag = DiagnosticArray()
    diag.status = [DiagnosticStatus(name='orbit_sim_node: plant', values=[
        KeyValue(key='step', value='10'), KeyValue(key='dt_s', value=str(DT_S)),
        KeyValue(key='n_steps', value=str(STEPS)), KeyValue(key='run_state', value='running')])]
    late = Message(channel_id=0, sequence=0, log_time=T0_NS + 10**9, publish_time=T0_NS + 10**9,
                   data=serialize_message(diag))
    cut = rewrite(synth, tmp_path / 'cut',
                  lambda t, m: t != '/diagnostics' and (t == '/rosout' or _stamp_s(m.data) <= 10 * DT_S),
                  extra=[('/diagnostics', late)])
    rep = verify_bag(cut)
    assert not rep.complete and rep.exit_code == 3
    # the stale report said step 10; the plan (its n_steps, the stored scenario) is longer
    assert rep.n_steps >= STEPS and 'planned' in ' '.join(rep.notes)
    # Nothing of the run at all (a file cut inside its first chunk, then recovered): not complete.
    empty = rewrite(synth, tmp_path / 'empty', lambda t, m: False)
    rep = verify_bag(empty)
    assert not rep.complete and any('nothing of the run' in ln for ln in rep.lines), rep.format()
