"""``orbit-gnc campaign``: Monte Carlo campaign of the GEO approach with dispersed cases.

Per-case seeds are saved in cases.csv; ``--case-seed S`` reruns one case alone.
No rclpy import.
"""
from __future__ import annotations

import json
import time
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser('campaign', help='Monte Carlo campaign over dispersed cases',
                              description='Run N GEO approach cases with dispersed initial attitude, '
                                          'position, mass and gains; aggregate statistics and plot.')
    p.add_argument('--scenario', default='geo_approach', help='scenario name or YAML path')
    p.add_argument('--cases', type=int, default=None, help='number of cases N [-] (default: scenario campaign.cases)')
    p.add_argument('--seed', type=int, default=None, help='campaign seed [-] (default: scenario campaign.seed)')
    p.add_argument('--case-seed', type=int, default=None, help='rerun only the case with this saved seed [-]')
    p.add_argument('--gain-unit', choices=['per_m', 'per_km'], default=None,
                   help='force-gain reading: per_m = N/m, N s/m; per_km = N/km, N s/km')
    p.add_argument('--duration', type=float, default=None, help='simulated horizon per case [s]')
    p.add_argument('--out', default='campaign_out', help='output directory')
    p.add_argument('--backend', choices=['serial', 'processes', 'dask'], default=None,
                   help='evaluation backend (default: dask if --scheduler, else processes)')
    p.add_argument('--scheduler', default=None, help='Dask scheduler address, e.g. tcp://host:8786')
    p.add_argument('--workers', type=int, default=2, help='local worker processes [-] (default 2)')
    p.set_defaults(func=run)


def check_inputs(args) -> dict:
    """Every argument, the scenario and the --out folder, before any work; returns the scenario.

    Raises ``orbit_gnc.graph.preflight.InputError`` (one line). The --out folder is created.
    """
    from orbit_gnc.graph.preflight import InputError, check_int, check_output_dir, check_positive

    check_int('--cases', args.cases, 1)
    check_int('--seed', args.seed, 0)
    check_int('--case-seed', args.case_seed, 0)
    check_int('--workers', args.workers, 1)
    check_positive('--duration', args.duration)
    from orbit_gnc_core.geo.scenario import load_geo_scenario

    try:
        sc = load_geo_scenario(args.scenario)
    except (ValueError, FileNotFoundError) as exc:
        raise InputError(str(exc)) from None
    dt = sc['campaign']['dt_s']
    if args.duration is not None and args.duration < dt:
        raise InputError(f'--duration={args.duration:g} is invalid: allowed >= one step (campaign.dt_s={dt:g} s)')
    check_output_dir('--out', args.out, keep=True)
    return sc


def run(args) -> int:
    import sys

    from orbit_gnc.graph.preflight import InputError

    try:
        sc = check_inputs(args)
    except InputError as exc:
        print(f'orbit-gnc campaign: {exc}', file=sys.stderr)
        return 2
    import numpy as np
    from orbit_gnc_core.geo import kernel as K
    from orbit_gnc_core.pso.backends import Evaluator
    from orbit_gnc_core.pso.campaign import CampaignProblem, run_campaign, run_case

    out = Path(args.out)
    if args.case_seed is not None:
        row = run_case(sc, args.case_seed, args.gain_unit, args.duration)
        res = {n: (None if not np.isfinite(v) else float(v)) for n, v in zip(K.METRIC_NAMES, row)}
        (out / f'case_{args.case_seed}.json').write_text(json.dumps(res, indent=2))
        print(json.dumps(res, indent=2))
        return 0
    t0 = time.time()
    backend = args.backend or ('dask' if args.scheduler else 'processes')
    cfg = sc['campaign']
    prob = CampaignProblem(sc, args.duration or cfg['duration_s'], cfg['dt_s'])
    with Evaluator(prob, backend=backend, workers=args.workers, scheduler=args.scheduler) as ev:
        res = run_campaign(sc, cases=args.cases, seed=args.seed, evaluator=ev,
                           gain_unit=args.gain_unit, duration_s=args.duration)
    m = res['metrics']
    with open(out / 'cases.csv', 'w') as fh:
        fh.write('case,seed,' + ','.join(K.METRIC_NAMES) + '\n')
        for k, (s, row) in enumerate(zip(res['seeds'], m)):
            fh.write(f'{k},{s},' + ','.join(f'{v:.9g}' for v in row) + '\n')
    (out / 'draws.json').write_text(json.dumps([dict(seed=s, **d) for s, d in zip(res['seeds'], res['draws'])]))
    stats = dict(res['stats'], wall_time_s=time.time() - t0, backend=backend)
    (out / 'stats.json').write_text(json.dumps(stats, indent=2))
    _plot(out / 'campaign.png', m)
    print(f"{stats['cases']} cases, {stats['approached']} approached, {stats['diverged']} diverged, "
          f"{stats['wall_time_s']:.1f} s -> {out}")
    return 0


def _plot(path, m):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np
    fig, axs = plt.subplots(1, 4, figsize=(14, 3.5))
    for ax, (k, lab) in zip(axs, ((0, 'approach time [s]'), (2, 'delta-v [m/s]'), (1, 'peak |F| [N]'),
                                  (3, 'max out-of-plane [m]'))):
        v = m[:, k][np.isfinite(m[:, k])]
        ax.hist(v, bins=20)
        ax.set_xlabel(lab)
        ax.set_ylabel('cases')
        ax.grid(True)
    fig.suptitle('Monte Carlo campaign, GEO approach')
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
