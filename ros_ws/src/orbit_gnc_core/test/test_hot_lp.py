"""The persistent HiGHS model (control/hot_lp.py) against scipy's milp on the same LPs."""
import subprocess
import sys

import numpy as np
import pytest

from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.fuel_lp import FuelLp
from orbit_gnc_core.control import highs_capi
from orbit_gnc_core.control.hot_lp import HotLp

MODEL = discretise_cw(1.1e-3, 60.0, 100.0)
START = np.array([1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0])


def test_hot_solves_reach_milps_optimum_along_a_sequence_of_states():
    lp = FuelLp(MODEL, [0.2] * 3, 30, [0.0, None, None], [5000.0] * 3, soft=True)
    hot = HotLp(lp)
    rng = np.random.default_rng(7)
    for k in range(12):
        x = START * (1.0 - k / 12.0) + rng.normal(0.0, [20.0] * 3 + [0.01] * 3)
        d = rng.normal(0.0, 1e-6, 3)
        ref = lp.solve(x, d)
        res = hot.solve(x, d)
        assert ref.status == 0 and res.status == 0 and res.message == 'Optimal'
        assert abs(lp.cost @ res.x - ref.fun) <= 1e-9 * max(1.0, abs(ref.fun))
        lo, hi = lp.row_bounds(x, d)
        rows = lp.A @ res.x
        assert np.all(rows >= lo - 1e-7) and np.all(rows <= hi + 1e-7)
        assert res.run_call_ms >= res.own_ms >= 0.0 and res.iterations >= 0


def test_an_infeasible_lp_says_so():
    # 2 steps of 0.2 N cannot null a 1 km offset
    lp = FuelLp(MODEL, [0.2] * 3, 2, [0.0, None, None])
    res = HotLp(lp, feasibility=True).solve(START)
    assert res.status == 2 and res.x is None and res.message == 'Infeasible'
    assert lp.solve(START, feasibility=True).status == 2


def test_the_first_model_of_a_process_prints_nothing():
    code = ('from orbit_gnc_core.control.cw_model import discretise_cw\n'
            'from orbit_gnc_core.control.fuel_lp import FuelLp\n'
            'from orbit_gnc_core.control.hot_lp import HotLp\n'
            'print("before", flush=True)\n'
            'lp = FuelLp(discretise_cw(1.1e-3, 60.0, 100.0), [0.2] * 3, 20, [0.0, None, None])\n'
            'HotLp(lp).solve([1000.0, 1000.0, 1000.0, 0, 0, 0])\n'
            'print("after")\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout == 'before\nafter\n' and 'HiGHS' not in out.stderr


def _sequence(lp, n_states=12, seed=7):
    rng = np.random.default_rng(seed)
    for k in range(n_states):
        yield (START * (1.0 - k / n_states) + rng.normal(0.0, [20.0] * 3 + [0.01] * 3),
               rng.normal(0.0, 1e-6, 3))


def test_the_c_api_and_highspy_give_the_same_points_bit_for_bit(monkeypatch):
    """The same LP along the same states through HiGHS's C API (the compiled step and its
    Python path) and through highspy: the same status, iterations, point and summary."""
    from orbit_gnc_core.control import hot_lp

    assert hot_lp.interface() == 'c_api', highs_capi.c_api_unavailable()
    lp = FuelLp(MODEL, [0.2] * 3, 20, [0.0, None, None], [5000.0] * 3, soft=True)
    fused, capi = HotLp(lp), HotLp(lp)
    monkeypatch.setenv('ORBIT_GNC_HIGHS_INTERFACE', 'python')
    py = HotLp(lp)
    assert (fused.interface, py.interface) == ('c_api', 'python')
    for x, d in _sequence(lp):
        r_fused, s_fused = fused.solve_summary(x, d)
        r_capi, r_py = capi.solve(x, d), py.solve(x, d)
        _, s_py = py.solve_summary(x, d)          # its second solve from the same state: 0 iterations
        assert r_fused.status == r_capi.status == r_py.status == 0
        assert r_fused.iterations == r_capi.iterations == r_py.iterations
        assert np.array_equal(r_fused.x, r_py.x) and np.array_equal(r_capi.x, r_py.x)
        assert s_fused == s_py
        u = lp.first_thrust_N(r_py.x)
        assert s_fused[:3] == tuple(np.clip(u, -0.2, 0.2)) and s_fused[3:5] == lp.terminal_miss(r_py.x)
        assert s_fused[5] == lp.max_slack_m(r_py.x)
        assert abs(s_fused[6] - lp.delta_v_m_s(r_py.x)) <= 1e-12 * lp.delta_v_m_s(r_py.x)
        assert r_fused.own_ms > 0.0 and r_fused.run_call_ms >= r_fused.own_ms


def test_a_failed_c_api_check_falls_back_to_highspy_and_says_why(monkeypatch):
    monkeypatch.setattr(highs_capi, '_check_version', lambda lib: 'HiGHS 0.0.0 (a test)')
    highs_capi._CHECKED.reset()
    try:
        assert highs_capi.library() is None
        assert highs_capi.c_api_unavailable() == 'HiGHS 0.0.0 (a test)'
        lp = FuelLp(MODEL, [0.2] * 3, 10, [0.0, None, None], soft=True)
        hot = HotLp(lp)
        res, summary = hot.solve_summary(START, np.zeros(3))
        assert hot.interface == 'python' and res.status == 0 and summary is not None
    finally:
        monkeypatch.undo()
        highs_capi._CHECKED.reset()
        assert highs_capi.library() is not None


@pytest.mark.parametrize('scenario, settle_s', [('leo_mpc_fuel', 3060.0), ('leo_mpc_fuel_peak', 3000.0)])
def test_the_fuel_mpc_flies_the_same_through_the_c_api_and_highspy(monkeypatch, scenario, settle_s):
    """leo_mpc_fuel (and its peak-priced form) for 6 h, the step compiled whole (C API) and through
    highspy: the same commands bit for bit, the same settle time and delta-v."""
    from orbit_gnc_core.loop import run_loop
    from orbit_gnc_core.missions import mission_of
    from orbit_gnc_core.scenario import load_scenario

    runs, metrics = {}, {}
    for name in ('c_api', 'python'):
        monkeypatch.setenv('ORBIT_GNC_HIGHS_INTERFACE', name)
        sc = load_scenario(scenario)
        runs[name] = run_loop(sc, duration_s=21600.0)[0]
        metrics[name] = mission_of(sc).metrics(sc, runs[name].result())
    assert np.array_equal(runs['c_api'].blocks['u_hill_N'], runs['python'].blocks['u_hill_N'])
    assert metrics['c_api']['settle_time_s'] == metrics['python']['settle_time_s'] == settle_s
    assert metrics['c_api']['delta_v_m_s'] == metrics['python']['delta_v_m_s']


def test_a_countdown_step_starts_from_the_last_plan_one_step_on():
    """The plan of N + 1 steps, flown one step, is a plan of N steps: the shorter LP started from
    the longer one's basis moved one step on reaches the cold solve's optimum in a few simplex
    iterations, where the cold solve takes many."""
    long_lp = FuelLp(MODEL, [0.2] * 3, 51, [0.0, None, None], [5000.0] * 3, soft=True)
    short_lp = FuelLp(MODEL, [0.2] * 3, 50, [0.0, None, None], [5000.0] * 3, soft=True)
    long_hot, warm, cold = HotLp(long_lp), HotLp(short_lp), HotLp(short_lp)
    first = long_hot.solve(START)
    assert first.status == 0 and first.iterations > 50
    x1 = long_lp.states(first.x)[0]               # where the plan's first step leads
    assert warm.start_from(long_hot)
    r_warm, r_cold = warm.solve(x1), cold.solve(x1)
    assert r_warm.status == r_cold.status == 0
    assert r_warm.iterations <= 5 < 50 < r_cold.iterations, (r_warm.iterations, r_cold.iterations)
    f_warm, f_cold = short_lp.cost @ r_warm.x, short_lp.cost @ r_cold.x
    assert abs(f_warm - f_cold) <= 1e-9 * f_cold
    # not one step longer (or not solved yet): nothing to start from
    assert not cold.start_from(HotLp(long_lp)) and not long_hot.start_from(warm)


def test_the_fuel_mpc_counts_down_from_its_last_plan(monkeypatch):
    """leo_mpc_fuel's manoeuvre (N = 52 down to 1, flown on its own model): each step after the
    first starts from the last plan one step on, and the countdown takes a fraction of the
    simplex iterations of cold starts, for the same plans' cost."""
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.scenario import load_scenario

    def countdown():
        ctrl = make_position_controller(load_scenario('leo_mpc_fuel'), 'mpc_fuel')
        x = np.array([1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0])
        steps = []
        for k in range(52):
            out = ctrl.command(60.0 * k, x)
            steps.append((out.info['horizon_steps'], out.info['simplex_iterations'],
                          out.info['planned_delta_v_m_s']))
            x = ctrl.model.A @ x + ctrl.model.B @ out.u_hill_N     # the model itself: the plan holds
        return ctrl, steps

    ctrl, warm = countdown()
    monkeypatch.setattr(HotLp, 'start_from', lambda self, prev: False)
    cold_ctrl, cold = countdown()
    assert [n for n, _, _ in warm] == [n for n, _, _ in cold] == list(range(52, 0, -1))
    assert ctrl.stats['shifted_starts'] == 51 and cold_ctrl.stats['shifted_starts'] == 0
    it_warm, it_cold = sum(it for _, it, _ in warm[1:]), sum(it for _, it, _ in cold[1:])
    assert it_warm * 4 < it_cold, (it_warm, it_cold)
    print(f"countdown simplex iterations: {it_warm} from the shifted bases, {it_cold} cold")
    for (_, _, dv_w), (_, _, dv_c) in zip(warm, cold):     # the same optimum (the vertex may differ)
        assert abs(dv_w - dv_c) <= 1e-6 * max(dv_c, 1e-3)


def test_a_solve_that_hits_the_iteration_limit_is_solved_again_from_scratch_and_counted(monkeypatch):
    """With an iteration limit of 1, a hot start that needs more stops at the limit; it is solved
    once more from scratch (which stops at the limit too, here), and both the result and the fuel
    MPC say so: the solve is marked restarted, the controller counts it and flies its fallback."""
    from orbit_gnc_core.control import hot_lp

    lp = FuelLp(MODEL, [0.2] * 3, 20, [0.0, None, None], [5000.0] * 3, soft=True)
    monkeypatch.setattr(hot_lp, 'iteration_limit', lambda rows, cols: 1)
    for name in ('c_api', 'python'):
        monkeypatch.setenv('ORBIT_GNC_HIGHS_INTERFACE', name)
        hot = HotLp(lp)
        res, summary = hot.solve_summary(START, np.zeros(3))
        assert res.restarted and res.status == 1 and summary is None, name
        assert res.message == 'Iteration limit reached' and res.iterations >= 2
    monkeypatch.delenv('ORBIT_GNC_HIGHS_INTERFACE')
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.scenario import load_scenario
    ctrl = make_position_controller(load_scenario('leo_mpc_fuel'), 'mpc_fuel')
    out = ctrl.command(0.0, START)
    assert out.status == 'zero' and out.info['fallback_reason'] == 'solver_failed'
    assert ctrl.stats['cold_restarts'] >= 1 and out.info['cold_restarts'] == ctrl.stats['cold_restarts']


def test_the_eq17_all_bisection_stall_of_highs_1_15_is_restarted_and_plans_as_a_fresh_controller():
    """mpc_fuel_eq17_all (every eq 17 bound priced), step 2: HiGHS 1.15.1 on one infeasible
    bisection LP ran 6.9 million iterations (65 s). Now it stops at the limit, is solved from
    scratch, and the plan is the one a fresh controller makes from the same state."""
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.experiments.leo_robustness import run_case
    from orbit_gnc_core.scenario import load_scenario

    mpc = load_scenario('leo')['controller']['mpc']
    sc = load_scenario('leo_mpc_fuel', {'controller': {'mpc_fuel': {
        'output_min_m': mpc['output_min_m'], 'output_max_m': mpc['output_max_m']}}})
    ctrl = make_position_controller(sc, 'mpc_fuel')
    tr = run_case(sc, ctrl, duration_s=180.0)
    step = tr.info[2]
    assert step['replanned'] and step['cold_restarts'] == ctrl.stats['cold_restarts']
    assert ctrl.stats['cold_restarts'] >= 1          # HiGHS 1.15.1 (requirements.txt) stalls here
    fresh = make_position_controller(sc, 'mpc_fuel')
    from orbit_gnc_core.leo.disturbance import DisturbanceModel
    from orbit_gnc_core.leo.plant import LeoPlant
    p = LeoPlant.from_scenario(sc)
    dist = DisturbanceModel(p.force_model)
    for k in range(2):
        p.step(tr.u_hill_N[k], 60.0)
    x2 = p.relative_state_hill()
    np.testing.assert_array_equal(x2, tr.x_hill[2])
    r_ref, v_ref = p.reference_eci()
    again = fresh.command(p.t_s, x2, dist.hill_accel(r_ref, v_ref, x2))
    assert again.info['min_steps'] == step['min_steps'] and again.info['horizon_steps'] == step['horizon_steps']
