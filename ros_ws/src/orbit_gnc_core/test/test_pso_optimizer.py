"""Global-best PSO (eq 30-32): convergence, reproducibility, bounds, infinite-cost masking."""
import numpy as np
import pytest

from orbit_gnc_core.pso.optimizer import inertia_weight, pso_minimize
from orbit_gnc_core.validation import ParameterError


def sphere(x):
    return np.sum((x - 0.3) ** 2, axis=1)


def test_converges_on_sphere_and_respects_bounds():
    seen = []

    def f(x):
        seen.append(x.copy())
        return sphere(x)
    r = pso_minimize(f, [-1] * 4, [1] * 4, particles=40, iterations=40, seed=1)
    assert r.best_cost < 1e-3
    allx = np.concatenate(seen)
    assert allx.min() >= -1 and allx.max() <= 1
    assert all(b <= a for a, b in zip(r.history_best_cost, r.history_best_cost[1:]))


def test_same_seed_same_result_other_seed_differs():
    a = pso_minimize(sphere, [-1] * 3, [1] * 3, particles=10, iterations=5, seed=7)
    b = pso_minimize(sphere, [-1] * 3, [1] * 3, particles=10, iterations=5, seed=7)
    c = pso_minimize(sphere, [-1] * 3, [1] * 3, particles=10, iterations=5, seed=8)
    np.testing.assert_array_equal(a.best_x, b.best_x)
    assert not np.array_equal(a.best_x, c.best_x)


def test_infinite_and_nan_costs_never_win():
    def f(x):
        c = sphere(x)
        c[x[:, 0] > 0] = np.nan      # half the space "diverges"
        return c
    r = pso_minimize(f, [-1, -1], [1, 1], particles=30, iterations=20, seed=0)
    assert np.isfinite(r.best_cost) and r.best_x[0] <= 0


def test_inertia_falls_linearly_over_iterations():
    assert inertia_weight(0, 50) == 1.0
    assert inertia_weight(49, 50) == pytest.approx(0.02)


def test_bad_bounds_rejected():
    with pytest.raises(ParameterError, match='lower < upper'):
        pso_minimize(sphere, [1.0], [0.0], particles=4, iterations=1)
