"""A controller step's input vectors (control/step_input.py): taken as they are when they already
are C-contiguous float64 vectors of the right length, converted otherwise."""
import numpy as np
import pytest

from orbit_gnc_core.control.step_input import all_finite, step_vector
from orbit_gnc_core.leo.plant import LeoPlant
from orbit_gnc_core.scenario import load_scenario


def test_the_plants_own_vectors_are_taken_as_they_are():
    """The compiled frames return float64 arrays whose dtype is not the ``np.dtype(np.float64)``
    instance: an identity check on the dtype had converted them at every step."""
    plant = LeoPlant.from_scenario(load_scenario('leo_mpc'))
    x = plant.relative_state_hill()
    assert x.dtype == np.float64
    assert step_vector(x, 6) is x
    a = plant.disturbance_hill()
    assert step_vector(a, 3) is a


@pytest.mark.parametrize('v', [[1.0, 2.0, 3.0], (1, 2, 3), np.arange(3), np.arange(6.0)[::2],
                               np.array([1.0, 2.0, 3.0], dtype='>f8'), np.array([[1.0, 2.0, 3.0]])])
def test_other_inputs_are_converted(v):
    out = step_vector(v, 3)
    assert out is not v and out.dtype == np.float64 and out.dtype.isnative and out.shape == (3,)
    assert out.flags.c_contiguous
    np.testing.assert_array_equal(out, np.asarray(v, dtype=float).reshape(3))


def test_a_wrong_length_is_refused():
    with pytest.raises(ValueError):
        step_vector([1.0, 2.0], 3)


def test_all_finite_decides_on_each_entry_when_the_sum_overflows():
    assert all_finite(np.array([1.0, -2.0])) and all_finite(np.array([1e308, 1e308]))
    assert not all_finite(np.array([np.inf, 0.0])) and not all_finite(np.array([np.nan, 1.0]))
