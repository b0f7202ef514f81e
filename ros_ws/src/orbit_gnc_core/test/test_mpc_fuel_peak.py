"""The fuel-optimal MPC with every eq 17 bound priced on its peak (``bound_slack: peak``,
config/leo_mpc_fuel_peak.yaml; issue 11: "violations minimal otherwise", over the closed loop).

The floor is ``bounds.min_violation``: the least largest excursion of any manoeuvre to rest within
a horizon, a min-max LP of its own (the box widened on the state variables, one epigraph slack).
"""
import numpy as np
import pytest

from orbit_gnc_core.control.bounds import min_violation
from orbit_gnc_core.control.factory import make_position_controller
from orbit_gnc_core.control.fuel_lp import FuelLp
from orbit_gnc_core.experiments.leo import _manoeuvre, output_bound_violation_m
from orbit_gnc_core.leo.simulation import run_closed_loop
from orbit_gnc_core.metrics import delta_v_m_s, settle_time_s
from orbit_gnc_core.scenario import deep_merge, load_scenario

DURATION_S = 9600.0     # settles by about 3,000 s; the rest is station keeping


def _least(sc, horizon_s):
    n, mass, x0, u_max = _manoeuvre(sc)
    mpc = sc['controller']['mpc']
    return min_violation(n, mass, x0, u_max, horizon_s, mpc['output_min_m'], mpc['output_max_m'],
                         sc['simulation']['control_dt_s'])['violation_m']


def _fly(sc):
    ctrl = make_position_controller(sc)
    traj = run_closed_loop(sc, ctrl)
    return ctrl, traj, output_bound_violation_m(traj.x_hill, sc['controller']['mpc'])


@pytest.fixture(scope='module')
def peak():
    sc = load_scenario('leo_mpc_fuel_peak', {'simulation': {'duration_s': DURATION_S}})
    return (sc,) + _fly(sc)


def test_a_peak_priced_plan_has_the_least_excursion_of_its_horizon():
    """One LP from the paper's start (52 steps of 60 s), priced well above fuel: its planned slack
    is the min-max LP's least excursion for the same horizon."""
    sc = load_scenario('leo_mpc_fuel_peak')
    ctrl = make_position_controller(sc)
    n_steps = 52
    lp = FuelLp(ctrl.model, ctrl.u_max_N, n_steps, ctrl.y_min_m, ctrl.y_max_m, soft=True,
                bound_penalty=100.0, terminal_penalty=1000.0, bound_slack='peak')
    n, mass, x0, u_max = _manoeuvre(sc)
    res = lp.solve(x0)
    assert res.status == 0
    least = _least(sc, 60.0 * n_steps)
    assert 450.0 < least < 490.0                              # 469 m: dy >= 0 cannot hold at 0.2 N
    assert lp.max_slack_m(res.x) == pytest.approx(least, abs=0.5)
    assert max(lp.terminal_miss(res.x)) < 1e-6               # and the plan ends at rest


def test_the_closed_loop_ends_at_the_least_excursion_of_its_own_manoeuvre_time(peak):
    sc, ctrl, traj, excursion = peak
    settle = settle_time_s(traj.t_s, traj.x_hill)
    assert settle is not None and settle <= 3300.0                   # 3,000 s
    # no manoeuvre at rest by then can stay closer to the box (1 % for the truth plant's drag and J2)
    floor = _least(sc, 60.0 * np.ceil(settle / 60.0))
    assert excursion <= 1.01 * floor, (excursion, floor)
    # nor any manoeuvre within 3 orbits by more than 10 %
    assert excursion <= 1.10 * _least(sc, 16980.0), excursion
    assert set(traj.status) == {'ok'} and ctrl.stats['plans'] == 1 and ctrl.stats['fallbacks'] == 0
    assert ctrl.stats['shifted_starts'] >= 50                         # the countdown's hot starts
    assert np.linalg.norm(traj.x_final_hill[:3]) < 1.0


def test_it_beats_the_sum_priced_form_on_excursion_time_and_fuel(peak):
    sc, _, traj, excursion = peak
    summed = deep_merge(sc, {'controller': {'mpc_fuel': {
        'bound_slack': 'per_step', 'bound_penalty_m_s_per_m': 0.1, 'terminal_penalty_m_s_per_m': 0.1}}})
    _, traj_sum, excursion_sum = _fly(summed)
    mass, dt = sc['spacecraft']['mass_kg'], sc['simulation']['control_dt_s']
    dv = delta_v_m_s(traj.t_s, traj.u_hill_N, mass, dt)
    dv_sum = delta_v_m_s(traj_sum.t_s, traj_sum.u_hill_N, mass, dt)
    assert excursion < 0.9 * excursion_sum, (excursion, excursion_sum)            # 461 against 543 m
    assert settle_time_s(traj.t_s, traj.x_hill) < settle_time_s(traj_sum.t_s, traj_sum.x_hill)
    assert dv < dv_sum, (dv, dv_sum)


def test_where_the_bounds_can_hold_it_keeps_them_exactly():
    """At 0.3 N some plan keeps every eq 17 bound: the peak price is exact. Slack is planned only
    where the truth plant (drag, J2) has already put the state millimetres outside the box."""
    sc = load_scenario('leo_mpc_fuel_peak', {'simulation': {'duration_s': DURATION_S},
                                             'thrusters': {'max_force_N': [0.3] * 3}})
    assert _least(sc, 3600.0) == 0.0
    ctrl, traj, excursion = _fly(sc)
    assert max(i['max_slack_m'] for i in traj.info) <= 0.05          # 460 m at 0.2 N
    assert excursion <= 0.05                                          # model error only (cm)
    assert set(traj.status) == {'ok'}
