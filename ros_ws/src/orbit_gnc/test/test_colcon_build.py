"""`colcon build` of ros_ws installs the node executables and the ament index markers."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

WS = Path(__file__).resolve().parents[3]  # ros_ws
COLCON = Path(sys.executable).parent / 'colcon'
NODES = ('orbit_sim_node', 'orbit_mpc_node', 'attitude_pd_node', 'mcap_recorder_node')


@pytest.mark.skipif(not COLCON.exists(), reason='colcon-common-extensions not installed')
def test_colcon_build_installs_executables_and_markers(tmp_path):
    # Build a copy so that nothing (build/, install/, log/, egg-info) lands in the repository.
    src = tmp_path / 'ws' / 'src'
    shutil.copytree(WS / 'src', src, ignore=shutil.ignore_patterns(
        '*.egg-info', '__pycache__', 'build', 'install', 'log', '.pytest_cache'))
    env = dict(os.environ, PATH=f'{COLCON.parent}:{os.environ.get("PATH", "")}')
    p = subprocess.run([str(COLCON), '--log-base', str(tmp_path / 'log'), 'build',
                        '--base-paths', str(src), '--build-base', str(tmp_path / 'build'),
                        '--install-base', str(tmp_path / 'install'), '--event-handlers', 'console_stderr-'],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    inst = tmp_path / 'install'
    for exe in NODES:
        path = inst / 'orbit_gnc' / 'lib' / 'orbit_gnc' / exe
        assert path.exists() and os.access(path, os.X_OK), exe
    for pkg in ('orbit_gnc', 'orbit_gnc_core'):
        assert (inst / pkg / 'share' / 'ament_index' / 'resource_index' / 'packages' / pkg).exists()
        assert (inst / pkg / 'share' / pkg / 'package.xml').exists()
    assert (inst / 'orbit_gnc_core' / 'share' / 'orbit_gnc_core' / 'config' / 'leo_mpc.yaml').exists()
    assert not list((tmp_path / 'ws' / 'src').glob('*/build'))
