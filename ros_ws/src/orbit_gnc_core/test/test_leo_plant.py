import numpy as np
import pytest

from orbit_gnc_core.leo.disturbance import DisturbanceModel
from orbit_gnc_core.leo.plant import LeoPlant
from orbit_gnc_core.scenario import deep_merge, load_scenario
from orbit_gnc_core.validation import ParameterError

SC = load_scenario('leo_mpc')


@pytest.mark.parametrize('reference_model', ['keplerian', 'j2', 'j2_drag'])
def test_compiled_rk4_equals_numpy_rk4(reference_model):
    sc = deep_merge(SC, {'reference_model': reference_model})
    fast = LeoPlant.from_scenario(sc)
    slow = LeoPlant.from_scenario(deep_merge(sc, {'simulation': {'integrator': 'rk4_numpy'}}))
    for u in ([0.1, -0.2, 0.05], [0.0, 0.0, 0.0]):
        fast.step(u, 60.0)
        slow.step(u, 60.0)
    np.testing.assert_allclose(fast.relative_state_hill(), slow.relative_state_hill(), rtol=1e-10, atol=1e-8)


def test_rk4_close_to_dop853_over_an_orbit():
    rk4 = LeoPlant.from_scenario(SC)
    ref = LeoPlant.from_scenario(deep_merge(SC, {'simulation': {'integrator': 'dop853'}}))
    for _ in range(95):
        rk4.step([0.05, 0.05, 0.0], 60.0)
        ref.step([0.05, 0.05, 0.0], 60.0)
    assert np.linalg.norm(rk4.relative_state_hill()[:3] - ref.relative_state_hill()[:3]) < 0.01


def test_initial_relative_state_is_the_scenario_one():
    np.testing.assert_allclose(LeoPlant.from_scenario(SC).relative_state_hill(),
                               [1000, 1000, 1000, 0, 0, 0], atol=1e-8)


def test_plant_saturates_and_rejects_non_finite_thrust():
    plant = LeoPlant.from_scenario(SC)
    np.testing.assert_array_equal(plant.step([5.0, -5.0, 0.1], 1.0), [0.2, -0.2, 0.1])
    np.testing.assert_array_equal(plant.step([np.nan, 0.1, 0.1], 1.0), [0.0, 0.0, 0.0])


def test_reference_model_sets_the_disturbance_level():
    # Keplerian reference: the full J2 differential ~1e-2 m/s^2, above what 0.2 N gives 100 kg.
    kep = LeoPlant.from_scenario(deep_merge(SC, {'reference_model': 'keplerian'})).disturbance_hill()
    j2 = LeoPlant.from_scenario(SC).disturbance_hill()
    assert np.linalg.norm(kep) > 5 * 0.2 / 100.0
    assert np.linalg.norm(j2) < 1e-4


def test_controller_disturbance_model_equals_plant_truth():
    plant = LeoPlant.from_scenario(SC)
    plant.step([0.1, 0.0, 0.0], 300.0)
    r_ref, v_ref = plant.reference_eci()
    est = DisturbanceModel.from_scenario(SC).hill_accel(r_ref, v_ref, plant.relative_state_hill())
    np.testing.assert_allclose(est, plant.disturbance_hill(), rtol=1e-9, atol=1e-15)


def test_invalid_scenario_values_are_refused():
    with pytest.raises(ParameterError, match=r'spacecraft.mass_kg=0.0 is invalid: must be > 0'):
        LeoPlant.from_scenario(deep_merge(SC, {'spacecraft': {'mass_kg': 0.0}}))
    with pytest.raises(ParameterError, match='reference_model'):
        LeoPlant.from_scenario(deep_merge(SC, {'reference_model': 'newtonian'}))


@pytest.mark.parametrize('reference_model', ['keplerian', 'j2', 'j2_drag'])
def test_compiled_accelerations_equal_the_numpy_force_model(reference_model):
    from orbit_gnc_core.leo.fast_propagator import pair_perturbation, reference_accel
    plant = LeoPlant.from_scenario(deep_merge(SC, {'reference_model': reference_model}))
    plant.step([0.1, 0.0, -0.1], 600.0)
    fm, y = plant.force_model, plant._rv.reshape(-1)
    np.testing.assert_allclose(pair_perturbation(y, *plant._packed), fm.pair_perturbation(plant._rv),
                               rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(reference_accel(y, *plant._packed), fm.pair_rhs(plant._rv, np.zeros(3))[1, 3:],
                               rtol=1e-13)


def test_own_ephemeris_equals_the_plant_reference_bit_for_bit():
    from orbit_gnc_core.leo.ephemeris import ReferenceEphemeris
    plant, eph = LeoPlant.from_scenario(SC), ReferenceEphemeris(SC)
    for k in range(50):
        r, v = eph.state_at(plant.t_s)
        assert np.array_equal(r, plant.reference_eci()[0]) and np.array_equal(v, plant.reference_eci()[1])
        plant.step([0.2, -0.1, 0.05], SC['simulation']['control_dt_s'])
    np.testing.assert_array_equal(eph.state_at(0.0)[0], LeoPlant.from_scenario(SC).reference_eci()[0])
    with pytest.raises(ValueError, match='multiple of control_dt_s'):
        eph.state_at(10.0)


def test_ephemeris_prefetch_gives_the_same_states_and_keeps_the_last_one():
    from orbit_gnc_core.leo.ephemeris import ReferenceEphemeris
    dt = SC['simulation']['control_dt_s']
    plain, ahead = ReferenceEphemeris(SC), ReferenceEphemeris(SC)
    for k in range(20):
        r, v = ahead.state_at(k * dt)
        assert np.array_equal(r, plain.state_at(k * dt)[0]) and np.array_equal(v, plain.state_at(k * dt)[1])
        ahead.prefetch_next()
        # A resent state (same stamp after the prefetch) is a lookup, not a propagation from t = 0.
        assert np.array_equal(ahead.state_at(k * dt)[0], r) and ahead._k == k + 1


@pytest.mark.parametrize('dt_s,h_max_s', [(60.0, 1.0), (60.0, 60.0), (10.0, 3.0), (0.1, 0.1)])
def test_split_rk4_is_rk4_pair_bit_for_bit(dt_s, h_max_s):
    from orbit_gnc_core.leo.fast_propagator import rk4_chaser, rk4_pair, rk4_reference_stages
    plant = LeoPlant.from_scenario(SC)
    plant.step([0.2, -0.1, 0.05], 600.0)
    y, a = plant._rv.reshape(-1).copy(), np.array([1e-4, -2e-4, 3e-5])
    stages, ref_final = rk4_reference_stages(y, dt_s, h_max_s, *plant._packed)
    assert np.array_equal(rk4_chaser(y, stages, ref_final, a, dt_s, *plant._packed),
                          rk4_pair(y, a, dt_s, h_max_s, *plant._packed))


def test_prepared_step_gives_the_same_trajectory():
    ahead, plain = LeoPlant.from_scenario(SC), LeoPlant.from_scenario(SC)
    dt = SC['simulation']['control_dt_s']
    for k in range(30):
        ahead.prepare_step(dt)
        if k == 10:
            ahead.prepare_step(2 * dt)   # prepared for another step length: redone, not misused
        ahead.step([0.2, -0.1, 0.05 * k], dt)
        plain.step([0.2, -0.1, 0.05 * k], dt)
        assert np.array_equal(ahead._rv, plain._rv)
