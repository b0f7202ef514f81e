import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.lqr import LqrController, dlqr_gain


def test_scalar_gain_matches_known_solution():
    # x+ = x + u, Q = R = 1: P = (1 + sqrt 5)/2 (golden ratio), K = P / (1 + P).
    p = (1 + np.sqrt(5)) / 2
    assert dlqr_gain(np.eye(1), np.eye(1), np.eye(1), np.eye(1))[0, 0] == pytest.approx(p / (1 + p), rel=1e-12)


def test_double_integrator_gain_satisfies_riccati():
    a = np.array([[1.0, 1.0], [0.0, 1.0]])
    b = np.array([[0.5], [1.0]])
    q, r = np.diag([1.0, 0.0]), np.array([[0.1]])
    k = dlqr_gain(a, b, q, r)
    p = solve_discrete_are(a, b, q, r)
    np.testing.assert_allclose(k, np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a))
    assert np.all(np.abs(np.linalg.eigvals(a - b @ k)) < 1.0)


def test_cw_lqr_is_stabilising_and_saturation_variant_clips():
    model = discretise_cw(1.1e-3, 60.0, 100.0)
    raw = LqrController(model, [0.015] * 3, [0.08] * 3, [0.2] * 3)
    sat = LqrController(model, [0.015] * 3, [0.08] * 3, [0.2] * 3, saturate=True)
    assert np.max(np.abs(np.linalg.eigvals(model.A - model.B @ raw.K))) < 1.0
    x = [1000.0, 1000.0, 1000.0, 0, 0, 0]
    assert np.max(np.abs(raw.command(0, x).u_hill_N)) > 0.2          # the paper's LQR asks for more
    out = sat.command(0, x)
    assert np.max(np.abs(out.u_hill_N)) <= 0.2 and out.status == 'saturated'
