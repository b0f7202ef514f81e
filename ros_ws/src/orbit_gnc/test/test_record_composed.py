"""The recorder composed into the plant's process (``launch --bag B --record-composed``).

The same bag as a recorder process of its own, message for message; a clean stop
finalises it; a killed plant leaves a bag that is recovered; bad use is refused.
Real processes and real signals (see orbit_gnc.ros.composition).
"""
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from orbit_gnc.graph.bringup import RunOptions, run_graph
from orbit_gnc.graph.testing import pids_with, private_domain, wait_until

EXE = str(Path(sys.executable).parent / 'orbit-gnc')
DURATION_S = 6000.0   # 100 MPC steps of 60 s
LONG_S = 600000.0     # 10,000 LQR steps: long enough to be stopped mid-run
# Per-step topics: their bytes are the plant's and the controller's data, no wall time in them.
PER_STEP = ('/clock', '/orbit/relative_state', '/orbit/reference_eci', '/orbit/chaser_eci',
            '/orbit/disturbance_accel', '/orbit/thrust_cmd')


def _per_step_messages(bag: Path) -> dict:
    from orbit_gnc.bag.io.bag_reader import open_bag

    out = {t: [] for t in PER_STEP}
    for m in open_bag(bag).messages(set(PER_STEP)):
        out[m.topic].append(m.data)
    return out


@pytest.fixture(scope='module')
def domain_id():
    with private_domain() as d:
        yield d


@pytest.mark.ros
def test_composed_bag_equals_a_recorder_process_bag(domain_id, tmp_path):
    from orbit_gnc.bag.io.verify import verify_bag

    runs = {}
    for mode in ('process', 'composed'):
        bag = tmp_path / f'bag_{mode}'
        res = run_graph(RunOptions('leo_mpc', DURATION_S, domain_id=domain_id, bag=str(bag),
                                   record_composed=mode == 'composed',
                                   run_dir=str(tmp_path / f'run_{mode}'), timeout_s=300))
        assert res.returncode == 0, (res.degraded, (res.run_dir / 'logs').as_posix())
        assert res.verify is not None and res.verify.complete, res.verify.format()
        assert verify_bag(bag).complete
        runs[mode] = (res, _per_step_messages(bag))
    (rp, bag_p), (rc, bag_c) = runs['process'], runs['composed']
    procs = set(rc.exit_codes)
    assert 'mcap_recorder_node' not in procs and 'mcap_recorder_node' in set(rp.exit_codes)
    for topic in PER_STEP:
        assert len(bag_c[topic]) == 101, topic   # t = 0 .. 6000 s, every 60 s
        assert bag_c[topic] == bag_p[topic], topic
    assert np.array_equal(np.asarray(rc.result['x_hill']), np.asarray(rp.result['x_hill']))


def _launch(tmp_path, *args):
    run_dir = tmp_path / 'run'
    cmd = [EXE, 'launch', *args, '--json', '--run-dir', str(run_dir)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), run_dir


def _wait_stepping(run_dir, proc):
    log = run_dir / 'logs' / 'orbit_sim_node.log'
    ok = wait_until(lambda: proc.poll() is not None or (
        log.exists() and 'graph complete: stepping' in log.read_text(errors='replace')), 120)
    assert ok and proc.poll() is None, 'the plant never started stepping'


def _plant_pid(run_dir):
    pids = [p for p in pids_with('bin/orbit_sim_node')
            if str(run_dir) in Path(f'/proc/{p}/cmdline').read_bytes().decode(errors='replace')]
    assert pids, 'orbit_sim_node not running'
    return pids[0]


def _start_long_composed_run(tmp_path):
    """A long composed-recorder launch, returned once the plant steps: (bag, process, run dir)."""
    bag = tmp_path / 'bag'
    proc, run_dir = _launch(tmp_path, 'leo_lqr', '--duration', str(LONG_S), '--bag', str(bag),
                            '--record-composed')
    _wait_stepping(run_dir, proc)
    return bag, proc, run_dir


@pytest.mark.ros
def test_sigint_mid_run_finalises_the_composed_bag(tmp_path):
    """Ctrl-C of the launch mid-run: the plant stops in order, the recorder closes its bag."""
    bag, proc, run_dir = _start_long_composed_run(tmp_path)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert 'recovered' not in err, err   # closed by the recorder itself, not salvaged
    log = (run_dir / 'logs' / 'orbit_sim_node.log').read_text(errors='replace')
    assert 'Traceback' not in log, log[-3000:]
    assert '[mcap_recorder_node] closed' in log, log[-3000:]
    info = subprocess.run([EXE, 'bag', 'info', str(bag)], capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    assert (bag / 'metadata.yaml').exists()


@pytest.mark.ros
def test_killed_plant_leaves_a_recovered_bag(tmp_path):
    """SIGKILL of the process that hosts plant and recorder: the run fails, the bag is salvaged."""
    bag, proc, run_dir = _start_long_composed_run(tmp_path)
    # Let at least one chunk reach the disk (chunk_interval 1 s) before the kill.
    wait_until(lambda: any(p.stat().st_size > 4096 for p in bag.glob('*.mcap')), 30)
    os.kill(_plant_pid(run_dir), signal.SIGKILL)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert 'recovered' in err, err
    info = subprocess.run([EXE, 'bag', 'info', str(bag)], capture_output=True, text=True)
    assert info.returncode == 0, info.stderr


def test_record_composed_without_a_bag_is_refused():
    r = subprocess.run([EXE, 'launch', 'leo_mpc', '--record-composed'], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and '--record-composed' in lines[0] and '--bag' in lines[0], r.stderr
