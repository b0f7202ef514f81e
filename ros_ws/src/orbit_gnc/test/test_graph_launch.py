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
