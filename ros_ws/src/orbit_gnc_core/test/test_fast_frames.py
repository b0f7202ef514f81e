"""The compiled Hill-frame kernels against the readable numpy frame functions."""
import numpy as np

from orbit_gnc_core.dynamics.frames import eci_to_hill_relative
from orbit_gnc_core.leo.disturbance import DisturbanceModel
from orbit_gnc_core.leo.fast_frames import hill_relative_from_pair
from orbit_gnc_core.leo.plant import LeoPlant
from orbit_gnc_core.scenario import load_scenario


def test_kernels_match_numpy_reference_along_a_thrusting_arc():
    sc = load_scenario('leo_mpc')
    plant, dist = LeoPlant.from_scenario(sc), DisturbanceModel.from_scenario(sc)
    for _ in range(100):
        plant.step([0.2, -0.1, 0.05], 60.0)
        r_ref, v_ref = plant.reference_eci()
        r_c, v_c = plant.chaser_eci()
        x_np = eci_to_hill_relative(r_ref, v_ref, r_c, v_c, plant.reference_accel_eci())
        x_fast = hill_relative_from_pair(plant._rv.reshape(-1), *plant._packed)
        np.testing.assert_allclose(x_fast, x_np, rtol=1e-11, atol=1e-9)
        np.testing.assert_allclose(dist.hill_accel(r_ref, v_ref, x_np),
                                   dist.hill_accel_numpy(r_ref, v_ref, x_np), rtol=1e-11, atol=1e-18)
    assert np.linalg.norm(x_np[:3]) > 1e3  # the arc went somewhere: the test is not at the origin
