"""Lockstep over DDS: deterministic, and equal to the in-process core run."""
import numpy as np
import pytest

from orbit_gnc.graph.bringup import RunOptions, metrics_of, run_graph
from orbit_gnc.graph.testing import private_domain

DURATION_S = 6000.0  # 100 MPC steps of 60 s: long enough to leave the transient


@pytest.fixture(scope='module')
def domain_id():
    with private_domain() as d:
        yield d


@pytest.fixture(scope='module')
def in_process():
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.leo.simulation import run_closed_loop
    from orbit_gnc_core.scenario import load_scenario

    sc = load_scenario('leo_mpc', {'simulation': {'duration_s': DURATION_S}})
    return sc, run_closed_loop(sc, make_position_controller(sc, 'mpc'))


@pytest.mark.ros
def test_two_lockstep_runs_identical_and_equal_in_process(domain_id, in_process, tmp_path):
    from orbit_gnc_core.metrics import leo_metrics

    # Run 0: the controller propagates the reference ephemeris itself (default);
    # run 1: it takes /orbit/reference_eci from the plant. Both must be identical.
    runs = [run_graph(RunOptions('leo_mpc', DURATION_S, domain_id=domain_id,
                                 controller_params={'ephemeris': source},
                                 run_dir=str(tmp_path / f'run{i}'), timeout_s=300))
            for i, source in enumerate(('own', 'topic'))]
    for r in runs:
        assert r.returncode == 0, (r.run_dir / 'logs').as_posix()
        assert r.result['coast_steps'] == 0 and r.result['timeouts'] == 0
    a, b = (np.asarray(r.result['x_hill']) for r in runs)
    assert np.array_equal(a, b)
    assert np.array_equal(np.asarray(runs[0].result['u_hill_N']), np.asarray(runs[1].result['u_hill_N']))

    sc, tr = in_process
    x_final = a[-1]
    assert np.linalg.norm(x_final - tr.x_final_hill) <= 1e-9 * np.linalg.norm(tr.x_final_hill)
    graph_m = metrics_of(runs[0].result, runs[0].scenario)
    from orbit_gnc_core.constants import earth_constants
    e = earth_constants(sc.get('constants'))
    period = 2 * np.pi * np.sqrt((e.r_eq_m + sc['orbit']['altitude_m']) ** 3 / e.mu_m3_s2)
    core_m = leo_metrics(tr.t_s, tr.x_hill, tr.u_hill_N, sc['spacecraft']['mass_kg'],
                         sc['thrusters']['max_force_N'], period)
    assert graph_m.keys() == core_m.keys()
    for k in core_m:
        if core_m[k] is None:
            assert graph_m[k] is None, k
        else:
            assert graph_m[k] == pytest.approx(core_m[k], rel=1e-9, abs=1e-12), k


@pytest.mark.ros
def test_two_launches_at_once_give_unchanged_results(in_process, tmp_path):
    """Two `orbit-gnc launch` at the same time, each on its own free domain."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    from orbit_gnc.ros.trajectory_log import load_result

    exe = str(Path(sys.executable).parent / 'orbit-gnc')
    procs = [subprocess.Popen([exe, 'launch', 'leo_mpc', '--duration', str(DURATION_S), '--json',
                               '--run-dir', str(tmp_path / f'l{i}')], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, env=_env_without_domain())
             for i in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
    summaries = [json.loads(out) for out, _ in outs]  # stdout is the JSON alone
    assert summaries[0]['domain_id'] != summaries[1]['domain_id']
    _, tr = in_process
    for s in summaries:
        traj = load_result(s['trajectory'])
        x_final = np.asarray(traj['x_hill'][-1])
        assert np.linalg.norm(x_final - tr.x_final_hill) <= 1e-9 * np.linalg.norm(tr.x_final_hill)
    for key in ('settle_time_s', 'delta_v_m_s', 'peak_force_N', 'min_radial_m'):
        assert summaries[0][key] == summaries[1][key]


def _env_without_domain():
    import os

    env = dict(os.environ)
    env.pop('ROS_DOMAIN_ID', None)  # exercise the free-domain picker
    return env
