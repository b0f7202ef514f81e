"""`orbit-gnc launch`: metrics printed, clean shutdown on completion and Ctrl-C, no orphans."""
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from orbit_gnc.graph.testing import pids_with, wait_until

EXE = str(Path(sys.executable).parent / 'orbit-gnc')


def _launch(run_dir, *extra):
    return subprocess.Popen([EXE, 'launch', 'leo_lqr', '--run-dir', str(run_dir), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


@pytest.mark.ros
def test_launch_completes_prints_metrics_and_leaves_no_process(tmp_path):
    proc = _launch(tmp_path / 'run', '--duration', '3000')
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    for key in ('settle_time_s', 'peak_force_N', 'delta_v_m_s', 'min_radial_m', 'domain_id'):
        assert key in out
    assert pids_with(str(tmp_path / 'run')) == []


@pytest.mark.ros
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGKILL])
def test_interrupted_launch_leaves_no_orphans(tmp_path, sig):
    """Ctrl-C stops every node; even a launcher killed outright takes its nodes with it."""
    run_dir = tmp_path / 'run'
    # Real time at 10x with 60 s steps: it would run for hours.
    proc = _launch(run_dir, '--rate', '10', '--duration', '100000')
    marker = str(run_dir)
    nodes = wait_until(lambda: len(pids_with(marker)) >= 2 and pids_with(marker), timeout_s=120)
    assert nodes, 'nodes did not start'
    log = run_dir / 'logs' / 'orbit_sim_node.log'
    assert wait_until(lambda: log.exists() and 'stepping' in log.read_text(), timeout_s=120)
    os.kill(proc.pid, sig)
    proc.communicate(timeout=120)
    assert wait_until(lambda: pids_with(marker) == [], timeout_s=60), pids_with(marker)


@pytest.mark.ros
def test_launch_with_bag_records_every_step(tmp_path):
    import yaml

    bag = tmp_path / 'bag'
    proc = _launch(tmp_path / 'run', '--duration', '3000', '--bag', str(bag))
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {t['topic_metadata']['name']: t['message_count'] for t in meta['topics_with_message_count']}
    steps = 3000 // 60
    assert counts['/orbit/relative_state'] == steps + 1  # t_0 .. t_N
    assert counts['/orbit/thrust_cmd'] >= steps
    for topic in ('/clock', '/orbit/chaser_eci', '/orbit/reference_eci', '/orbit/disturbance_accel'):
        assert counts[topic] == steps + 1, topic
    assert '/orbit/attitude' not in counts   # the LEO plant has no attitude model: no fake topic
    assert pids_with(str(tmp_path / 'run')) == []


@pytest.mark.ros
def test_real_time_starts_its_clock_once_the_controller_has_answered(tmp_path):
    """Real time at 5000x (12 ms steps): the plant used to start its clock at once, so the
    paper's MPC missed its first steps while it warmed up (coasted), and one lost first command
    sends it 1,300 km away. The clock now starts when every controller has answered t_0."""
    from orbit_gnc.ros.trajectory_log import load_result
    run_dir = tmp_path / 'run'
    proc = subprocess.Popen([EXE, 'launch', 'leo_mpc', '--run-dir', str(run_dir), '--rate', '5000',
                             '--duration', '6000'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    out, err = proc.communicate(timeout=300)
    r = load_result(run_dir / 'result.json')
    assert r['mode'] == 'realtime' and r['steps'] == 100, err
    first = [list(u) for u in r['u_hill_N'][:2]]
    assert all(any(v != 0.0 for v in u) for u in first), (first, err)   # steps 0 and 1 under control
    log = (run_dir / 'logs' / 'orbit_sim_node.log').read_text()
    assert 'no first command' not in log
