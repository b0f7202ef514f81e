"""Bench: the paper's full PSO (500 x 50 = 25,500 closed loops) on the GEO batch kernel.

One run measures, on the same machine and load:

* the profile of one PSO: the time in the compiled kernel against the Python around it
  (swarm update, parameter rows, costs), and the kernel's cost per run-step;
* the full PSO on the scalar reference kernel (one run at a time: the kernel before
  issue 11) and on the lane kernel (16 runs side by side, SIMD across runs), both with
  1 and with the machine's threads, and that both give the same costs bit for bit;
* optionally (``--before TREE``) the same PSO on another checkout of the project (e.g. the
  commit before, ``git archive HEAD | tar -x -C /tmp/before``), in a subprocess, first:
  before/after in one run;
* optionally (``--subset N``) pyswarms + one scipy ``solve_ivp`` per particle, timed on
  N particles and extrapolated.

    .venv/bin/python bench/bench_geo_pso.py [--particles 500 --iterations 50] [--objective paper]
        [--before /tmp/before] [--subset 0] [--skip-scalar]

``--objective paper`` (default) is the objective before issue 11, whose costs the lane
kernel must reproduce bit for bit; ``physical`` is the default objective of
``orbit-gnc tune`` (5400 s horizon, 2.7x the steps).  Prints markdown tables.
"""
from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import subprocess
import sys
import time

import numba
import numpy as np

from orbit_gnc_core.geo import kernel as K
from orbit_gnc_core.geo import layout as L
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.pso.objective import make_problem
from orbit_gnc_core.pso.optimizer import pso_minimize


def solve_ivp_cost(prob, x):
    """Same closed loop with one adaptive solve_ivp per particle (continuous PD, no ZOH)."""
    from scipy.integrate import solve_ivp

    p = prob.params_for(x[None])[0]

    def f(t, y):
        out, _ = K.control_one(y, p, True)
        return K.rhs_one(y, p, out[L.C_FORCE], out[L.C_TORQUE], prob.mu, True)
    sol = solve_ivp(f, (0.0, prob.duration_s), prob.y0, method='RK45', rtol=1e-9, atol=1e-6)
    return float(np.linalg.norm(sol.y[L.S_RHO, -1]))


def time_pyswarms_subset(prob, n_particles):
    """Seconds per simulation of pyswarms' GlobalBestPSO with one solve_ivp per particle."""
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


def run_pso(prob, a, seed):
    c0 = os.times()
    t0 = time.perf_counter()
    r = pso_minimize(prob, prob.lower, prob.upper, particles=a.particles, iterations=a.iterations,
                     seed=seed, log_scale=prob.log_scale)
    wall = time.perf_counter() - t0
    c1 = os.times()
    return r, wall, (c1.user - c0.user) + (c1.system - c0.system)


def profile(prob, a, seed):
    """(seconds in the compiled kernel, total seconds) of one PSO under cProfile."""
    pr = cProfile.Profile()
    t0 = time.perf_counter()
    pr.enable()
    pso_minimize(prob, prob.lower, prob.upper, particles=a.particles, iterations=a.iterations, seed=seed,
                 log_scale=prob.log_scale)
    pr.disable()
    total = time.perf_counter() - t0
    st = pstats.Stats(pr)
    # the outermost kernel entry (simulate_arrays calls lanes.simulate_batch, which calls the
    # compiled _simulate_batch): cumulative time, counted once
    kern = sum(v[3] for k, v in st.stats.items() if k[2] in ('simulate_batch', 'simulate_batch_scalar'))
    return kern, total


BEFORE = """
import os, time, numpy as np
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.pso.objective import make_problem
from orbit_gnc_core.pso.optimizer import pso_minimize
import orbit_gnc_core
prob = make_problem(load_geo_scenario(), objective={objective!r})
prob(prob.lower[None] * 1.5)
c0 = os.times(); t0 = time.perf_counter()
r = pso_minimize(prob, prob.lower, prob.upper, particles={n}, iterations={it}, seed={seed},
                 log_scale=prob.log_scale)
wall = time.perf_counter() - t0; c1 = os.times()
print(orbit_gnc_core.__file__, wall, (c1.user - c0.user) + (c1.system - c0.system), repr(r.best_cost))
"""


def run_before(tree, a):
    """(wall, cpu, best cost) of the same PSO on the checkout ``tree`` (its own code)."""
    env = dict(os.environ, PYTHONPATH=os.path.join(tree, 'ros_ws', 'src', 'orbit_gnc_core'))
    out = subprocess.run([sys.executable, '-c', BEFORE.format(n=a.particles, it=a.iterations, seed=a.seed, objective=a.objective)],
                         env=env, capture_output=True, text=True, check=True).stdout.split()
    if not out[0].startswith(os.path.abspath(tree)):
        raise SystemExit(f'--before {tree}: imported {out[0]}, not that tree')
    return float(out[1]), float(out[2]), float(out[3])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--particles', type=int, default=500)
    ap.add_argument('--iterations', type=int, default=50)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--objective', choices=['paper', 'physical'], default='paper')
    ap.add_argument('--subset', type=int, default=0, help='particles timed with solve_ivp (0: skip)')
    ap.add_argument('--skip-scalar', action='store_true', help='skip the scalar-kernel PSO runs')
    ap.add_argument('--before', default=None, help='another checkout to time first (same objective)')
    a = ap.parse_args()
    before = None
    if a.before:
        load0 = os.getloadavg()[0]
        before = run_before(a.before, a) + (load0,)
    sc = load_geo_scenario()
    n_threads = numba.config.NUMBA_NUM_THREADS
    rows, results = [], {}
    if before is not None:
        rows.append((f'before ({a.before}), {n_threads} threads', f'{a.particles * (a.iterations + 1)}',
                     f'{before[0]:.2f} s', f'{before[1]:.2f} s', '', f'{before[2]:.10g}'))
    steps = int(round(make_problem(sc, objective=a.objective).duration_s
                      / make_problem(sc, objective=a.objective).dt_s))
    for kernel in (('scalar', 'lanes') if not a.skip_scalar else ('lanes',)):
        prob = make_problem(sc, objective=a.objective)
        prob.kernel = kernel
        prob(np.atleast_2d(prob.lower * 1.5))            # compile / load the numba cache
        for threads in sorted({1, n_threads}):
            numba.set_num_threads(threads)
            r, wall, cpu = run_pso(prob, a, a.seed)
            results[(kernel, threads)] = r
            per = wall * threads / (r.n_evaluations * steps) * 1e9
            rows.append((f'{kernel} kernel, {threads} thread{"s" if threads > 1 else ""}',
                         f'{r.n_evaluations}', f'{wall:.2f} s', f'{cpu:.2f} s', f'{per:.0f} ns',
                         f'{r.best_cost:.10g}'))
    numba.set_num_threads(n_threads)
    prob = make_problem(sc, objective=a.objective)
    kern, total = profile(prob, a, a.seed)
    print(f'GEO PSO {a.particles} x {a.iterations} ({a.objective} objective, horizon {prob.duration_s:.0f} s, '
          f'{steps} RK4 steps per closed loop), seed {a.seed}; target <= 10 s on 2 cores; '
          f'load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores, numba threads {n_threads}')
    print()
    print('| kernel | closed loops | PSO wall | CPU (user+sys) | per run-step x threads | best cost |')
    print('|---|---|---|---|---|---|')
    for row in rows:
        print('| ' + ' | '.join(row) + ' |')
    ref = results.get(('scalar', n_threads))
    new = results[('lanes', n_threads)]
    if before is not None:
        print(f'\nbefore vs lanes: best cost {"bit-identical" if before[2] == new.best_cost else "DIFFERS"} '
              f'(load average {before[3]:.2f} when the before run started)')
    if ref is not None:
        same = (ref.history_best_cost == new.history_best_cost and np.array_equal(ref.best_x, new.best_x))
        print(f'\nscalar vs lanes: best cost and every iteration\'s best {"bit-identical" if same else "DIFFER"}')
        for (k, t), r in results.items():
            if r.history_best_cost != new.history_best_cost:
                print(f'  {k} kernel, {t} threads: DIFFERS')
    print(f'\nprofile (cProfile, lanes, {n_threads} threads): {total:.2f} s total, {kern:.2f} s in the compiled '
          f'kernel ({kern / total * 100:.1f} %), {total - kern:.2f} s Python (swarm update, parameter rows, costs)')
    if a.subset > 0:
        per_sim, ps = time_pyswarms_subset(make_problem(sc, objective=a.objective), a.subset)
        ext = per_sim * new.n_evaluations
        print(f'\n{ps} + solve_ivp per particle: {per_sim:.2f} s per simulation ({a.subset} timed), '
              f'{ext / 3600:.1f} h for the full PSO on 1 process (extrapolated)')


if __name__ == '__main__':
    main()
