import numpy as np
import pytest

from orbit_gnc_core.constants import EarthConstants
from orbit_gnc_core.dynamics.atmosphere import ExponentialAtmosphere
from orbit_gnc_core.dynamics.drag import drag_accel
from orbit_gnc_core.dynamics.gravity import j2_accel, two_body_accel

E = EarthConstants()


def test_j2_against_hand_computed_value():
    # r = (4000, 3000, 5000) km: |r| = 7071.0678 km, r.K = 5000 km.
    r = np.array([4.0e6, 3.0e6, 5.0e6])
    rn = np.sqrt(50.0) * 1e6
    f = 1.5 * 1.08263e-3 * 3.986004418e14 * 6378137.0 ** 2 / rn ** 5   # 3 J2 mu R^2 / (2 r^5)
    zz = 5.0 * 25.0 / 50.0                                               # 5 (r.K)^2 / r^2 = 2.5
    expected = np.array([f * 1.5 * 4.0e6, f * 1.5 * 3.0e6, f * (1.5 * 5.0e6 - 2 * 5.0e6)])
    assert zz == 2.5
    np.testing.assert_allclose(j2_accel(r, E.mu_m3_s2, E.r_eq_m, E.j2), expected, rtol=1e-12)
    # magnitude check by hand: f = 3.4186e-9 1/s^2 -> a_x = 2.0512e-2 m/s^2... order 1e-2 at LEO
    assert 5e-3 < np.linalg.norm(expected) < 3e-2


def test_j2_pulls_towards_equator_and_is_batchable():
    r = np.array([[7.0e6, 0.0, 1.0e6], [7.0e6, 0.0, -1.0e6]])
    a = j2_accel(r, E.mu_m3_s2, E.r_eq_m, E.j2)
    assert a[0, 2] < 0 < a[1, 2]
    np.testing.assert_allclose(a[1], a[0] * [1, 1, -1])


def test_two_body_magnitude():
    r = np.array([6878137.0, 0, 0])
    assert np.linalg.norm(two_body_accel(r, E.mu_m3_s2)) == pytest.approx(E.mu_m3_s2 / 6878137.0 ** 2)


def test_vallado_density_table_values_and_continuity():
    atm = ExponentialAtmosphere()
    assert atm.density_kg_m3(500e3) == pytest.approx(6.967e-13)
    assert atm.density_kg_m3(550e3) == pytest.approx(6.967e-13 * np.exp(-50 / 63.822))
    below, above = atm.density_kg_m3(500e3 - 1.0), atm.density_kg_m3(500e3 + 1.0)
    assert abs(below - above) / above < 0.02


def test_drag_opposes_relative_velocity_and_corotation_matters():
    r = np.array([6878137.0, 0, 0])
    v = np.array([0, 7612.0, 0])
    a_rot = drag_accel(r, v, 1e-12, 0.0325, E.omega_rad_s, corotating=True)
    a_in = drag_accel(r, v, 1e-12, 0.0325, E.omega_rad_s, corotating=False)
    assert a_rot[1] < 0 and a_in[1] < 0
    assert abs(a_rot[1]) < abs(a_in[1])     # the atmosphere moves with the satellite here
    v_rel = 7612.0 - E.omega_rad_s * 6878137.0
    assert a_rot[1] == pytest.approx(-0.5 * 1e-12 * 0.0325 * v_rel ** 2)
