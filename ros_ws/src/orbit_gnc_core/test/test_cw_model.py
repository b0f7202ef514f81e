import numpy as np
import pytest
from scipy.integrate import quad_vec
from scipy.linalg import expm

from orbit_gnc_core.control.cw_model import cw_continuous, discretise_cw
from orbit_gnc_core.validation import ParameterError

N = 1.1e-3


@pytest.mark.parametrize('dt', [1.0, 60.0, 600.0])
def test_zoh_matches_expm_and_integral(dt):
    a_c, bd_c = cw_continuous(N)
    model = discretise_cw(N, dt, 100.0, 'zoh')
    np.testing.assert_allclose(model.A, expm(a_c * dt), rtol=1e-10, atol=1e-12)
    integral, _ = quad_vec(lambda s: expm(a_c * s) @ bd_c, 0.0, dt, epsabs=1e-13)
    np.testing.assert_allclose(model.Bd, integral, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(model.B, integral / 100.0, rtol=1e-8, atol=1e-14)


def test_zoh_matches_cw_closed_form_free_motion():
    # x0 radial offset, zero velocity: x(t) = x0 (4 - 3 cos nt), y(t) = 6 x0 (sin nt - nt).
    dt, x0 = 100.0, 1000.0
    model = discretise_cw(N, dt, 100.0)
    x = np.linalg.matrix_power(model.A, 10) @ np.array([x0, 0, 0, 0, 0, 0])
    nt = N * dt * 10
    assert x[0] == pytest.approx(x0 * (4 - 3 * np.cos(nt)), rel=1e-10)
    assert x[1] == pytest.approx(6 * x0 * (np.sin(nt) - nt), rel=1e-10)


def test_euler_differs_from_zoh_and_misses_position_response():
    zoh = discretise_cw(N, 60.0, 100.0, 'zoh')
    euler = discretise_cw(N, 60.0, 100.0, 'euler')
    assert np.allclose(euler.B[:3], 0.0)           # forward Euler: thrust reaches position one step late
    assert zoh.B[0, 0] == pytest.approx(0.5 * 60.0 ** 2 / 100.0, rel=1e-3)


@pytest.mark.parametrize('kwargs, word', [({'dt_s': 0.0}, 'control_dt_s'), ({'mass_kg': -1.0}, 'mass_kg'),
                                          ({'method': 'rk4'}, 'discretisation')])
def test_invalid_inputs_name_the_parameter(kwargs, word):
    args = {'n_rad_s': N, 'dt_s': 60.0, 'mass_kg': 100.0, 'method': 'zoh'} | kwargs
    with pytest.raises(ParameterError, match=word):
        discretise_cw(**args)
