"""The least eq 17 excursion of any manoeuvre (``control.bounds.min_violation``, issue 11).

Checked against an LP of another form: FuelLp's hard form, with the bounds widened on the state
variables themselves, must be feasible just above the least excursion and infeasible just
below it. And the plan it returns, replayed through the model, has that excursion and ends at
rest.
"""
import numpy as np
import pytest

from orbit_gnc_core.control.bounds import min_violation
from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.fuel_lp import FuelLp

N_RAD_S = 0.0011067834463349404      # the paper's 500 km reference orbit
MASS_KG = 100.0
X0 = np.array([1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0])   # the paper's start [m, m/s]
LOWER_M, UPPER_M = [0.0, 0.0, 0.0], [5000.0] * 3        # eq 17
DT_S, HORIZON_S = 60.0, 5400.0


@pytest.fixture(scope='module')
def least():
    return min_violation(N_RAD_S, MASS_KG, X0, [0.2] * 3, HORIZON_S, LOWER_M, UPPER_M, DT_S)


def _box_feasible(margin_m):
    """Whether some plan keeps every position within eq 17's box widened by ``margin_m``."""
    lp = FuelLp(discretise_cw(N_RAD_S, DT_S, MASS_KG), [0.2] * 3, int(HORIZON_S / DT_S),
                [v - margin_m for v in LOWER_M], [v + margin_m for v in UPPER_M])
    return lp.solve(X0, feasibility=True).status == 0


def test_no_plan_keeps_closer_to_the_box_than_the_least_excursion(least):
    v = least['violation_m']
    assert 400.0 < v < 450.0          # dy >= 0 alone needs 0.225 N: it cannot hold at 0.2 N
    assert _box_feasible(v + 0.01) and not _box_feasible(v - 0.01)


def test_its_plan_has_that_excursion_and_ends_at_rest(least):
    model = discretise_cw(N_RAD_S, DT_S, MASS_KG)
    x, xs = X0.copy(), []
    u = least['thrust_N']
    assert u.shape == (int(HORIZON_S / DT_S), 3) and np.abs(u).max() <= 0.2 + 1e-9
    for u_k in u:
        x = model.A @ x + model.B @ u_k
        xs.append(x)
    pos = np.asarray(xs)[:, :3]
    excursion = max(0.0, np.max(np.asarray(LOWER_M) - pos), np.max(pos - np.asarray(UPPER_M)))
    assert excursion == pytest.approx(least['violation_m'], abs=1e-3)
    assert np.abs(x).max() < 1e-6
    dv = np.abs(u).sum() * DT_S / MASS_KG
    assert dv == pytest.approx(least['delta_v_m_s'], rel=1e-9)


def test_it_is_zero_where_the_bounds_can_hold():
    r = min_violation(N_RAD_S, MASS_KG, X0, [0.3] * 3, HORIZON_S, LOWER_M, UPPER_M, DT_S)
    assert r['violation_m'] == pytest.approx(0.0, abs=1e-6)


def test_a_horizon_too_short_to_reach_rest_is_refused():
    with pytest.raises(RuntimeError, match='no rest at the origin within 600'):
        min_violation(N_RAD_S, MASS_KG, X0, [0.2] * 3, 600.0, LOWER_M, UPPER_M, DT_S)
