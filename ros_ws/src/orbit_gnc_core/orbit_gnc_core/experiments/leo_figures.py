"""PNG figures of the LEO experiment, after the paper's figures 2 and 4-9, plus the LP frontier,
the cumulative delta-v and the MPC's QP solve time and status.

Every figure goes through :mod:`orbit_gnc_core.figstyle` (one style, one colour per controller
family in every figure, time axes in s/min/h). What each figure shows:

- the manoeuvre window (the first ~1.5 x the latest settle time, :func:`manoeuvre_window_s`)
  where everything happens, and the rest of the run in a panel of its own;
- the 10 m settle band, the eq 17 output bounds and the 0.2 N thrust limits drawn as lines;
- ``|error|`` on a log scale with only positive values and the y-limits taken from the data;
- a diverged run in its own panel (own scale) so it does not flatten the others.

:func:`draw_all` returns ``{figure id: {'file': name, 'caption': text}}`` for the report.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..figstyle import BAND_STYLE, HILL_AXES, LIMIT_STYLE, apply_style, color_for, save_figure, time_axis  # noqa: E402
from ..metrics import SETTLE_RADIUS_M  # noqa: E402
from .markdown import distance, duration, number, speed  # noqa: E402

AXES = HILL_AXES
HORIZON_STYLES = ('-', '--', '-.', ':', (0, (5, 1, 1, 1)))
WINDOW_MIN_S = 1800.0          # the manoeuvre window is at least 30 min ...
WINDOW_FACTOR = 1.5            # ... and 1.5 x the latest settle time of the main runs ...
WINDOW_ROUND_S = 900.0         # ... rounded up to 15 min
WINDOW_DEFAULT_S = 5400.0      # when none of the main runs settled
MAIN_RUNS = ('mpc', 'mpc_np20_nc8', 'mpc_np40_nc10', 'mpc_np80_nc20', 'mpc_fuel', 'lqr')
DELTA_V_RUNS = ('mpc', 'mpc_np20_nc8', 'mpc_np40_nc10', 'mpc_np80_nc20', 'mpc_fuel', 'lqr', 'lqr_q_per_km2',
                'lqr_saturated')
QP_RUNS = ('mpc', 'mpc_np20_nc8', 'mpc_np40_nc10', 'mpc_np80_nc20', 'mpc_fuel')
EXCURSION_RUNS = ('mpc', 'mpc_stable', 'mpc_stable_np20_nc8', 'mpc_fuel', 'mpc_fuel_eq17_all', 'mpc_fuel_eq17_peak')
STATUS_COLOURS = {'solved': 'tab:green', 'soft': 'tab:orange', 'other': 'tab:red'}
STATUS_LABELS = {'solved': 'step status: QP (LP) solved',
                 'soft': 'step status: QP infeasible, soft-constraint fallback',
                 'other': 'step status: other'}


# -- helpers ----------------------------------------------------------------------------------
def length(m) -> str:
    """A length for the text: µm, mm, m or km (``markdown.distance`` above 1 m)."""
    if m is None:
        return '-'
    m = float(m)
    if m != 0 and abs(m) < 1e-3:
        return number(m * 1e6, 2, 'µm')
    if m != 0 and abs(m) < 1.0:
        return number(m * 1e3, 3, 'mm')
    return distance(m)


def _t_end(traj) -> float:
    t = np.asarray(traj.t_s, dtype=float)
    return float(t[-1] + (t[-1] - t[-2] if t.size > 1 else 0.0))


def manoeuvre_window_s(results: dict, trajectories: dict) -> float:
    """The time window [0, W] s where the manoeuvres happen: 1.5 x the latest settle time of the
    main runs, at least 30 min, rounded up to 15 min, at most the run's length."""
    runs = results['runs']
    settles = [runs[k]['settle_time_s'] for k in MAIN_RUNS if k in runs and runs[k]['settle_time_s'] is not None]
    w = WINDOW_DEFAULT_S
    if settles:
        w = max(WINDOW_MIN_S, math.ceil(WINDOW_FACTOR * max(settles) / WINDOW_ROUND_S) * WINDOW_ROUND_S)
    t_end = max(_t_end(tr) for tr in trajectories.values())
    return float(min(w, t_end))


def _colour(name: str, results: dict) -> str:
    """The controller family's colour (figstyle.color_for of the run's controller kind)."""
    kind = results['runs'].get(name, {}).get('controller', name)
    return color_for(kind)


def _shade(colour: str, k: int, n: int = 0) -> tuple:
    """The ``k``-th shade of one family's colour: the colour itself first, then lighter and
    darker in turn (the family stays recognisable; line styles tell the members apart)."""
    rgb = np.array(mcolors.to_rgb(colour))
    f = (0.0, 0.4, -0.35, 0.6, -0.5, 0.75)[k % 6]
    out = rgb * (1 + f) if f < 0 else rgb + (1 - rgb) * f
    return tuple(np.clip(out, 0, 1))


def _mask(t_s, t0, t1):
    t_s = np.asarray(t_s, dtype=float)
    return (t_s >= t0) & (t_s <= t1)


def _length_unit(max_abs_m: float) -> tuple[float, str]:
    if max_abs_m >= 1e4:
        return 1e3, 'km'
    if max_abs_m < 1.0:
        return 1e-3, 'mm'
    return 1.0, 'm'


def _force_unit(max_abs_N: float) -> tuple[float, str]:
    if max_abs_N < 1e-5:
        return 1e-6, 'µN'
    return (1e-3, 'mN') if max_abs_N < 0.01 else (1.0, 'N')


def _diverged(run: dict, traj) -> bool:
    x0 = float(np.linalg.norm(np.asarray(traj.x_hill)[0, :3]))
    return run['settle_time_s'] is None and run['final_position_error_m'] > x0


def _settle_label(run: dict) -> str:
    s = run['settle_time_s']
    return 'never settles' if s is None else f'settles at {duration(s)}'


def _horizon_label(name: str, run: dict) -> str:
    h = run.get('horizon', {})
    if 'np' in h:
        return f"{name} (Np {h['np']}, Nc {h['nc']})"
    return name


def _bounds(sc: dict, key: str):
    mpc = sc['controller']['mpc']
    return [None if v is None else float(v) for v in mpc[key]]


def _limits_N(sc: dict) -> np.ndarray:
    return np.broadcast_to(np.asarray(sc['thrusters']['max_force_N'], dtype=float), (3,))


def _draw_bounds(ax, lo, hi, scale, ylim=None, label=True):
    """eq 17 bounds as lines (only those inside the axis' y range; the rest noted)."""
    y0, y1 = ax.get_ylim() if ylim is None else ylim
    off = []
    for v, name in ((lo, 'lower'), (hi, 'upper')):
        if v is None:
            continue
        if y0 <= v / scale <= y1:
            ax.axhline(v / scale, **LIMIT_STYLE, label=f'eq 17 {name} bound' if label else None)
        else:
            off.append(f'{name} bound {distance(v)}')
    ax.set_ylim(y0, y1)
    return off


def _step(ax, t_s, u, scale_t, **kw):
    t_s = np.asarray(t_s, dtype=float)
    if t_s.size == 0:
        return
    ax.step(t_s / scale_t, u, where='post', **kw)


def _positive(values):
    v = np.asarray(values, dtype=float).copy()
    v[~(v > 0)] = np.nan
    return v


def _log_limits(ax, arrays, top_min=None):
    """y-limits of a log axis from the positive data (half a decade of margin)."""
    pos = np.concatenate([a[np.isfinite(a) & (a > 0)] for a in arrays] or [np.array([1.0])])
    if pos.size == 0:
        return
    lo, hi = float(pos.min()), float(pos.max())
    if top_min is not None:
        hi = max(hi, top_min)
    ax.set_ylim(lo / 3.0, hi * 3.0)


def _fig(*args, **kw):
    apply_style(plt)
    kw.setdefault('layout', 'constrained')
    return plt.subplots(*args, **kw)


def _legend_below(fig, axes, ncol=4):
    """One legend under the figure with every labelled artist of ``axes`` (each label once)."""
    handles, labels = [], []
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if handles:
        fig.legend(handles, labels, loc='outside lower center', ncol=min(ncol, len(handles)), fontsize=8.5)


def _save(fig, path: Path, caption: str) -> dict:
    save_figure(fig, path)
    return {'file': path.name, 'caption': caption}


# -- figures ----------------------------------------------------------------------------------
def _drift_figure(path, name, traj, results):
    """Fig 2: the uncontrolled drift, per axis, over the whole run."""
    run = results['runs'][name]
    t_span = _t_end(traj)
    st, tu = time_axis(t_span)
    pos = np.asarray(traj.x_hill)[:, :3]
    scale, unit = _length_unit(float(np.max(np.abs(pos))))
    fig, axes = _fig(3, 1, figsize=(8, 7), sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(traj.t_s / st, pos[:, i] / scale, color=_colour(name, results), label=name)
        ax.set_ylabel(f'{AXES[i]} [{unit}]')
    axes[-1].set_xlabel(f'time [{tu}]')
    axes[0].legend(loc='upper left')
    axes[0].set_title('Uncontrolled drift in the Hill frame')
    fig.align_ylabels(axes)
    final = run['final_position_error_m']
    return _save(fig, path, f'Uncontrolled drift: position error per Hill axis over the whole run '
                            f'({duration(t_span)}); the error grows from {distance(np.linalg.norm(pos[0]))} to '
                            f'{distance(final)}.')


def _velocity_figure(path, names, trajectories, results, window_s):
    """Velocity error per Hill axis: the manoeuvre window, linear (left); the whole run, |.| on a
    log scale (right: the station-keeping residual is orders of magnitude below the manoeuvre)."""
    t_end = max(_t_end(trajectories[n]) for n in names)
    fig, axes = _fig(3, 2, figsize=(11, 7), sharex='col')
    peak = max(float(np.max(np.abs(np.asarray(trajectories[n].x_hill)[:, 3:6]))) for n in names)
    scale, unit = (1e-3, 'mm/s') if peak < 0.1 else (1.0, 'm/s')
    for col, t1 in enumerate((window_s, t_end)):
        st, tu = time_axis(t1)
        logs = []
        for name in names:
            traj = trajectories[name]
            keep = _mask(traj.t_s, 0.0, t1)
            vel = np.asarray(traj.x_hill)[keep, 3:6]
            for i in range(3):
                ax = axes[i][col]
                if col == 0:
                    ax.plot(traj.t_s[keep] / st, vel[:, i] / scale, color=_colour(name, results),
                            label=name if i == 0 else None)
                else:
                    v = _positive(np.abs(vel[:, i]))
                    logs.append(v)
                    ax.semilogy(traj.t_s[keep] / st, v, color=_colour(name, results))
        for i in range(3):
            axes[i][0].set_ylabel(f'd{AXES[i].split()[0]} rate [{unit}]')
            axes[i][1].set_ylabel('|error| [m/s]')
            if col == 1:
                _log_limits(axes[i][1], logs)
        axes[-1][col].set_xlabel(f'time [{tu}]')
    axes[0][0].set_title('manoeuvre window', loc='left')
    axes[0][1].set_title('whole run, |velocity error| (log)', loc='left')
    axes[0][0].legend(loc='best')
    fig.suptitle('Velocity error per Hill axis')
    finals = ', '.join(f'`{n}` {number(np.linalg.norm(np.asarray(trajectories[n].x_hill)[-1, 3:6]), 3, "m/s")}'
                       for n in names)
    return _save(fig, path, f'Velocity error per Hill axis (x radial, y along-track, z normal) in the first '
                            f'{duration(window_s)} (left, linear) and over the whole run (right, magnitude on '
                            f'a log scale); final |velocity error|: {finals}.')


def _thrust_detail_figure(path, name, traj, results, sc, window_s):
    """Fig 5: one run's applied thrust per Hill axis. Left: the manoeuvre window with the thrust
    limits; right: the rest of the run (station keeping), on a scale of its own."""
    run = results['runs'][name]
    settle = run['settle_time_s']
    t = np.asarray(traj.t_s, dtype=float)
    t_end = _t_end(traj)
    tail_from = window_s if window_s < t_end else None
    ncol = 2 if tail_from is not None else 1
    fig, axes = _fig(3, ncol, figsize=(12 if ncol == 2 else 8, 7.5), sharex='col', squeeze=False)
    colour = _colour(name, results)
    sw, uw = time_axis(window_s)
    limits = _limits_N(sc)
    vals = np.asarray(traj.u_hill_N)[:, :3]
    win = _mask(t, 0.0, window_s)
    for i in range(3):
        ax = axes[i, 0]
        _step(ax, t[win], vals[win, i], sw, color=colour, label=f'{name}: applied thrust')
        ax.axhline(limits[i], **LIMIT_STYLE, label=f'thrust limit ±{number(limits[i])} N')
        ax.axhline(-limits[i], **LIMIT_STYLE)
        ax.set_ylim(-1.25 * limits[i], 1.25 * limits[i])
        ax.set_ylabel(f'{AXES[i]} [N]')
        if settle is not None and settle <= window_s:
            ax.axvline(settle / sw, color='k', ls=':', lw=0.9, label=f'settle time ({duration(settle)})')
    axes[-1, 0].set_xlabel(f'time [{uw}]')
    axes[0, 0].set_title(f'first {duration(window_s)}')
    if tail_from is not None:
        st, ut = time_axis(t_end)
        tail = _mask(t, tail_from, t_end)
        for i in range(3):
            ax = axes[i, 1]
            scale, unit = _force_unit(float(np.max(np.abs(vals[tail, i]))))
            _step(ax, t[tail], vals[tail, i] / scale, st, color=colour)
            ax.set_ylabel(f'{AXES[i]} [{unit}]')
        axes[-1, 1].set_xlabel(f'time [{ut}]')
        axes[0, 1].set_title(f'rest of the run ({duration(tail_from)} to {duration(t_end)}): own scale')
    fig.align_ylabels(axes[:, 0])
    label = _horizon_label(name, run)
    fig.suptitle(f'{label}: applied thrust per Hill axis')
    _legend_below(fig, axes)
    text = (f'{label}: applied thrust per Hill axis, held over each {number(run["control_dt_s"])} s step. '
            f'Left: the first {duration(window_s)}, the ±{number(limits[0])} N thrust limits dashed; peak '
            f'{number(run["peak_force_N"])} N, delta-v {speed(run["delta_v_m_s"])}.')
    if tail_from is not None:
        keep = run.get('keep_delta_v_m_s_per_orbit')
        text += (f' Right: the rest of the run ({duration(tail_from)} to {duration(t_end)}) on its own scale '
                 '(station keeping'
                 + (f', {speed(keep)} per orbit' if keep is not None else '') + ').')
    return _save(fig, path, text)


def _max_abs_after(traj, t0):
    m = np.asarray(traj.t_s) >= t0
    return [float(v) for v in np.max(np.abs(np.asarray(traj.x_hill)[m, :3]), axis=0)] if np.any(m) else [0.0] * 3


def _bound_text(lo, hi):
    parts = []
    for a, l_, h_ in zip(AXES, lo, hi):
        ax = a.split()[0]
        if l_ is None and h_ is None:
            continue
        if l_ is not None and h_ is not None:
            parts.append(f'{distance(l_)} <= d{ax} <= {distance(h_)}')
        elif l_ is not None:
            parts.append(f'd{ax} >= {distance(l_)}')
        else:
            parts.append(f'd{ax} <= {distance(h_)}')
    return ', '.join(parts) if parts else 'none'


def _norm_figure(path, title, names, trajectories, results, window_s, caption_lead, label=None):
    """Figs 6 and the dt sweep: |position error| on a log scale. Left: the manoeuvre window;
    right: the whole run. Only positive values are drawn; the y-limits come from the data."""
    label = label or (lambda n: _horizon_label(n, results['runs'][n]))
    fig, axes = _fig(1, 2, figsize=(13, 5.5), gridspec_kw={'width_ratios': [1.1, 1]})
    base = {}
    for n in names:
        base.setdefault(_colour(n, results), []).append(n)
    drawn = [[], []]
    t_end = max(_t_end(trajectories[n]) for n in names)
    for k, (ax, t1) in enumerate(zip(axes, (window_s, t_end))):
        sc_t, unit = time_axis(t1)
        for n in names:
            tr, run = trajectories[n], results['runs'][n]
            group = base[_colour(n, results)]
            j = group.index(n)
            colour = _shade(_colour(n, results), j, len(group))
            m = _mask(tr.t_s, 0.0, t1)
            err = _positive(np.linalg.norm(np.asarray(tr.x_hill)[m, :3], axis=1))
            drawn[k].append(err)
            ax.plot(np.asarray(tr.t_s)[m] / sc_t, err, color=colour, ls=HORIZON_STYLES[j % len(HORIZON_STYLES)],
                    label=f'{label(n)}: {_settle_label(run)}')
            s = run['settle_time_s']
            if s is not None and s <= t1:
                ax.plot(s / sc_t, SETTLE_RADIUS_M, 'o', color=colour, ms=5, mfc='white')
        ax.set_yscale('log')
        _log_limits(ax, drawn[k], top_min=2 * SETTLE_RADIUS_M)
        y0 = ax.get_ylim()[0]
        ax.axhspan(y0, SETTLE_RADIUS_M, **BAND_STYLE, label=f'inside the {SETTLE_RADIUS_M:g} m settle radius')
        ax.axhline(SETTLE_RADIUS_M, color='tab:green', lw=0.9, ls='--',
                   label=f'{SETTLE_RADIUS_M:g} m settle radius (circle: settle time)')
        ax.set_xlim(0, t1 / sc_t)
        ax.set_xlabel(f'time [{unit}]')
        ax.set_ylabel('|position error| [m]')
        ax.grid(True, which='both', alpha=0.25)
    axes[0].set_title(f'first {duration(window_s)}')
    axes[1].set_title(f'whole run ({duration(t_end)})')
    fig.suptitle(title)
    _legend_below(fig, axes, ncol=3)
    return _save(fig, path, f'{caption_lead} |position error| on a log scale (only positive values drawn, y range '
                            f'from the data). Left: the first {duration(window_s)}; right: the whole run. Green: '
                            f'inside the {SETTLE_RADIUS_M:g} m settle radius; a circle marks each run\'s settle time.')


def _symlog_ticks(limit, peak):
    ticks = [0.0, limit]
    v = 10.0 ** math.ceil(math.log10(limit * 1.0001))
    while v <= peak * 1.5:
        ticks.append(v)
        v *= 10.0
    return sorted(set([-t for t in ticks] + ticks))


def _grid_thrust_figure(path, title, names, trajectories, results, sc, window_s, caption, symlog=()):
    """Thrust per Hill axis (columns) and run (rows), the thrust limits as dashed lines; runs in
    ``symlog`` (an ideal actuator far above the limits) on a symmetric log scale, linear inside
    the limits."""
    limits = _limits_N(sc)
    sw, uw = time_axis(window_s)
    fig, axes = _fig(len(names), 3, figsize=(12, 2.0 * len(names) + 1.4), sharex=True, squeeze=False)
    for r, n in enumerate(names):
        tr, run = trajectories[n], results['runs'][n]
        m = _mask(tr.t_s, 0.0, window_s)
        u = np.asarray(tr.u_hill_N)[m, :3]
        for i in range(3):
            ax = axes[r, i]
            _step(ax, np.asarray(tr.t_s)[m], u[:, i], sw, color=_colour(n, results))
            ax.axhline(limits[i], **LIMIT_STYLE, label=f'thrust limit ±{number(limits[i])} N')
            ax.axhline(-limits[i], **LIMIT_STYLE)
            if n in symlog:
                peak = max(float(np.max(np.abs(u))), limits[i])
                ax.set_yscale('symlog', linthresh=limits[i], linscale=1.0)
                ax.set_yticks(_symlog_ticks(limits[i], peak))
                ax.set_yticklabels([number(v) for v in _symlog_ticks(limits[i], peak)])
                ax.set_ylim(-1.5 * peak, 1.5 * peak)
            else:
                ax.set_ylim(-1.25 * limits[i], 1.25 * limits[i])
            if r == 0:
                ax.set_title(AXES[i])
            if i == 0:
                scale_note = ' (symlog)' if n in symlog else ''
                ax.set_ylabel(f'{n}\nF [N]{scale_note}', fontsize=9)
            ax.tick_params(labelsize=8)
        axes[r, 2].text(0.98, 0.95, f'peak {number(run["peak_force_N"])} N', transform=axes[r, 2].transAxes,
                        ha='right', va='top', fontsize=8, bbox={'fc': 'white', 'ec': 'none', 'alpha': 0.8})
    for ax in axes[-1]:
        ax.set_xlabel(f'time [{uw}]')
    fig.suptitle(title)
    fig.align_ylabels(axes[:, 0])
    _legend_below(fig, axes)
    return _save(fig, path, caption)


def _position_figure(path, title, names, trajectories, results, sc, window_s, caption_lead):
    """Figs 4, 8 and the fuel MPC: position error per Hill axis.

    Column 1: the runs that stay bounded, overlaid in the manoeuvre window, with the settle band
    and eq 17's bounds; the lowest point below a lower bound is marked. Column 2: a zoom on the
    ±10 m band from before the first settle time to the end of the run. Column 3 (only if one
    diverges): the diverged run(s) over the whole run on a scale of their own."""
    runs = results['runs']
    bounded = [n for n in names if not _diverged(runs[n], trajectories[n])]
    diverged = [n for n in names if n not in bounded]
    settles = [runs[n]['settle_time_s'] for n in bounded if runs[n]['settle_time_s'] is not None]
    t_end = max(_t_end(trajectories[n]) for n in names)
    zoom_from = 0.75 * min(settles) if settles else None
    zoom_to = min(t_end, max(window_s, 1.25 * max(settles))) if settles else None
    # (a run set that all diverges, e.g. the paper's MPC at dt 10 s, has only the last column)
    columns = (['window'] if bounded else []) + \
        (['zoom'] if zoom_from is not None and zoom_from < zoom_to else []) + (['diverged'] if diverged else [])
    width = {1: 8, 2: 12, 3: 15}[len(columns)]
    fig, axes = _fig(3, len(columns), figsize=(width, 8), sharex='col', squeeze=False)
    lo, hi = _bounds(sc, 'output_min_m'), _bounds(sc, 'output_max_m')
    off_notes = []
    dips = []
    for c, col in enumerate(columns):
        if col == 'diverged':
            t0, t1, shown = 0.0, t_end, diverged
        elif col == 'zoom':
            t0, t1, shown = zoom_from, zoom_to, bounded
        else:
            t0, t1, shown = 0.0, window_s, bounded
        st, ut = time_axis(t1)
        for i in range(3):
            ax = axes[i, c]
            data = [np.asarray(trajectories[n].x_hill)[_mask(trajectories[n].t_s, t0, t1), i] for n in shown]
            peak = max(float(np.max(np.abs(d))) for d in data)
            scale, unit = _length_unit(peak) if col != 'zoom' else (1.0, 'm')
            if col != 'diverged':
                ax.axhspan(-SETTLE_RADIUS_M / scale, SETTLE_RADIUS_M / scale, **BAND_STYLE,
                           label=f'settle band ±{SETTLE_RADIUS_M:g} m')
            for n, d in zip(shown, data):
                tr = trajectories[n]
                m = _mask(tr.t_s, t0, t1)
                t = np.asarray(tr.t_s)[m]
                if col == 'diverged':
                    lab = f'{n}: diverges, final error {distance(runs[n]["final_position_error_m"])}'
                else:
                    lab = f'{n}: {_settle_label(runs[n])}'
                ax.plot(t / st, d / scale, color=_colour(n, results), label=lab)
                if col == 'window' and lo[i] is not None and d.size and d.min() < lo[i] - 1.0:
                    k = int(np.argmin(d))
                    ax.plot(t[k] / st, d[k] / scale, 'v', color=_colour(n, results), ms=6)
                    ax.annotate(f'{distance(d[k])}', (t[k] / st, d[k] / scale), xytext=(8, 0),
                                textcoords='offset points', va='center', fontsize=8, color=_colour(n, results))
                    dips.append((n, AXES[i].split()[0], d[k]))
            if col == 'zoom':
                ax.set_ylim(-1.6 * SETTLE_RADIUS_M, 1.6 * SETTLE_RADIUS_M)
                for n in shown:
                    s = runs[n]['settle_time_s']
                    if s is not None:
                        ax.axvline(s / st, color=_colour(n, results), ls=':', lw=0.9)
            if col != 'diverged':
                off = _draw_bounds(ax, lo[i], hi[i], scale, label=True)
                off_notes += [o for o in off if o not in off_notes]
            ax.set_ylabel(f'{AXES[i]} [{unit}]')
            ax.set_xlim(t0 / st, t1 / st)
        axes[-1, c].set_xlabel(f'time [{ut}]')
        axes[0, c].set_title({'window': f'first {duration(window_s)}',
                              'zoom': f'zoom on the ±{SETTLE_RADIUS_M:g} m band, {duration(t0)} to {duration(t1)}',
                              'diverged': 'diverged: whole run, own scale'}[col])
    fig.suptitle(title)
    fig.align_ylabels(axes[:, 0])
    _legend_below(fig, axes, ncol=3)
    text = (f'{caption_lead} Position error per Hill axis. Left: the first {duration(window_s)}, the green band is '
            f'the ±{SETTLE_RADIUS_M:g} m settle radius, dashed lines are eq 17\'s output bounds ({_bound_text(lo, hi)}'
            + (f'; {", ".join(off_notes)} off scale' if off_notes else '') + ')')
    if dips:
        text += '; triangles mark the lowest point below a lower bound: ' + ', '.join(
            f'`{n}` d{a} = {distance(v)}' for n, a, v in dips)
    text += '.'
    if 'zoom' in columns:
        text += (f' {"Middle" if diverged else "Right"}: zoom on the band from {duration(zoom_from)} to '
                 f'{duration(zoom_to)} (dotted: settle times): '
                 + ', '.join(f'`{n}` {_settle_label(runs[n])}' for n in bounded) + '.')
        if zoom_to < t_end:
            tails = [f'`{n}` ' + ', '.join(length(v) for v in _max_abs_after(trajectories[n], zoom_to))
                     for n in bounded]
            text += (f' From {duration(zoom_to)} to the end of the run ({duration(t_end)}) the largest |error| per '
                     'axis (x, y, z) is ' + '; '.join(tails) + '.')
    if diverged:
        text += (' Right: ' + ', '.join(f'`{n}` (final error {distance(runs[n]["final_position_error_m"])})'
                                        for n in diverged)
                 + ' diverges; it is drawn over the whole run on its own scale so it does not flatten the comparison.')
    return _save(fig, path, text)


def cumulative_delta_v_m_s(traj, mass_kg: float, dt_last_s: float) -> np.ndarray:
    """Delta-v [m/s] spent by the end of each step: sum over axes of integral |F_i| / m (as
    ``metrics.delta_v_m_s``: its last value is the run's ``delta_v_m_s``)."""
    t = np.asarray(traj.t_s, dtype=float)
    dt = np.append(np.diff(t), dt_last_s) if t.size > 1 else np.full(t.shape, dt_last_s)
    return np.cumsum(np.sum(np.abs(np.asarray(traj.u_hill_N)[:, :3]), axis=1) * dt) / mass_kg


def _delta_v_figure(path, names, trajectories, results, sc, window_s):
    """Cumulative delta-v per run: the manoeuvre window (linear, runs far above clipped and named)
    and the whole run (log)."""
    mass = sc['spacecraft']['mass_kg']
    lp = results['bounds'].get('min_delta_v_m_s')
    curves = {}
    for n in names:
        tr, run = trajectories[n], results['runs'][n]
        curves[n] = (np.asarray(tr.t_s, dtype=float) + run['control_dt_s'],    # spent by the end of the step
                     cumulative_delta_v_m_s(tr, mass, run['control_dt_s']))
    fig, axes = _fig(1, 2, figsize=(13, 5), gridspec_kw={'width_ratios': [1.1, 1]})
    in_window = {n: float(c[1][c[0] <= window_s][-1]) if np.any(c[0] <= window_s) else 0.0 for n, c in curves.items()}
    families = {}
    for n in names:
        families.setdefault(_colour(n, results), []).append(n)
    thrust_limited = [n for n in names if results['runs'][n]['thrust_violation_N'] == 0.0
                      and not _diverged(results['runs'][n], trajectories[n])]
    top = 1.15 * max([in_window[n] for n in thrust_limited] or [max(in_window.values())])
    clipped = [n for n in names if in_window[n] > top]
    t_end = max(float(c[0][-1]) for c in curves.values())
    for k, (ax, t1) in enumerate(zip(axes, (window_s, t_end))):
        st, unit = time_axis(t1)
        for n in names:
            t, dv = curves[n]
            group = families[_colour(n, results)]
            j = group.index(n)
            m = t <= t1 + 1e-9
            label = f'{n}: {speed(results["runs"][n]["delta_v_m_s"])} by the end'
            if k == 0 and n in clipped:
                label += ' (off scale)'
            ax.plot(np.concatenate(([0.0], t[m])) / st, np.concatenate(([0.0], dv[m])) if k == 0 else
                    _positive(np.concatenate(([0.0], dv[m]))),
                    color=_shade(_colour(n, results), j, len(group)), ls=HORIZON_STYLES[j % len(HORIZON_STYLES)],
                    label=label if k == 0 else None)
        if lp is not None:
            ax.axhline(lp, **LIMIT_STYLE, label=(f'LP minimum for the manoeuvre: {speed(lp)}' if k == 0 else None))
        ax.set_xlim(0, t1 / st)
        ax.set_xlabel(f'time [{unit}]')
        ax.set_ylabel('cumulative delta-v, sum over axes [m/s]')
    axes[0].set_ylim(0, top)
    axes[1].set_yscale('log')
    _log_limits(axes[1], [_positive(c[1]) for c in curves.values()])
    axes[0].set_title(f'first {duration(window_s)} (linear; runs above {number(top)} m/s off scale)')
    axes[1].set_title(f'whole run ({duration(t_end)}, log)')
    fig.suptitle('Cumulative delta-v (sum over axes of the integral of |F_i| / m)')
    _legend_below(fig, axes, ncol=3)
    text = (f'Cumulative delta-v per run (sum over the Hill axes of the integral of |F_i| / m; the last value is '
            f'the run\'s delta-v in the tables). Left: the first {duration(window_s)}, linear'
            + (f', {", ".join(f"`{n}`" for n in clipped)} off scale (ideal actuator or diverged)' if clipped else '')
            + '; right: the whole run, log scale.')
    if lp is not None:
        text += f' Dashed: the LP minimum delta-v for the manoeuvre ({speed(lp)}).'
    text += ' After settling the curves rise only by the station keeping.'
    return _save(fig, path, text)


def _status_class(cmd_status: str, solver_status: str) -> str:
    if cmd_status == 'ok' and solver_status in ('solved', 'optimal', 'unconstrained'):
        return 'solved'
    if cmd_status == 'soft_constraints':
        return 'soft'
    return 'other'


def _qp_figure(path, names, trajectories, results, window_s):
    """The MPC runs' solve time per step (log) and the status of every step, in the manoeuvre
    window and over the whole run."""
    fig, axes = _fig(2, 2, figsize=(13, 6.5), gridspec_kw={'width_ratios': [1.1, 1], 'height_ratios': [1.4, 1]},
                     sharex='col')
    families = {}
    for n in names:
        families.setdefault(_colour(n, results), []).append(n)
    t_end = max(_t_end(trajectories[n]) for n in names)
    counts = {}
    for k, t1 in enumerate((window_s, t_end)):
        st, unit = time_axis(t1)
        ax, sx = axes[0, k], axes[1, k]
        drawn = []
        for r, n in enumerate(names):
            tr, run = trajectories[n], results['runs'][n]
            group = families[_colour(n, results)]
            j = group.index(n)
            colour = _shade(_colour(n, results), j, len(group))
            t = np.asarray(tr.t_s, dtype=float)
            m = t <= t1
            ms = _positive(np.asarray(tr.solve_ms, dtype=float)[m])
            drawn.append(ms)
            ax.plot(t[m] / st, ms, color=colour, ls=HORIZON_STYLES[j % len(HORIZON_STYLES)], lw=1.0,
                    label=f'{_horizon_label(n, run)}: median {number(run.get("solve_ms_median"))} ms, '
                          f'p99 {number(run.get("solve_ms_p99"))} ms' if k == 0 else None)
            classes = [_status_class(str(s), str(i.get('solver_status', ''))) for s, i in zip(tr.status, tr.info)]
            counts[n] = {c: classes.count(c) for c in STATUS_COLOURS}
            dt = run['control_dt_s']
            for cls, colour_s in STATUS_COLOURS.items():
                spans = [(float(tk) / st, dt / st) for tk, c in zip(t[m], np.asarray(classes)[m]) if c == cls]
                if spans:
                    sx.broken_barh(spans, (r - 0.38, 0.76), facecolors=colour_s, edgecolor='none',
                                   label=STATUS_LABELS[cls])
        ax.set_yscale('log')
        _log_limits(ax, drawn)
        ax.set_ylabel('solve time per step [ms]')
        ax.set_title(f'first {duration(window_s)}' if k == 0 else f'whole run ({duration(t_end)})')
        sx.set_yticks(range(len(names)))
        sx.set_yticklabels(names if k == 0 else [''] * len(names), fontsize=8)
        sx.set_ylim(len(names) - 0.5, -0.5)
        sx.set_xlim(0, t1 / st)
        sx.set_xlabel(f'time [{unit}]')
        sx.grid(False)
    axes[1, 0].set_ylabel('status of each step')
    fig.suptitle('MPC solver: wall time and status of every control step')
    _legend_below(fig, axes, ncol=3)
    text = ('Solver of the MPC runs: top, the wall time of each control step\'s solve (ms, log scale, this machine); '
            'bottom, the status of every step (green: the QP, or the fuel MPC\'s LP, solved; orange: the QP with '
            'eq 17\'s bounds was infeasible and the soft-constraint fallback gave the command; red: other). '
            f'Left: the first {duration(window_s)}; right: the whole run. Steps solved / soft / other: '
            + '; '.join(f'`{n}` {c["solved"]} / {c["soft"]} / {c["other"]}' for n, c in counts.items()) + '.')
    return _save(fig, path, text)


def _label_points(ax, points, dx_frac=0.03):
    """Label (x, y, name) points of a log-y axis, names of coincident points merged, labels
    pushed apart vertically so none overlaps the next (a thin line leads to each point)."""
    merged = {}
    for x, y, name in points:
        merged.setdefault((round(x, 6), round(y, 9)), []).append(name)
    y0, y1 = (math.log10(v) for v in ax.get_ylim())
    x0, x1 = ax.get_xlim()
    gap = 0.035 * (y1 - y0)
    prev = math.inf
    for (x, y), names in sorted(merged.items(), key=lambda kv: -kv[0][1]):
        ly = min(math.log10(y), prev - gap)
        prev = ly
        ax.annotate(' = '.join(names), (x, y), xytext=(x + dx_frac * (x1 - x0), 10 ** ly), textcoords='data',
                    fontsize=7, va='center', arrowprops={'arrowstyle': '-', 'lw': 0.4, 'color': '0.5'},
                    bbox={'fc': 'white', 'ec': 'none', 'alpha': 0.75, 'pad': 0.4})


def _frontier_marker(name: str, ideal: bool) -> str:
    """x: an ideal actuator, *: the fuel-optimal MPC, D (diamond): the stable MPC, o: other MPCs."""
    if ideal:
        return 'x'
    return '*' if name.startswith('mpc_fuel') else ('D' if name.startswith('mpc_stable') else 'o')


def _frontier_figure(path, results):
    """Delta-v against settle time: the LP frontiers as curves, every run that settled as a point
    in its family's colour; the right panel zooms on the frontier's knee, where the constrained
    runs sit."""
    f = results['bounds']['frontier']
    fig, axes = _fig(1, 2, figsize=(14, 6.5))
    settled = [n for n, r in results['runs'].items() if r['settle_time_s'] is not None and r['delta_v_m_s'] > 0]
    unsettled = [n for n in results['runs'] if n not in settled]
    t0 = f['thrust_limits']['min_time_s']
    zoom = (0.85 * t0, 2.0 * t0)
    spans = (1.02 * f['max_time_s'], zoom[1])
    for k, ax in enumerate(axes):
        st, unit = time_axis(spans[k])
        for key, label, style in (('thrust_limits', 'LP frontier: thrust limits', '-'),
                                  ('radial_dx_ge_0', 'LP frontier: thrust limits and dx >= 0', '--')):
            ax.plot(np.asarray(f[key]['time_s']) / st, f[key]['delta_v_m_s'], style, color='k', lw=1.5, label=label)
        in_zoom = [n for n in settled if zoom[0] <= results['runs'][n]['settle_time_s'] <= zoom[1]]
        shown = settled if k == 0 else in_zoom
        for name in shown:
            r = results['runs'][name]
            ideal = r.get('lp_fuel_bound_note', '').startswith('ideal')
            marker = _frontier_marker(name, ideal)
            ax.plot(r['settle_time_s'] / st, r['delta_v_m_s'], marker, color=_colour(name, results),
                    ms=12 if marker == '*' else 7, mec='k' if marker in 'oD' else None,
                    mew=0.5 if marker in 'oD' else 1.5)
        ax.set_yscale('log')
        ax.set_xlabel(f'manoeuvre (settle) time [{unit}]')
        ax.set_ylabel('delta-v, sum over axes [m/s]')
        ax.grid(True, which='both', alpha=0.25)
        if k == 0:
            ax.set_xlim(0.0, spans[0] / st)
            ax.axvspan(zoom[0] / st, zoom[1] / st, color='0.9', zorder=0, label='zoomed on the right')
        else:
            ax.set_xlim(zoom[0] / st, zoom[1] / st)
            ax.set_ylim(0.8 * min(f['thrust_limits']['delta_v_m_s']), 25.0)
        labelled = [n for n in shown if k == 1 or n not in in_zoom]
        _label_points(ax, [(results['runs'][n]['settle_time_s'] / st, results['runs'][n]['delta_v_m_s'], n)
                           for n in labelled])
    axes[0].set_title('every run that settled (x: ideal actuator, *: fuel-optimal MPC, D: stable MPC, '
                      'o: other MPC)')
    axes[1].set_title(f'zoom: {duration(zoom[0])} to {duration(zoom[1])}')
    fig.suptitle('Time-fuel frontier (LP on the CW model) and every LEO run that settled')
    _legend_below(fig, axes, ncol=3)
    text = ('The LP time-fuel frontier: the least delta-v that brings the initial error to rest at the origin in '
            'exactly the time on the x axis (solid: thrust limits alone; dashed: also dx >= 0), and every run that '
            'settled at (settle time, delta-v); colour: controller family (blue MPC, green fuel-optimal MPC, orange '
            'LQR with an ideal actuator, marked x: above the thrust limits the frontier assumes; diamonds: the '
            'stable quadratic MPC). Right: zoom on the '
            'knee; runs at the same point share a label.')
    if unsettled:
        text += ' Not settled, not shown: ' + ', '.join(f'`{n}`' for n in unsettled) + '.'
    return _save(fig, path, text)


def _excursion_figure(path, names, trajectories, results, sc, window_s):
    """The largest distance outside eq 17's box per sample, each run against the LP plan with
    the least excursion any manoeuvre to rest can have (``bounds.least_eq17_violation``)."""
    from .leo_robustness import bound_violation_m
    least = results['bounds']['least_eq17_violation']
    st, unit = time_axis(window_s)
    fig, ax = _fig(1, 1, figsize=(10, 5))
    for k, n in enumerate(names):
        tr = trajectories[n]
        ax.plot(np.asarray(tr.t_s) / st, bound_violation_m(tr.x_hill, sc['controller']['mpc']),
                color=f'C{k}', lw=1.5, label=n)
    ax.plot(np.asarray(least['plan_t_s']) / st, least['plan_excursion_m'], '--', color='k', lw=1.8,
            label='an LP plan with the least largest excursion (the least fuel of those)')
    ax.axhline(least['violation_m'], **LIMIT_STYLE, label=f"least possible: {distance(least['violation_m'])}")
    ax.set_xlim(0.0, window_s / st)
    ax.set_xlabel(f'time [{unit}]')
    ax.set_ylabel("distance outside eq 17's box [m]")
    ax.grid(True, alpha=0.25)
    ax.set_title('Eq 17 excursion: each run against the least any manoeuvre to rest can have')
    _legend_below(fig, [ax], ncol=3)
    runs = results['runs']

    def peak(n):
        ratio = runs[n].get('eq17_violation_ratio')
        return f"`{n}` {distance(runs[n]['eq17_violation_m'])}" + (f' ({number(ratio)} x)' if ratio else '')
    return _save(fig, path, f"The largest distance of any position outside eq 17's box at each control step, in "
                            f"the first {duration(window_s)}. Black, dashed: the LP plan whose largest excursion is "
                            f"the least any manoeuvre from this start to rest within {number(least['orbits'])} orbits "
                            f"can have ({distance(least['violation_m'])}, CW model at the control sample time), the "
                            f"one of least fuel ({speed(least['delta_v_m_s'])}): it need not come back into the box "
                            f"early, only never further out. Largest excursion of each run: "
                            + ', '.join(peak(n) for n in names) + '.')


# -- all --------------------------------------------------------------------------------------
def draw_all(out: Path, traj: dict, results: dict, sc: dict) -> dict:
    """Draw every figure whose runs exist; return {figure id: {'file': name, 'caption': text}}."""
    out = Path(out)
    runs = results['runs']
    have = lambda *names: all(n in traj and n in runs for n in names)  # noqa: E731
    window = manoeuvre_window_s(results, traj)
    figs = {}
    if have('uncontrolled'):
        figs['fig2'] = _drift_figure(out / 'fig2_uncontrolled_drift.png', 'uncontrolled', traj['uncontrolled'], results)
    if have('mpc'):
        figs['fig4'] = _position_figure(out / 'fig4_mpc_position.png',
                                        f"{_horizon_label('mpc', runs['mpc'])}: position error per Hill axis", ['mpc'],
                                        traj, results, sc, window, 'The paper\'s MPC (60 s steps).')
        figs['fig5'] = _thrust_detail_figure(out / 'fig5_mpc_force.png', 'mpc', traj['mpc'], results, sc, window)
        vel = [n for n in ('mpc', 'mpc_fuel') if have(n)]   # the 0.2 N controllers (LQR: fig 8)
        figs['velocity'] = _velocity_figure(out / 'fig_velocity_error.png', vel, traj, results, window)
    horizons = [k for k in runs if k in traj and (k == 'mpc' or k.startswith('mpc_np'))]
    if len(horizons) > 1:
        figs['fig6'] = _norm_figure(out / 'fig6_horizon_position.png', 'Horizon sweep: |position error|',
                                    horizons, traj, results, window,
                                    'Horizon sweep (the paper\'s Np = 10, Nc = 4 and longer horizons, 60 s steps):')
        figs['fig7'] = _grid_thrust_figure(
            out / 'fig7_horizon_force.png', 'Horizon sweep: applied thrust per Hill axis', horizons, traj, results,
            sc, window,
            f'Horizon sweep: applied thrust per Hill axis (columns) and horizon (rows) in the first '
            f'{duration(window)}, the ±{number(_limits_N(sc)[0])} N thrust limits dashed. Every horizon rides the '
            f'limit while the error is large: peaks ' +
            ', '.join(f'`{n}` {number(runs[n]["peak_force_N"])} N' for n in horizons) + '.')
    lqr_cmp = [n for n in ('mpc', 'lqr', 'lqr_saturated') if have(n)]
    if len(lqr_cmp) > 1:
        figs['fig8'] = _position_figure(
            out / 'fig8_lqr_position.png', 'LQR vs MPC: position error per Hill axis', lqr_cmp, traj, results, sc,
            window, 'LQR (ideal actuator, `lqr`; saturated at 0.2 N, `lqr_saturated`) against the paper\'s MPC.')
    if have('mpc', 'lqr'):
        figs['fig9'] = _grid_thrust_figure(
            out / 'fig9_lqr_force.png', 'LQR (ideal actuator) vs MPC: applied thrust per Hill axis',
            ['mpc', 'lqr'], traj, results, sc, window,
            f'Applied thrust per Hill axis in the first {duration(window)}: top the paper\'s MPC (linear), bottom '
            f'the LQR with an ideal actuator on a symmetric log scale (linear inside the thrust limits, '
            f'logarithmic beyond) so its {number(runs["lqr"]["peak_force_N"])} N peak and the '
            f'±{number(_limits_N(sc)[0])} N limits '
            f'(dashed) are both readable.', symlog=('lqr',))
    if 'frontier' in results['bounds']:
        figs['frontier'] = _frontier_figure(out / 'fig_frontier.png', results)
    if have('mpc_fuel', 'mpc'):
        figs['fuel_mpc'] = _grid_thrust_figure(
            out / 'fig_mpc_fuel_force.png', 'Fuel-optimal MPC vs the paper\'s MPC: applied thrust per Hill axis',
            ['mpc_fuel', 'mpc'], traj, results, sc, window,
            f'Applied thrust per Hill axis in the first {duration(window)}: the fuel-optimal MPC (`mpc_fuel`, '
            f'{speed(runs["mpc_fuel"]["delta_v_m_s"])}) coasts between burns, the paper\'s MPC '
            f'({speed(runs["mpc"]["delta_v_m_s"])}) rides the limit; the ±{number(_limits_N(sc)[0])} N thrust '
            'limits dashed.')
        figs['fuel_mpc_position'] = _position_figure(
            out / 'fig_mpc_fuel_position.png', 'Fuel-optimal MPC vs the paper\'s MPC: position error per Hill axis',
            ['mpc_fuel', 'mpc'], traj, results, sc, window,
            'Fuel-optimal MPC (`mpc_fuel`: keeps only eq 17\'s dx >= 0) against the paper\'s MPC (all eq 17 '
            'bounds, soft fallback).')
    dv = [n for n in DELTA_V_RUNS if have(n)]
    if dv:
        figs['delta_v'] = _delta_v_figure(out / 'fig_delta_v.png', dv, traj, results, sc, window)
    qp = [n for n in QP_RUNS if have(n)]
    if qp:
        figs['qp_solver'] = _qp_figure(out / 'fig_qp_solver.png', qp, traj, results, window)
    excursion = [n for n in EXCURSION_RUNS if have(n)]
    if excursion and 'least_eq17_violation' in results['bounds']:
        figs['excursion'] = _excursion_figure(out / 'fig_eq17_excursion.png', excursion, traj, results, sc, window)
    sweep = [k for k in runs if k in traj and k.startswith('mpc_dt')]
    if sweep:
        figs['dt_sweep'] = _norm_figure(
            out / 'fig_dt_sweep.png', 'Np = 10, Nc = 4 at several sample times: |position error|', sweep, traj,
            results, window, 'Sample-time sweep (the paper\'s Np = 10, Nc = 4 at each sample time; the horizon in '
            'time is Np x dt):', label=lambda n: f'dt {number(results["runs"][n]["control_dt_s"])} s')
    return figs
