"""GEO approach as a graph: orbit_sim_node (translation + attitude), orbit_mpc_node
(controller:=pd, eq 26-27) and attitude_pd_node (eq 28-29) in lockstep over DDS equal
the in-process lockstep loop of the same case (``run_closed_loop_geo``)."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from orbit_gnc.graph.bringup import RunOptions, metrics_of, run_graph
from orbit_gnc.graph.testing import private_domain

DURATION_S = 300.0  # 300 steps of 1 s: the approach's first minutes, both laws active


@pytest.fixture(scope='module')
def domain_id():
    with private_domain() as d:
        yield d


@pytest.fixture(scope='module')
def sc():
    from orbit_gnc_core.geo.scenario import load_geo_scenario

    return load_geo_scenario('geo_approach')


def _assert_equal_to_in_process(res, ref):
    assert res.returncode == 0, (res.run_dir / 'logs').as_posix()
    r = res.result
    assert r['steps'] == len(ref.t_s) - 1
    assert r['coast_steps'] == 0 and r['timeouts'] == 0
    states = np.asarray(r['states'])
    y, y_ref = states[-1], ref.states[-1]
    assert np.linalg.norm(y[:6] - y_ref[:6]) <= 1e-9 * np.linalg.norm(y_ref[:6])
    assert np.linalg.norm(y[12:19] - y_ref[12:19]) <= 1e-9 * np.linalg.norm(y_ref[12:19])
    # float64 on the wire and the core's own objects: measured bit for bit equal
    assert np.array_equal(states, ref.states)
    assert np.array_equal(np.asarray(r['x_lvlh']), ref.x_lvlh)
    m = metrics_of(r, res.scenario)
    assert m.keys() == ref.metrics.keys()
    for k, v in ref.metrics.items():
        assert m[k] == (pytest.approx(v, rel=1e-9, abs=1e-12) if isinstance(v, float) else v), k


@pytest.mark.ros
def test_geo_graph_equals_in_process_lockstep(domain_id, sc, tmp_path):
    from orbit_gnc_core.geo.closed_loop import run_closed_loop_geo

    ref = run_closed_loop_geo(sc, duration_s=DURATION_S)
    assert np.any(ref.torque_body_N_m != 0) and np.any(ref.force_lvlh_N != 0)
    res = run_graph(RunOptions('geo_approach', DURATION_S, domain_id=domain_id,
                               run_dir=str(tmp_path / 'run'), timeout_s=120))
    _assert_equal_to_in_process(res, ref)


@pytest.mark.ros
def test_geo_graph_loads_tuned_gains_params_file(domain_id, sc, tmp_path):
    """`orbit-gnc tune geo --out GAINS.yaml`, then `--params-file GAINS.yaml` on the controllers."""
    from orbit_gnc_core.attitude.pd_euler import AttitudePdController
    from orbit_gnc_core.geo.closed_loop import run_closed_loop_geo
    from orbit_gnc_core.geo.control import PdForceController

    gains = tmp_path / 'gains.yaml'
    exe = str(Path(sys.executable).parent / 'orbit-gnc')
    subprocess.run([exe, 'tune', 'geo', '--particles', '4', '--iterations', '1', '--seed', '3',
                    '--duration', '100', '--backend', 'serial', '--no-progress', '--out', str(gains)],
                   check=True, capture_output=True, timeout=300)
    d = yaml.safe_load(gains.read_text())
    mpc, att = d['orbit_mpc_node']['ros__parameters'], d['attitude_pd_node']['ros__parameters']
    pos = PdForceController(mpc['pd_kp_force_N_per_m'], mpc['pd_kd_force_N_s_per_m'],
                            coupling='lever_arm', lever_arm_body_m=sc['chaser']['lever_arm_body_m'])
    law = AttitudePdController(att['kp_torque_Nm_per_rad'], att['kd_torque_Nms_per_rad'],
                               mass_kg=sc['chaser']['mass_kg'])
    ref = run_closed_loop_geo(sc, duration_s=DURATION_S, pos=pos, att=law)
    default = run_closed_loop_geo(sc, duration_s=DURATION_S)
    assert not np.array_equal(ref.states[-1], default.states[-1])  # the file changed the gains
    res = run_graph(RunOptions('geo_approach', DURATION_S, domain_id=domain_id, params_file=str(gains),
                               run_dir=str(tmp_path / 'run'), timeout_s=120))
    _assert_equal_to_in_process(res, ref)


@pytest.mark.ros
def test_geo_nodes_refuse_bad_values_in_one_line(domain_id, tmp_path):
    from orbit_gnc.graph.processes import executable

    cases = [('orbit_mpc_node', 'controller:=mpc', "controller='mpc' is invalid"),
             ('orbit_mpc_node', 'pd_kp_force_N_per_m:=[1.0,-2.0,3.0]', 'pd_kp_force_N_per_m'),
             ('attitude_pd_node', 'law:=euler123', 'law'),
             ('attitude_pd_node', 'torque_max_N_m:=-1.0', 'torque_max_N_m'),
             ('orbit_sim_node', 'coupling:=weird', 'coupling')]
    for exe, arg, text in cases:
        p = subprocess.run([executable(exe), '--ros-args', '-p', 'scenario:=geo_approach', '-p', arg],
                           capture_output=True, text=True, timeout=60,
                           env={**__import__('os').environ, 'ROS_DOMAIN_ID': str(domain_id)})
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert p.returncode == 2, (exe, arg, p.stderr)
        assert len(lines) == 1 and text in lines[0], (exe, arg, p.stderr)
