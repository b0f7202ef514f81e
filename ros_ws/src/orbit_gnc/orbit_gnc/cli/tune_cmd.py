"""``orbit-gnc tune geo``: PSO gain tuning of the GEO approach (paper 001, eq 30-32, table 1).

Writes the best gains as a ROS 2 parameter file for ``--params-file``
(``orbit_mpc_node`` force gains and ``attitude_pd_node`` torque gains, SI units).
No rclpy import.
"""
from __future__ import annotations

import json
import time
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser('tune', help='tune controller gains by particle swarm optimisation',
                              description='Tune PD force and torque gains by global-best PSO with '
                                          'constriction and a linearly falling inertia weight.')
    p.add_argument('target', choices=['geo'], help='what to tune (geo: GEO approach PD gains)')
    p.add_argument('--scenario', default='geo_approach', help='scenario name or YAML path')
    p.add_argument('--particles', type=int, default=None, help='swarm size N [-] (default 500, table 1)')
    p.add_argument('--iterations', type=int, default=None, help='iterations n_max [-] (default 50, table 1)')
    p.add_argument('--seed', type=int, default=None, help='random seed [-] (default: scenario pso.seed)')
    p.add_argument('--out', default='gains.yaml', help='output ROS 2 parameter YAML path')
    p.add_argument('--gain-unit', choices=['per_m', 'per_km'], default=None,
                   help='reading of the force gains searched: per_m = N/m, N s/m; per_km = N/km, N s/km')
    p.add_argument('--duration', type=float, default=None, help='simulated horizon per evaluation [s] (default 2000)')
    p.add_argument('--dt', type=float, default=None, help='RK4 step [s] (default 1)')
    p.add_argument('--backend', choices=['serial', 'processes', 'dask'], default=None,
                   help='evaluation backend (default: dask if --scheduler, else processes)')
    p.add_argument('--scheduler', default=None, help='Dask scheduler address, e.g. tcp://host:8786')
    p.add_argument('--workers', type=int, default=2, help='local worker processes [-] (default 2)')
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.set_defaults(func=run)


def check_inputs(args) -> dict:
    """Every argument, the scenario and the --out path, before any work; returns the scenario.

    Raises ``orbit_gnc.graph.preflight.InputError`` (one line).
    """
    from orbit_gnc.graph.preflight import InputError, check_int, check_output_file, check_positive

    check_int('--particles', args.particles, 2)   # the swarm needs two particles
    check_int('--iterations', args.iterations, 1)
    check_int('--seed', args.seed, 0)
    check_int('--workers', args.workers, 1)
    check_positive('--duration', args.duration)
    check_positive('--dt', args.dt)
    from orbit_gnc_core.geo.scenario import load_geo_scenario

    try:
        sc = load_geo_scenario(args.scenario)
    except (ValueError, FileNotFoundError) as exc:
        raise InputError(str(exc)) from None
    dt = args.dt or sc['pso']['dt_s']
    duration = args.duration or sc['pso']['duration_s']
    if duration < dt:
        raise InputError(f'--duration={duration:g} is invalid: allowed >= one step (--dt={dt:g} s)')
    check_output_file('--out', args.out)
    return sc


def run(args) -> int:
    import sys

    from orbit_gnc.graph.preflight import InputError

    try:
        sc = check_inputs(args)
    except InputError as exc:
        print(f'orbit-gnc tune: {exc}', file=sys.stderr)
        return 2
    import numpy as np
    import yaml
    from orbit_gnc_core.pso.backends import Evaluator
    from orbit_gnc_core.pso.objective import (GAIN_NAMES, gains_to_ros_params, make_problem,
                                              paper_gains_vector)
    from orbit_gnc_core.pso.optimizer import pso_minimize

    cfg = sc['pso']
    unit = args.gain_unit or cfg['gain_unit']
    prob = make_problem(sc, gain_unit=unit, duration_s=args.duration, dt_s=args.dt)
    backend = args.backend or ('dask' if args.scheduler else 'processes')
    n = args.particles or cfg['particles']
    n_it = args.iterations or cfg['iterations']
    seed = cfg['seed'] if args.seed is None else args.seed
    bar = None
    if not args.no_progress:
        from tqdm import tqdm
        bar = tqdm(total=n_it, desc='PSO', unit='it')

    def cb(it, best):
        if bar is not None and it > 0:
            bar.update(1)
            bar.set_postfix(best_cost=f'{best:.4g}')

    t0 = time.time()
    with Evaluator(prob, backend=backend, workers=args.workers, scheduler=args.scheduler) as ev:
        res = pso_minimize(ev, prob.lower, prob.upper, particles=n, iterations=n_it, c0=cfg['c0'],
                           c1=cfg['c1'], c2=cfg['c2'], seed=seed,
                           velocity_max_fraction=cfg['velocity_max_fraction'], callback=cb)
        paper_cost = float(ev(np.atleast_2d(paper_gains_vector(sc)))[0])
    wall = time.time() - t0
    if bar is not None:
        bar.close()
    _, m, _ = prob.simulate(res.best_x)
    meta = {'gain_unit_searched': unit, 'best_cost': float(res.best_cost), 'seed': int(seed),
            'particles': int(n), 'iterations': int(n_it), 'paper_table_cost': paper_cost,
            'wall_time_s': round(wall, 2), 'backend': backend}
    params = gains_to_ros_params(res.best_x, unit, meta)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump(params, sort_keys=False))
    summary = {'best_x': dict(zip(GAIN_NAMES, map(float, res.best_x))), **meta,
               'approach_time_s': None if np.isnan(m[0, 0]) else float(m[0, 0]),
               'delta_v_m_s': float(m[0, 2]), 'history_best_cost': res.history_best_cost}
    out.with_suffix('.json').write_text(json.dumps(summary, indent=2))
    print(f'best cost {res.best_cost:.6g} (paper tables 6-7: {paper_cost:.6g}), {wall:.1f} s, '
          f'{res.n_evaluations} simulations -> {out}')
    return 0
