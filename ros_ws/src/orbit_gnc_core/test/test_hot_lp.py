"""The persistent HiGHS model (control/hot_lp.py) against scipy's milp on the same LPs."""
import subprocess
import sys

import numpy as np

from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.fuel_lp import FuelLp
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


def test_the_last_basis_answers_small_changes_and_hands_large_ones_to_highs():
    """Hold-like steps (small moves of the state): answered from the last optimal basis, the
    same optimum as milp; a large jump breaks a bound of that basis and goes to HiGHS."""
    lp = FuelLp(MODEL, [0.2] * 3, 10, [0.0, None, None], [5000.0] * 3, soft=True)
    hot, cold = HotLp(lp), HotLp(lp, reuse_basis=False)
    rng = np.random.default_rng(11)
    x_hold = np.array([0.5, -0.3, 0.2, 1e-4, -2e-4, 1e-4])
    hot.solve(x_hold)                     # HiGHS: the basis to reuse
    from_basis = []
    for k in range(20):
        x = x_hold + rng.normal(0.0, [1e-3] * 3 + [1e-7] * 3)
        ref, res, res_cold = lp.solve(x), hot.solve(x), cold.solve(x)
        assert res.status == 0 and ref.status == 0
        assert abs(lp.cost @ res.x - ref.fun) <= 1e-9 * max(1.0, abs(ref.fun))
        assert np.abs(res.x - res_cold.x).max() <= 1e-8    # the same vertex
        lo, hi = lp.row_bounds(x)
        rows = lp.A @ res.x
        assert np.all(rows >= lo - 1e-7) and np.all(rows <= hi + 1e-7)
        assert np.all(res.x >= lp.lb - 1e-9) and np.all(res.x <= lp.ub + 1e-9)
        from_basis.append(res.from_basis)
    assert all(from_basis[1:]) and hot.basis_solves >= 19 and cold.basis_solves == 0
    far = hot.solve(START)                # 1 km away: another basis, HiGHS solves it
    ref = lp.solve(START)
    assert not far.from_basis and far.status == 0
    assert abs(lp.cost @ far.x - ref.fun) <= 1e-9 * max(1.0, abs(ref.fun))


def test_the_fuel_mpc_flies_the_same_with_and_without_the_basis_reuse(monkeypatch):
    """leo_mpc_fuel for 6 h: answers from the last basis in station keeping, the same
    manoeuvre as HiGHS alone (its first moves to 1e-9 N, its delta-v to 1e-9 relative)."""
    from orbit_gnc_core.loop import run_loop
    from orbit_gnc_core.missions import mission_of
    from orbit_gnc_core.scenario import load_scenario

    answered = []
    solve = HotLp.solve

    def counting(self, x0, d=None):
        res = solve(self, x0, d)
        answered.append(res.from_basis)
        return res

    monkeypatch.setattr(HotLp, 'solve', counting)
    runs, metrics = {}, {}
    for flag in ('1', '0'):
        monkeypatch.setenv('ORBIT_GNC_FUEL_BASIS', flag)
        answered.clear()
        sc = load_scenario('leo_mpc_fuel')
        runs[flag] = run_loop(sc, duration_s=21600.0)[0]
        metrics[flag] = mission_of(sc).metrics(sc, runs[flag].result())
        assert (sum(answered) > 20) if flag == '1' else (sum(answered) == 0), sum(answered)
    assert np.abs(runs['1'].blocks['u_hill_N'] - runs['0'].blocks['u_hill_N']).max() <= 1e-9
    assert metrics['1']['settle_time_s'] == metrics['0']['settle_time_s'] == 3060.0
    assert abs(metrics['1']['delta_v_m_s'] / metrics['0']['delta_v_m_s'] - 1.0) <= 1e-9
