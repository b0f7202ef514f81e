"""A replayed state stream drives orbit_mpc_node; its commands equal the recorded ones.

The bag holds the LQR closed loop of ``leo_lqr`` (states and the commands
that answered them), written from the in-process core run. Only
``/orbit/relative_state`` is played; orbit_mpc_node (controller lqr) answers
each state; a recorder captures its ``/orbit/thrust_cmd``; every command must
equal the recorded one for the same stamp, bit for bit.
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest

from orbit_gnc.bag.bag_reader import open_bag
from orbit_gnc.bag.series import extract_leo_series

from test_bag_offline import _trajectory_bag
import time

from test_bag_support import cli_cmd, recorder_cmd, ros_env, stop, wait_for_line

pytestmark = pytest.mark.ros


def _mpc_node_cmd(*params: str) -> list[str]:
    exe = shutil.which('orbit_mpc_node')
    base = [exe] if exe else [sys.executable, '-m', 'orbit_gnc.nodes.orbit_mpc_node']
    args = ['--ros-args']
    for p in params:
        args += ['-p', p]
    return base + args


def test_replayed_states_reproduce_recorded_commands(tmp_path):
    pytest.importorskip('orbit_gnc.nodes.orbit_mpc_node')
    _sc, traj = _trajectory_bag(tmp_path / 'recorded', 'leo_lqr', 'lqr', 3000.0)
    env = ros_env(1 + (os.getpid() + 37) % 100)
    ctrl = subprocess.Popen(_mpc_node_cmd('scenario:=leo_lqr', 'controller:=lqr'), env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rec = subprocess.Popen(recorder_cmd(tmp_path / 'replayed', 'topics:=[/orbit/thrust_cmd]'),
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # The recorder subscribes once the node's publisher is discovered; the
        # match itself completes a moment later (localhost: well under 1 s).
        wait_for_line(rec, 'subscribed to /orbit/thrust_cmd', 60.0)
        time.sleep(1.0)
        # 1 ms recorded spacing / rate 0.05 = 20 ms per state: the node keeps up.
        res = subprocess.run(cli_cmd('bag', 'play', str(tmp_path / 'recorded'), '--topics',
                                     '/orbit/relative_state', '--rate', '0.05', '--wait', '60'),
                             env=env, capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stderr
    finally:
        stop(rec, signal.SIGINT)
        stop(ctrl, signal.SIGINT)
    got = {}
    from orbit_gnc.bag.decode import decode
    for m in open_bag(tmp_path / 'replayed').messages({'/orbit/thrust_cmd'}):
        msg = decode(m.data, m.type_name)
        ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        f = msg.wrench.force
        got[ns] = [f.x, f.y, f.z]
    recorded = extract_leo_series(open_bag(tmp_path / 'recorded'))
    stamps = [int(round(t * 1e9)) for t in recorded.t_s]
    assert set(stamps) <= set(got), f'{len(set(stamps) - set(got))} states unanswered'
    replayed = np.array([got[k] for k in stamps])
    assert np.array_equal(replayed, recorded.u_hill_N)
    assert np.array_equal(recorded.u_hill_N[:-1], traj.u_cmd_N)
