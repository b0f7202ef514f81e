"""The fuel-optimal MPC (controller.kind: mpc_fuel) and the LP time-fuel frontier (issue 11).

Targets, against LP bounds computed here independently of ``control/bounds.py`` and
``control/fuel_lp.py`` (own CW discretisation, condensed LP with the terminal map only):
settle within 1.3 x the LP minimum time, delta-v within 1.15 x the LP minimum delta-v for a
manoeuvre of the run's settle time, both with the thrust limits alone (the strictest: the
bound of any controller with these thrusters).
"""
import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import linprog

from orbit_gnc_core.control.bounds import fuel_frontier, min_delta_v_m_s
from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.factory import CONTROLLER_KINDS, make_position_controller
from orbit_gnc_core.control.mpc_fuel import FuelMpcController
from orbit_gnc_core.leo.simulation import run_closed_loop
from orbit_gnc_core.metrics import leo_metrics
from orbit_gnc_core.missions.leo.params import KINDS
from orbit_gnc_core.scenario import load_scenario
from orbit_gnc_core.scenario_schema import ScenarioError
from orbit_gnc_core.validation import ParameterError

MU = 3.986004418e14
DURATION_S = 9600.0          # settles by ~3,100 s; the rest is station keeping
LIMIT_N = 0.2
LP_DT_S = 10.0


# -- the independent LP ---------------------------------------------------------
def _cw(n, dt, mass):
    """Exact ZOH of the CW equations, written out here (not control.cw_model)."""
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    a[3, 0], a[3, 4], a[4, 3], a[5, 2] = 3 * n * n, 2 * n, -2 * n, -n * n
    m = np.zeros((9, 9))
    m[:6, :6] = a
    m[3:6, 6:9] = np.eye(3) / mass
    e = expm(m * dt)
    return e[:6, :6], e[:6, 6:]


def _lp(n, mass, x0, u_max, t_s):
    """min sum |u| dt / m with x_N = 0, |u_i| <= u_max (condensed: 6 equality rows)."""
    a, b = _cw(n, LP_DT_S, mass)
    steps = int(round(t_s / LP_DT_S))
    cols, p = [], np.eye(6)
    for _ in range(steps):
        cols.append(p @ b)
        p = a @ p
    e = np.hstack(cols[::-1])                        # x_N = e U + a^N x0
    res = linprog(np.ones(6 * steps), A_eq=np.hstack((e, -e)), b_eq=-p @ x0,
                  bounds=[(0.0, u_max)] * (6 * steps), method='highs')
    return None if res.status != 0 else res.fun * LP_DT_S / mass


def _lp_min_time(n, mass, x0, u_max):
    lo, hi = 100, 800                                # steps of 10 s: 1,000 s infeasible, 8,000 s feasible
    assert _lp(n, mass, x0, u_max, lo * LP_DT_S) is None and _lp(n, mass, x0, u_max, hi * LP_DT_S) is not None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if _lp(n, mass, x0, u_max, mid * LP_DT_S) is not None else (mid, hi)
    return hi * LP_DT_S


@pytest.fixture(scope='module')
def case():
    sc = load_scenario('leo_mpc_fuel', {'simulation': {'duration_s': DURATION_S}})
    r0 = 6378137.0 + sc['orbit']['altitude_m']
    n = math.sqrt(MU / r0 ** 3)
    x0 = np.concatenate((sc['initial_state_hill']['position_m'], sc['initial_state_hill']['velocity_m_s']))
    return sc, n, x0


@pytest.fixture(scope='module')
def run(case):
    sc = case[0]
    ctrl = make_position_controller(sc)
    traj = run_closed_loop(sc, ctrl)
    m = leo_metrics(traj.t_s, traj.x_hill, traj.u_hill_N, sc['spacecraft']['mass_kg'], LIMIT_N,
                    5677.0, sc['simulation']['control_dt_s'])
    return ctrl, traj, m


def test_kind_is_registered_for_the_factory_and_the_nodes():
    assert 'mpc_fuel' in CONTROLLER_KINDS and 'mpc_fuel' in KINDS
    sc = load_scenario('leo_mpc_fuel')
    assert sc['controller']['kind'] == 'mpc_fuel'
    assert isinstance(make_position_controller(sc), FuelMpcController)


def test_fuel_mpc_meets_the_time_and_fuel_targets(case, run):
    sc, n, x0 = case
    _, _, m = run
    mass = sc['spacecraft']['mass_kg']
    t_min = _lp_min_time(n, mass, x0, LIMIT_N)
    assert 2400.0 <= t_min <= 2600.0                   # 2,490 s
    settle = m['settle_time_s']
    assert settle is not None and settle <= 1.3 * t_min, (settle, t_min)
    bound = _lp(n, mass, x0, LIMIT_N, math.ceil(settle / LP_DT_S) * LP_DT_S)
    assert bound is not None
    assert m['delta_v_m_s'] <= 1.15 * bound, (m['delta_v_m_s'], bound)
    # and the project's own LP agrees with the independent one
    assert min_delta_v_m_s(n, mass, x0, [LIMIT_N] * 3, math.ceil(settle / LP_DT_S) * LP_DT_S) == \
        pytest.approx(bound, rel=1e-6)


def test_fuel_mpc_keeps_its_constraints(run):
    ctrl, traj, m = run
    assert np.max(np.abs(traj.u_cmd_N)) <= LIMIT_N + 1e-12           # eq 15 on the command itself
    assert m['thrust_violation_N'] == 0.0
    assert set(traj.status) == {'ok'}
    # eq 17's dx >= 0 is kept by every plan (no slack) and, on the truth model, to model error (cm)
    assert max(i['max_slack_m'] for i in traj.info) <= 1e-6
    assert m['min_radial_m'] >= -0.05
    assert np.max(traj.x_hill[:, :3]) <= 5000.0
    # one plan from the start, then its deadline kept; station keeping after it
    assert ctrl.stats['plans'] == 1 and ctrl.stats['fallbacks'] == 0
    modes = [i['mode'] for i in traj.info]
    assert modes[0] == 'manoeuvre' and modes[-1] == 'hold'
    assert np.linalg.norm(traj.x_final_hill[:3]) < 1.0


@pytest.mark.parametrize('radial', [None, 0.0])
def test_frontier_is_monotone_non_increasing(case, radial):
    sc, n, x0 = case
    period = 2 * math.pi / n
    f = fuel_frontier(n, sc['spacecraft']['mass_kg'], x0, [LIMIT_N] * 3, 3 * period, n_points=8, radial_min_m=radial)
    t, dv = np.asarray(f['time_s']), np.asarray(f['delta_v_m_s'])
    assert t[0] == f['min_time_s'] and t[-1] >= 3 * period - LP_DT_S and np.all(np.diff(t) > 0)
    assert np.all(np.diff(dv) <= 1e-6), dv
    assert dv[-1] < dv[0]
    if radial is None:
        assert f['min_time_s'] == 2490.0
    else:   # dx >= 0 costs time and fuel: never below the thrust-limits frontier
        free = [_lp(n, sc['spacecraft']['mass_kg'], x0, LIMIT_N, ti) for ti in t[[0, len(t) // 2, -1]]]
        assert np.all(dv[[0, len(t) // 2, -1]] >= np.asarray(free) - 1e-6)


# -- the controller's edges -----------------------------------------------------
def _ctrl(**kw):
    args = dict(model=discretise_cw(1.1e-3, 60.0, 100.0), horizon_steps=60, hold_steps=10, time_factor=1.2,
                max_force_N=[0.2, 0.15, 0.1], output_min_m=[0.0, None, None], output_max_m=[5000.0] * 3)
    args.update(kw)
    return FuelMpcController(**args)


@pytest.mark.parametrize('x', [[1000.0, 1000.0, 1000.0, 0, 0, 0], [3000.0, -2000.0, 500.0, 0.5, -0.3, 0.1],
                               [0.0, 0.0, 0.0, 0, 0, 0], [-200.0, 0.0, 0.0, -0.5, 0.0, 0.0]])
def test_commands_stay_within_each_axis_limit(x):
    out = _ctrl().command(0.0, x, [1e-6, -2e-6, 0.0])
    assert out.status == 'ok'
    assert np.all(np.abs(out.u_hill_N) <= np.array([0.2, 0.15, 0.1]) + 1e-12)


def test_below_the_radial_bound_it_climbs_back_with_the_least_violation():
    out = _ctrl().command(0.0, [-200.0, 0.0, 0.0, -0.5, 0.0, 0.0])
    assert out.status == 'ok' and out.info['max_slack_m'] > 0.0 and out.u_hill_N[0] > 0.0


def test_a_push_off_the_plan_plans_a_new_deadline():
    c = _ctrl()
    x = np.array([1000.0, 1000.0, 1000.0, 0, 0, 0])
    first = c.command(0.0, x)
    deadline = c.deadline_s
    assert first.info['replanned'] and first.info['mode'] == 'manoeuvre'
    assert c.command(60.0, x).info['replanned'] is False and c.deadline_s == deadline   # still reachable
    pushed = c.command(120.0, np.array([3000.0, -3000.0, 2000.0, 1.0, 1.0, 1.0]))
    assert pushed.info['replanned'] and c.deadline_s > deadline
    assert c.stats['plans'] == 2


def test_out_of_reach_of_the_horizon_it_approaches_then_plans():
    c = _ctrl(horizon_steps=10, hold_steps=5)          # 600 s: the 1 km error needs >= 2,490 s
    x = np.array([1000.0, 1000.0, 1000.0, 0, 0, 0])
    out = c.command(0.0, x)
    assert out.status == 'ok' and out.info['mode'] == 'approach' and out.info['horizon_steps'] == 10
    assert out.info['terminal_miss_m'] > 100.0 and np.max(np.abs(out.u_hill_N)) > 0.09
    near = c.command(60.0, np.array([5.0, -5.0, 5.0, 0.0, 0.0, 0.0]))   # now within reach: a plan
    assert near.info['replanned'] and near.info['mode'] == 'manoeuvre' and not c.approach
    assert c.stats['plans'] == 2


def test_at_the_origin_it_holds_with_a_short_plan():
    c = _ctrl()
    out = c.command(0.0, np.zeros(6), [0.0, 0.0, 1e-6])
    assert out.status == 'ok' and out.info['horizon_steps'] == 10 and out.info['min_steps'] == 1
    assert out.info['highs_interface'] == 'c_api'     # the step compiled whole (hot_lp.interface)
    # at most |d| T, the cost of cancelling d (u = -m d) for the 10 steps; the CW dynamics help a little
    assert 0.9 * 1e-6 * 600.0 < out.info['planned_delta_v_m_s'] <= 1e-6 * 600.0 * (1 + 1e-9)
    assert np.max(np.abs(out.u_hill_N)) <= 1e-3


def test_solver_failure_flies_the_shifted_plan_then_zero(monkeypatch):
    from orbit_gnc_core.control import hot_lp

    c = _ctrl()
    first = c.command(0.0, [1000.0, 1000.0, 1000.0, 0, 0, 0])
    planned = c._last[0].thrust_N(c._last[1])
    failed = hot_lp.HotResult(1, None, 'Time limit reached', 0.0, 0.0, 0)
    monkeypatch.setattr(hot_lp.HotLp, 'solve', lambda self, *a, **k: failed)
    monkeypatch.setattr(hot_lp.HotLp, 'solve_summary', lambda self, *a, **k: (failed, None))
    second = c.command(60.0, [990.0, 990.0, 990.0, 0, 0, 0])
    assert first.status == 'ok' and second.status == 'shifted_plan'
    np.testing.assert_allclose(second.u_hill_N, planned[1])
    fresh = _ctrl()
    assert fresh.command(0.0, [1.0, 0, 0, 0, 0, 0]).status == 'zero'
    assert fresh.stats['fallbacks'] == 1


def test_non_finite_state_gives_a_safe_command():
    out = _ctrl().command(0.0, [np.nan, 0, 0, 0, 0, 0])
    assert out.status == 'zero' and np.all(out.u_hill_N == 0.0)


def test_parameters_are_checked():
    with pytest.raises(ParameterError, match='hold'):
        _ctrl(hold_steps=70)
    with pytest.raises(ParameterError, match='time_factor'):
        _ctrl(time_factor=0.9)
    with pytest.raises(ScenarioError, match='mpc_fuel'):
        load_scenario('leo_mpc_fuel', {'controller': {'mpc_fuel': {'horizon_steps': 10}}})
    with pytest.raises(ScenarioError, match='time_factor'):
        load_scenario('leo_mpc_fuel', {'controller': {'mpc_fuel': {'time_factor': 0.5}}})
