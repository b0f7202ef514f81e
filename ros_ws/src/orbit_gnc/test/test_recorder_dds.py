"""mcap_recorder_node over real DDS: record, SIGINT/SIGTERM/SIGKILL, replay.

Each test uses its own leased ROS_DOMAIN_ID (test_bag_support.ros_env) with
localhost-only discovery, and waits on discovery (the publisher starts only
once the recorder matched every topic) instead of fixed sleeps.
"""
from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import pytest

from orbit_gnc.bag.io.bag_reader import open_bag
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.recovery import recover_bag

from test_bag_offline import read_all_readers
from test_bag_support import cli_cmd, publisher_cmd, recorder_cmd, ros_env, stop

pytestmark = pytest.mark.ros
ONLY_TEST_TOPICS = 'topic_regex:=^/(orbit/|clock$|diagnostics$)'


def _env() -> dict[str, str]:
    return ros_env()   # a leased domain of its own (test_bag_support.ros_env)


def _publish(env, count: int, rate_hz: float, *extra: str, timeout_s: float = 120) -> dict:
    res = subprocess.run(publisher_cmd(count, rate_hz, *extra), env=env, capture_output=True,
                         text=True, timeout=timeout_s)
    assert res.returncode == 0, res.stdout + res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def _record(env, bag: Path, *params: str) -> subprocess.Popen:
    return subprocess.Popen(recorder_cmd(bag, ONLY_TEST_TOPICS, *params), env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """One 400-frame recording of the five contract topics (SIGINT at the end)."""
    env = _env()
    bag = tmp_path_factory.mktemp('rec') / 'run'
    rec = _record(env, bag)
    try:
        sent = _publish(env, 400, 400.0)
    finally:
        code = stop(rec, signal.SIGINT)
    out = rec.stdout.read()
    assert code == 0, out
    return bag, sent['counts'], out


def test_record_counts_and_interop(recorded):
    bag, sent, _ = recorded
    counts = read_all_readers(bag)
    for topic, n in sent.items():
        if topic == '/diagnostics':      # best effort by contract: may drop, never invent
            assert 0.9 * n <= counts[topic] <= n
        else:
            assert counts[topic] == n, topic
    b = open_bag(bag)
    assert b.topics['/diagnostics'].qos_text.count('best_effort') == 1
    assert 'reliable' in b.topics['/orbit/relative_state'].qos_text
    assert b.topics['/orbit/relative_state'].type_hash.startswith('RIHS01_')


def test_sigterm_finalises_with_scenario_and_topic_list(tmp_path):
    env = _env()
    bag = tmp_path / 'term'
    rec = subprocess.Popen(recorder_cmd(bag, 'scenario_yaml:=leo_lqr',
                                        'topics:=[/orbit/relative_state,/orbit/thrust_cmd]'),
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        _publish(env, 100, 200.0, '--topics', '/orbit/relative_state,/orbit/thrust_cmd')
        # /clock is published too but must not be recorded (not in the list).
    finally:
        code = stop(rec, signal.SIGTERM)
    assert code == 0, rec.stdout.read()
    assert (bag / 'metadata.yaml').is_file()
    b = open_bag(bag)
    assert set(b.topics) == {'/orbit/relative_state', '/orbit/thrust_cmd'}
    assert b.metadata_record('orbit_gnc_scenario')['name'] == 'leo_lqr'
    assert 'extends' in b.metadata_record('orbit_gnc_scenario')['yaml']


def test_invalid_parameter_is_refused_in_one_line(tmp_path):
    env = _env()
    res = subprocess.run(recorder_cmd(tmp_path / 'x', 'compression:=brotli'), env=env,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2
    assert "'compression'" in res.stderr and 'brotli' in res.stderr
    assert 'Traceback' not in res.stderr
    res = subprocess.run(recorder_cmd(tmp_path / 'y', 'chunk_size:=12'), env=env,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and 'chunk_size' in res.stderr and 'Traceback' not in res.stderr


def test_sigkill_leaves_readable_bag_and_recover(tmp_path):
    env = _env()
    bag = tmp_path / 'killed'
    rec = _record(env, bag, 'chunk_size:=8192', 'chunk_interval:=0.2')
    pub = subprocess.Popen(publisher_cmd(3000, 500.0), env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 90
        mcap = bag / 'killed_0.mcap'
        # Kill once a few chunks are on disk (the recorder is mid-run).
        while time.monotonic() < deadline and (not mcap.exists() or mcap.stat().st_size < 60_000):
            time.sleep(0.05)
        rec.send_signal(signal.SIGKILL)
        rec.wait(timeout=30)
    finally:
        stop(pub, signal.SIGINT)
        stop(rec, signal.SIGKILL)
    assert not (bag / 'metadata.yaml').exists()
    with pytest.raises(BagError, match='truncated'):
        open_bag(bag)
    partial = open_bag(bag, allow_partial=True)
    assert partial.message_count > 0
    rep = recover_bag(bag)
    assert rep.rebuilt == ['killed_0.mcap']
    counts = read_all_readers(bag)
    assert sum(counts.values()) == partial.message_count == rep.message_count
    res = subprocess.run(cli_cmd('bag', 'info', str(bag)), capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0 and 'Messages:' in res.stdout


def test_play_to_a_subscriber_reproduces_the_bag(recorded, tmp_path):
    bag_a, _, _ = recorded
    env = _env()
    bag_b = tmp_path / 'replayed'
    rec = _record(env, bag_b)
    try:
        res = subprocess.run(cli_cmd('bag', 'play', str(bag_a), '--rate', '2', '--wait', '60'), env=env, capture_output=True, text=True,
                             timeout=120)
    finally:
        code = stop(rec, signal.SIGINT)
    assert res.returncode == 0, res.stderr
    assert code == 0
    a, b = open_bag(bag_a), open_bag(bag_b)
    for topic in ('/orbit/relative_state', '/orbit/thrust_cmd', '/clock',
                  '/orbit/disturbance_accel'):
        da = [m.data for m in a.messages({topic})]
        db = [m.data for m in b.messages({topic})]
        assert da == db, topic           # same bytes, same order, nothing lost
    # QoS kept: the replayed best-effort topic is offered best effort again
    assert 'best_effort' in b.topics['/diagnostics'].qos_text
    # timing: the replay spans about half the recorded time (rate 2)
    span_a = (a.end_ns - a.start_ns) * 1e-9
    span_b = (b.end_ns - b.start_ns) * 1e-9
    assert 0.3 * span_a <= span_b <= 0.5 * span_a + 1.0


def test_play_clock_publishes_sim_time(recorded, tmp_path):
    """--clock carries the headers' time base (issue 12), not the recorder's wall clock."""
    bag_a, _, _ = recorded
    env = _env()
    bag_b = tmp_path / 'clocked'
    rec = subprocess.Popen(recorder_cmd(bag_b, 'topics:=[/clock,/orbit/thrust_cmd]'), env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        res = subprocess.run(cli_cmd('bag', 'play', str(bag_a), '--topics', '/orbit/thrust_cmd',
                                     '--clock', '200', '--wait', '60'),
                             env=env, capture_output=True, text=True, timeout=120)
    finally:
        stop(rec, signal.SIGINT)
    assert res.returncode == 0, res.stderr
    from orbit_gnc.bag.io.decode import decode
    a = open_bag(bag_a)
    clocks = [decode(m.data, m.type_name).clock for m in open_bag(bag_b).messages({'/clock'})]
    ns = [c.sec * 1_000_000_000 + c.nanosec for c in clocks]
    assert len(ns) >= 20                       # ~1 s of bag time at 200 Hz
    assert ns == sorted(ns)                    # monotonic
    # Sim time: the header stamps of every stamped topic of the bag (0 .. 3.99 s here),
    # also those not played (--topics), never the log time (the recorder's wall clock).
    stamps = [decode(m.data, m.type_name).header.stamp for m in a.messages({'/orbit/relative_state'})]
    stamps = [s.sec * 1_000_000_000 + s.nanosec for s in stamps]
    assert min(stamps) <= ns[0] and ns[-1] == max(stamps)
    assert ns[-1] < a.start_ns


def test_play_shows_progress_on_a_terminal_only(recorded):
    """A progress bar on stderr when it is a terminal (here: ``script``'s pty), none with
    --quiet or when stderr is a pipe."""
    import shlex
    import shutil
    bag_a, _, _ = recorded
    env = _env()
    cmd = cli_cmd('bag', 'play', str(bag_a), '--rate', '20', '--wait', '0')
    piped = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert piped.returncode == 0 and 'play:' not in piped.stderr
    if shutil.which('script') is None:
        pytest.skip('no `script` to give the player a terminal')
    for quiet in (False, True):
        line = shlex.join(cmd + (['--quiet'] if quiet else []))
        tty = subprocess.run(['script', '-qec', line, '/dev/null'], env=env, capture_output=True,
                             text=True, timeout=120)
        assert tty.returncode == 0, tty.stdout
        assert ('play:' in tty.stdout) is not quiet and ('msg' in tty.stdout) is not quiet
