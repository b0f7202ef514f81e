"""The LP fuel bound where HiGHS's interior point method is wrong (control/bounds.py)."""
import numpy as np
import pytest

from orbit_gnc_core.control.bounds import IPM_MIN_STEPS, min_delta_v_m_s
from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.fuel_lp import FuelLp
from orbit_gnc_core.experiments.leo import _manoeuvre
from orbit_gnc_core.scenario import deep_merge, load_scenario


def test_an_lp_the_interior_point_method_calls_infeasible_gets_the_simplex_bound():
    # At 620 km (the paper's variant), dx >= 0, 5,640 s: HiGHS's IPM says "infeasible", which
    # stopped `orbit-gnc experiment leo --altitude 620` in its frontier; the simplex solves it.
    sc = deep_merge(load_scenario('leo_mpc'), {'orbit': {'altitude_m': 620000.0}})
    n, mass, x0, u_max = _manoeuvre(sc)
    steps = 564
    assert steps > IPM_MIN_STEPS
    lp = FuelLp(discretise_cw(n, 10.0, mass), u_max, steps, [0.0, None, None], soft=False)
    # (with highspy/scipy of requirements.lock the IPM answers status 2 here; measured 2026-12-24)
    simplex = lp.solve(x0, method='simplex')
    assert simplex.status == 0
    dv = min_delta_v_m_s(n, mass, x0, u_max, steps * 10.0, 10.0, radial_min_m=0.0)
    assert dv == pytest.approx(simplex.fun, rel=1e-9) and np.isfinite(dv)
