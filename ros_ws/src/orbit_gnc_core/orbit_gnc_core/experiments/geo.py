"""``orbit-gnc experiment geo``: the GEO paper's (001) cases, figures (the paper's 1-13 and 14-20) and a claims report.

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

Besides the batches that give the results, the figures use the figure unit's runs again over
the first 600 s with every step recorded and, for a horizon of days, over the first day every
30 s (the per_km PD loop has a ~1.8 h period; the 12-day batch records every 10 min).  A tqdm
bar on stderr counts the runs simulated (only on a terminal; ``--quiet`` turns it off).
"""
from __future__ import annotations

import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from ..attitude.quaternion import EulerSingularityWarning
from ..geo.scenario import GAIN_UNITS, load_geo_scenario
from ..geo.simulation import simulate_runs, spec_from_scenario
from .geo_cases import ATT, CASES, HOLD_SUFFIX, READING_SUFFIX, READINGS, RESULT_KEYS  # noqa: F401
from .geo_figures import draw_figures
from .geo_report import claims_by_section, pd_damping_ratios, render_report  # noqa: F401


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
    parser.add_argument('--quiet', action='store_true',
                        help='no progress bar (it is drawn on stderr only when stderr is a terminal)')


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
    plan = {unit: [s for r in READINGS for s in _specs(sc, unit, att_law, r)] for unit in ('per_m', 'per_km')}
    n_fig = len([s for s in plan[fig_unit] if s.orbital_rate_thrust_term == _default_reading(sc)])
    long_figs = not args.no_figures and durations[fig_unit] > 3 * 86400.0
    total = (2 * len(plan['per_m']) + len(plan['per_km'])
             + (0 if args.no_figures else n_fig * (2 if long_figs else 1)))
    bar = _progress_bar(total, args)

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
        _advance(bar, len(specs), f'{unit} {hold}')
        return res

    for unit in ('per_m', 'per_km'):
        specs = plan[unit]
        res = run_batch(specs, unit, False)
        keep = [b for b, s in enumerate(specs) if s.orbital_rate_thrust_term == _default_reading(sc)]
        batches[unit] = ([specs[b] for b in keep], _subset(res, keep))
        if unit == 'per_m':
            run_batch(specs, unit, True)
    results = {'paper': 'Kosari & Beglari 2017 (seed 001)', 'figure_gain_unit': fig_unit,
               'attitude_control_law': att_law, 'dt_s': dt, 'durations_s': durations,
               'figure_omega_ri_reading': 'thrust' if _default_reading(sc) else 'printed',
               'initial_state': _initial_state_summary(sc), 'runs': runs,
               'pd_damping_ratio': pd_damping_ratios(sc),
               'claims': claims_by_section(runs, dt),
               'warnings': warn_runs, 'figures': [], 'wall_time_s': None}
    if not args.no_figures:
        specs_u, _ = batches[fig_unit]
        # fine-grained first 600 s of the attitude (paper fig 10 spans 500 s), every step
        detail = simulate_runs(sc, specs_u, duration_s=min(600.0, durations[fig_unit]), dt_s=dt, record_every=1)
        _advance(bar, len(specs_u), 'first minutes')
        day = None
        if long_figs:   # the first day every 30 s: the fast PD loop (~1.8 h per_km) drawn without chords
            day = simulate_runs(sc, specs_u, duration_s=86400.0, dt_s=dt, record_every=max(1, int(round(30.0 / dt))))
            _advance(bar, len(specs_u), 'first day')
        fig_batch = batches[fig_unit]
        n_steps = int(round(durations[fig_unit] / dt))
        if fig_batch[1].t_s.size < 500:   # a short horizon recorded too coarsely to draw: record it finer
            fig_batch = (specs_u, simulate_runs(sc, specs_u, duration_s=durations[fig_unit], dt_s=dt,
                                                record_every=max(1, n_steps // 1000)))
        if bar is not None:
            bar.set_postfix_str('figures')
        figures = draw_figures(out, fig_batch, detail, fig_unit, sc, day)
        results['figures'] = [{'file': f, 'caption': c} for f, c in figures]
    if bar is not None:
        bar.close()
    results['wall_time_s'] = time.time() - t_start
    (out / 'results.json').write_text(json.dumps(results, indent=2, allow_nan=False, default=_json))
    (out / 'report.md').write_text(render_report(results))
    print(f'geo experiment: {len(runs)} runs, {time.time() - t_start:.1f} s -> {out}')
    return 0


def _progress_bar(total: int, args):
    """A tqdm bar over the runs simulated, on stderr; None with --quiet or when stderr is no terminal."""
    if getattr(args, 'quiet', False) or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(total=total, unit='run', desc='geo', file=sys.stderr, dynamic_ncols=True, leave=False)


def _advance(bar, n: int, what: str) -> None:
    if bar is not None:
        bar.set_postfix_str(what, refresh=False)
        bar.update(n)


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
