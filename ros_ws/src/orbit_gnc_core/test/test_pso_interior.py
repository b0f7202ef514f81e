"""PSO that finds an interior optimum (issue 11): the bound warning, the physical objective,
the convergence curve, and the paper objective reproducing the old results bit for bit."""
import json

import numpy as np
import pytest

from orbit_gnc_core.geo import layout as L
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.pso.objective import GAIN_NAMES, make_problem
from orbit_gnc_core.pso.optimizer import bound_hits, pso_minimize

# best cost of pso_minimize(make_problem(sc, duration_s=300.0), particles=12, iterations=3,
# seed=5) measured with the code before issue 11 (git 0f252e4, the paper objective)
OLD_PAPER_COST = 6049.4597319603845
# the physical objective's small swarm: measured interior, J and its approach
SMALL = dict(particles=100, iterations=20, seed=1)   # measured: J 197.5, approach 4423 s, settle 3263 s


@pytest.fixture(scope='module')
def sc():
    return load_geo_scenario()


def test_bound_hits_names_the_gains_on_a_bound():
    lo, hi = np.array([0.1, 1.0, 1.0]), np.array([20.0, 100.0, 300.0])
    hits = bound_hits([0.1, 50.0, 299.9], lo, hi, names=['a', 'b', 'c'])
    assert [(h['name'], h['bound']) for h in hits] == [('a', 'min'), ('c', 'max')]
    assert bound_hits([5.0, 50.0, 150.0], lo, hi) == []
    # in log coordinates 1.001 is on the bound of [1, 1e4] and 100 is the middle
    assert [h['bound'] for h in bound_hits([1.001, 100.0], [1.0, 1.0], [1e4, 1e4], log_scale=True)] == ['min']


def test_log_scale_swarm_finds_an_interior_optimum_of_a_known_function():
    target = np.array([3e-3, 40.0, 7.0])

    def cost(x):
        return np.sum(np.log10(x / target) ** 2, axis=1)
    r = pso_minimize(cost, [1e-4] * 3, [1e4] * 3, particles=40, iterations=40, seed=2, log_scale=True)
    np.testing.assert_allclose(r.best_x, target, rtol=1e-2)
    assert bound_hits(r.best_x, [1e-4] * 3, [1e4] * 3, log_scale=True) == []
    assert len(r.history_quantiles) == len(r.history_best_cost) == 41


def test_paper_objective_reproduces_the_old_results_bit_for_bit(sc):
    prob = make_problem(sc, duration_s=300.0, objective='paper')
    r = pso_minimize(prob, prob.lower, prob.upper, particles=12, iterations=3, seed=5)
    assert r.best_cost == OLD_PAPER_COST
    prob.kernel = 'scalar'       # the one-run-at-a-time reference kernel agrees bit for bit
    r2 = pso_minimize(prob, prob.lower, prob.upper, particles=12, iterations=3, seed=5)
    assert r2.history_best_cost == r.history_best_cost


def test_paper_objective_result_sits_on_the_bounds(sc):
    """The paper objective's optimum is the box's: effort falls with K_PF, nothing stops it."""
    prob = make_problem(sc, objective='paper')
    r = pso_minimize(prob, prob.lower, prob.upper, particles=100, iterations=20, seed=1)
    hits = bound_hits(r.best_x, prob.lower, prob.upper, names=GAIN_NAMES)
    assert {'kp_force_x', 'kp_force_y', 'kp_force_z'} <= {h['name'] for h in hits}


def test_physical_objective_optimum_is_interior(sc):
    prob = make_problem(sc)
    assert prob.objective == 'physical' and prob.log_scale
    assert prob.base_params[L.P_THRUST_MAX] == 22.0 and prob.base_params[L.P_TORQUE_MAX] == 0.2
    r = pso_minimize(prob, prob.lower, prob.upper, log_scale=True, **SMALL)
    assert bound_hits(r.best_x, prob.lower, prob.upper, log_scale=True, names=GAIN_NAMES) == []
    _, m, _ = prob.simulate(r.best_x)
    terms = prob.cost_terms(m)
    assert sum(v[0] for v in terms.values()) == pytest.approx(r.best_cost, rel=1e-12)
    assert np.isfinite(m[0, L.M_APPROACH_TIME]) and m[0, L.M_APPROACH_TIME] < prob.duration_s
    assert np.isfinite(m[0, L.M_ATT_SETTLE_TIME])
    assert m[0, L.M_PEAK_FORCE] <= 22.0 * np.sqrt(3) + 1e-9


def test_tune_warns_on_a_bound_and_writes_the_convergence_figure(tmp_path, capsys):
    pytest.importorskip('orbit_gnc.cli.main')
    from orbit_gnc.cli.main import main

    out = tmp_path / 'paper.yaml'
    assert main(['tune', 'geo', '--objective', 'paper', '--particles', '100', '--iterations', '20',
                 '--seed', '1', '--backend', 'serial', '--no-progress', '--out', str(out)]) == 0
    err = capsys.readouterr().err
    assert 'sit on a bound' in err and 'kp_force_x=0.1 at its min' in err
    d = json.loads(out.with_suffix('.json').read_text())
    assert 'kp_force_x' in d['on_bounds'] and d['objective'] == 'paper'
    assert (tmp_path / 'paper_convergence.png').stat().st_size > 10_000
    assert len(d['history_quantiles_10_50_90']) == 21
    out2 = tmp_path / 'phys.yaml'
    assert main(['tune', 'geo', '--particles', str(SMALL['particles']), '--iterations',
                 str(SMALL['iterations']), '--seed', str(SMALL['seed']), '--backend', 'serial',
                 '--no-progress', '--out', str(out2)]) == 0
    assert 'sit on a bound' not in capsys.readouterr().err
    d2 = json.loads(out2.with_suffix('.json').read_text())
    assert d2['objective'] == 'physical' and d2['on_bounds'] == [] and d2['cost_terms']['miss'] == 0.0
    assert (tmp_path / 'phys_convergence.png').exists()
