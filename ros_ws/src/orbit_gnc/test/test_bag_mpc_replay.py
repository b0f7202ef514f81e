"""A replayed state stream drives orbit_mpc_node; its commands equal the recorded ones.

The bag holds the LQR closed loop of ``leo_lqr`` (states and the commands
that answered them), written from the in-process core run. Only
``/orbit/relative_state`` is played; orbit_mpc_node (controller lqr) answers
each state; a recorder captures its ``/orbit/thrust_cmd``; every command must
equal the recorded one for the same stamp, bit for bit. One attempt, no retry:
the player publishes keep-all and waits for acknowledgements, the controller's
state queue is reliable, so no state may be lost (a state the controller never
answers is counted as ``states_skipped``: see test_replay_lossless.py).
"""
from __future__ import annotations


import numpy as np
import pytest

from orbit_gnc.bag.io.bag_reader import open_bag
from orbit_gnc.analysis.series import extract_leo_series

from test_bag_offline import _trajectory_bag
from test_bag_support import replay_states_through_controller

pytestmark = pytest.mark.ros


def test_replayed_states_reproduce_recorded_commands(tmp_path):
    pytest.importorskip('orbit_gnc.nodes.orbit_mpc_node')
    _sc, traj = _trajectory_bag(tmp_path / 'recorded', 'leo_lqr', 'lqr', 3000.0)
    recorded = extract_leo_series(open_bag(tmp_path / 'recorded'))
    stamps = [int(round(t * 1e9)) for t in recorded.t_s]
    # 1 ms recorded spacing / rate 0.05 = 20 ms per state: the node keeps up.
    got = replay_states_through_controller(tmp_path / 'recorded', tmp_path / 'replayed',
                                           None, rate=0.05)   # None: a leased domain
    assert set(stamps) <= set(got), f'{len(set(stamps) - set(got))} states unanswered'
    replayed = np.array([got[k] for k in stamps])
    assert np.array_equal(replayed, recorded.u_hill_N)
    assert np.array_equal(recorded.u_hill_N[:-1], traj.u_cmd_N)
