"""``orbit-gnc bag play`` into a live orbit_mpc_node loses nothing, or counts what it loses.

The bag is the in-process LQR closed loop of ``leo_lqr`` (states and the
commands that answered them, ``test_bag_offline._trajectory_bag``). The player
itself subscribes the controller's answers (``--compare``) and compares each
with the recorded command of the same stamp; no recorder, no retry.

* ``--lockstep``: one state at a time, each waiting for its answer; every
  step answered and every command equal to the recorded one bit for bit
  (tolerance 0: the node runs the same core controller on the same float64
  state, which survives CDR unchanged); with ``--clock`` /clock carries the
  steps' header stamps.
* a timed replay with the controller stopped (SIGSTOP) for 0.5 s in the
  middle: the states pile up in the controller's reliable state queue. With a
  keep-all queue none is lost (every state answered, commands bit for bit);
  whatever the queue, every state left unanswered is counted by the controller
  (``states_skipped`` on /diagnostics) and the two counts agree.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from orbit_gnc.graph.testing import Observer, graph_env, private_domain, start_node, stop

from test_bag_offline import _trajectory_bag

pytestmark = pytest.mark.ros

STALL_S = 0.5
PAUSE_S = 2.0  # from the first answer to the stall, of a 10 s replay [s]


@pytest.fixture(scope='module')
def domain_id():
    pytest.importorskip('orbit_gnc.nodes.orbit_mpc_node')
    with private_domain() as d:
        yield d


def _player(env, bag, *args) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, '-m', 'orbit_gnc.cli.main', 'bag', 'play', str(bag),
                             '--topics', '/orbit/relative_state', '--wait', '60', '--json', *args],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _controller(env, tmp_path):
    return start_node('orbit_mpc_node', {'scenario': 'leo_lqr', 'controller': 'lqr',
                                         'diagnostics_period_s': 0.1}, env, tmp_path / 'mpc.log')


def _keep_all():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def test_lockstep_replay_equals_recorded_commands_bit_for_bit(domain_id, tmp_path):
    from rosgraph_msgs.msg import Clock
    _sc, traj = _trajectory_bag(tmp_path / 'bag', 'leo_lqr', 'lqr', 3000.0)   # 51 states
    stamps = [int(round(t * 1e9)) for t in traj.t_s] + [int(round(3000.0 * 1e9))]
    env = graph_env(domain_id)
    obs = Observer(domain_id, 'clock_observer')
    obs.record(Clock, '/clock', _keep_all())
    ctrl = _controller(env, tmp_path)
    try:
        play = _player(env, tmp_path / 'bag', '--lockstep', '--clock', '--compare',
                       '--tolerance', '0')
        obs.spin_until(lambda: play.poll() is not None, 180)
        out, err = play.communicate(timeout=30)
    finally:
        stop(ctrl)
        obs.close()
    assert play.returncode == 0, out + err + (tmp_path / 'mpc.log').read_text()
    rep = json.loads(out)
    assert rep['mode'] == 'lockstep' and rep['answer_topics'] == ['/orbit/thrust_cmd']
    assert rep['steps'] == rep['answered'] == 51 and rep['unanswered'] == 0
    assert rep['undelivered'] == 0 and rep['complete']
    c = rep['compare']['/orbit/thrust_cmd']
    assert c['count'] == 51 and c['identical'] and c['max_abs_diff'] == 0.0
    # --clock in lockstep: one /clock per step carrying its header stamp (sim time),
    # step 0 possibly more than once (resent until answered).
    clocks = [m.clock.sec * 1_000_000_000 + m.clock.nanosec for m in obs.inbox['/clock']]
    assert sorted(set(clocks)) == stamps and clocks == sorted(clocks)


def _skipped_after(obs, min_steps: int) -> int | None:
    """states_skipped of the controller's newest /diagnostics counting >= min_steps steps."""
    from orbit_gnc.ros.diagnostics import values_of
    for msg in reversed(obs.inbox.get('/diagnostics', [])):
        v = values_of(msg, 'orbit_mpc_node: controller')
        if v is not None and int(v['steps']) >= min_steps:
            return int(v['states_skipped'])
    return None


def test_stalled_controller_loses_no_state_or_counts_it(domain_id, tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import HistoryPolicy

    from orbit_gnc.ros.qos import DIAGNOSTICS_QOS, STATE_QOS

    _trajectory_bag(tmp_path / 'bag', 'leo_lqr', 'lqr', 59940.0)   # 1000 states, 1 ms apart
    env = graph_env(domain_id)
    obs = Observer(domain_id, 'stall_observer')
    # When each answer reached this process, by Fast DDS's reception timestamp [s]: under load
    # the observer's Python callbacks can run seconds behind the wire.
    arrivals = []
    obs.node.create_subscription(WrenchStamped, '/orbit/thrust_cmd',
                                 lambda m, info: arrivals.append(1e-9 * info['received_timestamp']),
                                 _keep_all())
    obs.record(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
    ctrl = _controller(env, tmp_path)
    play = None
    try:
        # rate 0.1: a state every 10 ms, 10 s in all; the stall holds back ~50 states. It comes
        # PAUSE_S after the first answer: by wall time, since the observer may lag the wire.
        play = _player(env, tmp_path / 'bag', '--rate', '0.1', '--compare')
        assert obs.spin_until(lambda: len(arrivals) >= 1, 120), (tmp_path / 'mpc.log').read_text()
        obs.spin_until(lambda: False, PAUSE_S)
        os.kill(ctrl.pid, signal.SIGSTOP)
        try:
            obs.spin_until(lambda: False, STALL_S)
        finally:
            os.kill(ctrl.pid, signal.SIGCONT)
        obs.spin_until(lambda: play.poll() is not None, 180)   # the answers keep arriving
        out, err = play.communicate(timeout=30)
        rep = json.loads(out)
        answered = rep['answered']
        assert obs.spin_until(lambda: _skipped_after(obs, answered) is not None, 30)
        skipped = _skipped_after(obs, answered)
    finally:
        if play is not None and play.poll() is None:
            play.kill()
        stop(ctrl)
        obs.close()
    log = (tmp_path / 'mpc.log').read_text()
    print(f"stall: {rep['answered']} answered, {rep['unanswered']} unanswered, "
          f"states_skipped {skipped}, STATE_QOS {STATE_QOS.history.name}")
    # The stall happened in the middle of the replay: a gap in the answers, answers after it.
    gaps = np.diff(arrivals)
    k = int(np.argmax(gaps))
    assert gaps[k] >= 0.8 * STALL_S and len(arrivals) - (k + 1) >= 100, (gaps[k], k, len(arrivals))
    assert rep['steps'] == 1000 and rep['undelivered'] == 0, err
    # Every state the controller did not answer is counted by it, and only those.
    assert rep['unanswered'] == skipped, (rep['unanswered'], skipped, log[-2000:])
    c = rep['compare']['/orbit/thrust_cmd']
    assert c['count'] == answered and c['identical'], c
    if STATE_QOS.history == HistoryPolicy.KEEP_ALL:   # lossless queue: nothing may be lost
        assert rep['unanswered'] == 0 and skipped == 0 and play.returncode == 0, (rep, log[-2000:])
    else:
        assert play.returncode == (0 if rep['unanswered'] == 0 else 3)


def test_state_skips_counts_gaps_and_old_states():
    """The counter every controller uses (no DDS): whole missing steps and late old states."""
    from orbit_gnc.nodes.skips import StateSkips

    warnings = []

    class Log:
        def warn(self, text, throttle_duration_sec=None):
            warnings.append(text)

    s = StateSkips(Log(), 60.0)
    s.answered(0, None)
    s.answered(60 * 10**9, 0)                  # one step: nothing skipped
    assert s.count == 0 and not warnings
    s.answered(240 * 10**9, 60 * 10**9)        # 120 s and 180 s never answered
    assert s.count == 2
    s.old(120 * 10**9, 240 * 10**9)            # an old state dropped
    assert s.count == 3 and s.log.suppressed == 1     # counted; its line within 5 s is not repeated
    assert warnings == ['2 state(s) between 60 s and 240 s never answered (not received or '
                        'incomplete); states_skipped=2']
