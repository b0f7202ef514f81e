"""``orbit-gnc experiment leo``: the LEO paper's experiment, in-process.

Runs uncontrolled drift, the paper's MPC, raw and saturated LQR, the horizon
sweep, the stable quadratic MPC at the same horizons, the fuel-optimal MPC, and
diagnostic variants (forward-Euler prediction, dx >= 0 bound only, Keplerian
reference, LQR at 10 s and 1 s and with Q read per km^2, sample-time sweep at
Np = 10); computes the LP bounds and the LP time-fuel frontier (with and without
the dx >= 0 bound) and places every run on it (``lp_fuel_bound_m_s``,
``fuel_ratio``), and the least eq 17 excursion of any manoeuvre to rest
(``eq17_violation_ratio``); runs the paper's and the stable MPC through the disturbance
cases of ``leo_robustness`` (``robustness``); writes ``results.json``, PNG
figures and ``report.md`` into ``--out``.
"""
from __future__ import annotations

import argparse
import json
import math
import platform
import sys
from pathlib import Path

import numpy as np

from ..control.bounds import fuel_frontier, min_delta_v_m_s, min_time_s, min_violation
from ..control.cw_model import mean_motion
from ..control.factory import make_position_controller, reference_radius_m
from ..constants import earth_constants
from ..leo.simulation import run_closed_loop
from ..metrics import leo_metrics
from ..scenario import deep_merge, load_scenario
from ..validation import ParameterError
from . import leo_figures, leo_report, leo_robustness

IDEAL_ACTUATOR_N = 1.0e9   # "unsaturated" LQR: the plant gives whatever is asked (paper's LQR)
HORIZONS = [(20, 8), (40, 10), (80, 20)]
DT_SWEEP_S = [10.0, 30.0, 60.0, 120.0, 300.0]
LQR_DT_S = [10.0, 1.0]        # the raw LQR's peak at other sample times (the scenario's dt: run 'lqr')
M2_PER_KM2 = 1.0e-6           # Q per km^2 -> per m^2
FRONTIER_ORBITS = 3.0         # the frontier runs from the minimum time to this many orbits
FRONTIER_POINTS = 16
LP_DT_S = 10.0                # the LP bounds' sample time
RADIAL_KEPT_M = 1.0           # a run keeps dx >= 0 (and gets the dx-bound ratio) if its min dx >= -this
MPC_KINDS = ('mpc', 'mpc_fuel')
STABLE_SCENARIO = 'leo_mpc_stable'   # its controller.mpc options make the stable form
STABLE_OPTIONS = ('terminal', 'soft')   # what leo_mpc_stable.yaml sets over leo.yaml
FUEL_PEAK_SCENARIO = 'leo_mpc_fuel_peak'   # the fuel MPC priced on each bound's peak violation
FUEL_PEAK_OPTIONS = ('bound_slack', 'bound_penalty_m_s_per_m', 'terminal_penalty_m_s_per_m')
ROBUSTNESS_RUNS = ('mpc', 'mpc_stable', 'mpc_fuel_eq17_peak')   # flown through the disturbance cases


def stable_mpc_options() -> dict:
    """The stable form's ``controller.mpc`` options, as ``config/leo_mpc_stable.yaml`` sets them
    (the one place they are defined), to merge over the experiment's own MPC."""
    mpc = load_scenario(STABLE_SCENARIO)['controller']['mpc']
    return {k: mpc[k] for k in STABLE_OPTIONS}


def fuel_peak_options() -> dict:
    """The peak-priced fuel MPC's ``controller.mpc_fuel`` options, as ``config/leo_mpc_fuel_peak.yaml``
    sets them, to merge over the experiment's own fuel MPC (with eq 17's bounds of its MPC)."""
    fuel = load_scenario(FUEL_PEAK_SCENARIO)['controller']['mpc_fuel']
    return {k: fuel[k] for k in FUEL_PEAK_OPTIONS}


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
    parser.epilog = ("Runs, in process: uncontrolled drift, the paper's MPC and LQR (ideal and saturated), "
                     'the horizon sweep, the stable MPC (terminal LQR, exact L1 penalty) at the same horizons, '
                     'the fuel-optimal MPC, diagnostic variants and the sample-time sweep; the LP bounds, the '
                     'time-fuel frontier and the least eq 17 excursion any manoeuvre to rest can have; the '
                     "paper's and the stable MPC through 12 disturbance cases (lost and reversed first commands, "
                     'drag error, thrust misalignment). Writes results.json (each run with its LP fuel bound and '
                     'fuel_ratio, its eq 17 excursion over the least one; robustness), report.md and PNG figures '
                     'into --out.')


def load_leo_scenario(name_or_path) -> dict:
    """The scenario (``scenario.load_scenario``), refused in one line unless its mission is LEO."""
    sc = load_scenario(name_or_path)
    if sc.get('mission') != 'leo':
        raise ParameterError(f'scenario={str(name_or_path)!r} is invalid: not a LEO scenario (mission '
                             f"{sc.get('mission')!r}; allowed: a mission: leo scenario such as leo_mpc)")
    return sc


def main(args) -> int:
    sc = load_leo_scenario(args.scenario)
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
    for name, why in results['skipped_runs'].items():
        print(f'experiment leo: run {name} skipped: {why}', file=sys.stderr)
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
    stable = stable_mpc_options()
    plan['mpc_stable'] = (deep_merge(sc, {'controller': {'mpc': stable}}), 'mpc')
    for n_p, n_c in HORIZONS:
        plan[f'mpc_stable_np{n_p}_nc{n_c}'] = (
            deep_merge(sc, {'controller': {'mpc': {**stable, 'np': n_p, 'nc': n_c}}}), 'mpc')
    plan['mpc_euler'] = (deep_merge(sc, {'controller': {'mpc': {'discretisation': 'euler'}}}), 'mpc')
    plan['mpc_dx_bound_only'] = (deep_merge(sc, {'controller': {'mpc': {
        'output_min_m': [0.0, None, None], 'output_max_m': [mpc['output_max_m'][0], None, None]}}}), 'mpc')
    plan['mpc_keplerian_reference'] = (deep_merge(sc, {'reference_model': 'keplerian'}), 'mpc')
    plan['mpc_fuel'] = (sc, 'mpc_fuel')
    plan['mpc_fuel_eq17_all'] = (deep_merge(sc, {'controller': {'mpc_fuel': {
        'output_min_m': mpc['output_min_m'], 'output_max_m': mpc['output_max_m']}}}), 'mpc_fuel')
    plan['mpc_fuel_eq17_peak'] = (deep_merge(sc, {'controller': {'mpc_fuel': {
        'output_min_m': mpc['output_min_m'], 'output_max_m': mpc['output_max_m'], **fuel_peak_options()}}}), 'mpc_fuel')
    ideal = plan['lqr'][0]
    for dt in LQR_DT_S:
        plan[f'lqr_dt{dt:g}'] = (deep_merge(ideal, {'simulation': {'control_dt_s': dt}}), 'lqr')
    q_km = (np.asarray(mpc['q'], dtype=float) * M2_PER_KM2).tolist()
    plan['lqr_q_per_km2'] = (deep_merge(ideal, {'controller': {'mpc': {'q': q_km}}}), 'lqr')
    plan['mpc_q_per_km2'] = (deep_merge(sc, {'controller': {'mpc': {'q': q_km}}}), 'mpc')
    if sweep:
        for dt in DT_SWEEP_S:
            plan[f'mpc_dt{int(dt)}'] = (deep_merge(sc, {'simulation': {'control_dt_s': dt}}), 'mpc')
    return plan


def build_controllers(plan: dict) -> tuple[dict, dict]:
    """({run: its controller}, {run: why it cannot be made}) for ``run_plan``'s runs: a variant
    the base scenario cannot make (the forward-Euler model of a stable-form base has no terminal
    LQR) is refused by the controller's own checks, and left out rather than stopping the rest."""
    controllers, skipped = {}, {}
    for name, (case, kind) in plan.items():
        try:
            controllers[name] = make_position_controller(case, kind)
        except ValueError as exc:   # ParameterError included
            skipped[name] = str(exc)
    return controllers, skipped


def run_experiment(sc: dict, sweep: bool = True, progress: bool = True,
                   frontier_points: int = FRONTIER_POINTS) -> dict:
    """Run every case; return the results.json content plus the trajectories under '_traj'.

    A run whose controller cannot be made from this base scenario (e.g. the forward-Euler
    model of a stable-form base: no terminal LQR) is left out and named, with why, in
    ``skipped_runs``.

    ``frontier_points``: the LP frontier's sample count (fewer: a faster, coarser frontier; no
    other number changes)."""
    plan = run_plan(sc, sweep)
    controllers, skipped = build_controllers(plan)
    plan = {name: plan[name] for name in controllers}
    bar = _progress_bar(plan, progress)
    runs, trajectories = {}, {}
    for name, (case, kind) in plan.items():
        if bar is not None:
            bar.set_description(name)
        traj = run_closed_loop(case, controllers.pop(name), progress=bar)
        runs[name] = _run_metrics(sc, case, kind, traj)
        trajectories[name] = traj
    if bar is not None:
        bar.close()
    bounds = physical_bounds(sc, runs)
    bounds['frontier'] = time_fuel_frontier(sc, frontier_points)
    place_on_frontier(sc, plan, runs)
    bounds['least_eq17_violation'] = least_eq17_violation(sc)
    place_on_violation_bound(sc, plan, runs, bounds['least_eq17_violation'])
    bounds['lqr_first_command_N'] = lqr_first_commands(sc)
    return {'scenario': sc['name'], 'parameters': _parameters(sc), 'bounds': bounds,
            'runs': runs, 'skipped_runs': skipped,
            'robustness': robustness({n: plan[n] for n in ROBUSTNESS_RUNS if n in plan}, progress),
            'environment': {'python': platform.python_version()}, '_traj': trajectories}


def robustness(runs: dict, progress: bool = False) -> dict:
    """Each controller ({run name: (its scenario, its kind)}) through ``leo_robustness``'s
    disturbance cases.

    Returns {'cases': {run: [row dicts]}, 'violation_over_time': {run: [[t_s, m], ...]} (the
    nominal case's largest eq 17 violation per 600 s window), 'kinds' ({run: controller kind})
    and 'case_kinds' (what each kind of case does)}."""
    bar = None
    if progress:
        from tqdm import tqdm
        n = sum(len(leo_robustness.disturbance_cases(case, kind)) for case, kind in runs.values())
        bar = tqdm(total=n, unit='case', leave=False)
    out = {'cases': {}, 'violation_over_time': {}, 'kinds': {}, 'case_kinds': dict(leo_robustness.CASE_KINDS)}
    for name, (case, kind) in runs.items():
        pairs = leo_robustness.disturbance_table(case, keep=True, progress=bar, kind=kind)
        out['cases'][name] = [row.as_dict() for row, _ in pairs]
        out['kinds'][name] = kind
        nominal = next(traj for row, traj in pairs if row.case == 'nominal')
        out['violation_over_time'][name] = [list(p) for p in leo_robustness.violation_over_time(case, nominal)]
    if bar is not None:
        bar.close()
    return out


def _run_metrics(sc, case, kind, traj) -> dict:
    e = earth_constants(sc.get('constants'))
    period = 2 * np.pi / mean_motion(e.mu_m3_s2, reference_radius_m(case))
    m = leo_metrics(traj.t_s, traj.x_hill, traj.u_hill_N, case['spacecraft']['mass_kg'],
                    sc['thrusters']['max_force_N'], period, case['simulation']['control_dt_s'])
    m.update({'controller': kind, 'control_dt_s': case['simulation']['control_dt_s'],
              'reference_model': case.get('reference_model', 'j2'),
              # the plant's state failed (inside the Earth, non-finite): the run stopped there
              'state_failure': traj.failure})
    m['min_position_m'] = traj.x_hill[:, :3].min(axis=0).tolist()
    m['radial_violation_m'] = float(max(0.0, -m['min_radial_m']))
    m['eq17_violation_m'] = output_bound_violation_m(traj.x_hill, sc['controller']['mpc'])
    if kind in MPC_KINDS:
        solve = traj.solve_ms[np.isfinite(traj.solve_ms)]
        m['solve_ms_median'] = float(np.median(solve))
        m['solve_ms_p99'] = float(np.percentile(solve, 99))
        own = case['controller'][kind]
        m['output_bound_violation_m'] = output_bound_violation_m(traj.x_hill, own)
        statuses, counts = np.unique([i.get('solver_status', '') for i in traj.info], return_counts=True)
        fb, fcounts = np.unique(traj.status, return_counts=True)
        m['command_status_counts'] = {str(s): int(c) for s, c in zip(fb, fcounts)}
        if kind == 'mpc':
            m['horizon'] = {'np': own['np'], 'nc': own['nc']}
            m['osqp_status_counts'] = {str(s): int(c) for s, c in zip(statuses, counts)}
        else:
            m['horizon'] = {'horizon_s': own['horizon_s'], 'hold_horizon_s': own['hold_horizon_s'],
                            'time_factor': own['time_factor']}
            m['solver_status_counts'] = {str(s): int(c) for s, c in zip(statuses, counts)}
            m['plans'] = int(sum(bool(i.get('replanned')) for i in traj.info))
            m['max_slack_m'] = float(max((i.get('max_slack_m', 0.0) for i in traj.info), default=0.0))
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


def _manoeuvre(sc):
    e = earth_constants(sc.get('constants'))
    n = mean_motion(e.mu_m3_s2, reference_radius_m(sc))
    init = sc['initial_state_hill']
    x0 = np.concatenate((init['position_m'], init['velocity_m_s']))
    return n, sc['spacecraft']['mass_kg'], x0, sc['thrusters']['max_force_N']


def _frontier_horizon_s(n_rad_s: float, dt_s: float) -> float:
    """FRONTIER_ORBITS orbits [s], rounded down to the ``dt_s`` grid: the longest manoeuvre the
    LP bounds consider."""
    return math.floor(FRONTIER_ORBITS * 2.0 * np.pi / n_rad_s / dt_s) * dt_s


def _bound_skip_note(run: dict, case: dict, u_max) -> str | None:
    """Why an LP bound of the base scenario does not apply to ``run`` (flown on ``case``):
    it did not settle, or its ideal actuator exceeds the thrust limits ``u_max`` the bound
    assumes; None if it applies."""
    if run['settle_time_s'] is None:
        return 'did not settle'
    if list(case['thrusters']['max_force_N']) != list(u_max):
        return 'ideal actuator: thrust beyond the limits the bound assumes'
    return None


def time_fuel_frontier(sc: dict, n_points: int = FRONTIER_POINTS) -> dict:
    """The LP time-fuel frontier from the minimum time to FRONTIER_ORBITS orbits, with the thrust
    limits alone and with the no-altitude-loss bound dx >= 0 as well."""
    n, mass, x0, u_max = _manoeuvre(sc)
    t_max = _frontier_horizon_s(n, LP_DT_S)
    return {'thrust_limits': fuel_frontier(n, mass, x0, u_max, t_max, n_points, LP_DT_S),
            'radial_dx_ge_0': fuel_frontier(n, mass, x0, u_max, t_max, n_points, LP_DT_S, radial_min_m=0.0),
            'max_time_s': t_max, 'orbits': FRONTIER_ORBITS,
            'method': 'CW model, ZOH at 10 s, min sum |u| dt / m to rest at the origin at exactly that time '
                      '(LP, HiGHS); radial_dx_ge_0 adds dx >= 0 at every 10 s sample'}


def least_eq17_violation(sc: dict) -> dict:
    """The least largest eq 17 excursion [m] of any manoeuvre from the scenario's start to rest
    at the origin within FRONTIER_ORBITS orbits, at the controller's sample time and thrust
    limits (``bounds.min_violation``; the LP ignores drag and J2), with the least delta-v of
    the plans that achieve it, and that plan's excursion per sample (``plan_t_s``,
    ``plan_excursion_m``: 0 inside the box)."""
    n, _, x0, _ = _manoeuvre(sc)
    dt = sc['simulation']['control_dt_s']
    mpc = sc['controller']['mpc']
    r = _min_violation(sc, _frontier_horizon_s(n, dt))
    plan_x = np.vstack((x0[None, :3], r['position_m']))
    return {'violation_m': r['violation_m'], 'delta_v_m_s': r['delta_v_m_s'], 'horizon_s': r['horizon_s'],
            'plan_t_s': (dt * np.arange(len(plan_x))).tolist(),
            'plan_excursion_m': leo_robustness.bound_violation_m(plan_x, mpc).tolist(),
            'dt_s': r['dt_s'], 'orbits': FRONTIER_ORBITS, 'lower_m': mpc['output_min_m'],
            'upper_m': mpc['output_max_m'],
            'method': 'CW model, ZOH at the control sample time, positions at its samples; min over plans that '
                      'end at rest at the origin of the largest excursion outside eq 17 (one slack, LP, HiGHS), '
                      'then the least delta-v among them'}


def place_on_violation_bound(sc: dict, plan: dict, runs: dict, bound: dict) -> None:
    """Add each run's ``eq17_violation_ratio`` = its ``eq17_violation_m`` over the least one
    (in place), for runs the bound applies to: the same sample time and thrust limits, settled
    within the bound's horizon. Otherwise None, with ``eq17_violation_ratio_note``. Those runs
    also get the least excursion of a manoeuvre at rest by their own settle time
    (``eq17_violation_bound_at_settle_m``, :func:`least_violation_by`) and the ratio to it."""
    u_max = sc['thrusters']['max_force_N']    # the limits the bound assumes (least_eq17_violation)
    by_settle = {}                            # settle time [s] -> its least excursion (runs share them)
    for name, run in runs.items():
        run['eq17_violation_ratio'] = None
        skip = ('another sample time than the bound' if run['control_dt_s'] != bound['dt_s']
                else _bound_skip_note(run, plan[name][0], u_max))
        if skip is None and run['settle_time_s'] > bound['horizon_s']:
            skip = 'did not settle within the bound\'s horizon'
        if skip is not None:
            run['eq17_violation_ratio_note'] = skip
        elif bound['violation_m'] > 0.0:
            run['eq17_violation_ratio'] = run['eq17_violation_m'] / bound['violation_m']
            settle = run['settle_time_s']
            if settle not in by_settle:
                by_settle[settle] = least_violation_by(sc, settle)
            at_settle = by_settle[settle]
            run['eq17_violation_bound_at_settle_m'] = at_settle
            run['eq17_violation_ratio_at_settle'] = (run['eq17_violation_m'] / at_settle
                                                     if at_settle else None)
        else:
            run['eq17_violation_ratio_note'] = 'some plan keeps every bound (least excursion 0)'


def _min_violation(sc: dict, horizon_s: float) -> dict:
    """``bounds.min_violation`` of the scenario's manoeuvre over ``horizon_s`` [s], at its control
    sample time, thrust limits and eq 17 bounds."""
    n, mass, x0, u_max = _manoeuvre(sc)
    mpc = sc['controller']['mpc']
    return min_violation(n, mass, x0, u_max, horizon_s, mpc['output_min_m'], mpc['output_max_m'],
                         sc['simulation']['control_dt_s'])


def least_violation_by(sc: dict, t_s: float) -> float | None:
    """The least largest eq 17 excursion [m] of a manoeuvre from the scenario's start that is at
    rest at the origin by ``t_s`` [s] (rounded up to the control sample time), as
    ``least_eq17_violation`` over that shorter horizon: the fair floor for a run that settles then.
    None when no plan reaches rest that soon (a run's settle is the 10 m ball, not exact rest)."""
    dt = sc['simulation']['control_dt_s']
    try:
        return _min_violation(sc, math.ceil(t_s / dt - 1e-9) * dt)['violation_m']
    except RuntimeError:
        return None


def lp_time_s(settle_s: float) -> float:
    """A settle time on the LP's 10 s grid, rounded up (a run that settles by t has also by ceil(t))."""
    return math.ceil(settle_s / LP_DT_S - 1e-9) * LP_DT_S


def place_on_frontier(sc: dict, plan: dict, runs: dict) -> None:
    """Add each run's LP fuel bound at its settle time and its fuel ratio (in place).

    ``lp_fuel_bound_m_s`` / ``fuel_ratio``: the thrust limits alone (a bound on any controller
    with these thrusters). ``lp_fuel_bound_radial_m_s`` / ``fuel_ratio_radial``: also dx >= the
    run's own lowest dx, for runs that keep dx >= -RADIAL_KEPT_M. None where the run did not
    settle, or settled faster than the thrust limits allow (an ideal actuator)."""
    n, mass, x0, u_max = _manoeuvre(sc)
    cache = {}

    def bound(t_s, radial):
        key = (t_s, radial)
        if key not in cache:
            try:
                cache[key] = min_delta_v_m_s(n, mass, x0, u_max, t_s, LP_DT_S, radial_min_m=radial)
            except RuntimeError:
                cache[key] = None
        return cache[key]

    for name, run in runs.items():
        case = plan[name][0]
        run['lp_fuel_bound_m_s'] = run['fuel_ratio'] = None
        run['lp_fuel_bound_radial_m_s'] = run['fuel_ratio_radial'] = None
        run['lp_time_s'] = None
        skip = _bound_skip_note(run, case, u_max)
        if skip is not None:
            run['lp_fuel_bound_note'] = skip
            continue
        t_lp = lp_time_s(max(run['settle_time_s'], LP_DT_S))
        run['lp_time_s'] = t_lp
        b = bound(t_lp, None)
        if b is None:
            run['lp_fuel_bound_note'] = 'settled faster than the LP minimum time'
            continue
        run['lp_fuel_bound_m_s'] = b
        run['fuel_ratio'] = run['delta_v_m_s'] / b
        if run['min_radial_m'] >= -RADIAL_KEPT_M:
            br = bound(t_lp, min(0.0, round(run['min_radial_m'], 6)))
            if br is not None:
                run['lp_fuel_bound_radial_m_s'] = br
                run['fuel_ratio_radial'] = run['delta_v_m_s'] / br


def lqr_first_commands(sc: dict) -> dict:
    """|u_0|_inf [N] of the paper's LQR from the initial state, Q per m^2 and per km^2, at 1, 10, 60 s."""
    from ..control.factory import prediction_model
    from ..control.lqr import LqrController
    _, _, x0, _ = _manoeuvre(sc)
    mpc = sc['controller']['mpc']
    out = {}
    for reading, scale in (('q_per_m2', 1.0), ('q_per_km2', M2_PER_KM2)):
        q = (np.asarray(mpc['q'], dtype=float) * scale).tolist()
        out[reading] = {}
        for dt in (1.0, 10.0, 60.0):
            case = deep_merge(sc, {'simulation': {'control_dt_s': dt}})
            lqr = LqrController(prediction_model(case), q, mpc['r'], case['thrusters']['max_force_N'])
            out[reading][f'{dt:g}'] = float(np.max(np.abs(lqr.K @ x0)))
    return out


def _parameters(sc):
    return {'orbit': sc['orbit'], 'spacecraft': sc['spacecraft'], 'thrusters': sc['thrusters'],
            'simulation': sc['simulation'], 'mpc': sc['controller']['mpc'],
            'reference_model': sc.get('reference_model', 'j2')}


def write_outputs(out: Path, sc: dict, results: dict) -> dict:
    """Write results.json, the figures and report.md into ``out``; return the figures
    ({figure id: {'file': PNG name, 'caption': text}}, as embedded in report.md)."""
    out.mkdir(parents=True, exist_ok=True)
    trajectories = results.pop('_traj')
    try:
        (out / 'results.json').write_text(json.dumps(results, indent=2, default=_json_default))
        figures = leo_figures.draw_all(out, trajectories, results, sc)
        (out / 'report.md').write_text(leo_report.render(results, figures))
    finally:
        results['_traj'] = trajectories
    return figures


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
