import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.mpc import MpcController
from orbit_gnc_core.validation import ParameterError

MODEL = discretise_cw(1.1e-3, 60.0, 100.0)
U_MAX = np.array([0.2, 0.15, 0.1])


def _mpc(**kw):
    args = dict(model=MODEL, n_pred=10, n_ctrl=4, q=[0.015] * 3, r=[0.08] * 3, max_force_N=U_MAX,
                output_min_m=[0.0, None, None], output_max_m=[5000.0, None, None])
    args.update(kw)
    return MpcController(**args)


MPC = _mpc()

states = st.tuples(*[st.floats(-3000, 3000)] * 3, *[st.floats(-3, 3)] * 3)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(states, st.tuples(*[st.floats(-1e-4, 1e-4)] * 3))
def test_mpc_never_commands_beyond_thrust_limits(x, d):
    out = MPC.command(0.0, np.array(x), np.array(d))
    assert np.all(np.isfinite(out.u_hill_N))
    assert np.all(np.abs(out.u_hill_N) <= U_MAX + 1e-12)
    assert out.status in {'ok', 'soft_constraints', 'shifted_plan', 'zero'}


@settings(max_examples=60, deadline=None)
@given(st.tuples(st.floats(200, 3000), *[st.floats(-3000, 3000)] * 2, *[st.floats(-0.05, 0.05)] * 3))
def test_nominal_plan_keeps_the_output_bounds_on_the_model(x):
    mpc = _mpc()
    out = mpc.command(0.0, np.array(x))
    if out.status != 'ok':
        return   # infeasible from here: the fallback is tested elsewhere
    # Apply the whole optimal plan to the prediction model: every predicted dx within [0, 5000] m.
    plan = mpc._plan.reshape(mpc.n_ctrl, 3) * U_MAX
    state = np.array(x, dtype=float)
    for k in range(mpc.n_pred):
        state = MODEL.A @ state + MODEL.B @ plan[min(k, mpc.n_ctrl - 1)]
        assert -1e-2 <= state[0] <= 5000.0 + 1e-2


def test_infeasible_state_falls_back_to_soft_constraints_and_reports_it():
    mpc = _mpc()
    out = mpc.command(0.0, np.array([-500.0, 0, 0, -2.0, 0, 0]))   # already below dx = 0, falling
    assert out.status == 'soft_constraints'
    assert out.info['solver_status'] == 'primal infeasible'
    assert out.info['max_slack_m'] > 0
    assert np.all(np.abs(out.u_hill_N) <= U_MAX)


def test_solver_failure_falls_back_to_shifted_plan_then_zero():
    mpc = _mpc(osqp_settings={'max_iter': 1})
    out = mpc.command(0.0, np.array([-500.0, 0, 0, -2.0, 0, 0]))
    assert out.status == 'zero' and np.all(out.u_hill_N == 0.0)
    good = _mpc()
    first = good.command(0.0, np.array([1000.0, 0, 0, 0, 0, 0]))
    good._hard.update_settings(max_iter=1)
    good._soft.update_settings(max_iter=1)
    second = good.command(60.0, np.array([-800.0, 0, 0, -2.0, 0, 0]))
    assert first.status == 'ok' and second.status == 'shifted_plan'
    np.testing.assert_allclose(second.u_hill_N, good.u_max_N * good._plan[:3])


def test_non_finite_state_gives_a_safe_command():
    out = _mpc().command(0.0, np.array([np.nan, 0, 0, 0, 0, 0]))
    assert out.status == 'zero' and np.all(out.u_hill_N == 0.0)


def test_qp_is_set_up_once_and_only_updated():
    mpc = _mpc()
    solver = mpc._hard
    for k in range(5):
        mpc.command(60.0 * k, np.array([1000.0 - 10 * k, 500.0, 100.0, 0, 0, 0]))
    assert mpc._hard is solver and mpc.stats['solves'] == 5


@pytest.mark.parametrize('kw, text', [
    ({'n_pred': 4, 'n_ctrl': 10}, 'controller.mpc.nc=10 is invalid: must be <= np=4'),
    ({'q': [0.015, -1.0, 0.015]}, 'controller.mpc.q'),
    ({'r': [[0.08, 0.01, 0], [0, 0.08, 0], [0, 0, 0.08]]}, 'must be symmetric'),
    ({'output_min_m': [10.0, None, None], 'output_max_m': [5.0, None, None]}, r'min=10 > max=5'),
    ({'max_force_N': [0.2, -0.1, 0.2]}, 'thrusters.max_force_N'),
])
def test_invalid_parameters_are_refused_with_one_line(kw, text):
    with pytest.raises(ParameterError, match=text) as err:
        _mpc(**kw)
    assert '\n' not in str(err.value)


def test_consecutive_soft_steps_are_warm_started():
    """A run of infeasible steps: the soft QP starts from the shifted plan and slacks, and
    needs fewer iterations than a cold controller on the same states (deterministic)."""
    warm, x = _mpc(), np.array([-500.0, 0, 0, -2.0, 0, 0])
    warm_its = cold_its = 0
    for k in range(6):
        out = warm.command(60.0 * k, x)
        assert out.status == 'soft_constraints' and warm._soft_slack is not None
        if k:
            warm_its += out.info['iterations']
            cold_its += _mpc().command(60.0 * k, x).info['iterations']
        x = MODEL.A @ x + MODEL.B @ out.u_hill_N
    assert warm_its < cold_its
    ok = warm.command(0.0, np.array([1000.0, 0, 0, 0, 0, 0]))
    assert ok.status == 'ok' and warm._soft_slack is None   # the next soft step starts its slacks at 0


def test_a_controller_built_in_code_starts_from_the_scenario_defaults():
    """config/leo.yaml is the one place the MPC's defaults live: a controller built with no
    options equals the one the factory builds from leo_mpc, step for step."""
    from orbit_gnc_core.control.factory import make_position_controller, prediction_model
    from orbit_gnc_core.scenario import load_scenario

    sc = load_scenario('leo_mpc')
    cfg = sc['controller']['mpc']
    from_scenario = make_position_controller(sc)
    in_code = MpcController(prediction_model(sc), cfg['np'], cfg['nc'], cfg['q'], cfg['r'],
                            sc['thrusters']['max_force_N'], cfg['output_min_m'], cfg['output_max_m'])
    assert in_code.settings == from_scenario.settings
    assert in_code.settings['polishing'] == cfg['osqp']['polishing']
    for name in ('soft_penalty', 'terminal', 'soft', 'terminal_region_m', 'l1_penalty', 'feedforward'):
        assert getattr(in_code, name) == getattr(from_scenario, name) == cfg[name], name
    x = np.array([1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0])
    for k in range(5):
        a, b = in_code.command(60.0 * k, x), from_scenario.command(60.0 * k, x)
        assert np.array_equal(a.u_hill_N, b.u_hill_N)
    # A partial OSQP block overrides only what it names.
    assert _mpc(osqp_settings={'max_iter': 77}).settings['eps_abs'] == cfg['osqp']['eps_abs']
