"""The fuel LP's matrix (control/fuel_lp.py), built from its entries, against the same LP stacked
from scipy's sparse blocks (the formula of the module docstring, written out independently)."""
import numpy as np
import pytest
import scipy.sparse as sp

from orbit_gnc_core.control.cw_model import discretise_cw
from orbit_gnc_core.control.fuel_lp import FuelLp


def block_matrix(lp: FuelLp) -> sp.csc_matrix:
    """Rows: dynamics z_{k+1} - A z_k - B (w+_k - w-_k); soft form also z_N + e+ - e- and, per step
    and side, position_axis(z_k) +- s (s: that row's own slack, or the side's peak slack)."""
    n = lp.n
    n_s = lp.off_e - lp.off_s
    n_rows_b = n * len(lp.sides)
    s_x = sp.identity(6 * n, format='csr') - sp.kron(sp.eye(n, k=-1), lp.a, format='csr')
    s_u = sp.kron(sp.identity(n, format='csr'), lp.b, format='csr')
    tail = [sp.csr_matrix((6 * n, n_s + 12))] if lp.soft else []
    rows = [sp.hstack([-s_u, s_u, s_x] + tail, format='csr')]
    if lp.soft:
        rows.append(sp.hstack((sp.csr_matrix((6, 6 * n + 6 * (n - 1))), sp.identity(6),
                               sp.csr_matrix((6, n_s)), sp.identity(6), -sp.identity(6)), format='csr'))
        r, c, v = [], [], []
        for k in range(n):
            for j, (axis, is_lower, _) in enumerate(lp.sides):
                row = k * len(lp.sides) + j
                r += [row, row]
                c += [lp.off_z + 6 * k + axis, lp.off_s + (j if lp.bound_slack == 'peak' else row)]
                v += [1.0, 1.0 if is_lower else -1.0]
        rows.append(sp.csr_matrix((v, (r, c)), shape=(n_rows_b, lp.n_var)))
    return sp.vstack(rows, format='csc')


@pytest.mark.parametrize('dt_s', [10.0, 60.0])
@pytest.mark.parametrize('n', [1, 2, 10, 37])
@pytest.mark.parametrize('bounds', [([0.0, None, None], [5000.0] * 3), (None, None), ([0.0] * 3, None)])
@pytest.mark.parametrize('soft, slack', [(True, 'per_step'), (True, 'peak'), (False, 'per_step')])
def test_the_matrix_is_the_block_formulas_entry_for_entry(dt_s, n, bounds, soft, slack):
    lp = FuelLp(discretise_cw(1.1e-3, dt_s, 100.0), [0.2, 0.1, 0.3], n, *bounds, soft=soft,
                scale=(1000.0, 1.0), bound_slack=slack)
    ref, got = block_matrix(lp), lp.A
    assert got.shape == ref.shape and got.has_sorted_indices
    # the same arrays (HiGHS is handed them as they are, so the same LP to the bit)
    for name in ('indptr', 'indices', 'data'):
        assert np.array_equal(getattr(got, name), getattr(ref, name)), name
        assert getattr(got, name).dtype == getattr(ref, name).dtype, name


def test_the_bound_rows_and_columns_hold_each_side():
    lp = FuelLp(discretise_cw(1.1e-3, 60.0, 100.0), [0.2] * 3, 4, [0.0, -10.0, None], [5000.0, None, 20.0],
                soft=True)
    n_dyn = 6 * lp.n + 6
    sides = len(lp.sides)
    assert sides == 4 and lp.row_lo.size == n_dyn + 4 * sides
    # per step: dx >= 0, dy >= -10 m, dx <= 5 km, dz <= 20 m (lower sides first)
    np.testing.assert_array_equal(lp.row_lo[n_dyn:n_dyn + sides], [0.0, -10.0, -np.inf, -np.inf])
    np.testing.assert_array_equal(lp.row_hi[n_dyn:n_dyn + sides], [np.inf, np.inf, 5000.0, 20.0])
    hard = FuelLp(discretise_cw(1.1e-3, 60.0, 100.0), [0.2] * 3, 4, [0.0, -10.0, None], [5000.0, None, 20.0])
    z1 = hard.off_z
    assert (hard.lb[z1], hard.lb[z1 + 1], hard.ub[z1], hard.ub[z1 + 2]) == (0.0, -10.0, 5000.0, 20.0)
    assert np.all(hard.lb[hard.off_s - 6:hard.off_s] == 0.0) and np.all(hard.ub[hard.off_s - 6:hard.off_s] == 0.0)


def test_the_peak_form_has_one_slack_per_side_priced_per_m():
    model = discretise_cw(1.1e-3, 60.0, 100.0)
    sides = ([0.0, -10.0, None], [5000.0, None, 20.0])
    step = FuelLp(model, [0.2] * 3, 4, *sides, soft=True, bound_penalty=0.7)
    peak = FuelLp(model, [0.2] * 3, 4, *sides, soft=True, bound_penalty=0.7, bound_slack='peak')
    assert step.off_e - step.off_s == 4 * 4 and peak.off_e - peak.off_s == 4
    assert peak.A.shape[0] == step.A.shape[0]          # the same rows, fewer columns
    np.testing.assert_array_equal(peak.row_lo, step.row_lo)
    np.testing.assert_array_equal(peak.cost[peak.off_s:peak.off_e], [0.7] * 4)     # m/s per m, positions in m
    # each side's rows (one per step) all hold its one slack
    bound_rows = peak.A[6 * peak.n + 6:].tocsr()
    for j in range(4):
        col = bound_rows[:, peak.off_s + j].toarray().ravel()
        assert np.count_nonzero(col) == peak.n
    with pytest.raises(ValueError, match='bound_slack'):
        FuelLp(model, [0.2] * 3, 4, *sides, soft=True, bound_slack='max')
