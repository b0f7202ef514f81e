"""The stable quadratic MPC (issue 11): terminal Riccati ingredients, the exact L1 penalty, robustness.

The numbers these tests pin are in docs/leo_stable_mpc.md (one run of
``python -m orbit_gnc_core.experiments.leo_robustness --grid``).
"""
import numpy as np
import pytest

from orbit_gnc_core.control.cw_model import discretise_cw, mean_motion
from orbit_gnc_core.control.factory import make_position_controller
from orbit_gnc_core.control.mpc import L1_SLACK_TOL, MpcController
from orbit_gnc_core.control.terminal import (POSITION_OUTPUT, choose_gain_scale, region_states,
                                             terminal_controller)
from orbit_gnc_core.experiments import leo_robustness as rob
from orbit_gnc_core.leo.simulation import run_closed_loop
from orbit_gnc_core.metrics import delta_v_m_s, settle_time_s
from orbit_gnc_core.scenario import deep_merge, load_scenario

N_RAD_S = mean_motion(3.986004418e14, 6378137.0 + 500e3)
Q, R, U_MAX = [0.015] * 3, [0.08] * 3, np.full(3, 0.2)
Q_STATE = POSITION_OUTPUT.T @ np.diag(Q) @ POSITION_OUTPUT
X0 = np.array([1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0])
# Converged: settled (within 10 m for good) and closer than this at the end of the 22,800 s run.
FINAL_M = 0.5
STABLE = load_scenario('leo_mpc_stable')
PAPER = load_scenario('leo_mpc')


# -- the reproduction is untouched ---------------------------------------------------
def test_default_mpc_keeps_the_paper_numbers():
    """terminal: none, soft: fallback (leo.yaml's defaults): settle 3,420 s, delta-v 15.97 m/s."""
    mpc = PAPER['controller']['mpc']
    assert mpc['terminal'] == 'none' and mpc['soft'] == 'fallback'
    traj = run_closed_loop(PAPER, make_position_controller(PAPER))
    assert settle_time_s(traj.t_s, traj.x_hill) == 3420.0
    assert delta_v_m_s(traj.t_s, traj.u_hill_N, 100.0, 60.0) == pytest.approx(15.968702409654632, rel=1e-9)


def test_harness_loop_equals_run_closed_loop_bit_for_bit():
    sc = deep_merge(PAPER, {'simulation': {'duration_s': 1800.0}})
    a = run_closed_loop(sc, make_position_controller(sc))
    b = rob.run_case(sc, rob.build_mpc(sc))
    assert np.array_equal(a.x_hill, b.x_hill) and np.array_equal(a.u_hill_N, b.u_hill_N)
    assert np.array_equal(a.x_final_hill, b.x_final_hill)


# -- terminal ingredients ---------------------------------------------------------------
@pytest.mark.parametrize('dt', [10.0, 30.0, 60.0])
def test_terminal_cost_decreases_by_the_stage_cost_under_the_terminal_lqr(dt):
    model = discretise_cw(N_RAD_S, dt, 100.0)
    tc = choose_gain_scale(model, Q_STATE, np.diag(R), U_MAX, 1000.0)
    lhs = tc.phi.T @ tc.P @ tc.phi - tc.P
    rhs = -(Q_STATE + tc.K.T @ np.diag(R) @ tc.K)
    assert np.allclose(lhs, rhs, rtol=1e-6, atol=1e-9 * np.abs(tc.P).max())
    assert np.max(np.abs(np.linalg.eigvals(tc.phi))) < 1.0
    # The region (the paper's start is a corner) lies in the invariant ellipsoid, where
    # -K x stays within the limits (checked on the ellipsoid's extreme points per axis).
    assert all(x @ tc.P @ x <= tc.alpha for x in region_states(1000.0))
    p_inv = np.linalg.inv(tc.P)
    for k in tc.K:
        x_ext = p_inv @ k * np.sqrt(tc.alpha / (k @ p_inv @ k))
        assert abs(k @ x_ext) <= 0.2 * (1 + 1e-9)


def test_gain_scale_one_is_the_paper_lqr():
    model = discretise_cw(N_RAD_S, 60.0, 100.0)
    tc = terminal_controller(model, Q_STATE, np.diag(R), U_MAX, 1.0)
    from orbit_gnc_core.control.lqr import dlqr_gain
    assert np.allclose(tc.K, dlqr_gain(model.A, model.B, Q_STATE, np.diag(R)))


@pytest.mark.parametrize('dt, n_pred, n_ctrl', [(60.0, 10, 4), (10.0, 10, 4), (30.0, 40, 10)])
def test_optimal_cost_is_a_lyapunov_function_on_the_model(dt, n_pred, n_ctrl):
    """On its own model (no bounds, no disturbance) from the paper's start, inside the terminal
    set: J(x_k+1) <= J(x_k) - l(x_k, u_k), to OSQP's tolerance, and the state goes to 0."""
    model = discretise_cw(N_RAD_S, dt, 100.0)
    mpc = MpcController(model, n_pred, n_ctrl, Q, R, U_MAX, None, None, terminal='riccati',
                        osqp_settings={'polishing': False})
    x, j_prev, stage, j0 = X0.copy(), None, None, None
    for _ in range(int(20000 / dt)):
        u = mpc.command(0.0, x).u_hill_N
        j = mpc.plan_cost(x)
        j0 = j if j0 is None else j0
        if j_prev is not None:
            assert j <= j_prev - stage + 1e-6 * j0
        stage = x @ Q_STATE @ x + u @ np.diag(R) @ u
        j_prev = j
        x = model.A @ x + model.B @ u
    assert np.linalg.norm(x[:3]) < 1e-3


def test_the_terminal_tail_cancels_the_held_disturbance():
    """After the free moves the tail is u = -K_f x - m d: from rest, with W = 0, x_Np is
    phi^(Np-1) Bd d (the deviation decays), not the offset (I - A + B K_f)^-1 Bd d that
    u = -K_f x settles at."""
    from orbit_gnc_core.control.terminal import dual_mode_prediction
    model = discretise_cw(N_RAD_S, 60.0, 100.0)
    tc = choose_gain_scale(model, Q_STATE, np.diag(R), U_MAX, 1000.0)
    d = np.array([2e-7, -5e-7, 1e-7])      # m/s^2: the size of the differential drag and J2
    n_pred = 80
    pred = dual_mode_prediction(model, n_pred, 1, U_MAX, tc.K)
    x_end = pred.Fn @ np.concatenate((np.zeros(6), d))
    expected = np.linalg.matrix_power(tc.phi, n_pred - 1) @ model.Bd @ d
    assert np.allclose(x_end, expected, rtol=1e-9, atol=1e-12 * np.abs(model.Bd @ d).max())


def test_a_settled_long_horizon_plan_keeps_the_bounds_exactly():
    """dt 60 s, Np 80: once settled (after 6,000 s) every plan keeps eq 17 with zero slack and
    OSQP converges. (With u = -K_f x in the tail, the tail's offset put 6 cm of planned slack
    in 10 % of these steps and the degenerate L1 QP ran to 3,400 iterations a step.)"""
    case = deep_merge(STABLE, {'simulation': {'control_dt_s': 60.0}, 'controller': {'mpc': {'np': 80, 'nc': 20}}})
    traj = rob.run_case(case, rob.build_mpc(case))
    late = traj.t_s > 6000.0
    assert late.sum() > 250
    assert {s for s, keep in zip(traj.status, late) if keep} == {'ok'}
    assert max(i['max_slack_m'] for i, keep in zip(traj.info, late) if keep) == 0.0
    assert all(i['solver_status'] in ('solved', 'unconstrained')
               for i, keep in zip(traj.info, late) if keep)


# -- every sweep horizon at dt 10, 30, 60 s ------------------------------------------------
GRID = [(dt, h) for dt in rob.GRID_DT_S for h in rob.grid_horizons(STABLE)]
# the suite's slowest tests, dt 10 s at long horizons (timings: docs/testing.md)
SLOW = {(10.0, (40, 10)), (10.0, (80, 20))}


@pytest.mark.parametrize('dt, horizon', [pytest.param(dt, h, marks=pytest.mark.slow) if (dt, h) in SLOW
                                          else (dt, h) for dt, h in GRID],
                         ids=[f'dt{dt:g}-np{h[0]}-nc{h[1]}' for dt, h in GRID])
def test_stable_mpc_converges_for_every_sweep_horizon(dt, horizon):
    row = rob.horizon_grid(STABLE, dts=[dt], horizons=[horizon])[0]
    assert row.converged, row
    assert row.final_error_m < FINAL_M
    assert row.settle_time_s <= 13000.0      # of the 22,800 s run (docs/leo_stable_mpc.md)


@pytest.mark.parametrize('dt', [10.0, 30.0])
def test_paper_mpc_diverges_at_short_sample_times(dt):
    row = rob.horizon_grid(PAPER, dts=[dt], horizons=[(10, 4)])[0]
    assert not row.converged and row.final_error_m > 1e5


# -- disturbances -----------------------------------------------------------------
@pytest.fixture(scope='module')
def stable_cases():
    return {r.case: r for r in rob.disturbance_table(STABLE)}


def test_every_disturbance_case_is_run(stable_cases):
    assert set(stable_cases) == set(rob.disturbance_cases(STABLE))
    assert len(stable_cases) == 12


@pytest.mark.parametrize('case', list(rob.disturbance_cases(STABLE)))
def test_stable_mpc_converges_in_every_disturbance_case(stable_cases, case):
    row = stable_cases[case]
    assert row.converged, row
    assert row.final_error_m < FINAL_M
    assert row.settle_time_s <= 9000.0


def test_paper_mpc_is_knocked_over_by_one_wrong_push_and_two_lost_commands():
    rows = {r.case: r for r in rob.disturbance_table(PAPER, cases={'push_1', 'drop_2'})}
    assert not rows['push_1'].converged and rows['push_1'].final_error_m > 1e5
    assert not rows['drop_2'].converged and rows['drop_2'].final_error_m > 1e5


def test_overrides_replace_exactly_the_first_k_commands():
    class Const:
        def command(self, t, x, a=None):
            from orbit_gnc_core.control.output import ControlOutput
            return ControlOutput(np.array([-0.1, 0.0, 0.2]), 'ok', {})
    push = rob.CommandOverride(Const(), 2, 'push')
    x = np.array([5.0, -3.0, 1.0, 0, 0, 0])
    outs = [push.command(0.0, x).u_hill_N for _ in range(3)]
    assert np.allclose(outs[0], [0.2, -0.2, -0.2]) and np.allclose(outs[1], outs[0])
    assert np.allclose(outs[2], [-0.1, 0.0, 0.2])
    drop = rob.CommandOverride(Const(), 1, 'drop')
    assert np.all(drop.command(0.0, x).u_hill_N == 0.0)


def test_misaligned_plant_rotates_the_limited_thrust():
    plant = rob.MisalignedPlant(PAPER, 2.0, 2)
    assert np.allclose(plant.saturate([0.5, -0.1, 0.0]), [0.2, -0.1, 0.0])
    a = np.radians(2.0)
    assert np.allclose(plant.R @ [0.2, 0.0, 0.0], [0.2 * np.cos(a), 0.2 * np.sin(a), 0.0])
    applied = plant.step([0.2, 0.2, 0.0], 1.0)
    assert np.allclose(applied, plant.R @ [0.2, 0.2, 0.0])   # the inner plant's clip did not bind


# -- exact L1 penalty -----------------------------------------------------------------------
# A start from which the eq 17 bounds can hold: the paper's at 0.3 N (0.225 N is the least
# that keeps dy >= 0). At dt 60 s every plan keeps them.
FEASIBLE = deep_merge(STABLE, {'thrusters': {'max_force_N': [0.3] * 3},
                               'controller': {'mpc': {'soft': 'l1'}}})


def test_l1_keeps_the_bounds_exactly_when_a_plan_can():
    traj = rob.run_case(FEASIBLE, rob.build_mpc(FEASIBLE))
    viol = rob.bound_violation_m(traj.x_hill, FEASIBLE['controller']['mpc'])
    # No step planned a violation: every plan's slacks are within L1_SLACK_TOL OSQP tolerances
    # (1 cm), the level below which a slack counts as zero. The truth plant (J2, drag, the
    # nonlinear orbit) then stays within that too: 7.5 mm at one step near the reference,
    # where a plan of 3.4 mm slack was solved inexactly (docs/leo_stable_mpc.md).
    tol_m = L1_SLACK_TOL * STABLE['controller']['mpc']['osqp']['eps_abs'] * 1e3
    assert all(s == 'ok' for s in traj.status)
    assert max(i['max_slack_m'] for i in traj.info) <= tol_m
    assert viol.max() <= tol_m
    assert np.linalg.norm(traj.x_final_hill[:3]) < FINAL_M


def test_l1_plan_equals_the_hard_plan_whenever_the_hard_qp_is_feasible():
    hard_sc = deep_merge(FEASIBLE, {'controller': {'mpc': {'soft': 'fallback'}}})
    traj = rob.run_case(hard_sc, rob.build_mpc(hard_sc), duration_s=3600.0)
    l1, hard = rob.build_mpc(FEASIBLE), rob.build_mpc(hard_sc)
    for x in traj.x_hill[::3]:
        h, s = hard.command(0.0, x), l1.command(0.0, x)
        if h.status == 'ok':
            # The L1 plan keeps the bounds too, and costs what the hard plan costs (the same
            # QP's minimiser; its first move agrees to OSQP's accuracy on a Hessian spanning
            # 8 decades, a few per cent of the limit at eps 1e-6).
            # (Compared away from the reference: within metres the costs are OSQP's noise.)
            assert s.status == 'ok' and s.info['max_slack_m'] <= 1e-2
            if np.linalg.norm(x[:3]) > 10.0:
                j_l1, j_hard = l1.plan_cost(x), hard.plan_cost(x)
                assert abs(j_l1 - j_hard) <= 1e-2 * j_hard


def test_l1_reports_a_planned_violation_when_no_plan_keeps_the_bounds():
    l1 = rob.build_mpc(deep_merge(STABLE, {'controller': {'mpc': {'soft': 'l1'}}}))
    out = l1.command(0.0, np.array([-500.0, 0, 0, -2.0, 0, 0]))   # below dx = 0, falling
    assert out.status == 'soft_constraints' and out.info['max_slack_m'] > 1.0
    assert np.all(np.abs(out.u_hill_N) <= 0.2)


def test_new_keys_are_checked():
    from orbit_gnc_core.validation import ParameterError
    model = discretise_cw(N_RAD_S, 60.0, 100.0)
    with pytest.raises(ParameterError, match='controller.mpc.terminal'):
        MpcController(model, 10, 4, Q, R, U_MAX, terminal='lqr')
    with pytest.raises(ParameterError, match='controller.mpc.soft'):
        MpcController(model, 10, 4, Q, R, U_MAX, soft='l2')
