"""The MPC's compiled element-wise steps against their numpy equivalents."""
import numpy as np

from orbit_gnc_core.control.mpc_kernels import clipped_moves, load_state, output_bounds


def test_load_state_packs_and_refuses_non_finite():
    xd = np.full(9, 7.0)
    assert load_state(np.arange(6.0), np.array([1.0, 2.0, 3.0]), True, xd)
    assert xd.tolist() == [0, 1, 2, 3, 4, 5, 1, 2, 3]
    assert load_state(np.arange(6.0), np.array([1.0, np.nan, 3.0]), True, xd) and xd[6:].tolist() == [0, 0, 0]
    assert load_state(np.arange(6.0), np.array([1.0, 2.0, 3.0]), False, xd) and xd[6:].tolist() == [0, 0, 0]
    assert not load_state(np.array([0, 0, np.inf, 0, 0, 0.0]), np.zeros(3), True, xd)


def test_bounds_and_clipping_equal_numpy():
    rng = np.random.default_rng(3)
    y_lo = np.where(rng.random(30) < 0.3, -np.inf, rng.normal(size=30))
    y_hi = np.where(rng.random(30) < 0.3, np.inf, y_lo + 1.0)
    y_free, inf = rng.normal(size=30), 1e30
    lower, upper = np.zeros(42), np.zeros(42)
    output_bounds(y_lo, y_hi, y_free, lower, upper, 12, inf)
    np.testing.assert_array_equal(lower[12:], np.maximum(y_lo - y_free, -inf))
    np.testing.assert_array_equal(upper[12:], np.minimum(y_hi - y_free, inf))
    w, y, out = rng.normal(scale=2.0, size=12), rng.normal(scale=1e-6, size=42), np.empty(12)
    finite, active = clipped_moves(w, y, 1e-7, out)
    assert finite and active == np.count_nonzero(np.abs(y) > 1e-7)
    np.testing.assert_array_equal(out, np.clip(w, -1.0, 1.0))
    w[3] = np.nan
    assert not clipped_moves(w, y, 1e-7, out)[0]
