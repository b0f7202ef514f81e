"""A plant state that fails mid-run over DDS: the run stops at that step, says so, and keeps its record.

The crash case of ``test_state_failure.py`` (a chaser diving into the ground) launched as a
node graph with a bag: exit code 1, the summary and the last line name the step and the
reason, /diagnostics carries it at ERROR, the bag verifies complete up to that step, and the
trajectory equals the in-process loop's, which stops at the same step, bit for bit.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from orbit_gnc.graph.testing import pids_with

EXE = str(Path(sys.executable).parent / 'orbit-gnc')
CRASH = {'position_m': [-450e3, 0.0, 0.0], 'velocity_m_s': [-1000.0, 0.0, 0.0]}


@pytest.mark.ros
def test_failed_state_stops_the_run_named_with_a_complete_bag(tmp_path):
    from orbit_gnc.bag.io.bag_reader import open_bag
    from orbit_gnc.bag.io.decode import decode
    from orbit_gnc.ros.trajectory_log import load_result
    from orbit_gnc_core.loop import run_loop
    from orbit_gnc_core.scenario import load_scenario

    sc_path = tmp_path / 'crash.yaml'
    sc_path.write_text(yaml.safe_dump({'extends': 'leo_lqr', 'name': 'leo_crash',
                                       'initial_state_hill': CRASH}))
    run_dir, bag = tmp_path / 'run', tmp_path / 'bag'
    proc = subprocess.run([EXE, 'launch', str(sc_path), '--duration', '3600', '--bag', str(bag),
                           '--run-dir', str(run_dir), '--json', '--quiet'],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr
    summary = json.loads(proc.stdout)
    ref = run_loop(load_scenario(str(sc_path), {'simulation': {'duration_s': 3600.0}}))[0]
    n = ref.failure['step']
    assert 1 <= n < 60
    assert summary['status'] == 'failed' and summary['steps'] == n
    assert summary['state_failed_at_step'] == n and summary['state_failed_at_s'] == 60.0 * n
    assert summary['state_failure'] == ref.failure['reason']
    assert f'run FAILED: plant state failed at step {n} (t = {60 * n:g} s): chaser below' in proc.stderr
    result = load_result(run_dir / 'result.json')
    assert result['failure'] == ref.failure
    assert np.array_equal(np.asarray(result['x_hill']), ref.blocks['x_hill'])
    assert np.array_equal(np.asarray(result['u_hill_N']), ref.blocks['u_hill_N'])
    verify = subprocess.run([EXE, 'bag', 'verify', str(bag)], capture_output=True, text=True, timeout=120)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    assert f'stopped at step {n} of 60 planned' in verify.stdout
    last = None
    for m in open_bag(bag).messages({'/diagnostics'}):
        for st in decode(m.data, m.type_name).status:
            if st.name == 'orbit_sim_node: plant':
                last = st
    values = {kv.key: kv.value for kv in last.values}
    assert last.level == 2 and last.message.startswith(f'plant state failed at step {n}')
    assert values['run_state'] == 'failed' and values['state_failure'] == ref.failure['reason']
    assert pids_with(str(run_dir)) == []
