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
