import numpy as np
import pytest

from orbit_gnc_core.constants import MU_EARTH_M3_S2
from orbit_gnc_core.dynamics.frames import eci_to_hill_relative, hill_dcm, hill_to_eci_state
from orbit_gnc_core.dynamics.kepler import elements_to_rv


def _reference():
    return elements_to_rv(6878137.0, 0.001, np.radians(97), np.radians(75), np.radians(55),
                          np.radians(10), MU_EARTH_M3_S2)


@pytest.mark.parametrize('seed', range(5))
def test_eci_hill_round_trip(seed):
    rng = np.random.default_rng(seed)
    r_ref, v_ref = _reference()
    x_hill = np.concatenate((rng.uniform(-5e3, 5e3, 3), rng.uniform(-5, 5, 3)))
    a_ref = rng.normal(0, 1e-2, 3)
    r, v = hill_to_eci_state(r_ref, v_ref, x_hill, a_ref)
    back = eci_to_hill_relative(r_ref, v_ref, r, v, a_ref)
    np.testing.assert_allclose(back, x_hill, rtol=0, atol=1e-9)


def test_hill_axes_follow_convention():
    r_ref, v_ref = _reference()
    dcm = hill_dcm(r_ref, v_ref)
    np.testing.assert_allclose(dcm @ dcm.T, np.eye(3), atol=1e-14)
    assert dcm[0] @ r_ref == pytest.approx(np.linalg.norm(r_ref))      # x radial out
    assert dcm[1] @ v_ref > 0.99 * np.linalg.norm(v_ref)               # y along-track
    assert np.linalg.det(dcm) == pytest.approx(1.0)


def test_point_fixed_in_rotating_frame_has_zero_relative_velocity():
    # A point radially above the reference, rotating with the frame: v = v_ref + omega x dr.
    r_ref, v_ref = _reference()
    omega = np.cross(r_ref, v_ref) / np.linalg.norm(r_ref) ** 2
    dr = 100.0 * r_ref / np.linalg.norm(r_ref)
    rel = eci_to_hill_relative(r_ref, v_ref, r_ref + dr, v_ref + np.cross(omega, dr))
    np.testing.assert_allclose(rel, [100.0, 0, 0, 0, 0, 0], atol=1e-9)
