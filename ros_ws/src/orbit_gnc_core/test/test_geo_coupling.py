"""Coupling models (eq 20-22): the paper's form and the lever-arm kinematics."""
import numpy as np
import pytest

from orbit_gnc_core.attitude.quaternion import dcm_from_quat
from orbit_gnc_core.constants import MU_EARTH_GEO_PAPER_M3_S2 as MU
from orbit_gnc_core.geo import kernel as K
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.geo.simulation import initial_state, param_row, spec_from_scenario


@pytest.fixture(scope='module')
def sc():
    return load_geo_scenario()


def _yp(sc, coupling, case='tumbling'):
    s = spec_from_scenario(sc, 'x', gains='coupled', gain_unit='per_m', coupling=coupling,
                           attitude_case=case, attitude_control='off')
    return initial_state(sc, s), param_row(sc, s)


def test_paper_term_is_centrifugal_with_omega_br(sc):
    y, p = _yp(sc, 'paper')
    y0, p0 = _yp(sc, 'none')
    d = K.rhs_one(y, p, np.zeros(3), np.zeros(3), MU, True)[3:6] - \
        K.rhs_one(y0, p0, np.zeros(3), np.zeros(3), MU, True)[3:6]
    _, eul = K.control_one(y, p, True)
    out, _ = K.control_one(y, p, True)
    w = out[8:11]
    # |w x (w x rho)| is of order |w|^2 |rho| and dominates K_P/m |rho| (the instability)
    assert np.linalg.norm(d) > 0.3 * (w @ w) * np.linalg.norm(y[0:3])
    assert w @ w > p[0] / p[15]


def test_lever_arm_point_kinematics(sc):
    y, p = _yp(sc, 'lever_arm')
    out, _ = K.control_one(y, p, True)
    a = dcm_from_quat(y[12:16])
    rho_p = y[0:3] - a.T @ p[16:19]
    assert out[6] == pytest.approx(np.linalg.norm(rho_p), rel=1e-12)
    # the PD force acts on rho_p, rho_p' = rho' - A^T (w x d)
    rho_p_dot = y[3:6] - a.T @ np.cross(y[16:19], p[16:19])
    np.testing.assert_allclose(out[0:3], p[0:3] * rho_p + p[3:6] * rho_p_dot, rtol=1e-10)
    # the centre of mass itself is not accelerated by the rotation
    y0, p0 = _yp(sc, 'none')
    np.testing.assert_array_equal(K.rhs_one(y, p, np.zeros(3), np.zeros(3), MU, True)[3:6],
                                  K.rhs_one(y0, p0, np.zeros(3), np.zeros(3), MU, True)[3:6])
