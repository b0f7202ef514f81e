"""report.md of the LEO experiment: each paper claim held against the measured results."""
from __future__ import annotations

import numpy as np


def _fmt(v, unit='', digits=3):
    if v is None:
        return 'never'
    if isinstance(v, float):
        return f'{v:.{digits}g}{unit}'
    return f'{v}{unit}'


def summary_table(results: dict) -> str:
    head = ('| run | settle [s] | peak |F| [N] | delta-v [m/s] | LP bound [m/s] | fuel_ratio | fuel_ratio dx>=0 | '
            'min dx [m] | eq 17 excursion [m] | own bounds [m] | thrust excess [N] | keep [m/s/orbit] | solve median/p99 [ms] |\n'
            '|---|---|---|---|---|---|---|---|---|---|---|---|---|')
    rows = []
    for name, r in results['runs'].items():
        solve = (f"{r['solve_ms_median']:.2f} / {r['solve_ms_p99']:.1f}" if 'solve_ms_median' in r else '-')
        bound = _fmt(r.get('lp_fuel_bound_m_s')) if r.get('lp_fuel_bound_m_s') is not None else \
            (f"- ({r['lp_fuel_bound_note']})" if r.get('lp_fuel_bound_note') else '-')
        rows.append(f"| {name} | {_fmt(r['settle_time_s'])} | {_fmt(r['peak_force_N'])} | {_fmt(r['delta_v_m_s'])} | "
                    f"{bound} | {_ratio(r.get('fuel_ratio'))} | {_ratio(r.get('fuel_ratio_radial'))} | "
                    f"{_fmt(r['min_radial_m'])} | {_fmt(r.get('eq17_violation_m'))} | "
                    f"{_fmt(r['output_bound_violation_m']) if 'output_bound_violation_m' in r else '-'} | "
                    f"{_fmt(r['thrust_violation_N'])} | {_fmt(r['keep_delta_v_m_s_per_orbit'])} | {solve} |")
    return head + '\n' + '\n'.join(rows)


def _ratio(v):
    return '-' if v is None else f'{v:.2f}'


def _claims(results):
    runs, b = results['runs'], results['bounds']
    mpc, lqr, lqrs = runs['mpc'], runs['lqr'], runs['lqr_saturated']
    ratio = (mpc['delta_v_m_s'] / b['min_delta_v_m_s']) if b['min_delta_v_m_s'] else None
    horizon_runs = ['mpc'] + [k for k in runs if k.startswith('mpc_np')]
    settles = [runs[k]['settle_time_s'] for k in horizon_runs]
    monotone = all(s is not None for s in settles) and all(a >= c for a, c in zip(settles, settles[1:]))
    lines = [
        ('MPC removes the 1 km error in about 300 s',
         f"does not hold: MPC settles (10 m) in {_fmt(mpc['settle_time_s'], ' s')}; no controller can do better than "
         f"{_fmt(b['min_time_s'], ' s')} with 0.2 N per axis on 100 kg (LP bound on the CW model; a 1-D double integrator "
         f"alone needs {_fmt(b['double_integrator_min_time_1km_s'], ' s')})."),
        ('MPC peak force is 0.1 N',
         f"measured {_fmt(mpc['peak_force_N'], ' N')}: with Q/R as printed the input weight is negligible and the MPC "
         'rides the 0.2 N limit while the error is large.'),
        ('dx never goes negative under MPC',
         f"min dx = {_fmt(mpc['min_radial_m'], ' m')}; largest excursion outside eq 17's bounds on any axis "
         f"{_fmt(mpc['output_bound_violation_m'], ' m')} (min position per axis {[round(v, 1) for v in mpc['min_position_m']]} m). "
         f"From +1 km on every axis the three lower bounds cannot all be kept with 0.2 N: the QP turns infeasible and "
         f"the soft-constraint fallback lets y or z dip below 0 (command statuses {mpc.get('command_status_counts')})."),
        ('without control the satellite drifts away',
         f"holds: final error {_fmt(runs['uncontrolled']['final_position_error_m'], ' m')} after the run."),
        ('longer horizons shorten settling and lower the force',
         f"settle times for {horizon_runs}: {[_fmt(s) for s in settles]} s; monotone: {monotone}. delta-v: "
         f"{[_fmt(runs[k]['delta_v_m_s']) for k in horizon_runs]} m/s."),
        ('LQR settles in about the same time, dips below the reference altitude, peaks at 1 N',
         f"raw LQR (ideal actuator) settles in {_fmt(lqr['settle_time_s'], ' s')}, min dx {_fmt(lqr['min_radial_m'], ' m')}, "
         f"peak {_fmt(lqr['peak_force_N'], ' N')} (excess over the limit {_fmt(lqr['thrust_violation_N'], ' N')}): far above 1 N; "
         f"saturated LQR settles in {_fmt(lqrs['settle_time_s'], ' s')}, min dx {_fmt(lqrs['min_radial_m'], ' m')}."),
        ('MPC uses much less fuel than LQR',
         f"MPC {_fmt(mpc['delta_v_m_s'], ' m/s')} vs raw LQR {_fmt(lqr['delta_v_m_s'], ' m/s')} and saturated LQR "
         f"{_fmt(lqrs['delta_v_m_s'], ' m/s')}; physical minimum {_fmt(b['min_delta_v_m_s'], ' m/s')} over "
         f"{_fmt(b['min_delta_v_horizon_s'], ' s')}: MPC uses {_fmt(ratio)} times the minimum; against the minimum for a "
         f"manoeuvre of its own settle time ({_fmt(mpc.get('lp_fuel_bound_m_s'), ' m/s')}) it uses "
         f"{_ratio(mpc.get('fuel_ratio'))} times (fuel_ratio), the fuel-optimal MPC "
         f"{_ratio(runs.get('mpc_fuel', {}).get('fuel_ratio'))} times."),
    ]
    return lines


def _frontier_section(results):
    f = results['bounds'].get('frontier')
    if not f:
        return []
    a, r = f['thrust_limits'], f['radial_dx_ge_0']
    out = ['## The LP time-fuel frontier', '',
           f"Minimum delta-v to bring the initial error to rest at the origin in exactly T, for T from the minimum time to "
           f"{f['orbits']:g} orbits ({f['max_time_s']:.0f} s): {f['method']}. Minimum time: {a['min_time_s']:.0f} s with "
           f"the thrust limits alone, {r['min_time_s']:.0f} s with dx >= 0. Both curves are non-increasing in T (a manoeuvre "
           'that ends early can wait at the origin for free).', '',
           '| T [s] | min delta-v, thrust limits [m/s] | T [s] | min delta-v, thrust limits and dx >= 0 [m/s] |',
           '|---|---|---|---|']
    for i in range(max(len(a['time_s']), len(r['time_s']))):
        left = (f"{a['time_s'][i]:.0f} | {a['delta_v_m_s'][i]:.3f}" if i < len(a['time_s']) else ' | ')
        right = (f"{r['time_s'][i]:.0f} | {r['delta_v_m_s'][i]:.3f}" if i < len(r['time_s']) else ' | ')
        out.append(f'| {left} | {right} |')
    return out + ['']


def _fuel_mpc_section(results):
    runs, b = results['runs'], results['bounds']
    fm = runs.get('mpc_fuel')
    if fm is None or fm['settle_time_s'] is None:
        return ['## Fuel-optimal MPC', '', '- `mpc_fuel` did not settle.', ''] if fm is not None else []
    t_min = b['min_time_s']
    settle_ratio = fm['settle_time_s'] / t_min
    out = ['## Fuel-optimal MPC (`controller.kind: mpc_fuel`)', '',
           f"- settles in {fm['settle_time_s']:.0f} s = {settle_ratio:.3f} x the LP minimum time {t_min:.0f} s "
           f"(target <= 1.3: {'met' if settle_ratio <= 1.3 else 'NOT met'});",
           f"- uses {fm['delta_v_m_s']:.3f} m/s = {_ratio(fm['fuel_ratio'])} x the LP minimum delta-v for a manoeuvre of "
           f"{fm['lp_time_s']:.0f} s with the thrust limits alone ({fm['lp_fuel_bound_m_s']:.3f} m/s; target <= 1.15: "
           f"{'met' if fm['fuel_ratio'] is not None and fm['fuel_ratio'] <= 1.15 else 'NOT met'}), and "
           f"{_ratio(fm['fuel_ratio_radial'])} x the bound that also keeps dx >= 0 "
           f"({_fmt(fm['lp_fuel_bound_radial_m_s'])} m/s);",
           f"- lowest dx {fm['min_radial_m']:.3f} m, peak {fm['peak_force_N']:.3g} N, {fm.get('plans', '?')} plan(s), "
           f"command statuses {fm.get('command_status_counts')}; the paper's MPC uses {runs['mpc']['delta_v_m_s']:.2f} m/s "
           f"({_ratio(runs['mpc']['fuel_ratio'])} x its own bound)."]
    all_b = runs.get('mpc_fuel_eq17_all')
    if all_b is not None:
        out.append(f"- with all three eq 17 lower bounds (dy, dz >= 0 too, which no plan can keep from this start at 0.2 N) "
                   f"it settles in {_fmt(all_b['settle_time_s'], ' s')} with {all_b['delta_v_m_s']:.2f} m/s, its lowest "
                   f"dy {all_b['min_position_m'][1]:.0f} m: the exact penalty spends fuel on the least violation.")
    return out + ['']


def _lqr_section(results):
    runs, b = results['runs'], results['bounds']
    first = b.get('lqr_first_command_N')
    if not first:
        return []
    dt_run = f"{results['parameters']['simulation']['control_dt_s']:g}"
    peak = {dt: runs[name]['peak_force_N'] for dt, name in ((dt_run, 'lqr'), ('10', 'lqr_dt10'), ('1', 'lqr_dt1'))
            if name in runs}
    out = ['## The LQR baseline and the paper\'s units', '',
           "The paper's LQR (Q, R of table 3, ideal actuator) from the initial error: its first command |K x0|_inf and, "
           'where the run exists, the peak over the run [N].', '',
           '| sample time [s] | Q per m^2: first command | Q per m^2: run peak | Q per km^2: first command |',
           '|---|---|---|---|']
    for dt in ('60', '10', '1'):
        out.append(f"| {dt} | {first['q_per_m2'][dt]:.3g} | {_fmt(peak.get(dt))} | {first['q_per_km2'][dt]:.3g} |")
    km = runs.get('lqr_q_per_km2')
    mk = runs.get('mpc_q_per_km2')
    out += ['',
            f"- Read per m^2 (this project's default), the LQR's peak depends on the sample time, "
            f"{_fmt(peak.get('60'))} N at 60 s, {_fmt(peak.get('10'))} N at 10 s and {_fmt(peak.get('1'))} N at 1 s: "
            'two to three orders of magnitude above the paper\'s "about 1 N".']
    if km is not None:
        out.append(f"- Read per km^2 (Q = {np.asarray(results['parameters']['mpc']['q']).ravel()[0]:g} per km^2, run "
                   f"`lqr_q_per_km2`), it peaks at {km['peak_force_N']:.3g} N and settles in {_fmt(km['settle_time_s'], ' s')} "
                   f"with {km['delta_v_m_s']:.2f} m/s; the first command is {first['q_per_km2']['1']:.2f} to "
                   f"{first['q_per_km2']['60']:.2f} N for sample times 1 to 60 s, nearly independent of the sample time.")
    impl = ('- What it implies: the paper\'s LQR peak of "about 1 N", above the 0.2 N thrusters, is reproduced only '
            'when its Q weights positions in km (0.015 per km^2, R per N^2): the LQR was most likely computed with the '
            'state in km.')
    if mk is not None:
        impl += (f" Read the same way, the MPC's Q is too weak against R in this project's MPC (eq 17 bounds, soft "
                 f"fallback): `mpc_q_per_km2` "
                 f"{'does not settle' if mk['settle_time_s'] is None else 'settles in ' + _fmt(mk['settle_time_s'], ' s')} "
                 f"(delta-v {mk['delta_v_m_s']:.1f} m/s, final error {mk['final_position_error_m']:.0f} m), so the paper's "
                 'MPC results do not follow from the same reading of table 3; the print does not say which units each used.')
    out.append(impl)
    return out + ['']


def render(results: dict, figures: dict) -> str:
    p = results['parameters']
    b = results['bounds']
    out = ['# LEO orbit correction: the paper\'s claims against this run', '',
           f"Reference orbit {p['orbit']['altitude_m'] / 1000:.0f} km, i = {p['orbit']['inclination_deg']} deg; "
           f"reference feels `{p['reference_model']}`; control sample time {p['simulation']['control_dt_s']} s; "
           f"MPC Np = {p['mpc']['np']}, Nc = {p['mpc']['nc']}, Q = {p['mpc']['q']}, R = {p['mpc']['r']}; "
           f"output bounds {p['mpc']['output_min_m']} .. {p['mpc']['output_max_m']} m.", '',
           '## Claims', '']
    for claim, verdict in _claims(results):
        out.append(f'- **{claim}**: {verdict}')
    out += ['', '## Physical bounds (LP on the CW model)', '',
            f"- minimum time to null the initial error: {b['min_time_s']:.0f} s",
            f"- minimum delta-v over {b['min_delta_v_horizon_s']:.0f} s: {b['min_delta_v_m_s']:.3f} m/s "
            f"({b['min_delta_v_at_min_time_m_s']:.3f} m/s at the minimum time)", '',
            '## All runs', '',
           'Columns: settle = first time after which |position error| stays below 10 m; delta-v = sum over axes of '
           'integral |F_i| / m over the whole run (station keeping included); LP bound and fuel_ratio = delta-v / bound: '
           'the minimum delta-v of any manoeuvre with these thrust limits that brings the initial error to rest at the '
           "origin at the run's settle time (LP on the CW model, 10 s ZOH, no disturbances; the settle time rounded up to "
           "10 s); fuel_ratio dx>=0: the same with the no-altitude-loss bound dx >= (the run's own lowest dx, <= 0) at every "
           f"10 s sample, for runs whose lowest dx is >= -1 m; eq 17 excursion: largest distance of any position outside "
           f"the paper's eq 17 box {p['mpc']['output_min_m']} .. {p['mpc']['output_max_m']} m; own bounds: the same for the "
           "bounds the run's MPC was given; thrust excess: largest |F_i| above 0.2 N. The LP nulls the state exactly "
           'while a run only enters the 10 m ball at its settle time, so a ratio slightly below 1 is possible.', '',
           summary_table(results), '',
           *_frontier_section(results), *_fuel_mpc_section(results), *_lqr_section(results),
            '## Notes', '',
            '- `lqr` uses an ideal actuator (the plant passes any force) as in the paper; its thrust excess is measured against 0.2 N.',
            '- `mpc_euler` predicts with the paper\'s forward-Euler model (eq 10) instead of the exact ZOH one.',
            '- `mpc_keplerian_reference`: the reference feels no J2, so the thrusters must cancel the full J2 differential (about 1e-2 m/s^2, five times 0.2 N / 100 kg): it cannot hold.',
            '- `mpc_dt*`: the paper\'s Np = 10, Nc = 4 at several sample times; the horizon in time is what matters.',
            '- `mpc_fuel`: the fuel-optimal MPC (L1 delta-v cost, a deadline of 1.2 x the fewest steps, then station '
            'keeping), with eq 17\'s no-altitude-loss bound dx >= 0; `mpc_fuel_eq17_all` adds dy, dz >= 0.',
            '- `lqr_dt10`, `lqr_dt1`: the raw LQR (ideal actuator) at 10 s and 1 s; `lqr_q_per_km2`, `mpc_q_per_km2`: '
            'Q of table 3 read per km^2. `lqr_q_per_km2` plots below the thrust-limits frontier: its ideal actuator '
            'gives up to 0.65 N, beyond the 0.2 N the frontier assumes.',
            '', '## Figures', '']
    out += [f'![{k}]({v})' for k, v in figures.items()]
    return '\n'.join(out) + '\n'
