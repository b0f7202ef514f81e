"""OSQP's C API through ctypes (``osqp_capi``) against osqp's Python interface: the same solver,
so every solve and every closed loop must be the same bit for bit."""
import numpy as np
import osqp
import pytest
import scipy.sparse as sp

from orbit_gnc_core.control import osqp_capi
from orbit_gnc_core.control.osqp_problem import OsqpProblem
from orbit_gnc_core.loop import run_loop
from orbit_gnc_core.scenario import load_scenario

SETTINGS = {'eps_abs': 1e-6, 'eps_rel': 1e-6, 'max_iter': 10000, 'polishing': False,
            'check_termination': 10, 'verbose': False}


def test_c_api_passes_its_checks_here():
    assert osqp_capi.c_api() is not None, osqp_capi.c_api_unavailable()
    assert osqp_capi.c_api_unavailable() is None


def _random_qp(rng, n, m):
    """P > 0, A = [I; random rows; e_0] (the last row repeats x_0: infeasible at will)."""
    half = rng.normal(size=(n, n))
    P = sp.csc_matrix(np.triu(half @ half.T + 0.1 * np.eye(n)))
    A = sp.csc_matrix(np.vstack((np.eye(n), rng.normal(size=(m - 1, n)), np.eye(1, n))))
    return P, A


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_every_solve_equals_the_python_interface(seed):
    """Updates with infinite bounds, warm starts, an infeasible step and polishing on one seed."""
    rng = np.random.default_rng(seed)
    n, m = 8, 12
    P, A = _random_qp(rng, n, m)
    settings = {**SETTINGS, 'polishing': seed == 2}
    lo, hi = -np.ones(n + m), np.ones(n + m)
    c = OsqpProblem(P, A, lo, hi, settings, interface='c_api')
    py = OsqpProblem(P, A, lo, hi, settings, interface='python')
    assert (c.interface, py.interface) == ('c_api', 'python')
    statuses = set()
    for k in range(12):
        q = rng.normal(size=n)
        l, u = -rng.uniform(0.1, 2.0, n + m), rng.uniform(0.1, 2.0, n + m)
        l[n + k % m] = -np.inf
        if k == 7:     # primal infeasible: x_0 <= 0.5 (box row) and x_0 >= 1 (last row)
            u[0], l[-1], u[-1] = 0.5, 1.0, 2.0
        for prob in (c, py):
            prob.update(q, l, u)
            if k % 3:
                prob.warm_start(np.full(n, 0.01 * k))
        rc, rp = c.solve_raw(), py.solve_raw()
        statuses.add(rp[0])
        assert rc[0] == rp[0] and rc[3] == rp[3], k
        if rp[0] == 'solved':
            assert np.array_equal(rc[1], rp[1]) and np.array_equal(rc[2], rp[2]), k
    assert {'solved', 'primal infeasible'} <= statuses


def test_data_osqp_refuses_is_an_error_not_ignored():
    """l > u: the Python interface prints OSQP's error and keeps the old data; the C path raises."""
    P, A = sp.eye(2, format='csc'), sp.eye(2, format='csc')
    prob = OsqpProblem(P, A, -np.ones(2), np.ones(2), SETTINGS, interface='c_api')
    with pytest.raises(ValueError, match='refused the data'):
        prob.update(np.zeros(2), np.array([1.0, -1.0]), np.array([0.5, 1.0]))


def test_solution_is_a_copy_not_a_view():
    rng = np.random.default_rng(5)
    P, A = _random_qp(rng, 4, 2)
    prob = OsqpProblem(P, A, -np.ones(6), np.ones(6), SETTINGS, interface='c_api')
    prob.update(np.ones(4), -np.ones(6), np.ones(6))
    x1 = prob.solve_raw()[1]
    keep = x1.copy()
    prob.update(-np.ones(4), -np.ones(6), np.ones(6))
    prob.solve_raw()
    assert np.array_equal(x1, keep)


@pytest.mark.parametrize('name, soft', [('leo_mpc', None), ('leo_mpc', 'l1'), ('leo_mpc_stable', None)])
def test_closed_loop_is_the_same_through_either_interface(name, soft, monkeypatch):
    """The paper's MPC through the compiled hard step (``mpc_fused``) on the C API, against
    the Python interface step by step: its hard QP and soft fallback, its L1 form, and the
    stable form (whitened and plain QPs, not fused): 40 steps of 60 s, the same states and
    commands bit for bit."""
    runs = {}
    for interface in ('c_api', 'python'):
        monkeypatch.setenv('ORBIT_GNC_OSQP_INTERFACE', interface)
        sc = load_scenario(name, {'controller': {'mpc': {'soft': soft}}} if soft else None)
        runs[interface] = run_loop(sc, duration_s=2400.0)[0]
    a, b = runs['c_api'], runs['python']
    assert np.array_equal(a.blocks['x_hill'], b.blocks['x_hill'])
    assert np.array_equal(a.blocks['u_hill_N'], b.blocks['u_hill_N'])
    assert a.status == b.status
    assert np.abs(a.blocks['u_hill_N']).max() > 0.1    # it manoeuvres
    if name == 'leo_mpc':   # both the hard QP and the path after its rejection were taken
        assert {'ok', 'soft_constraints'} <= set(a.status), set(a.status)


def test_the_paper_form_takes_the_fused_step_on_the_c_api(monkeypatch):
    from orbit_gnc_core.control.cw_model import discretise_cw
    from orbit_gnc_core.control.mpc import MpcController

    model = discretise_cw(1.1e-3, 60.0, 100.0)
    args = (model, 10, 4, [0.015] * 3, [0.08] * 3, [0.2] * 3, [0, 0, 0], [5000.0] * 3)
    assert MpcController(*args)._fused is not None
    assert MpcController(*args, terminal='riccati')._fused is None
    monkeypatch.setenv('ORBIT_GNC_OSQP_INTERFACE', 'python')
    assert MpcController(*args)._fused is None


def _odd(x):
    """x as other inputs a caller may send: numba's dispatch refuses each, the step converts it."""
    readonly = x.copy()
    readonly.flags.writeable = False
    return {'list': x.tolist(), 'tuple': tuple(x), 'float32': x.astype(np.float32), 'big_endian': x.astype('>f8'),
            'strided': np.repeat(x, 2)[::2], 'readonly': readonly, 'row': x[None, :]}


def test_the_fused_step_takes_every_input_the_python_path_takes(monkeypatch):
    """The fused step passes the state and disturbance to the compiled call as they come (its
    dispatch checks the type, the step the length). Any other input is converted and gives the
    Python interface's command, bit for bit; a wrong length is refused with ValueError as there."""
    from orbit_gnc_core.control.factory import make_position_controller

    x = np.array([1000.0, -800.0, 300.0, 0.1, 0.0, -0.2])
    d = np.array([1e-6, -2e-6, 3e-7])
    sc = load_scenario('leo_mpc')

    def commands(interface, x_in, d_in):
        monkeypatch.setenv('ORBIT_GNC_OSQP_INTERFACE', interface)
        c = make_position_controller(sc, 'mpc')
        return [c.command(60.0 * k, x_in, d_in).u_hill_N for k in range(3)], c

    for name, x_odd in (('ndarray', x), *_odd(x).items()):
        for name_d, d_odd in (('ndarray', d), *_odd(d).items()):
            ref, c_py = commands('python', x_odd, d_odd)   # float32 rounds: the same values both ways
            got, c = commands('c_api', x_odd, d_odd)
            assert c._fused is not None and c_py._fused is None
            assert all(np.array_equal(g, r) for g, r in zip(got, ref)), (name, name_d)
    monkeypatch.setenv('ORBIT_GNC_OSQP_INTERFACE', 'c_api')
    c = make_position_controller(sc, 'mpc')
    with pytest.raises(ValueError):
        c.command(0.0, x[:5], d)
    with pytest.raises(ValueError):
        c.command(0.0, x, d[:2])


def test_unknown_interface_or_setting_is_refused():
    P, A = sp.eye(2, format='csc'), sp.eye(2, format='csc')
    with pytest.raises(ValueError, match="OSQP interface 'cuda' is invalid"):
        OsqpProblem(P, A, -np.ones(2), np.ones(2), SETTINGS, interface='cuda')
    with pytest.raises(ValueError, match="OSQP setting 'eps_absolute'"):
        OsqpProblem(P, A, -np.ones(2), np.ones(2), {'eps_absolute': 1e-3}, interface='c_api')
    assert osqp.constant('OSQP_INFTY') == OsqpProblem(P, A, -np.ones(2), np.ones(2), SETTINGS).inf


def test_settings_changed_after_setup_act_alike():
    rng = np.random.default_rng(3)
    P, A = _random_qp(rng, 6, 4)
    lo, hi = -np.ones(10), np.ones(10)
    probs = [OsqpProblem(P, A, lo, hi, SETTINGS, interface=i) for i in ('c_api', 'python')]
    q = rng.normal(size=6)
    out = []
    for prob in probs:
        prob.update_settings(max_iter=10, rho=0.5)
        prob.update(q, lo, hi)
        out.append(prob.solve_raw())
    assert out[0][0] == out[1][0] == 'maximum iterations reached'
    assert out[0][3] == out[1][3] == 10 and np.array_equal(out[0][1], out[1][1])
