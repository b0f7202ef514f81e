"""GEO orbit, initial state (paper 001 sec. 5) and the eq 5 dynamics in the compiled kernel."""
import numpy as np
import pytest

from orbit_gnc_core.constants import MU_EARTH_GEO_PAPER_M3_S2 as MU
from orbit_gnc_core.geo import kernel as K
from orbit_gnc_core.geo.orbit import elements_to_rv, initial_relative_state, relative_accel_eci, to_lvlh
from orbit_gnc_core.geo.scenario import load_geo_scenario, mu_si, target_elements_si
from orbit_gnc_core.geo.simulation import initial_state, param_row, simulate_arrays, spec_from_scenario
from orbit_gnc_core.validation import ParameterError
from orbit_gnc_core.dynamics.integrators import dop853_propagate


@pytest.fixture(scope='module')
def sc():
    return load_geo_scenario()


def test_initial_state_reproduces_printed_r_rel0(sc):
    assert mu_si(sc) == MU
    _, _, rho, rho_dot = initial_relative_state(target_elements_si(sc), 60e3, MU)
    assert np.linalg.norm(rho - np.array([-29064.5, 52433.7, 0.0])) < 0.065
    assert np.linalg.norm(rho_dot - np.array([1.9176, 1.0615, 0.0])) < 1e-3   # x 10^-3 km/s
    assert 2.1 < np.linalg.norm(rho_dot) < 2.3


def test_elements_to_rv_energy_and_bad_input():
    r, v = elements_to_rv(42164.16e3, 0.001, 0.0, 1.0, 0.4, 0.6, MU)
    a = 1.0 / (2.0 / np.linalg.norm(r) - v @ v / MU)
    assert a == pytest.approx(42164.16e3, rel=1e-12)
    with pytest.raises(ParameterError, match='e=1.2'):
        elements_to_rv(42164.16e3, 1.2, 0, 0, 0, 0, MU)


def test_lvlh_of_radial_offset_is_radial():
    r, v = elements_to_rv(42164.16e3, 0.0, 0.0, 0.0, 0.0, 0.3, MU)
    pos, _ = to_lvlh(0.01 * r, np.zeros(3), r, v)
    assert pos[0] == pytest.approx(0.01 * np.linalg.norm(r)) and abs(pos[1]) < 1e-6


def test_kernel_translation_rhs_matches_eq5(sc):
    spec = spec_from_scenario(sc, 'x', gains='decoupled', gain_unit='per_m', coupling='none',
                              attitude_case='calm', attitude_control='off')
    y, p = initial_state(sc, spec), param_row(sc, spec)
    f = np.array([10.0, -5.0, 2.0])
    dy = K.rhs_one(y, p, f, np.zeros(3), MU, True)
    ref = relative_accel_eci(y[0:3], y[6:9], f, p[15], MU)
    np.testing.assert_allclose(dy[3:6], ref, rtol=1e-12, atol=1e-15)


def test_rk4_1s_within_013m_of_dop853_over_2000s(sc):
    spec = spec_from_scenario(sc, 'x', gains='decoupled', gain_unit='per_m', coupling='none',
                              attitude_case='calm', attitude_control='off')
    y0, p = initial_state(sc, spec), param_row(sc, spec)
    p[0:6] = 0.0   # free drift: the controlled loop is ZOH, which DOP853 cannot mirror
    y, _, _ = simulate_arrays(y0[None], p[None], mu=MU, dt_s=1.0, duration_s=2000.0, record_every=10**9)
    ref = dop853_propagate(lambda t, s: K.rhs_one(s, p, np.zeros(3), np.zeros(3), MU, True), 0.0, y0,
                           2000.0, rtol=1e-12, atol=1e-9)
    assert np.linalg.norm(y[0, 0:3] - ref[0:3]) < 0.13


def test_divergence_is_masked_and_does_not_spoil_batch(sc):
    good = spec_from_scenario(sc, 'g', gains='coupled', gain_unit='per_m', coupling='lever_arm',
                              attitude_case='calm', attitude_control='euler321')
    bad = spec_from_scenario(sc, 'b', gains='coupled', gain_unit='per_m', coupling='paper',
                             attitude_case='tumbling', attitude_control='off')
    kw = dict(mu=MU, dt_s=1.0, duration_s=1500.0, record_every=10**9)
    y0 = np.stack([initial_state(sc, s) for s in (good, bad)])
    pp = np.stack([param_row(sc, s) for s in (good, bad)])
    _, m2, _ = simulate_arrays(y0, pp, **kw)
    _, m1, _ = simulate_arrays(y0[:1], pp[:1], **kw)
    assert m2[1, 6] == 1.0 and np.isnan(m2[1, 0])
    assert m2[0, 6] == 0.0
    np.testing.assert_array_equal(m1[0], m2[0])
