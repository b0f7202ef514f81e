"""``orbit-gnc tune geo``: PSO gain tuning of the GEO approach (paper 001, eq 30-32, table 1).

Writes the best gains as a ROS 2 parameter file for ``--params-file``
(``orbit_mpc_node`` force gains and ``attitude_pd_node`` torque gains, SI units), a JSON
summary beside it (``OUT.json``: gains, cost, history, the gains on a bound) and the
swarm's convergence curve (``OUT_convergence.png``).  Warns (stderr) when a gain of the
result sits on a bound of the search box.  No rclpy import.
"""
from __future__ import annotations

import json
import time
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser(
        'tune', help='tune controller gains by particle swarm optimisation',
        description='Tune PD force and torque gains by global-best PSO with constriction and a '
                    'linearly falling inertia weight. Writes OUT (a ROS 2 parameter file), OUT.json '
                    '(the gains, cost terms, per-iteration history and the gains that sit on a bound) '
                    'and OUT_convergence.png beside it (the swarm\'s convergence: best cost and the '
                    '10/50/90 % quantiles of each iteration). Warns on stderr when a gain of the result '
                    'sits on a bound of the search box. Objective (--objective): physical (default: '
                    'a real bus\'s thrust and torque limits, approach time, delta-v, attitude settle and '
                    'actuator cycling, weights in the scenario\'s pso.physical section) or paper (the '
                    'objective before issue 11, reproduces old results).')
    p.add_argument('target', choices=['geo'], help='what to tune (geo: GEO approach PD gains)')
    p.add_argument('--scenario', default='geo_approach', help='scenario name or YAML path')
    p.add_argument('--particles', type=int, default=None, help='swarm size N [-] (default 500, table 1)')
    p.add_argument('--iterations', type=int, default=None, help='iterations n_max [-] (default 50, table 1)')
    p.add_argument('--seed', type=int, default=None, help='random seed [-] (default: scenario pso.seed)')
    p.add_argument('--out', default='gains.yaml', help='output ROS 2 parameter YAML path')
    p.add_argument('--objective', choices=['physical', 'paper'], default=None,
                   help='cost function (default: scenario pso.objective.kind, physical); paper = the '
                        'objective before issue 11 (bit-identical old results)')
    p.add_argument('--gain-unit', choices=['per_m', 'per_km'], default=None,
                   help='reading of the force gains searched, --objective paper only: per_m = N/m, '
                        'N s/m; per_km = N/km, N s/km (the physical objective searches SI gains)')
    p.add_argument('--duration', type=float, default=None,
                   help='simulated horizon per evaluation [s] (default: physical 5400, paper 2000)')
    p.add_argument('--dt', type=float, default=None, help='RK4 step and control period [s] (default 1)')
    p.add_argument('--backend', choices=['serial', 'processes', 'dask'], default=None,
                   help='evaluation backend (default: dask if --scheduler, else serial: the batch kernel '
                        'already spreads a swarm over every core with numba\'s threads; processes only '
                        'adds worker start-up and copies on one machine)')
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

    from orbit_gnc_core.pso.objective import objective_of

    try:
        sc = load_geo_scenario(args.scenario)
        kind = objective_of(sc, getattr(args, 'objective', None))
    except (ValueError, FileNotFoundError) as exc:
        raise InputError(str(exc)) from None
    if kind == 'physical' and args.gain_unit not in (None, 'per_m'):
        raise InputError(f'--gain-unit={args.gain_unit} is invalid with --objective physical: its gains '
                         f'are SI; allowed per_m, or --objective paper')
    section = sc['pso']['physical'] if kind == 'physical' else sc['pso']
    dt = args.dt or section['dt_s']
    duration = args.duration or section['duration_s']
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
    from orbit_gnc_core.geo.layout import METRIC_NAMES
    from orbit_gnc_core.pso.objective import (GAIN_NAMES, gains_to_ros_params, make_problem, objective_of,
                                              paper_gains_vector)
    from orbit_gnc_core.pso.optimizer import bound_hits, pso_minimize

    cfg = sc['pso']
    kind = objective_of(sc, args.objective)
    unit = 'per_m' if kind == 'physical' else (args.gain_unit or cfg['gain_unit'])
    prob = make_problem(sc, gain_unit=unit, duration_s=args.duration, dt_s=args.dt, objective=kind)
    backend = args.backend or ('dask' if args.scheduler else 'serial')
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
                           velocity_max_fraction=cfg['velocity_max_fraction'], callback=cb,
                           log_scale=prob.log_scale)
        paper_cost = float(ev(np.atleast_2d(paper_gains_vector(sc)))[0])
    wall = time.time() - t0
    if bar is not None:
        bar.close()
    _, m, _ = prob.simulate(res.best_x)
    hits = bound_hits(res.best_x, prob.lower, prob.upper, log_scale=prob.log_scale, names=GAIN_NAMES)
    meta = {'objective': kind, 'gain_unit_searched': unit, 'best_cost': float(res.best_cost),
            'seed': int(seed), 'particles': int(n), 'iterations': int(n_it),
            'paper_table_cost': paper_cost, 'wall_time_s': round(wall, 2), 'backend': backend,
            'on_bounds': [h['name'] for h in hits]}
    params = gains_to_ros_params(res.best_x, unit, meta)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump(params, sort_keys=False))
    metrics = {name: (None if np.isnan(v) else float(v)) for name, v in zip(METRIC_NAMES, m[0])}
    summary = {'best_x': dict(zip(GAIN_NAMES, map(float, res.best_x))), **meta,
               'bounds': {'lower': prob.lower.tolist(), 'upper': prob.upper.tolist(),
                          'search': 'log' if prob.log_scale else 'linear'},
               'on_bounds_detail': hits,
               'approach_time_s': metrics['approach_time_s'], 'delta_v_m_s': metrics['delta_v_m_s'],
               'metrics': metrics,
               'cost_terms': ({k: float(v[0]) for k, v in prob.cost_terms(m).items()}
                              if kind == 'physical' else None),
               'history_best_cost': res.history_best_cost,
               'history_quantiles_10_50_90': res.history_quantiles,
               'history_diverged': res.history_diverged}
    out.with_suffix('.json').write_text(json.dumps(_finite(summary), indent=2, allow_nan=False))
    fig = convergence_figure(res, out, kind, paper_cost)
    print(f'best cost {res.best_cost:.6g} (paper tables 6-7: {paper_cost:.6g}), {wall:.1f} s, '
          f'{res.n_evaluations} simulations -> {out} ({fig.name})')
    if hits:
        where = ', '.join(f"{h['name']}={h['value']:.4g} at its {h['bound']} {h['limit']:g}" for h in hits)
        print(f'orbit-gnc tune: warning: {len(hits)} of {len(GAIN_NAMES)} gains sit on a bound of the '
              f'search box ({where}): the optimum is the box\'s, not the problem\'s; '
              + ('widen the bounds or use --objective physical' if kind == 'paper' else
                 'widen pso.physical.bounds or fly more particles/iterations'), file=sys.stderr)
    return 0


def _finite(o):
    """JSON-safe: inf and NaN (a swarm with no finite cost yet) as null."""
    import math
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def convergence_figure(res, out: Path, objective: str, paper_cost: float) -> Path:
    """OUT_convergence.png: the best cost and the swarm's 10/50/90 % cost quantiles per iteration."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np

    it = np.arange(len(res.history_best_cost))
    q = np.asarray(res.history_quantiles, float)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.fill_between(it, q[:, 0], q[:, 2], color='tab:blue', alpha=0.2, label='swarm 10-90 %')
    ax.plot(it, q[:, 1], color='tab:blue', lw=1, label='swarm median')
    ax.plot(it, res.history_best_cost, color='k', lw=2, label='global best')
    if np.isfinite(paper_cost):
        ax.axhline(paper_cost, color='tab:red', ls=':', label='paper tables 6-7')
    ax.set_yscale('log')
    ax.set_xlabel('iteration')
    ax.set_ylabel(f'cost J ({objective} objective) [m/s]')
    ax.set_title(f'PSO convergence: {res.n_evaluations} closed loops')
    ax.grid(True, which='both', alpha=0.4)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out.with_name(out.stem + '_convergence.png')
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
