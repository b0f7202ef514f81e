"""``orbit-gnc tune geo`` / ``campaign`` / ``experiment geo`` CLI modules (no rclpy)."""
import json
import subprocess
import sys

import yaml

from orbit_gnc.cli.main import main


def test_tune_writes_ros_params_file(tmp_path):
    out = tmp_path / 'gains.yaml'
    rc = main(['tune', 'geo', '--particles', '8', '--iterations', '2', '--seed', '1', '--duration', '200',
               '--backend', 'serial', '--no-progress', '--out', str(out)])
    assert rc == 0
    d = yaml.safe_load(out.read_text())
    kp = d['orbit_mpc_node']['ros__parameters']['pd_kp_force_N_per_m']
    assert len(kp) == 3 and all(0.1 <= v <= 20.0 for v in kp)
    assert len(d['attitude_pd_node']['ros__parameters']['kd_torque_Nms_per_rad']) == 3


def test_batch_commands_do_not_load_rclpy():
    # In a fresh interpreter: other tests in this process may have imported rclpy already.
    code = ("import sys; from orbit_gnc.cli.main import build_parser; "
            "[build_parser([c]) for c in ('tune', 'campaign', 'experiment')]; "
            "import orbit_gnc_core.experiments.leo, orbit_gnc_core.experiments.geo; "
            "sys.exit(1 if 'rclpy' in sys.modules else 0)")
    assert subprocess.run([sys.executable, '-c', code]).returncode == 0


def test_campaign_and_single_case(tmp_path):
    rc = main(['campaign', '--cases', '4', '--duration', '200', '--backend', 'serial', '--out', str(tmp_path)])
    assert rc == 0
    rows = (tmp_path / 'cases.csv').read_text().splitlines()
    assert len(rows) == 5 and (tmp_path / 'campaign.png').exists()
    seed = int(rows[2].split(',')[1])
    assert main(['campaign', '--case-seed', str(seed), '--duration', '200', '--out', str(tmp_path)]) == 0
    one = json.loads((tmp_path / f'case_{seed}.json').read_text())
    assert abs(one['delta_v_m_s'] - float(rows[2].split(',')[2 + 2])) < 1e-6 * one['delta_v_m_s']
