"""Faults injected into real `orbit-gnc launch` runs: real processes, real signals.

Each test waits for events (the plant stepping, the run ending), never for a
fixed time, so they hold on a loaded two-core machine. See also
bench/fault_matrix.py (the whole matrix, with a table) and docs/fault_matrix.md.
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from orbit_gnc.graph.testing import pids_with, private_domain, wait_until
from orbit_gnc.ros.trajectory_log import load_result

EXE = str(Path(sys.executable).parent / 'orbit-gnc')
LONG_S = 600000.0  # 10,000 lockstep steps of 60 s
# The long runs fly the paper's MPC: the paper's LQR baseline (leo_lqr, saturated by the plant)
# diverges, and its chaser meets the ground at step 9,814, where the plant now stops the run
# (rc 1, 'plant state failed'); before, such a run went on with a chaser inside the Earth.
LONG_SCENARIO = 'leo_mpc'
# ... but not where control must resume after the kill. The test kills the controller as soon as
# the plant steps, and on a loaded machine that lands in the paper's saturated first minutes: one
# coasted step at any of steps 0-13 sends the paper's MPC 1e7 m away (in process; from step 14 on
# it converges; docs/leo_stable_mpc.md), and a CI run met the ground at step 6,539. The stable
# form converges after a coasted step anywhere, so the respawn test flies it.
RESUME_SCENARIO = 'leo_mpc_stable'
RESUMED_M = 1.0  # the stable form ends within mm of the reference after 10,000 steps (docs/leo_stable_mpc.md)
# An intrusion makes the plant coast for thousands of steps (the foreign writer's 20 s lease),
# and the chaser drifts: from the paper's 1 km start hundreds of km along-track, from rest at the
# reference about 12 km (drag on the chaser, none on the reference). The paper's MPC, resuming
# 12 km out, lowers the chaser into the ground (plant state failed at step 4,912 of this test,
# rc 1; in process from that state: step 1,501). The stable form converges from there (6 mm
# after 8,000 steps), so the intrusion test flies it, from rest: the run tests the refusal and that
# control resumes once the intruder has left.
AT_REST = {'extends': 'leo_mpc_stable', 'name': 'leo_mpc_stable_at_rest',
           'initial_state_hill': {'position_m': [0.0, 0.0, 0.0], 'velocity_m_s': [0.0, 0.0, 0.0]}}


def _at_rest_scenario(tmp_path) -> str:
    import yaml
    path = tmp_path / 'leo_mpc_stable_at_rest.yaml'
    path.write_text(yaml.safe_dump(AT_REST))
    return str(path)


INTRUSION_S = 2.0  # how long the stray publisher sends [s]
# The run must outlast the intrusion: 10,000 steps can end before the intruder leaves on a fast
# host (docs/fault_matrix.md), so the intrusion run is 5 times as long.
INTRUSION_RUN_S = 5 * LONG_S


def _launch(tmp_path, *args, run='run'):
    run_dir = tmp_path / run
    cmd = [EXE, 'launch', *args, '--json', '--run-dir', str(run_dir)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, run_dir


def _wait_stepping(run_dir, proc, timeout_s=120):
    log = run_dir / 'logs' / 'orbit_sim_node.log'
    ok = wait_until(lambda: proc.poll() is not None or (
        log.exists() and 'graph complete: stepping' in log.read_text(errors='replace')), timeout_s)
    assert ok and proc.poll() is None, 'the plant never started stepping'


def _node_pid(run_dir, node):
    pids = [p for p in pids_with(f'bin/{node}') if str(run_dir) in Path(f'/proc/{p}/cmdline')
            .read_bytes().decode(errors='replace')]
    assert pids, f'{node} not running'
    return pids[0]


def _finish(proc, timeout_s=300):
    out, err = proc.communicate(timeout=timeout_s)
    return proc.returncode, (json.loads(out) if out.strip().startswith('{') else None), err


def _no_tracebacks(run_dir):
    for log in (run_dir / 'logs').glob('*.log'):
        text = log.read_text(errors='replace')
        assert 'Traceback' not in text, f'{log.name}:\n{text[-3000:]}'


@pytest.mark.ros
@pytest.mark.parametrize('respawn', [False, True], ids=['no_respawn', 'respawn'])
def test_controller_killed_lockstep_run_goes_on(tmp_path, respawn):
    extra = ['--respawn'] if respawn else []
    scenario = RESUME_SCENARIO if respawn else LONG_SCENARIO
    proc, run_dir = _launch(tmp_path, scenario, '--duration', str(LONG_S), *extra)
    _wait_stepping(run_dir, proc)
    os.kill(_node_pid(run_dir, 'orbit_mpc_node'), signal.SIGKILL)
    rc, summary, err = _finish(proc)
    assert rc == 3, err
    assert 'orbit_mpc_node killed by SIGKILL' in err and 'DEGRADED' in err
    assert summary['steps'] == 10000 and summary['status'] == 'degraded'
    assert summary['lost_nodes'] == 'orbit_mpc_node'
    r = load_result(run_dir / 'result.json')
    if respawn:
        # Simulated time holds while the respawn is awaited (respawn_wait_s), however long the
        # restart takes on a loaded machine: only the steps before the plant saw the node
        # leave (lost_wait_s each, a few seconds' worth) may coast.
        assert 'orbit_mpc_node respawned' in err and summary['respawns'] >= 1
        assert summary['coast_steps'] < 200
        u = np.asarray(r['u_hill_N'])
        zero = np.flatnonzero(np.all(u == 0.0, axis=1))
        assert np.any(u[-100:] != 0.0), (f'no thrust after the respawn: {summary}, zero-thrust '
                                         f'steps {zero[:5]}..{zero[-5:]} of {len(zero)}\n{err}')
        final_m = float(np.linalg.norm(np.asarray(r['x_hill'])[-1, :3]))
        assert final_m < RESUMED_M, f'control resumed but did not converge: {final_m:.3g} m'
    else:
        assert summary['respawns'] == 0 and summary['coast_steps'] > 0
        assert np.all(np.asarray(r['u_hill_N'])[-100:] == 0.0)  # coasting to the end
    _no_tracebacks(run_dir)


@pytest.mark.ros
def test_controller_killed_realtime_run_goes_on(tmp_path):
    proc, run_dir = _launch(tmp_path, 'leo_lqr', '--rate', '6000', '--duration', '30000')  # 500 steps
    _wait_stepping(run_dir, proc)
    os.kill(_node_pid(run_dir, 'orbit_mpc_node'), signal.SIGKILL)
    rc, summary, err = _finish(proc)
    assert rc == 3, err
    assert summary['steps'] == 500 and summary['coast_steps'] > 0
    assert summary['lost_nodes'] == 'orbit_mpc_node'
    _no_tracebacks(run_dir)


@pytest.mark.ros
def test_recorder_killed_run_completes_and_bag_is_recovered(tmp_path):
    bag = tmp_path / 'bag'
    proc, run_dir = _launch(tmp_path, LONG_SCENARIO, '--duration', str(LONG_S), '--bag', str(bag))
    _wait_stepping(run_dir, proc)
    os.kill(_node_pid(run_dir, 'mcap_recorder_node'), signal.SIGKILL)
    rc, summary, err = _finish(proc)
    assert rc == 3, err
    assert 'mcap_recorder_node killed by SIGKILL' in err and 'recovered' in err
    assert summary['steps'] == 10000 and summary['bag_complete'] is False
    info = subprocess.run([EXE, 'bag', 'info', str(bag)], capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    _no_tracebacks(run_dir)


@pytest.mark.ros
def test_recorder_paused_loses_nothing(tmp_path):
    """SIGSTOP the recorder for 1 s: the lockstep plant waits for it, the bag is complete."""
    bag = tmp_path / 'bag'
    proc, run_dir = _launch(tmp_path, LONG_SCENARIO, '--duration', str(LONG_S), '--bag', str(bag))
    _wait_stepping(run_dir, proc)
    pid = _node_pid(run_dir, 'mcap_recorder_node')
    os.kill(pid, signal.SIGSTOP)
    try:
        time.sleep(1.0)  # the fault: the recorder paused for 1 s
    finally:
        os.kill(pid, signal.SIGCONT)
    rc, summary, err = _finish(proc)
    assert rc == 0, err
    assert summary['bag_complete'] is True and summary['dropped_messages'] == 0
    verify = subprocess.run([EXE, 'bag', 'verify', str(bag)], capture_output=True, text=True)
    assert verify.returncode == 0 and 'complete' in verify.stdout, verify.stdout + verify.stderr
    _no_tracebacks(run_dir)


@pytest.mark.ros
def test_intruding_publisher_is_refused_and_reported(tmp_path):
    from geometry_msgs.msg import WrenchStamped

    from orbit_gnc.graph.testing import Observer
    from orbit_gnc.ros.qos import COMMAND_QOS

    with private_domain() as domain:
        proc, run_dir = _launch(tmp_path, _at_rest_scenario(tmp_path), '--duration', str(INTRUSION_RUN_S),
                                '--domain-id', str(domain))
        _wait_stepping(run_dir, proc)
        obs = Observer(domain, 'stray_commander')
        try:
            pub = obs.node.create_publisher(WrenchStamped, '/orbit/thrust_cmd', COMMAND_QOS)
            msg = WrenchStamped()
            msg.header.frame_id = 'hill'
            msg.wrench.force.x = -0.2
            assert obs.spin_until(lambda: pub.get_subscription_count() > 0, 60)
            end = time.monotonic() + INTRUSION_S  # the fault's length, not a wait for an event

            def intrude():
                pub.publish(msg)
                return time.monotonic() > end

            obs.spin_until(intrude, 30)
        finally:
            obs.close()  # the intruder leaves; the run must finish under its own controller
        rc, summary, err = _finish(proc)
    assert rc == 3, err
    assert 'stray_commander' in summary['intruders']
    r = load_result(run_dir / 'result.json')
    assert r['commands']['position']['rejected_unauthorized'] > 0
    # Once it left, the plant obeyed its own controller again (coasting applies no thrust). The
    # refused steps were paced by the controller's refused answers, so no backlog of states was
    # answered stale afterwards (unpaced, about as many stale answers as coasted steps).
    u = np.asarray(r['u_hill_N'])
    assert np.all(np.abs(u[-len(u) // 10:]).sum(axis=1) > 0), 'control did not resume'
    cmds = r['commands']['position']
    assert cmds['rejected_stale'] <= max(10, summary['coast_steps'] // 10), (cmds, summary['coast_steps'])
    assert 'unexpected' in err
    _no_tracebacks(run_dir)


@pytest.mark.ros
def test_launch_refuses_a_domain_that_holds_a_graph(tmp_path):
    with private_domain() as domain:
        first, run_dir = _launch(tmp_path, LONG_SCENARIO, '--duration', str(100 * LONG_S), '--domain-id',
                                 str(domain))
        _wait_stepping(run_dir, first)
        second = subprocess.run([EXE, 'launch', 'leo_lqr', '--duration', '600', '--domain-id', str(domain)],
                                capture_output=True, text=True, timeout=120)
        assert first.poll() is None, 'the first run ended before the second was tried'
        assert second.returncode == 2
        assert second.stderr.count('\n') == 1 and 'in use by' in second.stderr and '/orbit_sim_node' in second.stderr
        first.send_signal(signal.SIGINT)
        rc, summary, err = _finish(first)
    assert rc == 130, err
    assert 'commands refused' not in err and 'DEGRADED' not in err  # the first run did not notice


@pytest.mark.ros
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
@pytest.mark.parametrize('moment', ['startup', 'midrun', 'end'])
def test_signal_stops_everything_cleanly(tmp_path, sig, moment):
    proc, run_dir = _launch(tmp_path, LONG_SCENARIO, '--duration', str(100 * LONG_S if moment != 'end' else 6000.0))
    log = run_dir / 'logs' / 'orbit_sim_node.log'
    if moment == 'startup':
        wait_until(lambda: log.exists(), 60)
    elif moment == 'midrun':
        _wait_stepping(run_dir, proc)
    else:  # as the plant finishes
        wait_until(lambda: proc.poll() is not None or (log.exists() and 'run complete' in log.read_text()), 120)
    proc.send_signal(sig)
    rc, _, err = _finish(proc)
    if moment == 'end':
        assert rc in (130, 0), err  # 0: the run had already ended
    else:
        assert rc == 130, err  # a million steps: the signal, not the end, stopped it
    assert wait_until(lambda: not pids_with(str(run_dir)), 30), 'node processes left behind'
    _no_tracebacks(run_dir)


@pytest.mark.ros
def test_temporary_run_folders_are_removed(tmp_path):
    tmp = Path(tempfile.gettempdir())
    before = set(tmp.glob('orbit_gnc_run_*'))
    out = subprocess.run([EXE, 'launch', 'leo_lqr', '--duration', '600', '--json'], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)  # stdout is the JSON alone
    assert 'trajectory' not in summary
    assert set(tmp.glob('orbit_gnc_run_*')) <= before
