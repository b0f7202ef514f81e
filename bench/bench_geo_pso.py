"""Bench: the paper's full PSO (500 x 50) on the batched numba kernel vs pyswarms + one
scipy solve_ivp per particle (timed on a subset, extrapolated).  Prints a table.

    .venv/bin/python bench/bench_geo_pso.py [--subset 4] [--particles 500 --iterations 50]
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np
from scipy.integrate import solve_ivp

from orbit_gnc_core.geo import kernel as K
from orbit_gnc_core.geo import layout as L
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.pso.objective import make_problem
from orbit_gnc_core.pso.optimizer import pso_minimize


def solve_ivp_cost(prob, x):
    """Same closed loop with one adaptive solve_ivp per particle (continuous PD, no ZOH)."""
    p = prob.params_for(x[None])[0]

    def f(t, y):
        out, _ = K.control_one(y, p, True)
        return K.rhs_one(y, p, out[L.C_FORCE], out[L.C_TORQUE], prob.mu, True)
    sol = solve_ivp(f, (0.0, prob.duration_s), prob.y0, method='RK45', rtol=1e-9, atol=1e-6)
    return float(np.linalg.norm(sol.y[L.S_RHO, -1]))


def time_pyswarms_subset(prob, n_particles):
    """One pyswarms GlobalBestPSO iteration over ``n_particles``, each simulated by solve_ivp.

    Returns (seconds per simulation, label). pyswarms calls the objective once per
    iteration with the whole swarm; here the objective loops over particles.
    """
    try:
        from pyswarms.single import GlobalBestPSO
    except ImportError:
        rng = np.random.default_rng(0)
        xs = prob.lower + rng.random((n_particles, prob.lower.size)) * (prob.upper - prob.lower)
        t1 = time.perf_counter()
        for x in xs:
            solve_ivp_cost(prob, x)
        return (time.perf_counter() - t1) / n_particles, 'solve_ivp loop (pyswarms not installed)'
    calls = []

    def swarm_cost(xs):
        calls.append(len(xs))
        return np.array([solve_ivp_cost(prob, x) for x in xs])

    opt = GlobalBestPSO(n_particles=n_particles, dimensions=prob.lower.size,
                        options={'c1': 2.0, 'c2': 2.0, 'w': 0.9}, bounds=(prob.lower, prob.upper))
    t1 = time.perf_counter()
    opt.optimize(swarm_cost, iters=1, verbose=False)
    return (time.perf_counter() - t1) / max(1, sum(calls)), 'pyswarms GlobalBestPSO'


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--particles', type=int, default=500)
    ap.add_argument('--iterations', type=int, default=50)
    ap.add_argument('--subset', type=int, default=4, help='particles timed with solve_ivp')
    a = ap.parse_args()
    sc = load_geo_scenario()
    prob = make_problem(sc)
    prob(prob.lower[None] + 1.0)            # compile / load the numba cache
    c0 = os.times()
    t0 = time.perf_counter()
    r = pso_minimize(prob, prob.lower, prob.upper, particles=a.particles, iterations=a.iterations, seed=0)
    wall = time.perf_counter() - t0
    c1 = os.times()
    cpu = (c1.user - c0.user) + (c1.system - c0.system)
    n_sims = r.n_evaluations
    per_sim, ps = time_pyswarms_subset(prob, a.subset)
    ext = per_sim * n_sims
    rows = [('batched numba RK4 (this repo), 1 process', f'{n_sims}', f'{wall / n_sims * 1e3:.3f} ms', f'{wall:.1f} s (cpu {cpu:.1f} s)'),
            (f'{ps} + solve_ivp per particle, 1 process', f'{a.subset} timed', f'{per_sim:.2f} s', f'{ext / 3600:.1f} h (extrapolated)'),
            (f'{ps} + solve_ivp per particle, 2 processes', '', '', f'{ext / 2 / 3600:.1f} h (extrapolated)')]
    print(f'GEO PSO {a.particles} x {a.iterations}, horizon {prob.duration_s:.0f} s, target <= 30 s; '
          f'best cost {r.best_cost:.4g}; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores')
    print(f'| {"method":50s} | {"simulations":>12s} | {"per simulation":>15s} | {"full PSO":>26s} |')
    print('|' + '-' * 52 + '|' + '-' * 14 + '|' + '-' * 17 + '|' + '-' * 28 + '|')
    for m, n, s, t in rows:
        print(f'| {m:50s} | {n:>12s} | {s:>15s} | {t:>26s} |')
    print(f'speed-up: {ext / wall:.0f}x')


if __name__ == '__main__':
    main()
