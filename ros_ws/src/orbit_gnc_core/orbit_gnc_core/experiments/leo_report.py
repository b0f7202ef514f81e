"""report.md of the LEO experiment: each paper claim held against the measured results.

Every table goes through :func:`markdown.table` (a GFM table with one cell per column) and has a
legend under it that explains each column; every number goes through the formatters of
:mod:`.markdown` (min, h, km, m/s: no Python repr reaches the text); every claim of the paper
gets exactly one verdict word of :data:`markdown.VERDICTS` with the numbers behind it; every
figure is embedded with its caption.

:func:`build` returns the text and the number of tables it wrote (the render test parses the
text and checks it holds as many tables).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .leo_figures import length
from .markdown import distance, duration, figure, number, speed, table, verdict

PAPER_SETTLE_S = 300.0        # the paper: "the 1 km error is removed in about 300 s"
PAPER_PEAK_N = 0.1            # the paper: MPC peak force 0.1 N
PAPER_LQR_PEAK_N = 1.0        # the paper: LQR peaks at about 1 N
ABOUT = 1.5                   # "about" a value: within this factor
RADIAL_TOL_M = 0.01           # dx >= 0 kept to this (the bound is imposed at the samples only)
DRIFT_AWAY_M = 10_000.0       # "drifts away": final error above 10 km
FUEL_MPC_TIME_TARGET = 1.3    # the fuel-optimal MPC's targets (issue 11)
FUEL_MPC_FUEL_TARGET = 1.15
STATUS_NAMES = {'ok': 'solved', 'soft_constraints': 'soft fallback', 'shifted_plan': 'shifted plan',
                'solved': 'solved', 'primal infeasible': 'infeasible', 'optimal': 'optimal'}
RUN_DESCRIPTIONS = {
    'uncontrolled': 'no control: the free drift of the initial error',
    'mpc': "the paper's MPC: Np = 10, Nc = 4, Q and R of table 3 per m^2 and N^2, eq 17 bounds, ZOH prediction",
    'lqr': "the paper's LQR (same Q, R) with an ideal actuator: the plant passes any force",
    'lqr_saturated': 'the same LQR, its command clipped at 0.2 N per axis',
    'mpc_np20_nc8': 'MPC with Np = 20, Nc = 8', 'mpc_np40_nc10': 'MPC with Np = 40, Nc = 10',
    'mpc_np80_nc20': 'MPC with Np = 80, Nc = 20',
    'mpc_stable': "the stable quadratic MPC (`leo_mpc_stable`): the paper's Np, Nc, Q, R, then the terminal LQR "
                  "u = -K_f x - m d and its cost to go, eq 17 bounds as an exact L1 penalty",
    'mpc_stable_np20_nc8': 'the stable MPC with Np = 20, Nc = 8', 'mpc_stable_np40_nc10': 'the stable MPC with '
    'Np = 40, Nc = 10', 'mpc_stable_np80_nc20': 'the stable MPC with Np = 80, Nc = 20',
    'mpc_euler': "MPC predicting with the paper's forward-Euler model (eq 10) instead of the exact ZOH one",
    'mpc_dx_bound_only': "MPC with only eq 17's dx >= 0 as a lower bound (dy, dz free)",
    'mpc_keplerian_reference': 'MPC with a reference orbit that feels no J2: the thrusters must cancel the '
                               'full J2 differential (about 1e-2 m/s^2, five times 0.2 N / 100 kg)',
    'mpc_fuel': "fuel-optimal MPC: L1 delta-v cost, a deadline of 1.2 x the fewest steps, then station keeping; "
                "eq 17's dx >= 0 only",
    'mpc_fuel_eq17_all': 'the fuel-optimal MPC with all three eq 17 lower bounds (dy, dz >= 0 too)',
    'mpc_fuel_eq17_peak': 'the same, each bound priced on its largest violation over the plan, not on the sum '
                          '(`leo_mpc_fuel_peak`)',
    'lqr_dt10': 'the raw LQR (ideal actuator) at a 10 s sample time',
    'lqr_dt1': 'the raw LQR (ideal actuator) at a 1 s sample time',
    'lqr_q_per_km2': 'the raw LQR with Q of table 3 read per km^2 (ideal actuator)',
    'mpc_q_per_km2': "the paper's MPC with Q of table 3 read per km^2",
}


@dataclass
class Claim:
    """One claim of the paper: its text, the verdict (True, False, 'partly' or None: not tested)
    and the measured numbers behind it."""
    text: str
    holds: object
    evidence: str

    @property
    def verdict(self) -> str:
        return verdict(self.holds)


# -- formatting -------------------------------------------------------------------------------
def _time(s) -> str:
    """A time with the precision the runs are sampled at: s below 2 min, min to 3 h, then h."""
    if s is None:
        return 'never'
    s = float(s)
    if abs(s) < 120.0:
        return f'{s:.0f} s' if abs(s) >= 10 else f'{s:.3g} s'
    if abs(s) < 3 * 3600.0:
        return number(s / 60.0, 3, 'min')
    return duration(s)


def _ratio(v) -> str:
    return '-' if v is None else number(v, 3)


def _statuses(counts) -> str:
    if not counts:
        return '-'
    return ', '.join(f'{c} {STATUS_NAMES.get(s, s.replace("_", " "))}' for s, c in counts.items())


def _bounds_text(lo, hi) -> str:
    parts = []
    for axis, l_, h_ in zip(('dx', 'dy', 'dz'), lo, hi):
        if l_ is None and h_ is None:
            parts.append(f'{axis} free')
        elif l_ is None:
            parts.append(f'{axis} <= {distance(h_)}')
        elif h_ is None:
            parts.append(f'{axis} >= {distance(l_)}')
        else:
            parts.append(f'{distance(l_)} <= {axis} <= {distance(h_)}')
    return ', '.join(parts)


def _diag(values, unit) -> str:
    v = np.asarray(values, dtype=float).ravel()
    if v.size and np.all(v == v[0]):
        return f'{number(v[0])} per {unit} on every axis'
    return ', '.join(number(x) for x in v) + f' per {unit}'


class _Doc:
    """The report's lines, counting the tables it holds."""

    def __init__(self):
        self.lines: list[str] = []
        self.tables = 0

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    def table(self, headers, rows, legend: dict | None = None, align=None) -> None:
        self.lines += [table(headers, rows, align), '']
        self.tables += 1
        if legend:
            self.lines += ['Columns:', '']
            self.lines += [f'- **{k}**: {v}' for k, v in legend.items()]
            self.lines.append('')


# -- the claims -------------------------------------------------------------------------------
def _count(parts) -> object:
    """True when every part is met, False when none is, else 'partly'."""
    met = sum(bool(p) for p in parts)
    return True if met == len(parts) else (False if met == 0 else 'partly')


def _missing(runs, *names) -> str:
    return ', '.join(f'`{n}`' for n in names if n not in runs)


def claims(results: dict, figures: dict | None = None) -> list[Claim]:
    """The paper's seven LEO claims, each with its verdict and the numbers behind it
    (``figures``: the report's figures, in order, for the references)."""
    runs, b = results['runs'], results['bounds']
    out = []
    numbers = {fid: k for k, fid in enumerate(figures or {}, 1)}

    def ref(*ids):
        found = [numbers[i] for i in ids if i in numbers]
        if not found:
            return ''
        return ' (figure ' + ' and '.join(str(n) for n in found) + ')' if len(found) == 1 else \
            ' (figures ' + ' and '.join(str(n) for n in found) + ')'

    def untested(text, *names):
        out.append(Claim(text, None, f'the run(s) {_missing(runs, *names)} are not in this experiment.'))

    text = 'MPC removes the 1 km error in about 300 s'
    if 'mpc' in runs:
        s = runs['mpc']['settle_time_s']
        ok = s is not None and s <= ABOUT * PAPER_SETTLE_S
        out.append(Claim(text, ok, (
            f"the paper's MPC settles (|error| below 10 m for good) at {_time(s)}"
            + (f', {number(s / PAPER_SETTLE_S)} x 300 s' if s is not None else '')
            + f'; no controller with {number(_limit(results))} N per axis on {number(_mass(results))} kg can null the '
              f"initial error in under {_time(b['min_time_s'])} (LP bound on the CW model), and a 1-D double "
              f"integrator alone needs {_time(b['double_integrator_min_time_1km_s'])} for 1 km.")))
    else:
        untested(text, 'mpc')

    text = 'MPC peak force is 0.1 N'
    if 'mpc' in runs:
        peak = runs['mpc']['peak_force_N']
        out.append(Claim(text, peak <= ABOUT * PAPER_PEAK_N, (
            f"measured peak {number(peak)} N against the {number(_limit(results))} N thrust limit: with Q and R as "
            'printed the input weight is negligible and the MPC rides the limit while the error is large'
            + ref('fig5') + '.')))
    else:
        untested(text, 'mpc')

    text = 'dx never goes negative under MPC'
    if 'mpc' in runs:
        m = runs['mpc']
        lo = m['min_radial_m']
        ok = True if lo >= -RADIAL_TOL_M else ('partly' if lo >= -1.0 else False)
        mins = m.get('min_position_m') or [lo, None, None]
        soft = (m.get('command_status_counts') or {}).get('soft_constraints', 0)
        steps = sum((m.get('command_status_counts') or {}).values())
        out.append(Claim(text, ok, (
            f'lowest dx {length(lo)} (tolerance {length(RADIAL_TOL_M)}: the bound is imposed at the samples). '
            f"The other eq 17 lower bounds are not kept: lowest dy {length(mins[1])}, dz {length(mins[2])}. From "
            f'+1 km on every axis the three lower bounds cannot all be kept with {number(_limit(results))} N: the QP '
            f'is infeasible at {soft} of {steps} steps and the soft-constraint fallback gives the command'
            + ref('fig4', 'qp_solver') + '.')))
    else:
        untested(text, 'mpc')

    text = 'Without control the satellite drifts away'
    if 'uncontrolled' in runs:
        final = runs['uncontrolled']['final_position_error_m']
        out.append(Claim(text, final > DRIFT_AWAY_M, (
            f'the position error reaches {distance(final)} by the end of the run '
            f"({duration(results['parameters']['simulation']['duration_s'])})" + ref('fig2') + '.')))
    else:
        untested(text, 'uncontrolled')

    text = 'Longer horizons shorten settling and lower the force'
    horizon = ['mpc'] + [k for k in runs if k.startswith('mpc_np')]
    if 'mpc' in runs and len(horizon) > 1:
        st = [runs[k]['settle_time_s'] for k in horizon]
        dv = [runs[k]['delta_v_m_s'] for k in horizon]
        pk = [runs[k]['peak_force_N'] for k in horizon]
        sooner = all(s is not None for s in st) and all(s < st[0] for s in st[1:])
        monotone = all(s is not None for s in st) and all(a >= c for a, c in zip(st, st[1:]))
        lower_peak = all(p < pk[0] for p in pk[1:])
        lower_dv = all(d < dv[0] for d in dv[1:])
        names = [_horizon(runs[k]) for k in horizon]
        out.append(Claim(text, _count([sooner, monotone, lower_peak, lower_dv]), (
            'settle times ' + ', '.join(f'{n}: {_time(s)}' for n, s in zip(names, st))
            + f" (every longer horizon sooner than Np = 10: {'yes' if sooner else 'no'}; shorter with every "
              f"longer horizon: {'yes' if monotone else 'no'}); delta-v "
            + ', '.join(speed(d) for d in dv)
            + f" (lower than Np = 10: {'yes' if lower_dv else 'no'}); peak force "
            + ', '.join(f'{number(p)} N' for p in pk)
            + f" (lower: {'yes' if lower_peak else 'no'}; every horizon rides the limit)" + ref('fig6', 'fig7') + '.')))
    else:
        untested(text, 'mpc', 'mpc_np20_nc8', 'mpc_np40_nc10', 'mpc_np80_nc20')

    text = 'LQR settles in about the same time, dips below the reference altitude, peaks at about 1 N'
    if {'mpc', 'lqr'} <= set(runs):
        mpc_s = runs['mpc']['settle_time_s']

        def parts(r):
            s = r['settle_time_s']
            same = s is not None and mpc_s is not None and 1 / ABOUT <= s / mpc_s <= ABOUT
            dips = r['min_radial_m'] < -RADIAL_TOL_M
            peak = 1 / (2 * ABOUT) <= r['peak_force_N'] / PAPER_LQR_PEAK_N <= 2 * ABOUT
            return [same, dips, peak]

        def describe(name):
            r = runs[name]
            return (f"`{name}` settles at {_time(r['settle_time_s'])} (MPC {_time(mpc_s)}), lowest dx "
                    f"{length(r['min_radial_m'])}, peak {number(r['peak_force_N'])} N")

        per_m = parts(runs['lqr'])
        holds = _count(per_m)
        ev = f'Q read per m^2: {describe("lqr")}: {sum(per_m)} of 3 parts met'
        if 'lqr_q_per_km2' in runs:
            per_km = parts(runs['lqr_q_per_km2'])
            ev += f'; Q read per km^2: {describe("lqr_q_per_km2")}: {sum(per_km)} of 3 parts met'
            if holds is not True and all(per_km):
                holds = 'partly'
        if 'lqr_saturated' in runs:
            r = runs['lqr_saturated']
            settles = 'never settles' if r['settle_time_s'] is None else 'settles at ' + _time(r['settle_time_s'])
            ev += (f"; saturated at 0.2 N (`lqr_saturated`) it {settles}"
                   f" and ends {distance(r['final_position_error_m'])} away")
        out.append(Claim(text, holds, ev + ref('fig8', 'fig9') + '; see also the LQR section below.'))
    else:
        untested(text, 'mpc', 'lqr')

    text = 'MPC uses much less fuel than LQR'
    if {'mpc', 'lqr'} <= set(runs):
        d = runs['mpc']['delta_v_m_s']
        others = [n for n in ('lqr', 'lqr_saturated', 'lqr_q_per_km2') if n in runs]
        less = {n: d < runs[n]['delta_v_m_s'] for n in others}
        ev = (f"the paper's MPC uses {speed(d)}; "
              + ', '.join(f"`{n}` {speed(runs[n]['delta_v_m_s'])} ({number(runs[n]['delta_v_m_s'] / d)} x the MPC's)"
                          for n in others)
              + f". The LP minimum for the manoeuvre is {speed(b['min_delta_v_m_s'])} (over "
                f"{_time(b['min_delta_v_horizon_s'])}); for a manoeuvre as long as the MPC's settle time it is "
                f"{speed(runs['mpc'].get('lp_fuel_bound_m_s'))}, so the MPC uses "
                f"{_ratio(runs['mpc'].get('fuel_ratio'))} "
                'x the least possible')
        if 'mpc_fuel' in runs:
            ev += f", the fuel-optimal MPC {_ratio(runs['mpc_fuel'].get('fuel_ratio'))} x"
        if 'lqr_q_per_km2' in runs and not less['lqr_q_per_km2']:
            ev += ('. Against the LQR with Q read per km^2 (the reading that gives the paper\'s 1 N peak) the MPC '
                   'uses more')
        out.append(Claim(text, _count(list(less.values())), ev + ref('delta_v') + '.'))
    else:
        untested(text, 'mpc', 'lqr')
    return out


def _limit(results) -> float:
    return float(np.max(results['parameters']['thrusters']['max_force_N']))


def _mass(results) -> float:
    return float(results['parameters']['spacecraft']['mass_kg'])


def _horizon(run) -> str:
    h = run.get('horizon') or {}
    return f"Np = {h['np']}" if 'np' in h else '-'


# -- the tables -------------------------------------------------------------------------------
def _fuel_rows(results):
    rows = []
    for name, r in results['runs'].items():
        note = r.get('lp_fuel_bound_note') or ''
        rows.append([f'`{name}`', _time(r['settle_time_s']), number(r['delta_v_m_s'], 4),
                     number(r.get('lp_fuel_bound_m_s'), 4), _ratio(r.get('fuel_ratio')),
                     _ratio(r.get('fuel_ratio_radial')),
                     number(None if r['keep_delta_v_m_s_per_orbit'] is None else 1e3 * r['keep_delta_v_m_s_per_orbit']),
                     note or '-'])
    return rows


FUEL_HEADERS = ['run', 'settle', 'delta-v [m/s]', 'LP bound [m/s]', 'fuel ratio', 'fuel ratio, dx >= 0',
                'keep [mm/s per orbit]', 'no bound because']
FUEL_LEGEND = {
    'settle': 'the first time after which the position error stays below 10 m; never: not by the end of the run '
              '(`settle_time_s` in results.json)',
    'delta-v': 'the sum over the three Hill axes of the integral of |F_i| / m over the whole run, station keeping '
               'included (`delta_v_m_s`)',
    'LP bound': "the least delta-v of any manoeuvre with these thrust limits that brings the initial error to rest "
                "at the origin at the run's settle time (LP on the CW model, 10 s ZOH, no disturbances; the settle "
                'time rounded up to 10 s; `lp_fuel_bound_m_s`)',
    'fuel ratio': 'delta-v / LP bound, 1 is fuel-optimal; the LP nulls the state exactly while a run only enters '
                  'the 10 m ball, so slightly below 1 is possible (`fuel_ratio`)',
    'fuel ratio, dx >= 0': "the same against the LP bound that also keeps dx >= the run's own lowest dx (<= 0) at "
                           'every 10 s sample; only for runs whose lowest dx is >= -1 m (`fuel_ratio_radial`)',
    'keep': 'station keeping: the delta-v per orbit spent over the last full orbit of the run, after settling; '
            'only when the run settled at least one orbit before its end (`keep_delta_v_m_s_per_orbit`, in m/s)',
    'no bound because': 'why a run has no LP bound: it did not settle, or its ideal actuator exceeds the thrust '
                        'limits the bound assumes (`lp_fuel_bound_note`)',
}


def _constraint_rows(results):
    rows = []
    for name, r in results['runs'].items():
        own = r.get('output_bound_violation_m')
        status = r.get('command_status_counts')
        rows.append([f'`{name}`', number(r['peak_force_N']), number(r['thrust_violation_N']),
                     length(r['min_radial_m']), length(r.get('eq17_violation_m')),
                     _ratio(r.get('eq17_violation_ratio')), _ratio(r.get('eq17_violation_ratio_at_settle')),
                     '-' if own is None else length(own), _statuses(status),
                     number(r.get('solve_ms_median')), number(r.get('solve_ms_p99'))])
    return rows


CONSTRAINT_HEADERS = ['run', 'peak force [N]', 'thrust excess [N]', 'lowest dx', 'eq 17 excursion',
                      'excursion / least', 'excursion / least by its settle', 'own-bound excursion', 'steps by command status', 'solve median [ms]', 'solve p99 [ms]']


def _constraint_legend(results):
    p = results['parameters']
    return {
        'peak force': 'the largest |F_i| on any Hill axis over the run, applied thrust (`peak_force_N`)',
        'thrust excess': f'the largest |F_i| above the {number(_limit(results))} N thrust limit, non-zero only for '
                         'an ideal actuator (`thrust_violation_N`)',
        'lowest dx': 'the lowest radial position error; eq 17\'s dx >= 0 is no altitude loss (`min_radial_m`)',
        'eq 17 excursion': "the largest distance of any position outside the paper's eq 17 box "
                           f"({_bounds_text(p['mpc']['output_min_m'], p['mpc']['output_max_m'])}; `eq17_violation_m`)",
        'excursion / least': 'the eq 17 excursion over the least one any manoeuvre to rest within '
                             f"{number(results['bounds']['least_eq17_violation']['orbits'])} orbits can have "
                             "(physical bounds); - where it does not apply: another sample time, an ideal "
                             "actuator, or not settled within that time (`eq17_violation_ratio`)",
        'excursion / least by its settle': 'the same against the least excursion of a manoeuvre at rest by the '
                                           "run's own settle time (`eq17_violation_bound_at_settle_m`, "
                                           '`eq17_violation_ratio_at_settle`): below 1 where the run settles into '
                                           'the 10 m ball before a plan could be exactly at rest',
        'own-bound excursion': "the same for the bounds the run's own MPC was given, MPC runs only "
                               '(`output_bound_violation_m`)',
        'steps by command status': 'control steps by how the command was made: solved (the QP or LP solved), soft '
                                   'fallback (the QP with the hard bounds was infeasible; the soft-constraint QP gave '
                                   'the command), shifted plan (the previous plan, shifted; `command_status_counts`)',
        'solve median': 'the median wall time of the controller per step on this machine (`solve_ms_median`)',
        'solve p99': 'the 99th percentile of the same (`solve_ms_p99`)',
    }


def summary_table(results: dict) -> str:
    """The console summary: one row per run (a GFM table)."""
    rows = [[f'`{n}`', _time(r['settle_time_s']), number(r['delta_v_m_s'], 4), number(r['peak_force_N']),
             length(r['min_radial_m']), _ratio(r.get('fuel_ratio'))] for n, r in results['runs'].items()]
    return table(['run', 'settle', 'delta-v [m/s]', 'peak force [N]', 'lowest dx', 'fuel ratio'], rows)


# -- the sections -----------------------------------------------------------------------------
def _setup(doc, results):
    p = results['parameters']
    mpc = p['mpc']
    sim = p['simulation']
    doc.add('## Setup', '')
    doc.table(['quantity', 'value'], [
        ['reference orbit', f"{distance(p['orbit']['altitude_m'])} altitude, inclination "
                            f"{number(p['orbit']['inclination_deg'])} deg, eccentricity "
                            f"{number(p['orbit']['eccentricity'])}"],
        ['reference orbit feels', 'J2' if p['reference_model'] == 'j2' else 'point-mass gravity only (Keplerian)'],
        ['spacecraft', f"{number(p['spacecraft']['mass_kg'])} kg, drag area {number(p['spacecraft']['area_m2'])} m^2, "
                       f"cD {number(p['spacecraft']['drag_coefficient'])}"],
        ['thrusters', f'{number(_limit(results))} N per Hill axis'],
        ['control sample time', _time(sim['control_dt_s'])],
        ['length of each run', f"{duration(sim['duration_s'])} ({number(sim['duration_s'], 5)} s)"],
        ['MPC horizon', f"Np = {mpc['np']}, Nc = {mpc['nc']} steps "
                        f"({_time(mpc['np'] * sim['control_dt_s'])} predicted)"],
        ['MPC weights', f"Q = {_diag(mpc['q'], 'm^2')}, R = {_diag(mpc['r'], 'N^2')}"],
        ['eq 17 output bounds', _bounds_text(mpc['output_min_m'], mpc['output_max_m'])],
        ['prediction model', 'Clohessy-Wiltshire, zero-order hold' if mpc.get('discretisation') == 'zoh'
         else 'Clohessy-Wiltshire, forward Euler'],
    ], legend=None, align='ll')


def _claims_section(doc, results, figures):
    doc.add('## Claims', '',
            'Each claim of the paper, its verdict (holds, partly holds, does not hold or not tested) and the '
            'numbers behind it.', '')
    for k, c in enumerate(claims(results, figures), 1):
        doc.add(f'{k}. *{c.text}.* Verdict: **{c.verdict}**: {c.evidence}')
    doc.add('')


def _bounds_section(doc, results):
    b = results['bounds']
    doc.add('## Physical bounds (LP on the CW model)', '')
    doc.table(['quantity', 'value', 'how'], [
        ['minimum time to null the initial error', _time(b['min_time_s']),
         'bisection on the horizon of a feasibility LP'],
        ['minimum delta-v', speed(b['min_delta_v_m_s']),
         f"L1 LP over {_time(b['min_delta_v_horizon_s'])} (twice the minimum time)"],
        ['minimum delta-v at the minimum time', speed(b['min_delta_v_at_min_time_m_s']), 'L1 LP at the minimum time'],
        ['1-D double integrator, 1 km at the thrust limit', _time(b['double_integrator_min_time_1km_s']),
         '2 sqrt(d / a), a = F / m: the bound without orbital dynamics'],
        _least_violation_row(b['least_eq17_violation']),
    ], legend={'value': 'the bound', 'how': 'CW model, thrust limits only, LP solved with HiGHS; ZOH at 10 s '
                                            'unless stated'},
        align='lrl')


def _least_violation_row(v):
    return ['least eq 17 excursion of any manoeuvre to rest', length(v['violation_m']),
            f"min-max LP over {_time(v['horizon_s'])} ({number(v['orbits'])} orbits), ZOH and positions at the "
            f"control sample time ({_time(v['dt_s'])}), box {_bounds_text(v['lower_m'], v['upper_m'])}; the "
            f"least delta-v of a plan that achieves it: {speed(v['delta_v_m_s'])}"]


def _runs_section(doc, results):
    doc.add('## All runs', '', 'What each run changes from the paper\'s MPC run:', '')
    doc.table(['run', 'controller', 'what it is'],
              [[f'`{n}`', r['controller'], RUN_DESCRIPTIONS.get(n, _sweep_description(n, r))]
               for n, r in results['runs'].items()],
              legend={'controller': 'the controller kind (`controller.kind`): none, mpc, mpc_fuel, lqr, lqr_saturated'},
              align='lll')
    skipped = results.get('skipped_runs') or {}
    if skipped:
        doc.add('Not run: ' + '; '.join(f'`{n}` ({why})' for n, why in skipped.items())
                + ' (its controller cannot be made from this base scenario).', '')
    doc.add('### Settling and fuel', '')
    doc.table(FUEL_HEADERS, _fuel_rows(results), FUEL_LEGEND, align='lrrrrrrl')
    doc.add('### Constraints and solver', '')
    doc.table(CONSTRAINT_HEADERS, _constraint_rows(results), _constraint_legend(results), align='lrrrrrrrlrr')


def _sweep_description(name, run):
    if name.startswith('mpc_dt'):
        return f"the paper's Np = 10, Nc = 4 at a {_time(run['control_dt_s'])} sample time"
    return '-'


def _frontier_section(doc, results):
    f = results['bounds'].get('frontier')
    if not f:
        return
    a, r = f['thrust_limits'], f['radial_dx_ge_0']
    doc.add('## The LP time-fuel frontier', '',
            f"The least delta-v that brings the initial error to rest at the origin in exactly T, for T from the "
            f"minimum time to {number(f['orbits'])} orbits ({_time(f['max_time_s'])}): CW model, 10 s ZOH, L1 LP "
            f"(HiGHS). Minimum time {_time(a['min_time_s'])} with the thrust limits alone, {_time(r['min_time_s'])} "
            'with dx >= 0 as well. Both curves are non-increasing in T (a manoeuvre that ends early can wait at the '
            'origin for free). The frontier figure places every run on them.', '')
    n = max(len(a['time_s']), len(r['time_s']))
    rows = []
    for i in range(n):
        left = [_time(a['time_s'][i]), speed(a['delta_v_m_s'][i])] if i < len(a['time_s']) else ['-', '-']
        right = [_time(r['time_s'][i]), speed(r['delta_v_m_s'][i])] if i < len(r['time_s']) else ['-', '-']
        rows.append(left + right)
    doc.table(['T, thrust limits', 'least delta-v', 'T, with dx >= 0', 'least delta-v, with dx >= 0'], rows,
              legend={'T': 'the manoeuvre time (the state must be at rest at the origin at T)',
                      'least delta-v': 'the LP minimum of the sum over axes of the integral of |F_i| / m',
                      'with dx >= 0': 'the same LP with the no-altitude-loss bound dx >= 0 at every 10 s sample'})


def _fuel_mpc_section(doc, results):
    runs, b = results['runs'], results['bounds']
    fm = runs.get('mpc_fuel')
    if fm is None:
        return
    doc.add('## Fuel-optimal MPC (`controller.kind: mpc_fuel`)', '')
    if fm['settle_time_s'] is None:
        doc.add(f"`mpc_fuel` never settles (final error {distance(fm['final_position_error_m'])}).", '')
        return
    t_ratio = fm['settle_time_s'] / b['min_time_s']
    f_ratio = fm.get('fuel_ratio')
    rows = [
        ['settle time / LP minimum time',
         f"{number(t_ratio, 4)} ({_time(fm['settle_time_s'])} / {_time(b['min_time_s'])})",
         f'<= {number(FUEL_MPC_TIME_TARGET)}', 'yes' if t_ratio <= FUEL_MPC_TIME_TARGET else 'no'],
        ['delta-v / LP bound, thrust limits', f"{_ratio(f_ratio)} ({speed(fm['delta_v_m_s'])} / "
                                               f"{speed(fm.get('lp_fuel_bound_m_s'))})",
         f'<= {number(FUEL_MPC_FUEL_TARGET)}',
         'yes' if f_ratio is not None and f_ratio <= FUEL_MPC_FUEL_TARGET else 'no'],
        ['delta-v / LP bound, also dx >= 0', f"{_ratio(fm.get('fuel_ratio_radial'))} (bound "
                                             f"{speed(fm.get('lp_fuel_bound_radial_m_s'))})", '-', '-'],
        ['lowest dx', length(fm['min_radial_m']), '-', '-'],
        ['peak force', f"{number(fm['peak_force_N'])} N", f'<= {number(_limit(results))} N',
         'yes' if fm['thrust_violation_N'] == 0.0 else 'no'],
        ['plans, steps by status', f"{fm.get('plans', '-')} plan(s); {_statuses(fm.get('command_status_counts'))}",
         '-', '-'],
    ]
    if 'mpc' in runs:
        rows.append(["the paper's MPC, for comparison", f"{speed(runs['mpc']['delta_v_m_s'])}, fuel ratio "
                     f"{_ratio(runs['mpc'].get('fuel_ratio'))}, settles at {_time(runs['mpc']['settle_time_s'])}",
                     '-', '-'])
    doc.table(['quantity', 'measured', 'target (issue 11)', 'met'], rows,
              legend={'measured': 'this run', 'target (issue 11)': 'what the fuel-optimal MPC was built to reach',
                      'met': 'whether the measured value meets the target'}, align='llll')
    all_b = runs.get('mpc_fuel_eq17_all')
    if all_b is not None:
        doc.add(f"With all three eq 17 lower bounds (`mpc_fuel_eq17_all`: dy, dz >= 0 too, which no plan can keep "
                f"from this start at {number(_limit(results))} N) it settles at {_time(all_b['settle_time_s'])} with "
                f"{speed(all_b['delta_v_m_s'])}, its lowest dy {length(all_b['min_position_m'][1])}: the exact penalty "
                'spends fuel on the least violation.', '')
    peak = runs.get('mpc_fuel_eq17_peak')
    if all_b is not None and peak is not None:
        doc.add(_peak_text(all_b, peak), '')


def _peak_text(all_b: dict, peak: dict) -> str:
    """The sum-priced and the peak-priced fuel MPC with every eq 17 bound, against the least excursion."""
    def run(r):
        return (f"{length(r['eq17_violation_m'])} ({_ratio(r.get('eq17_violation_ratio'))} x the least within the "
                f"bound's horizon, {_ratio(r.get('eq17_violation_ratio_at_settle'))} x the least by its own settle "
                f"time), settle {_time(r['settle_time_s'])}, {speed(r['delta_v_m_s'])}")
    return ("Priced on the sum of the violations, the plan spreads them; priced on each bound's peak "
            "(`mpc_fuel_eq17_peak`, `bound_slack: peak`), the shrinking-horizon plan minimises the manoeuvre's "
            f"excursion itself. Excursion: sum-priced {run(all_b)}; peak-priced {run(peak)}.")


def _robustness_section(doc, results):
    rob = results.get('robustness')
    if not rob or not {'mpc', 'mpc_stable'} <= set(rob['cases']):
        return
    paper = {r['case']: r for r in rob['cases']['mpc']}
    stable = {r['case']: r for r in rob['cases']['mpc_stable']}
    ok = {name: sum(r['converged'] for r in rows) for name, rows in rob['cases'].items()}
    doc.add('## The stable MPC under disturbances (issue 11)', '',
            f"The paper's MPC (`mpc`) and the stable form (`mpc_stable`) from the same start, each through the same "
            f"{len(stable)} disturbance cases (`experiments/leo_robustness.py`). Converged in "
            f"{ok['mpc']} of {len(paper)} (paper's form) and {ok['mpc_stable']} of {len(stable)} (stable form).", '')

    def cells(r, violation):
        if r is None:
            return ['-'] * (5 if violation else 4)
        out = ['yes' if r['converged'] else '**no**', _time(r['settle_time_s']), speed(r['delta_v_m_s'])]
        return out + ([length(r['max_violation_m'])] if violation else []) + [length(r['final_error_m'])]

    rows = [[f'`{c}`'] + cells(paper.get(c), False) + cells(stable.get(c), True) for c in stable]
    doc.table(['case', 'paper: converged', 'settle', 'delta-v', 'final error', 'stable: converged', 'settle',
               'delta-v', 'max eq 17 violation', 'final error'], rows,
              legend={'case': '; '.join(f'{k}: {v}' for k, v in rob['case_kinds'].items()),
                      'converged': 'settled (within 10 m for good) and within 10 m at the end of the run',
                      'settle': 'the first time after which the position error stays below 10 m',
                      'delta-v': "from the thrusters' applied force over the whole run",
                      'max eq 17 violation': "the largest distance of any position outside eq 17's box",
                      'final error': 'the position error at the end of the run'}, align='llrrrlrrrr')
    _other_robustness_tables(doc, rob, [n for n in rob['cases'] if n not in ('mpc', 'mpc_stable')])
    series = rob['violation_over_time']
    names = list(series)
    n_win = min(len(series[n]) for n in names)
    shown = min(n_win, 12)
    rows = [[_time(series[names[0]][i][0])] + [length(series[n][i][1]) for n in names] for i in range(shown)]
    if n_win > shown:
        rows.append([f'after {_time(series[names[0]][shown - 1][0])} (max)']
                    + [length(max(v for _, v in series[n][shown:])) for n in names])
    doc.add('Eq 17 violation over time, nominal runs: the largest distance outside the box in each 600 s window.', '')
    doc.table(['window end'] + [f'`{n}`' for n in names], rows,
              legend={'window end': 'the end of the 600 s window (the last row: the largest after it)'})
    least = results['bounds'].get('least_eq17_violation')
    if least is not None and least['violation_m'] > 0.0:
        runs = results['runs']
        got = '; '.join(f"`{n}` {length(runs[n]['eq17_violation_m'])} ({_ratio(runs[n].get('eq17_violation_ratio'))} x)"
                        for n in names if n in runs)
        doc.add(f"No manoeuvre from this start to rest within {number(least['orbits'])} orbits stays closer to the box "
                f"than {length(least['violation_m'])} (LP, physical bounds; its least delta-v "
                f"{speed(least['delta_v_m_s'])}). The nominal runs: {got}.", '')


def _other_robustness_tables(doc, rob, names):
    """One table per other controller flown through the same disturbance cases (the peak-priced
    fuel MPC)."""
    for name in names:
        rows = rob['cases'][name]
        ok = sum(r['converged'] for r in rows)
        doc.add(f"`{name}` ({RUN_DESCRIPTIONS.get(name, name)}), controller `{rob.get('kinds', {}).get(name, '?')}`, "
                f"through the same cases: converged in {ok} of {len(rows)}.", '')
        doc.table(['case', 'converged', 'settle', 'delta-v', 'max eq 17 violation', 'final error'],
                  [[f"`{r['case']}`", 'yes' if r['converged'] else '**no**', _time(r['settle_time_s']),
                    speed(r['delta_v_m_s']), length(r['max_violation_m']), length(r['final_error_m'])] for r in rows],
                  align='llrrrr')


def _lqr_section(doc, results):
    runs, b = results['runs'], results['bounds']
    first = b.get('lqr_first_command_N')
    if not first:
        return
    dt_run = f"{results['parameters']['simulation']['control_dt_s']:g}"
    peak = {dt: runs[name]['peak_force_N'] for dt, name in ((dt_run, 'lqr'), ('10', 'lqr_dt10'), ('1', 'lqr_dt1'))
            if name in runs}
    doc.add("## The LQR baseline and the paper's units", '',
            "The paper's LQR (Q, R of table 3, ideal actuator) from the initial error, read with Q per m^2 (this "
            'project\'s default) and per km^2.', '')
    doc.table(['sample time', 'first command, Q per m^2 [N]', 'run peak, Q per m^2 [N]',
               'first command, Q per km^2 [N]'],
              [[_time(float(dt)), number(first['q_per_m2'][dt]), number(peak.get(dt)), number(first['q_per_km2'][dt])]
               for dt in ('60', '10', '1')],
              legend={'first command': 'the largest axis of |K x0|, the LQR\'s command from the initial error',
                      'run peak': 'the largest |F_i| over the run (runs `lqr`, `lqr_dt10`, `lqr_dt1`; - where not '
                                  'run)'})
    km, mk = runs.get('lqr_q_per_km2'), runs.get('mpc_q_per_km2')
    doc.add(f"- Read per m^2, the LQR's peak depends on the sample time: {number(peak.get('60'))} N at 60 s, "
            f"{number(peak.get('10'))} N at 10 s and {number(peak.get('1'))} N at 1 s, two to three orders of "
            'magnitude '
            'above the paper\'s "about 1 N".')
    if km is not None:
        q = np.asarray(results['parameters']['mpc']['q'], dtype=float).ravel()[0]
        doc.add(f"- Read per km^2 (Q = {number(q)} per km^2, run `lqr_q_per_km2`) it peaks at "
                f"{number(km['peak_force_N'])} N and settles at {_time(km['settle_time_s'])} with "
                f"{speed(km['delta_v_m_s'])}; its first command is {number(first['q_per_km2']['1'])} to "
                f"{number(first['q_per_km2']['60'])} N for sample times of 1 to 60 s, nearly independent of the "
                'sample time.')
    impl = ('- What it implies: the paper\'s LQR peak of "about 1 N", above the 0.2 N thrusters, is reproduced only '
            'when its Q weights positions in km: the LQR was most likely computed with the state in km.')
    if mk is not None:
        impl += (" Read the same way, the MPC's Q is too weak against R in this project's MPC (eq 17 bounds, soft "
                 "fallback): `mpc_q_per_km2` "
                 + ('never settles' if mk['settle_time_s'] is None else f"settles at {_time(mk['settle_time_s'])}")
                 + f" (delta-v {speed(mk['delta_v_m_s'])}, final error {distance(mk['final_position_error_m'])}), so "
                   "the paper's MPC results do not follow from the same reading of table 3; the print does not say "
                   'which units each used.')
    doc.add(impl, '')


def _figures_section(doc, figures):
    if not figures:
        return
    doc.add('## Figures', '')
    for k, (fid, fig) in enumerate(figures.items(), 1):
        if isinstance(fig, str):
            fig = {'file': fig, 'caption': fid}
        doc.add(figure(fig['file'], f"Figure {k}. {fig['caption']}"), '')


# -- the report -------------------------------------------------------------------------------
FIGURE_ORDER = ('fig2', 'fig4', 'fig5', 'fig6', 'fig7', 'fig8', 'fig9', 'frontier', 'fuel_mpc',
                'fuel_mpc_position', 'delta_v', 'dt_sweep', 'qp_solver')


def build(results: dict, figures: dict) -> tuple[str, int]:
    """The report's text and the number of tables in it."""
    doc = _Doc()
    doc.add("# LEO orbit correction: the paper's claims against this run", '',
            'Written by `orbit-gnc experiment leo`; every number below is in `results.json` of the same folder.', '')
    ordered = {k: figures[k] for k in FIGURE_ORDER if k in figures}
    ordered.update({k: v for k, v in figures.items() if k not in ordered})
    _setup(doc, results)
    _claims_section(doc, results, ordered)
    _bounds_section(doc, results)
    _runs_section(doc, results)
    _frontier_section(doc, results)
    _fuel_mpc_section(doc, results)
    _robustness_section(doc, results)
    _lqr_section(doc, results)
    _figures_section(doc, ordered)
    return '\n'.join(doc.lines).rstrip('\n') + '\n', doc.tables


def render(results: dict, figures: dict) -> str:
    """report.md's text."""
    return build(results, figures)[0]
