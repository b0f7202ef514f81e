"""``orbit-gnc experiment leo``: the LEO paper's experiment, in-process.

Runs uncontrolled drift, the paper's MPC, raw and saturated LQR, the horizon
sweep, and diagnostic variants (forward-Euler prediction, dx >= 0 bound only,
Keplerian reference, sample-time sweep at Np = 10); writes
``results.json``, PNG figures and ``report.md`` into ``--out``.
"""
from __future__ import annotations

import argparse
import json
import platform
from pathlib import Path

import numpy as np

from ..control.bounds import min_delta_v_m_s, min_time_s
from ..control.cw_model import mean_motion
from ..control.factory import make_position_controller, reference_radius_m
from ..constants import earth_constants
from ..leo.simulation import run_closed_loop
from ..metrics import leo_metrics
from ..scenario import deep_merge, load_scenario
from . import leo_figures, leo_report

IDEAL_ACTUATOR_N = 1.0e9   # "unsaturated" LQR: the plant gives whatever is asked (paper's LQR)
HORIZONS = [(20, 8), (40, 10), (80, 20)]
DT_SWEEP_S = [10.0, 30.0, 60.0, 120.0, 300.0]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--out', required=True, type=Path, help='output folder (created)')
    parser.add_argument('--scenario', default='leo_mpc', help='base scenario name or YAML path (default leo_mpc)')
    parser.add_argument('--altitude', type=float, default=None, metavar='KM',
                        help='reference altitude [km] (default: scenario, 500; the paper\'s variant is 620)')
    parser.add_argument('--dt', type=float, default=None, metavar='S',
                        help='controller sample time [s] (default: scenario, 60: the shortest at which Np = 10 converges)')
    parser.add_argument('--duration', type=float, default=None, metavar='S', help='simulated time per run [s]')
    parser.add_argument('--no-sweep', action='store_true', help='skip the sample-time sweep')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')


def main(args) -> int:
    sc = load_scenario(args.scenario)
    overrides = {'simulation': {}, 'orbit': {}}
    if args.altitude is not None:
        if not 150.0 <= args.altitude <= 2000.0:
            raise SystemExit(f'--altitude={args.altitude} km is invalid: allowed [150, 2000] km')
        overrides['orbit']['altitude_m'] = args.altitude * 1000.0
    if args.dt is not None:
        if not 0.1 <= args.dt <= 3600.0:
            raise SystemExit(f'--dt={args.dt} s is invalid: allowed [0.1, 3600] s')
        overrides['simulation']['control_dt_s'] = args.dt
    if args.duration is not None:
        if args.duration <= 0:
            raise SystemExit(f'--duration={args.duration} s is invalid: must be > 0')
        overrides['simulation']['duration_s'] = args.duration
    sc = deep_merge(sc, overrides)
    results = run_experiment(sc, sweep=not args.no_sweep, progress=not args.quiet)
    write_outputs(args.out, sc, results)
    print(leo_report.summary_table(results))
    print(f'wrote {args.out}/results.json, report.md and figures')
    return 0


def run_plan(sc: dict, sweep: bool = True) -> dict:
    """name -> (scenario, controller kind): every run of the experiment."""
    mpc = sc['controller']['mpc']
    plan = {
        'uncontrolled': (sc, 'none'),
        'mpc': (sc, 'mpc'),
        'lqr': (deep_merge(sc, {'thrusters': {'max_force_N': [IDEAL_ACTUATOR_N] * 3}}), 'lqr'),
        'lqr_saturated': (sc, 'lqr_saturated'),
    }
    for n_p, n_c in HORIZONS:
        plan[f'mpc_np{n_p}_nc{n_c}'] = (deep_merge(sc, {'controller': {'mpc': {'np': n_p, 'nc': n_c}}}), 'mpc')
    plan['mpc_euler'] = (deep_merge(sc, {'controller': {'mpc': {'discretisation': 'euler'}}}), 'mpc')
    plan['mpc_dx_bound_only'] = (deep_merge(sc, {'controller': {'mpc': {
        'output_min_m': [0.0, None, None], 'output_max_m': [mpc['output_max_m'][0], None, None]}}}), 'mpc')
    plan['mpc_keplerian_reference'] = (deep_merge(sc, {'reference_model': 'keplerian'}), 'mpc')
    if sweep:
        for dt in DT_SWEEP_S:
            plan[f'mpc_dt{int(dt)}'] = (deep_merge(sc, {'simulation': {'control_dt_s': dt}}), 'mpc')
    return plan


def run_experiment(sc: dict, sweep: bool = True, progress: bool = True) -> dict:
    """Run every case; return the results.json content plus the trajectories under '_traj'."""
    plan = run_plan(sc, sweep)
    bar = _progress_bar(plan, progress)
    runs, trajectories = {}, {}
    for name, (case, kind) in plan.items():
        if bar is not None:
            bar.set_description(name)
        traj = run_closed_loop(case, make_position_controller(case, kind), progress=bar)
        runs[name] = _run_metrics(sc, case, kind, traj)
        trajectories[name] = traj
    if bar is not None:
        bar.close()
    return {'scenario': sc['name'], 'parameters': _parameters(sc), 'bounds': physical_bounds(sc, runs),
            'runs': runs, 'environment': {'python': platform.python_version()}, '_traj': trajectories}


def _run_metrics(sc, case, kind, traj) -> dict:
    e = earth_constants(sc.get('constants'))
    period = 2 * np.pi / mean_motion(e.mu_m3_s2, reference_radius_m(case))
    m = leo_metrics(traj.t_s, traj.x_hill, traj.u_hill_N, case['spacecraft']['mass_kg'],
                    sc['thrusters']['max_force_N'], period, case['simulation']['control_dt_s'])
    m.update({'controller': kind, 'control_dt_s': case['simulation']['control_dt_s'],
              'reference_model': case.get('reference_model', 'j2')})
    if kind == 'mpc':
        solve = traj.solve_ms[np.isfinite(traj.solve_ms)]
        m['solve_ms_median'] = float(np.median(solve))
        m['solve_ms_p99'] = float(np.percentile(solve, 99))
        m['horizon'] = {'np': case['controller']['mpc']['np'], 'nc': case['controller']['mpc']['nc']}
        m['output_bound_violation_m'] = output_bound_violation_m(traj.x_hill, case['controller']['mpc'])
        m['min_position_m'] = traj.x_hill[:, :3].min(axis=0).tolist()
        statuses, counts = np.unique([i.get('solver_status', '') for i in traj.info], return_counts=True)
        m['osqp_status_counts'] = {str(s): int(c) for s, c in zip(statuses, counts)}
        fb, fcounts = np.unique(traj.status, return_counts=True)
        m['command_status_counts'] = {str(s): int(c) for s, c in zip(fb, fcounts)}
    return m


def output_bound_violation_m(x_hill, mpc_cfg) -> float:
    """Largest excursion [m] of any position outside eq 17's bounds (0 when all are kept)."""
    lo = np.array([-np.inf if v is None else v for v in mpc_cfg['output_min_m']])
    hi = np.array([np.inf if v is None else v for v in mpc_cfg['output_max_m']])
    pos = np.asarray(x_hill)[:, :3]
    return float(max(0.0, np.max(lo - pos), np.max(pos - hi)))


def physical_bounds(sc: dict, runs: dict) -> dict:
    e = earth_constants(sc.get('constants'))
    n = mean_motion(e.mu_m3_s2, reference_radius_m(sc))
    init = sc['initial_state_hill']
    x0 = np.concatenate((init['position_m'], init['velocity_m_s']))
    mass, u_max = sc['spacecraft']['mass_kg'], sc['thrusters']['max_force_N']
    t_min = min_time_s(n, mass, x0, u_max)
    horizon = 2.0 * t_min
    return {'min_time_s': t_min, 'min_delta_v_m_s': min_delta_v_m_s(n, mass, x0, u_max, horizon),
            'min_delta_v_horizon_s': horizon,
            'min_delta_v_at_min_time_m_s': min_delta_v_m_s(n, mass, x0, u_max, t_min),
            'double_integrator_min_time_1km_s': float(2.0 * np.sqrt(1000.0 / (max(u_max) / mass))),
            'method': 'CW model, ZOH at 10 s, thrust limits only, LP (HiGHS): bisection for time, L1 for fuel'}


def _parameters(sc):
    return {'orbit': sc['orbit'], 'spacecraft': sc['spacecraft'], 'thrusters': sc['thrusters'],
            'simulation': sc['simulation'], 'mpc': sc['controller']['mpc'],
            'reference_model': sc.get('reference_model', 'j2')}


def write_outputs(out: Path, sc: dict, results: dict) -> None:
    out.mkdir(parents=True, exist_ok=True)
    trajectories = results.pop('_traj')
    (out / 'results.json').write_text(json.dumps(results, indent=2, default=_json_default))
    figures = leo_figures.draw_all(out, trajectories, results, sc)
    (out / 'report.md').write_text(leo_report.render(results, figures))
    results['_traj'] = trajectories


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(type(obj))


def _progress_bar(plan, enabled):
    if not enabled:
        return None
    from tqdm import tqdm
    total = sum(int(round(c['simulation']['duration_s'] / c['simulation']['control_dt_s'])) for c, _ in plan.values())
    return tqdm(total=total, unit='step', leave=False)
