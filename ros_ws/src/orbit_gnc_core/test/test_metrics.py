import numpy as np
import pytest

from orbit_gnc_core.metrics import leo_metrics, settle_time_s


def test_settle_time_is_first_time_after_which_error_stays_small():
    t = np.arange(6) * 10.0
    x = np.zeros((6, 6))
    x[:, 0] = [100, 5, 20, 5, 1, 0]
    assert settle_time_s(t, x) == 30.0
    x[-1, 0] = 50
    assert settle_time_s(t, x) is None


def test_delta_v_peak_and_violation_with_zoh():
    t = np.array([0.0, 10.0, 20.0])
    u = np.array([[0.2, -0.1, 0.0], [0.0, 0.0, 0.3], [0.0, 0.0, 0.0]])
    x = np.zeros((3, 6))
    x[:, 0] = [-2.0, 0.0, 1.0]
    m = leo_metrics(t, x, u, 100.0, 0.2, 5677.0, dt_last_s=10.0)
    assert m['delta_v_m_s'] == pytest.approx((0.3 * 10 + 0.3 * 10) / 100.0)
    assert m['peak_force_N'] == pytest.approx(0.3)
    assert m['thrust_violation_N'] == pytest.approx(0.1)
    assert m['min_radial_m'] == -2.0


def test_keep_cost_uses_the_last_orbit_after_settling():
    t = np.arange(0.0, 300.0, 10.0)
    x = np.zeros((30, 6))
    x[:5, 0] = 100.0                       # settles at t = 50 s
    u = np.zeros((30, 3))
    u[:10, 0] = 0.2                        # manoeuvre tail, outside the last orbit
    u[20:, 1] = 0.01                       # holding thrust over the last 100 s
    m = leo_metrics(t, x, u, 100.0, 0.2, period_s=100.0)
    assert m['settle_time_s'] == 50.0
    assert m['keep_delta_v_m_s_per_orbit'] == pytest.approx(0.01 * 100.0 / 100.0)
    assert leo_metrics(t, x, u, 100.0, 0.2, period_s=400.0)['keep_delta_v_m_s_per_orbit'] is None
