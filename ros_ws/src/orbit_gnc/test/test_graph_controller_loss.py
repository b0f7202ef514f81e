"""A controller that dies mid-run: the plant times out, coasts, reports, keeps publishing;
a restarted controller resumes control."""
import signal

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry

from orbit_gnc.graph.testing import Observer, graph_env, private_domain, start_node, stop
from orbit_gnc.ros.conversions import stamp_to_ns
from orbit_gnc.ros.diagnostics import values_of


@pytest.fixture(scope='module')
def domain_id():
    with private_domain() as d:
        yield d


def _plant_values(obs):
    msgs = obs.inbox.get('/diagnostics', [])
    for m in reversed(msgs):
        v = values_of(m, 'orbit_sim_node: plant')
        if v is not None:
            return v
    return None


@pytest.mark.ros
@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_controller_loss_and_restart(domain_id, tmp_path, mode):
    env = graph_env(domain_id)
    plant_params = {'scenario': 'leo_lqr', 'mode': mode, 'duration_s': 1.0e7,
                    'command_timeout_s': 1.0, 'lost_wait_s': 0.05, 'diagnostics_period_s': 0.2}
    if mode == 'realtime':  # 60 s steps at 600x: 10 steps per wall second
        plant_params.update(rate_factor=600.0, stale_timeout_s=120.0)
    ctrl_params = {'scenario': 'leo_lqr', 'use_sim_time': True}
    obs = Observer(domain_id)
    plant = ctrl = None
    try:
        obs.record(Odometry, '/orbit/relative_state')
        obs.record(DiagnosticArray, '/diagnostics')
        ctrl = start_node('orbit_mpc_node', ctrl_params, env, tmp_path / 'ctrl1.log')
        plant = start_node('orbit_sim_node', plant_params, env, tmp_path / 'plant.log')
        states = obs.inbox['/orbit/relative_state']
        assert obs.spin_until(lambda: len(states) >= 5, 120), (tmp_path / 'plant.log').read_text()
        assert obs.spin_until(lambda: (_plant_values(obs) or {}).get('position_accepted', '0') != '0', 60)

        ctrl.send_signal(signal.SIGKILL)  # dies without a goodbye
        ctrl.wait(30)
        lost = obs.spin_until(lambda: (v := _plant_values(obs)) and v['lost_controllers'] == 'position'
                              and int(v['coast_steps']) > 0 and v, 60)
        assert lost, _plant_values(obs)
        # It keeps publishing while coasting.
        n = len(states)
        assert obs.spin_until(lambda: len(states) >= n + 3, 60)
        assert stamp_to_ns(states[-1].header.stamp) > stamp_to_ns(states[n - 1].header.stamp)
        coasting = int(_plant_values(obs)['coast_steps'])

        ctrl = start_node('orbit_mpc_node', ctrl_params, env, tmp_path / 'ctrl2.log')
        accepted_before = int(_plant_values(obs)['position_accepted'])
        back = obs.spin_until(lambda: (v := _plant_values(obs)) and v['lost_controllers'] == 'none'
                              and int(v['position_accepted']) > accepted_before + 2 and v, 120)
        assert back, _plant_values(obs)
        if mode == 'lockstep':
            assert int(back['recoveries']) >= 1 and int(back['timeouts']) >= 1
        # Thrust is applied again (the LQR pushes at the limit far from the target).
        assert any(abs(float(u)) > 0 for u in back['applied_thrust_N'].split())
        assert int(back['coast_steps']) >= coasting
    finally:
        for p in (ctrl, plant):
            if p is not None:
                stop(p)
        obs.close()
