"""The experiment's qualitative results (issue 2), on a shortened run."""
import json

import numpy as np
import pytest

from orbit_gnc_core.experiments.leo import run_experiment, write_outputs
from orbit_gnc_core.scenario import deep_merge, load_scenario

LIMIT_N = 0.2


@pytest.fixture(scope='module')
def results(tmp_path_factory):
    sc = deep_merge(load_scenario('leo_mpc'), {'simulation': {'duration_s': 9600.0}})
    out = tmp_path_factory.mktemp('leo')
    res = run_experiment(sc, sweep=False, progress=False)
    write_outputs(out, sc, res)
    return res, out


def test_mpc_respects_thrust_limit_and_radial_bound(results):
    mpc = results[0]['runs']['mpc']
    assert mpc['peak_force_N'] <= LIMIT_N + 1e-12
    assert mpc['thrust_violation_N'] == 0.0
    assert mpc['min_radial_m'] >= -1.0
    assert mpc['settle_time_s'] is not None


def test_station_keeping_cost_is_the_drag_make_up(results):
    # Differential drag at 500 km (Vallado rho = 6.97e-13 kg/m^3, cD A/m = 0.0325 m^2/kg, v_rel ~ 7.2 km/s):
    # a = 0.5 rho (cD A/m) v^2 ~ 5.9e-7 m/s^2, i.e. ~3.3e-3 m/s per 5677 s orbit.
    keep = results[0]['runs']['mpc']['keep_delta_v_m_s_per_orbit']
    assert keep is not None and 2e-3 < keep < 6e-3


def test_unsaturated_lqr_exceeds_the_limit(results):
    lqr = results[0]['runs']['lqr']
    assert lqr['peak_force_N'] > LIMIT_N
    assert lqr['thrust_violation_N'] > 0.0


def test_uncontrolled_drifts_away(results):
    assert results[0]['runs']['uncontrolled']['final_position_error_m'] > 10_000.0


def test_settling_never_beats_the_physical_bound(results):
    res = results[0]
    bound = res['bounds']['min_time_s']
    assert 1414.0 <= bound
    for name, run in res['runs'].items():
        if run['settle_time_s'] is not None and run['controller'] in ('mpc', 'lqr_saturated'):
            assert run['settle_time_s'] >= bound - 60.0, name
    assert res['runs']['mpc']['delta_v_m_s'] >= res['bounds']['min_delta_v_m_s'] * 0.999


def test_outputs_written(results):
    res, out = results
    data = json.loads((out / 'results.json').read_text())
    expected = {'uncontrolled', 'mpc', 'lqr', 'lqr_saturated', 'mpc_np20_nc8', 'mpc_np40_nc10', 'mpc_np80_nc20'}
    assert expected <= set(data['runs'])
    for key in ('settle_time_s', 'peak_force_N', 'delta_v_m_s', 'min_radial_m', 'thrust_violation_N',
                'keep_delta_v_m_s_per_orbit'):
        assert key in data['runs']['mpc']
    assert np.isfinite(data['runs']['mpc']['solve_ms_median']) and 'solve_ms_p99' in data['runs']['mpc']
    assert {'min_time_s', 'min_delta_v_m_s'} <= set(data['bounds'])
    assert (out / 'report.md').read_text().count('does not hold') >= 1
    assert len(list(out.glob('fig*.png'))) >= 7


def test_every_run_is_placed_on_the_time_fuel_frontier(results):
    """Issue 11: the LP frontier (with and without dx >= 0), each run's bound and fuel ratio, the LQR readings."""
    res, out = results
    f = res['bounds']['frontier']
    for key in ('thrust_limits', 'radial_dx_ge_0'):
        dv = np.asarray(f[key]['delta_v_m_s'])
        assert f[key]['time_s'][0] == f[key]['min_time_s'] and f[key]['time_s'][-1] == f['max_time_s']
        assert np.all(np.diff(dv) <= 1e-6)
    assert f['radial_dx_ge_0']['min_time_s'] >= f['thrust_limits']['min_time_s'] == res['bounds']['min_time_s']
    for name, run in res['runs'].items():
        assert {'lp_fuel_bound_m_s', 'fuel_ratio', 'eq17_violation_m', 'radial_violation_m'} <= set(run), name
        if run['fuel_ratio'] is not None:
            assert run['fuel_ratio'] == pytest.approx(run['delta_v_m_s'] / run['lp_fuel_bound_m_s'])
            assert run['settle_time_s'] >= res['bounds']['min_time_s'] - 60.0, name
    mpc, fuel = res['runs']['mpc'], res['runs']['mpc_fuel']
    assert mpc['settle_time_s'] == 3420.0 and 2.3 < mpc['fuel_ratio'] < 2.6      # the paper's MPC: ~6.5 m/s bound
    assert fuel['fuel_ratio'] <= 1.15 and fuel['settle_time_s'] <= 1.3 * res['bounds']['min_time_s']
    assert fuel['fuel_ratio_radial'] is not None and fuel['thrust_violation_N'] == 0.0
    # the raw LQR's peak at 60, 10 and 1 s (about 75, 280 and 423 N), and with Q read per km^2
    peaks = [res['runs'][k]['peak_force_N'] for k in ('lqr', 'lqr_dt10', 'lqr_dt1')]
    np.testing.assert_allclose(peaks, [74.9, 279.7, 423.05], rtol=0.01)
    assert 0.6 < res['runs']['lqr_q_per_km2']['peak_force_N'] < 0.75
    assert res['runs']['lqr']['fuel_ratio'] is None        # ideal actuator: the bound does not apply
    report = (out / 'report.md').read_text()
    assert 'fuel_ratio' in report and 'per km^2' in report and (out / 'fig_frontier.png').exists()


def test_every_run_is_placed_against_the_least_eq17_excursion(results):
    """Issue 11's "violations minimal otherwise": each run's eq 17 excursion over the least one
    any manoeuvre to rest can have (LP on the CW model, the control sample time)."""
    res, out = results
    least = res['bounds']['least_eq17_violation']
    assert 400.0 < least['violation_m'] < 450.0 and least['dt_s'] == 60.0
    for name, run in res['runs'].items():
        ratio = run['eq17_violation_ratio']
        if ratio is None:
            assert run['eq17_violation_ratio_note'], name
            continue
        assert ratio == pytest.approx(run['eq17_violation_m'] / least['violation_m']), name
        # the truth plant (J2, drag) is not the LP's model: allow it 1 % below the bound
        assert ratio >= 0.99, name
    assert 1.0 < res['runs']['mpc']['eq17_violation_ratio'] < 1.2         # the paper's MPC: 462 m
    assert res['runs']['lqr']['eq17_violation_ratio'] is None              # ideal actuator
    assert 'least eq 17 excursion' in (out / 'report.md').read_text()


def test_a_variant_the_base_scenario_cannot_make_is_left_out_and_named():
    # `experiment leo --scenario leo_mpc_stable` stopped with a traceback: its forward-Euler
    # variant has no terminal LQR. That run is now left out, with why; every other one is made.
    import warnings

    from scipy.linalg import LinAlgWarning

    from orbit_gnc_core.experiments.leo import build_controllers, run_plan
    plan = run_plan(load_scenario('leo_mpc_stable'), sweep=False)
    with warnings.catch_warnings():
        # the terminal-gain scan's ill-conditioned candidates no longer flood stderr (five before)
        warnings.simplefilter('error', LinAlgWarning)
        controllers, skipped = build_controllers(plan)
    assert list(skipped) == ['mpc_euler'] and 'terminal_region_m' in skipped['mpc_euler']
    assert set(controllers) == set(plan) - {'mpc_euler'}
    plan = run_plan(load_scenario('leo_mpc'), sweep=False)
    assert build_controllers(plan)[1] == {}
