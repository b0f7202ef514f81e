"""``orbit-gnc experiment geo``: the GEO paper's (001) cases, figures 1-13 and a claims report.

Cases (paper sec. 5): decoupled (table 5 gains, no coupling), coupled from a calm start and
coupled from a tumbling start (table 6 gains), each with the attitude PD on and off.
They run under both coupling models (``paper``: eq 22 as printed, omega_BR added to
inertial components; ``lever_arm``: the body-fixed point kinematics) and both gain-unit
readings (per_m, per_km).  One extra control run per reading, ``gains_only``, flies
table 6 gains on the uncoupled model, to separate the gain change from the model change.

Two model choices the paper leaves open are run both ways, and every claim verdict says
which of them it rests on (docs/geo_model_choices.md):

* the orbital-frame rate omega_RI (``model.orbital_rate_thrust_term``): with the held
  thrust's out-of-plane part (``thrust``, run names without suffix) or the printed
  ``[0, -h/r^2, 0]`` (``printed``, names ending ``__wri_printed``);
* the control hold: zero-order hold over the step (the names without suffix) or the laws
  evaluated at every RK4 stage (``continuous``, names ending ``__continuous``; per_m only,
  where the ~1-2 min closed loop feels a 1 s hold; per_km's loop is ~1 h and does not).
"""
from __future__ import annotations

import json
import math
import time
import warnings
from pathlib import Path

import numpy as np

from ..attitude.quaternion import EulerSingularityWarning
from ..geo.layout import R_FORCE, R_OMEGA_BR, R_R_T, R_RHO, R_RHO_DOT, R_V_T
from ..geo.orbit import to_lvlh
from ..geo.scenario import GAIN_UNITS, load_geo_scenario
from ..geo.simulation import simulate_runs, spec_from_scenario

CASES = [('decoupled_calm', 'decoupled', 'calm', False),
         ('coupled_calm', 'coupled', 'calm', True),
         ('coupled_tumbling', 'coupled', 'tumbling', True)]
ATT = {'attctl': True, 'attfree': False}
READINGS = {'thrust': True, 'printed': False}     # omega_RI with / without the thrust term
READING_SUFFIX = {'thrust': '', 'printed': '__wri_printed'}
HOLD_SUFFIX = {'zoh': '', 'continuous': '__continuous'}
RESULT_KEYS = ('approach_time_s', 'peak_force_N', 'delta_v_m_s', 'max_out_of_plane_m',
               'attitude_settle_time_s', 'peak_torque_Nm', 'diverged')


def add_arguments(parser) -> None:
    parser.add_argument('--out', required=True, help='output directory (results.json, report.md, fig*.png)')
    parser.add_argument('--scenario', default='geo_approach', help='scenario name or YAML path (default geo_approach)')
    parser.add_argument('--gain-unit', choices=sorted(GAIN_UNITS), default=None,
                        help='reading of the paper gains drawn in the figures: per_m = N/m and N s/m, '
                             'per_km = N/km and N s/km (default: gains.unit of the scenario); both are always run')
    parser.add_argument('--attitude-control', choices=['euler321', 'quaternion'], default=None,
                        help='attitude PD law when attitude is controlled (default: scenario model.attitude_control)')
    parser.add_argument('--dt', type=float, default=None, help='RK4 step and control period [s] (default: scenario simulation.dt_s)')
    parser.add_argument('--duration-per-m', type=float, default=None,
                        help='horizon under the per_m reading [s] (default: scenario)')
    parser.add_argument('--duration-per-km', type=float, default=None,
                        help='horizon under the per_km reading [s] (default: scenario, 12 days)')
    parser.add_argument('--thrust-max', type=float, default=None, help='thrust limit per axis [N] (default: unlimited)')
    parser.add_argument('--torque-max', type=float, default=None, help='torque limit per axis [N m] (default: unlimited)')
    parser.add_argument('--no-figures', action='store_true', help='skip the PNG figures')


def _specs(sc, unit, att_law, reading='thrust'):
    specs = []
    thrust = READINGS[reading]
    sfx = READING_SUFFIX[reading]
    for model in ('paper', 'lever_arm'):
        for case, gains, start, coupled in CASES:
            if not coupled and model == 'lever_arm':
                continue
            for att, on in ATT.items():
                name = f'{case}_{att}__{model if coupled else "none"}__{unit}{sfx}'
                specs.append(spec_from_scenario(sc, name, gains=gains, gain_unit=unit,
                                                coupling=model if coupled else 'none',
                                                attitude_case=start,
                                                attitude_control=att_law if on else 'off',
                                                orbital_rate_thrust_term=thrust))
    specs.append(spec_from_scenario(sc, f'gains_only_calm_attctl__none__{unit}{sfx}', gains='coupled',
                                    gain_unit=unit, coupling='none', attitude_case='calm',
                                    attitude_control=att_law, orbital_rate_thrust_term=thrust))
    return specs


def main(args) -> int:
    t_start = time.time()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    over = {'limits': {}}
    if args.thrust_max is not None:
        over['limits']['thrust_max_N'] = args.thrust_max
    if args.torque_max is not None:
        over['limits']['torque_max_Nm'] = args.torque_max
    sc = load_geo_scenario(args.scenario, over)
    att_law = args.attitude_control or sc['model']['attitude_control']
    if att_law == 'off':
        att_law = 'euler321'
    dt = args.dt or float(sc['simulation']['dt_s'])
    fig_unit = args.gain_unit or sc['gains']['unit']
    durations = {'per_m': args.duration_per_m or sc['simulation']['per_m']['duration_s'],
                 'per_km': args.duration_per_km or sc['simulation']['per_km']['duration_s']}
    runs, batches, warn_runs = {}, {}, []

    def run_batch(specs, unit, continuous):
        with warnings.catch_warnings(record=True) as wl:
            warnings.simplefilter('always', EulerSingularityWarning)
            res = simulate_runs(sc, specs, duration_s=durations[unit], dt_s=dt,
                                record_every=sc['simulation'][unit]['record_every_steps'],
                                continuous=continuous)
        warn_runs.extend(str(w.message) for w in wl)
        hold = 'continuous' if continuous else 'zoh'
        for b, s in enumerate(specs):
            m = res.metric_dict(b)
            name = s.name + HOLD_SUFFIX[hold]
            runs[name] = {k: m[k] for k in RESULT_KEYS}
            runs[name].update(final_range_m=m['final_range_m'], euler_singular_steps=m['euler_singular_steps'],
                              **s.meta, omega_ri_reading='thrust' if s.orbital_rate_thrust_term else 'printed',
                              control_hold=hold, duration_s=durations[unit])
        return res

    for unit in ('per_m', 'per_km'):
        specs = [s for r in READINGS for s in _specs(sc, unit, att_law, r)]
        res = run_batch(specs, unit, False)
        keep = [b for b, s in enumerate(specs) if s.orbital_rate_thrust_term == _default_reading(sc)]
        batches[unit] = ([specs[b] for b in keep], _subset(res, keep))
        if unit == 'per_m':
            run_batch(specs, unit, True)
    # fine-grained first 600 s of the attitude (paper fig 10 spans 500 s)
    specs_u, _ = batches[fig_unit]
    detail = simulate_runs(sc, specs_u, duration_s=600.0, dt_s=dt, record_every=1)
    results = {'paper': 'Kosari & Beglari 2017 (seed 001)', 'figure_gain_unit': fig_unit,
               'attitude_control_law': att_law, 'dt_s': dt, 'durations_s': durations,
               'figure_omega_ri_reading': 'thrust' if _default_reading(sc) else 'printed',
               'initial_state': _initial_state_summary(sc), 'runs': runs,
               'pd_damping_ratio': pd_damping_ratios(sc),
               'claims': claims_by_section(runs, dt),
               'warnings': warn_runs, 'wall_time_s': None}
    if not args.no_figures:
        _figures(out, batches[fig_unit], detail, fig_unit)
    results['wall_time_s'] = time.time() - t_start
    (out / 'results.json').write_text(json.dumps(results, indent=2, allow_nan=False, default=_json))
    (out / 'report.md').write_text(_report(results))
    print(f'geo experiment: {len(runs)} runs, {time.time() - t_start:.1f} s -> {out}')
    return 0


def _default_reading(sc) -> bool:
    """The scenario's omega_RI reading (the figures'): model.orbital_rate_thrust_term."""
    from ..geo.simulation import model_thrust_term
    return model_thrust_term(sc)


def _subset(res, keep):
    from ..geo.simulation import BatchResult
    return BatchResult([res.names[b] for b in keep], res.t_s, res.metrics[keep], res.records[keep],
                       res.y_final[keep])


def _json(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o))


def _initial_state_summary(sc):
    from ..geo.orbit import initial_relative_state
    from ..geo.scenario import mu_si, target_elements_si
    _, _, rho, rho_dot = initial_relative_state(target_elements_si(sc), sc['chaser']['delta_a_km'] * 1e3, mu_si(sc))
    printed = np.array([-29.0645, 52.4337, 0.0]) * 1e3
    return {'rho0_eci_m': rho.tolist(), 'rho_dot0_eci_m_s': rho_dot.tolist(),
            'rho0_minus_printed_m': float(np.linalg.norm(rho - printed)),
            'v_rel0_norm_m_s': float(np.linalg.norm(rho_dot))}


# ----------------------------------------------------------------------------- figures
def _figures(out, batch, detail, unit):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    specs, res = batch
    idx = {s.name.replace(READING_SUFFIX['printed'], ''): b for b, s in enumerate(specs)}
    t_h = res.t_s / 3600.0
    tu = 'h'

    def rec(name, cols, r=res):
        return r.records[idx[name]][:, cols]

    def n(case, att, model):
        mdl = 'none' if case == 'decoupled_calm' else model
        return f'{case}_{att}__{mdl}__{unit}'

    styles = {'decoupled_calm': ('k', '-', 'decoupled'), 'coupled_calm': ('tab:blue', '--', 'coupled, calm start'),
              'coupled_tumbling': ('tab:red', ':', 'coupled, tumbling start')}
    for att, first in (('attctl', 1), ('attfree', 6)):
        for k, axis in enumerate('XYZ'):
            fig, axs = plt.subplots(1, 2, figsize=(11, 4), sharey=False)
            for ax, model in zip(axs, ('paper', 'lever_arm')):
                for case, (c, ls, lab) in styles.items():
                    ax.plot(t_h, rec(n(case, att, model), R_RHO)[:, k] / 1e3, color=c, ls=ls, label=lab)
                ax.set_title(f'{model} coupling')
                ax.set_xlabel(f'time [{tu}]')
                ax.set_ylabel(f'rho {axis}_I [km]')
                ax.grid(True)
                ax.legend(fontsize=8)
            fig.suptitle(f'Fig {first + k}: relative position, {axis}_I axis, attitude '
                         f'{"controlled" if att == "attctl" else "uncontrolled"} ({unit} gains)')
            fig.tight_layout()
            fig.savefig(out / f'fig{first + k:02d}_rel_pos_{axis.lower()}_{att}.png', dpi=80)
            plt.close(fig)
    t_d = detail.t_s
    for fig_n, att, case, tr in ((4, 'attctl', 'coupled_calm', None), (5, 'attctl', 'coupled_tumbling', None),
                                 (9, 'attfree', 'coupled_calm', 'long'), (10, 'attfree', 'coupled_tumbling', None)):
        fig, axs = plt.subplots(1, 2, figsize=(11, 4))
        for ax, model in zip(axs, ('paper', 'lever_arm')):
            if tr == 'long':
                x, w = t_h, rec(n(case, att, model), R_OMEGA_BR)
                ax.set_xlabel(f'time [{tu}]')
            else:
                x, w = t_d, detail.records[idx[n(case, att, model)]][:, R_OMEGA_BR]
                ax.set_xlabel('time [s]')
            for j, (lab, ls) in enumerate((('X_R', '--'), ('Y_R', ':'), ('Z_R', '-'))):
                ax.plot(x, np.degrees(w[:, j]), ls=ls, label=f'omega_BR about {lab}')
            ax.set_ylabel('body rate relative to orbital frame [deg/s]')
            ax.set_title(f'{model} coupling')
            ax.grid(True)
            ax.legend(fontsize=8)
        fig.suptitle(f'Fig {fig_n}: omega_BR, {case.replace("coupled_", "")} start, attitude '
                     f'{"controlled" if att == "attctl" else "uncontrolled"}')
        fig.tight_layout()
        fig.savefig(out / f'fig{fig_n:02d}_omega_br_{case}_{att}.png', dpi=80)
        plt.close(fig)
    for fig_n, att in ((11, 'attctl'), (12, 'attfree')):
        fig, axs = plt.subplots(1, 2, figsize=(11, 4))
        for ax, start in zip(axs, ('calm', 'tumbling')):
            f_dec = np.linalg.norm(rec(n('decoupled_calm', att, 'paper'), R_FORCE), axis=1)
            ax.semilogy(t_h, f_dec, 'k-', label='decoupled')
            for model, c in (('paper', 'tab:red'), ('lever_arm', 'tab:blue')):
                f = np.linalg.norm(rec(n(f'coupled_{start}', att, model), R_FORCE), axis=1)
                ax.semilogy(t_h, f, color=c, ls=':', label=f'coupled ({model})')
            ax.set_xlabel(f'time [{tu}]')
            ax.set_ylabel('|F_C| [N]')
            ax.set_title(f'{start} start')
            ax.grid(True, which='both')
            ax.legend(fontsize=8)
        fig.suptitle(f'Fig {fig_n}: control force magnitude, attitude '
                     f'{"controlled" if att == "attctl" else "uncontrolled"} ({unit} gains)')
        fig.tight_layout()
        fig.savefig(out / f'fig{fig_n:02d}_force_{att}.png', dpi=80)
        plt.close(fig)
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection='3d')
    for case, (c, ls, lab) in styles.items():
        name = n(case, 'attctl', 'lever_arm')
        pos, _ = to_lvlh(rec(name, R_RHO), rec(name, R_RHO_DOT), rec(name, R_R_T), rec(name, R_V_T))
        ax.plot(pos[:, 0] / 1e3, pos[:, 1] / 1e3, pos[:, 2], color=c, ls=ls, label=lab)
    ax.set_xlabel('radial [km]')
    ax.set_ylabel('along-track [km]')
    ax.set_zlabel('cross-track [m]')
    ax.set_title(f'Fig 13: rho in target LVLH (lever-arm model, {unit})')
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / 'fig13_trajectory_lvlh.png', dpi=80)
    plt.close(fig)


# ----------------------------------------------------------------------------- report
def _fmt(v, unit=''):
    if v is None:
        return 'n/a'
    if isinstance(v, bool):
        return str(v)
    if abs(v) >= 1e5 or (0 < abs(v) < 1e-2):
        return f'{v:.3g}{unit}'
    return f'{v:.1f}{unit}'


def pd_damping_ratios(sc: dict) -> dict:
    """Per-axis damping ratio zeta = K_D / (2 sqrt(K_P m)) of the PD force law on a free mass.

    The reading of the units decides it: per_km scales K_P and K_D alike by 1e-3,
    so zeta falls by sqrt(1e-3) = 1/31.6. (Orbital coupling at n = 7.3e-5 rad/s is
    slow next to either loop.)
    """
    from ..geo.scenario import force_gains_si
    mass = float(sc['chaser']['mass_kg'])
    out = {}
    for unit in ('per_m', 'per_km'):
        for table in ('decoupled', 'coupled'):
            g = sc['gains'][table]
            kp, kd = force_gains_si(g['kp_force'], unit), force_gains_si(g['kd_force'], unit)
            out[f'{table}_{unit}'] = (kd / (2.0 * np.sqrt(kp * mass))).tolist()
    return out


def _report(res):
    runs = res['runs']
    L = ['# GEO approach (paper 001): claims against measured results', '',
         'Generated by `orbit-gnc experiment geo`. Nothing here is tuned to fit the paper: gains are '
         'tables 5-7 as printed, read in both unit conventions.', '',
         '## Initial state', '',
         f"rho0 = R_T - R_C = {np.round(np.array(res['initial_state']['rho0_eci_m']) / 1e3, 4).tolist()} km; "
         f"distance to the printed R_rel0: {res['initial_state']['rho0_minus_printed_m']:.3f} m; "
         f"|V_rel0| = {res['initial_state']['v_rel0_norm_m_s']:.3f} m/s (the print's x10^3 km/s is x10^-3 km/s).", '',
         '## All runs', '',
         '| run | approach [s] | peak |F| [N] | dv [m/s] | max out-of-plane [m] | att. settle [s] | peak |T| [N m] | diverged |',
         '|---|---|---|---|---|---|---|---|']
    for name, r in runs.items():
        L.append(f"| {name} | {_fmt(r['approach_time_s'])} | {_fmt(r['peak_force_N'])} | {_fmt(r['delta_v_m_s'])} | "
                 f"{_fmt(r['max_out_of_plane_m'])} | {_fmt(r['attitude_settle_time_s'])} | {_fmt(r['peak_torque_Nm'])} | {r['diverged']} |")
    L += ['', 'Approach: |rho| < 100 m and stays. Settle: attitude within 1 deg of the orbital frame and stays. '
          'n/a = never reached within the horizon (or diverged).', '']
    L += ['## Claims', '',
          'Each verdict names the model readings it rests on: the orbital-frame rate omega_RI '
          '(`thrust`: eq 12 with the held thrust\'s out-of-plane part; `printed`: the paper\'s '
          'omega_RI = [0, -h/r^2, 0]) and the control hold (`ZOH`: held over each '
          f"{res['dt_s']:g} s step; `continuous`: evaluated at every RK4 stage, per_m only). "
          'Where the readings agree the verdict is given once.', '']
    for section, items in res['claims'].items():
        L += [f'### {section}', '']
        for c in items:
            L.append(f"- {c['id']} \"{c['claim']}\": {c['verdict']} (rests on: {c['rests_on']}). "
                     f"{c['detail']}")
        L.append('')
    L += _model_choice_tables(runs, res['dt_s'])
    L += ['## Gain units', '']
    for unit in ('per_m', 'per_km'):
        d = runs[f'decoupled_calm_attctl__none__{unit}']
        L.append(f"- {unit}: decoupled peak force {_fmt(d['peak_force_N'])} N, approach {_fmt(d['approach_time_s'])} s "
                 f"({_fmt((d['approach_time_s'] or math.nan) / 86400.0)} days), dv {_fmt(d['delta_v_m_s'])} m/s.")
    L += ['', 'Default reading: **per_km**. Under per_m a 1082 kg GEO satellite would need ~10^5 N '
          '(~10 g) and ~4-6 km/s of delta-v for a 60 km relocation, which no GEO platform has; '
          'per_km gives ~10^2 N and a drift phase of days, and the paper plots the calm attitude over '
          '10^5 s (fig 9), which only makes sense for a manoeuvre lasting days. Even so ~100 N is '
          'large for a GEO bus (typical thrusters 10-22 N): set limits.thrust_max_N to study that.', '',
          'Against that reading, the damping ratio of the PD loop on the 1082.578 kg chaser, '
          'zeta = K_D / (2 sqrt(K_P m)) per axis X, Y, Z:', '']
    for key, zeta in res['pd_damping_ratio'].items():
        L.append(f"- {key}: {', '.join(f'{z:.3f}' for z in zeta)}")
    zeta = res['pd_damping_ratio']
    span = {u: (min(min(v) for k, v in zeta.items() if k.endswith(u)),
                max(max(v) for k, v in zeta.items() if k.endswith(u))) for u in ('per_m', 'per_km')}
    L += ['', f"Read per m, zeta spans {span['per_m'][0]:.3f}-{span['per_m'][1]:.3f}; read per km "
          f"{span['per_km'][0]:.3f}-{span['per_km'][1]:.3f} (sqrt(1000) = 31.6 times less): per km the "
          'loop is nearly undamped and the days-long approach is a slowly decaying oscillation. Neither '
          'reading fits a real GEO bus: the per-m force is impossible, the per-km loop is badly damped.', '',
          '## Coupling models', '',
          '- `paper`: eq 22 as printed: omega_BR (body rate relative to the orbital frame, body '
          'components) is crossed with the inertial rho and rho\' as if it were an inertial vector. '
          'The centrifugal term has magnitude |omega_BR|^2 |rho|; with the tumbling rates '
          '(|omega_BR| ~ 0.075 rad/s, |omega|^2 ~ 5.7e-3 s^-2) it exceeds K_P/m (9e-4 s^-2 per_m, '
          '9e-7 per_km) and the closed loop diverges. The term treats the 60 km separation as a '
          'lever arm rigidly attached to the chaser body, which it is not.',
          '- `lever_arm` (physically consistent, Segal & Gurfil 2009, the paper\'s ref [22]): the centre '
          'of mass follows eq 5 unchanged; the rotation enters through the body-fixed point d that '
          'is measured and controlled, rho_p = rho - A^T d, whose acceleration carries '
          'omega_BI x (omega_BI x d) + omega_BI\' x d with the *inertial* rate and the ~1.7 m '
          'lever arm (eq 20 applied to d, not to rho).', '',
          '## PSO', '', 'The paper does not give its objective, so its table values are not a target: see '
          '`orbit-gnc tune geo` and pso/objective.py for ours.', '']
    if res['warnings']:
        L += ['## Warnings', ''] + [f'- {w}' for w in res['warnings']] + ['']
    L.append(f"Wall time: {res['wall_time_s']:.1f} s.")
    return '\n'.join(L) + '\n'


CLAIM_TEXT = {
    'C1': 'tumbling start: longer approach, larger errors, out of plane',
    'C2': 'coupling raises the control force, much more with attitude uncontrolled',
    'C3': 'calm start: uncontrolled attitude costs little; tumbling: a lot',
    'C4': 'decoupled manoeuvre is planar, coupled leaves the plane'}


def _tags(unit):
    """The (label, name suffix) of every model reading the runs of ``unit`` were flown under."""
    out = []
    for hold in (('zoh', 'continuous') if unit == 'per_m' else ('zoh',)):
        for reading in READINGS:
            label = f"{reading} omega_RI, {'ZOH' if hold == 'zoh' else 'continuous'}"
            out.append((label, READING_SUFFIX[reading] + HOLD_SUFFIX[hold]))
    return out


def claims_by_section(runs: dict, dt: float) -> dict:
    """{'<unit> gains, <model> coupling': [{id, claim, verdict, detail, rests_on}]} over every
    reading; verdicts that differ between readings are given per reading."""
    out = {}
    for unit in ('per_m', 'per_km'):
        for model in ('paper', 'lever_arm'):
            per_tag = {label: _claims(runs, unit, model, sfx) for label, sfx in _tags(unit)
                       if f'coupled_calm_attctl__{model}__{unit}{sfx}' in runs}
            items = []
            for cid in CLAIM_TEXT:
                by_verdict = {}
                for label, claims in per_tag.items():
                    v, d = claims[cid]
                    by_verdict.setdefault(v, []).append((label, d))
                if len(by_verdict) == 1:
                    (v, pairs), = by_verdict.items()
                    verdict = v
                    rests = 'every reading run, ' + '; '.join(lab for lab, _ in pairs)
                    detail = pairs[0][1] + f' [{pairs[0][0]}]'
                else:
                    verdict = 'DEPENDS ON THE READING: ' + '; '.join(
                        f"{v} under {', '.join(lab for lab, _ in pairs)}" for v, pairs in by_verdict.items())
                    rests = 'differs by reading'
                    detail = ' | '.join(f'[{lab}] {d}' for v, pairs in by_verdict.items() for lab, d in pairs)
                items.append({'id': cid, 'claim': CLAIM_TEXT[cid], 'verdict': verdict, 'detail': detail,
                              'rests_on': rests})
            out[f'{unit} gains, {model} coupling'] = items
    return out


def _model_choice_tables(runs, dt):
    """Report tables: the omega_RI reading and the control hold, run by run."""
    L = ['## Model choices', '',
         '### Orbital-frame rate omega_RI (model.orbital_rate_thrust_term)', '',
         'The thrust term turns the orbital frame about the radius at -r a_h/h (a_h the held thrust\'s '
         'out-of-plane acceleration); it enters the plant through the paper coupling (omega_BR) and '
         'the torque law. Same gains, start and law, both readings:', '',
         '| run | approach thrust [s] | approach printed [s] | max out-of-plane thrust / printed [m] | '
         'dv thrust / printed [m/s] | diverged thrust / printed |', '|---|---|---|---|---|---|']
    for name, r in runs.items():
        if r.get('omega_ri_reading') != 'thrust' or r.get('control_hold') != 'zoh':
            continue
        p = runs.get(name + READING_SUFFIX['printed'])
        if p is None:
            continue
        L.append(f"| {name} | {_fmt(r['approach_time_s'])} | {_fmt(p['approach_time_s'])} | "
                 f"{_fmt(r['max_out_of_plane_m'])} / {_fmt(p['max_out_of_plane_m'])} | "
                 f"{_fmt(r['delta_v_m_s'])} / {_fmt(p['delta_v_m_s'])} | {r['diverged']} / {p['diverged']} |")
    L += ['', f'### Control hold: zero-order hold over {dt:g} s against continuous evaluation (per_m)', '',
          'ZOH is what a flight computer does (the command of t_k held to t_k+1); continuous evaluates '
          'both laws at every RK4 stage (the limit of a vanishing step). Difference = ZOH / continuous - 1.', '',
          '| run | approach ZOH [s] | approach continuous [s] | difference | dv ZOH [m/s] | dv continuous [m/s] '
          '| difference |', '|---|---|---|---|---|---|---|']
    for name, r in runs.items():
        c = runs.get(name + HOLD_SUFFIX['continuous'])
        if r.get('control_hold') != 'zoh' or c is None:
            continue
        L.append(f"| {name} | {_fmt(r['approach_time_s'])} | {_fmt(c['approach_time_s'])} | "
                 f"{_rel(r['approach_time_s'], c['approach_time_s'])} | {_fmt(r['delta_v_m_s'])} | "
                 f"{_fmt(c['delta_v_m_s'])} | {_rel(r['delta_v_m_s'], c['delta_v_m_s'])} |")
    L += ['', 'A smaller step shrinks the difference: `orbit-gnc experiment geo --dt 0.1` (measured in '
          'docs/geo_model_choices.md: within 1 % at 0.2 s for table 6, 0.5 % at 0.1 s).', '']
    return L


def _rel(a, b):
    if a is None or b is None or b == 0:
        return 'n/a'
    return f'{(a / b - 1.0) * 100.0:+.1f} %'


def _claims(runs, unit, model, sfx=''):
    """{claim id: (verdict, measured)} of one unit, model and reading (run-name suffix ``sfx``)."""
    def g(case, att, key, mdl=model):
        return runs[f'{case}_{att}__{mdl}__{unit}{sfx}'][key]

    def dec(key, att='attctl'):
        return runs[f'decoupled_calm_{att}__none__{unit}{sfx}'][key]

    out = {}
    tum_div = g('coupled_tumbling', 'attctl', 'diverged') or g('coupled_tumbling', 'attfree', 'diverged')
    # C1
    ta, tc = g('coupled_tumbling', 'attctl', 'approach_time_s'), g('coupled_calm', 'attctl', 'approach_time_s')
    oa, oc = g('coupled_tumbling', 'attctl', 'max_out_of_plane_m'), g('coupled_calm', 'attctl', 'max_out_of_plane_m')
    if g('coupled_tumbling', 'attctl', 'diverged'):
        v = 'NOT REPRODUCED (diverges)'
    elif ta is not None and tc is not None and ta > tc and oa > oc:
        v = 'REPRODUCED'
    elif ta is not None and tc is not None and ta > tc:
        v = 'PARTLY (longer approach, not more out-of-plane)'
    else:
        v = 'NOT REPRODUCED'
    out['C1'] = (v, f'approach tumbling {_fmt(ta)} s vs calm {_fmt(tc)} s; max out-of-plane {_fmt(oa)} m vs '
                    f'{_fmt(oc)} m (decoupled {_fmt(dec("max_out_of_plane_m"))} m).')
    # C2
    fd = dec('peak_force_N')
    go = runs[f'gains_only_calm_attctl__none__{unit}{sfx}']
    fg, dvg = go['peak_force_N'], go['delta_v_m_s']
    dvd = dec('delta_v_m_s')
    dvc = g('coupled_calm', 'attctl', 'delta_v_m_s')
    dvcf = g('coupled_calm', 'attfree', 'delta_v_m_s')
    dvt = g('coupled_tumbling', 'attctl', 'delta_v_m_s')
    dvtf = g('coupled_tumbling', 'attfree', 'delta_v_m_s')
    raised = dvc is not None and dvc > dvg * (1 + 1e-4)
    v = ('REPRODUCED' if raised else
         'NOT REPRODUCED by the model itself') if not tum_div else ('NOT TESTABLE for tumbling (diverged); '
                                                                    + ('calm: raised' if raised else 'calm: not raised'))
    out['C2'] = (v, f'dv decoupled (table 5) {_fmt(dvd)} m/s, table 6 gains on the uncoupled model {_fmt(dvg)} m/s, '
                    f'coupled calm {_fmt(dvc)} / uncontrolled {_fmt(dvcf)} m/s, coupled tumbling {_fmt(dvt)} / '
                    f'uncontrolled {_fmt(dvtf)} m/s; peak |F| decoupled {_fmt(fd)} N vs table-6 gains {_fmt(fg)} N: '
                    f'most of the decoupled/coupled difference is the gain table, not the coupling.')
    # C3
    if dvc is not None and dvcf is not None and dvt is not None and dvtf is not None and not tum_div:
        dc, dt_ = dvcf - dvc, dvtf - dvt
        v = 'REPRODUCED' if abs(dt_) > 10 * abs(dc) and dt_ > 0 else 'NOT REPRODUCED'
        out['C3'] = (v, f'extra dv from leaving attitude uncontrolled: calm {dc:+.4g} m/s, tumbling {dt_:+.4g} m/s.')
    else:
        out['C3'] = ('NOT TESTABLE', 'a tumbling run diverges under this model.')
    # C4
    out['C4'] = ('REPRODUCED' if dec('max_out_of_plane_m') < 1e-3 and (oc or 0) > 1e-3 else 'NOT REPRODUCED',
                 f'decoupled {_fmt(dec("max_out_of_plane_m"))} m, coupled calm {_fmt(oc)} m.')
    return out
