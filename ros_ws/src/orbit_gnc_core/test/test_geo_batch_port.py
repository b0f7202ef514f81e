"""The GEO batch port (PSO particles, campaign cases) equals the same cases flown through the
per-step Plant and Law ports (``loop.control_step``), as the paper cases do in
test_geo_closed_loop.py."""
import math
import warnings

import numpy as np
import pytest

from orbit_gnc_core.geo import layout as L
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.missions import get_mission
from orbit_gnc_core.pso.campaign import CampaignProblem, case_inputs, case_seeds
from orbit_gnc_core.pso.objective import make_problem

DURATION_S = 600.0
GEO = get_mission('geo')


@pytest.fixture(scope='module')
def sc():
    return load_geo_scenario('geo_approach')


def _rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


def _assert_equal(sc, y0, params, dt_s, metric_row, y_final, rel=1e-11, metric_rel=None):
    """``rel``: the relative agreement asked of the final state; ``metric_rel`` (per metric):
    of the metrics (default 1e-9)."""
    ref = GEO.batch.through_ports(sc, y0, params, duration_s=DURATION_S, dt_s=dt_s)
    y = ref.states[-1]
    # measured: ~1e-14 relative (the ports' LVLH round trips of rho and F)
    assert _rel(y[:6], y_final[:6]) <= rel and _rel(y[12:19], y_final[12:19]) <= rel
    for k, name in enumerate(L.METRIC_NAMES):
        v, w = float(metric_row[k]), ref.metrics[name]
        if name == 'diverged':
            assert w == bool(v), name
        elif name == 'euler_singular_steps':
            assert w == int(v), name
        elif math.isnan(v):
            assert w is None, name
        else:
            tol = 1e-9 if metric_rel is None else max(1e-9, metric_rel[k])
            assert w == pytest.approx(v, rel=tol, abs=1e-9), name
    return ref.metrics


def test_campaign_cases_fly_the_same_through_the_ports(sc):
    dt = float(sc['campaign']['dt_s'])
    rows = [np.concatenate(case_inputs(sc, s)[:2]) for s in case_seeds(7, 2)]
    rows = np.stack(rows)
    prob = CampaignProblem(sc, DURATION_S, dt)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        y_final, m, _ = GEO.batch.simulate(rows[:, :L.N_STATE], rows[:, L.N_STATE:], **prob.kw)
    assert np.array_equal(m, prob(rows))          # the campaign flies the batch port
    assert not np.array_equal(rows[0], rows[1])   # two different dispersed cases
    for b in range(len(rows)):
        _assert_equal(sc, rows[b, :L.N_STATE], rows[b, L.N_STATE:], dt, m[b], y_final[b])


@pytest.mark.parametrize('objective', ['physical', 'paper'])
def test_pso_particles_fly_the_same_through_the_ports(sc, objective):
    prob = make_problem(sc, duration_s=DURATION_S, objective=objective)
    rng = np.random.default_rng(3)
    if prob.log_scale:
        x = 10.0 ** rng.uniform(np.log10(prob.lower), np.log10(prob.upper), (2, len(prob.lower)))
    else:
        x = rng.uniform(prob.lower, prob.upper, (2, len(prob.lower)))
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        y_final, m, _ = prob.simulate(x)
    params = prob.params_for(x)
    # A particle that chatters on its thrust limits amplifies round-off: the kernel itself,
    # started 1e-15 away, ends up to ~4e-7 apart in state and ~5e-4 in delta-v (measured).
    # Ask the ports for agreement within 10 times that sensitivity, state and metric by
    # metric (and 1e-11 / 1e-9 where the particle is well conditioned).
    base = prob.y0.copy()
    prob.y0 = base * (1.0 + 1e-15)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        y_nudged, m_nudged, _ = prob.simulate(x)
    prob.y0 = base
    for b in range(len(x)):
        sensitivity = max(_rel(y_nudged[b, :6], y_final[b, :6]), _rel(y_nudged[b, 12:19], y_final[b, 12:19]))
        with np.errstate(invalid='ignore', divide='ignore'):
            metric_sens = np.nan_to_num(np.abs(m_nudged[b] - m[b]) / np.abs(m[b]))
        got = _assert_equal(sc, prob.y0, params[b], prob.dt_s, m[b], y_final[b],
                            rel=max(1e-11, 10.0 * sensitivity), metric_rel=10.0 * metric_sens)
        assert got['delta_v_m_s'] > 0.0   # the particle's laws act
