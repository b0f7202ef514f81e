"""Sidi quaternion convention, eq 9-11 and 28, the Euler-rate conversion and the kernel's attitude rhs."""
import warnings

import numpy as np
import pytest

from orbit_gnc_core.attitude.dynamics import euler_rhs, orbital_frame_dcm, orbital_rate_R
from orbit_gnc_core.attitude.quaternion import (EulerSingularityWarning, dcm_from_euler321, dcm_from_quat,
                                                euler321_from_quat, euler321_rates_to_body_rates,
                                                normalize, quat_derivative, quat_from_euler321,
                                                quat_multiply)
from orbit_gnc_core.constants import MU_EARTH_GEO_PAPER_M3_S2 as MU
from orbit_gnc_core.geo import kernel as K
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.geo.simulation import initial_state, param_row, simulate_runs, spec_from_scenario


def test_scalar_last_single_axis_rotation():
    a = 0.3
    q = np.array([0.0, 0.0, np.sin(a / 2), np.cos(a / 2)])   # about z
    np.testing.assert_allclose(dcm_from_quat(q), dcm_from_euler321(0, 0, a), atol=1e-15)


def test_composition_and_euler_roundtrip():
    rng = np.random.default_rng(4)
    qa, qb = normalize(rng.normal(size=4)), normalize(rng.normal(size=4))
    np.testing.assert_allclose(dcm_from_quat(quat_multiply(qa, qb)), dcm_from_quat(qa) @ dcm_from_quat(qb), atol=1e-14)
    e = np.radians([3.0, 2.5, 4.0])
    np.testing.assert_allclose(euler321_from_quat(quat_from_euler321(*e)), e, atol=1e-14)


def test_euler_singularity_warns():
    q = quat_from_euler321(0.1, np.radians(89.0), 0.2)
    with pytest.warns(EulerSingularityWarning):
        euler321_from_quat(q)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        euler321_from_quat(quat_from_euler321(0.1, np.radians(40.0), 0.2))


def test_euler_rate_to_body_rate_by_finite_difference():
    e = np.radians([3.0, 2.5, 4.0])
    de = np.radians([2.5, 2.5, 2.5])
    h = 1e-6
    a0, a1 = dcm_from_euler321(*e), dcm_from_euler321(*(e + h * de))
    skew = -(a1 - a0) @ a0.T / h   # A' = -[w x] A
    w_fd = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    np.testing.assert_allclose(euler321_rates_to_body_rates(e, de), w_fd, rtol=1e-5)


def test_orbital_rate_circular_is_minus_omega0():
    r = np.array([42164e3, 0, 0.0])
    v = np.array([0, np.sqrt(MU / 42164e3), 0.0])
    w = orbital_rate_R(r, v)
    assert w[1] == pytest.approx(-np.sqrt(MU / 42164e3**3)) and w[0] == 0 and w[2] == 0
    c = orbital_frame_dcm(r, v)
    np.testing.assert_allclose(c[2], [-1, 0, 0])   # z_R nadir


def test_kernel_attitude_rhs_matches_references():
    sc = load_geo_scenario()
    s = spec_from_scenario(sc, 'x', gains='coupled', gain_unit='per_m', coupling='none',
                           attitude_case='tumbling', attitude_control='off')
    y, p = initial_state(sc, s), param_row(sc, s)
    y[19:22] = [1.0, -2.0, 0.5]
    t = np.array([0.1, -0.2, 0.3])
    dy = K.rhs_one(y, p, np.zeros(3), t, MU, True)
    np.testing.assert_allclose(dy[12:16], quat_derivative(y[12:16], y[16:19]), rtol=1e-12)
    np.testing.assert_allclose(dy[16:19], euler_rhs(y[16:19], y[19:22], p[12:15], np.zeros(3), -t), rtol=1e-12)


def test_initial_attitude_matches_table4():
    sc = load_geo_scenario()
    s = spec_from_scenario(sc, 'x', gains='coupled', gain_unit='per_m', coupling='none',
                           attitude_case='tumbling', attitude_control='euler321')
    out, eul = K.control_one(initial_state(sc, s), param_row(sc, s), True)
    np.testing.assert_allclose(np.degrees(eul), [3.0, 2.5, 4.0], atol=1e-9)
    e = np.radians([3.0, 2.5, 4.0])
    np.testing.assert_allclose(out[8:11], euler321_rates_to_body_rates(e, np.radians([2.5] * 3)), atol=1e-12)


@pytest.mark.parametrize('law', ['euler321', 'quaternion'])
def test_pd_laws_calm_a_tumble(law):
    sc = load_geo_scenario()
    s = spec_from_scenario(sc, 'x', gains='coupled', gain_unit='per_m', coupling='none',
                           attitude_case='tumbling', attitude_control=law)
    r = simulate_runs(sc, [s], duration_s=1500.0)
    m = r.metric_dict(0)
    assert m['attitude_settle_time_s'] is not None and m['attitude_settle_time_s'] < 1500
    assert m['final_attitude_error_deg'] < 0.5
    assert np.all(np.abs(np.linalg.norm(r.y_final[0, 12:16]) - 1.0) < 1e-12)
