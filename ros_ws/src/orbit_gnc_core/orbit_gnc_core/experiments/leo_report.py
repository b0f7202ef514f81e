"""report.md of the LEO experiment: each paper claim held against the measured results."""
from __future__ import annotations


def _fmt(v, unit='', digits=3):
    if v is None:
        return 'never'
    if isinstance(v, float):
        return f'{v:.{digits}g}{unit}'
    return f'{v}{unit}'


def summary_table(results: dict) -> str:
    head = ('| run | settle [s] | peak |F| [N] | delta-v [m/s] | min dx [m] | thrust excess [N] | keep [m/s/orbit] | solve median/p99 [ms] |\n'
            '|---|---|---|---|---|---|---|---|')
    rows = []
    for name, r in results['runs'].items():
        solve = (f"{r['solve_ms_median']:.2f} / {r['solve_ms_p99']:.1f}" if 'solve_ms_median' in r else '-')
        rows.append(f"| {name} | {_fmt(r['settle_time_s'])} | {_fmt(r['peak_force_N'])} | {_fmt(r['delta_v_m_s'])} | "
                    f"{_fmt(r['min_radial_m'])} | {_fmt(r['thrust_violation_N'])} | {_fmt(r['keep_delta_v_m_s_per_orbit'])} | {solve} |")
    return head + '\n' + '\n'.join(rows)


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
         f"{_fmt(b['min_delta_v_horizon_s'], ' s')}: MPC uses {_fmt(ratio)} times the minimum."),
    ]
    return lines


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
            '## All runs', '', summary_table(results), '',
            '## Notes', '',
            '- `lqr` uses an ideal actuator (the plant passes any force) as in the paper; its thrust excess is measured against 0.2 N.',
            '- `mpc_euler` predicts with the paper\'s forward-Euler model (eq 10) instead of the exact ZOH one.',
            '- `mpc_keplerian_reference`: the reference feels no J2, so the thrusters must cancel the full J2 differential (about 1e-2 m/s^2, five times 0.2 N / 100 kg): it cannot hold.',
            '- `mpc_dt*`: the paper\'s Np = 10, Nc = 4 at several sample times; the horizon in time is what matters.',
            '', '## Figures', '']
    out += [f'![{k}]({v})' for k, v in figures.items()]
    return '\n'.join(out) + '\n'
