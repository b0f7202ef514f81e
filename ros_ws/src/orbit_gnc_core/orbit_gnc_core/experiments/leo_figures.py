"""PNG figures after the LEO paper's figures 2 and 4-9 (units and legends on every axis)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

AXES = ('x (radial)', 'y (along-track)', 'z (normal)')


def _components(ax_list, t_s, values, label, unit, style='-'):
    for i, ax in enumerate(ax_list):
        ax.plot(t_s / 3600.0, values[:, i], style, label=label)
        ax.set_ylabel(f'{AXES[i]} [{unit}]')
        ax.grid(True, alpha=0.3)
    ax_list[-1].set_xlabel('time [h]')


def _figure(path, title, series, key, unit, step=False):
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for label, traj in series.items():
        vals = getattr(traj, key)[:, :3]
        if step:
            for i, ax in enumerate(axes):
                ax.step(traj.t_s / 3600.0, vals[:, i], where='post', label=label)
                ax.set_ylabel(f'{AXES[i]} [{unit}]')
                ax.grid(True, alpha=0.3)
            axes[-1].set_xlabel('time [h]')
        else:
            _components(axes, traj.t_s, vals, label, unit)
    axes[0].set_title(title)
    axes[0].legend(loc='best', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def _norm_figure(path, title, series, results):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, traj in series.items():
        err = np.linalg.norm(traj.x_hill[:, :3], axis=1)
        ax.semilogy(traj.t_s / 3600.0, np.maximum(err, 1e-3), label=f"{label} (settle {results['runs'][label]['settle_time_s']} s)")
    ax.axhline(10.0, color='k', lw=0.8, ls='--', label='10 m settle radius')
    ax.set_xlabel('time [h]')
    ax.set_ylabel('|position error| [m]')
    ax.set_title(title)
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def _frontier_figure(path, results):
    """Delta-v against settle time: the LP frontiers as curves, every run that settled as a labelled
    point; the right panel zooms on the frontier's knee, where the constrained runs sit."""
    f = results['bounds']['frontier']
    fig, axes = plt.subplots(1, 2, figsize=(13, 6))
    settled = [n for n, r in results['runs'].items() if r['settle_time_s'] is not None and r['delta_v_m_s'] > 0]
    unsettled = [n for n in results['runs'] if n not in settled]
    t0 = f['thrust_limits']['min_time_s']
    zoom = (0.85 * t0, 2.0 * t0)
    for k, ax in enumerate(axes):
        for key, label, style in (('thrust_limits', 'LP frontier: thrust limits', '-'),
                                  ('radial_dx_ge_0', 'LP frontier: thrust limits and dx >= 0', '--')):
            ax.plot(np.asarray(f[key]['time_s']), f[key]['delta_v_m_s'], style, color='k', lw=1.5, label=label)
        shown = [n for n in settled if k == 0 or zoom[0] <= results['runs'][n]['settle_time_s'] <= zoom[1]]
        shown.sort(key=lambda n: results['runs'][n]['delta_v_m_s'])
        for i, name in enumerate(shown):
            r = results['runs'][name]
            ideal = r.get('lp_fuel_bound_note', '').startswith('ideal')
            marker = 'x' if ideal else ('*' if name.startswith('mpc_fuel') else 'o')
            ax.plot(r['settle_time_s'], r['delta_v_m_s'], marker, ms=10 if marker == '*' else 6)
            in_zoom = zoom[0] <= r['settle_time_s'] <= zoom[1]
            if k == 1 or not in_zoom:
                ax.annotate(name, (r['settle_time_s'], r['delta_v_m_s']), fontsize=7,
                            xytext=(6, (-1) ** i * 5 - 3), textcoords='offset points')
        ax.set_yscale('log')
        ax.set_xlabel('manoeuvre (settle) time [s]')
        ax.set_ylabel('delta-v, sum over axes [m/s]')
        ax.grid(True, which='both', alpha=0.3)
    axes[0].set_xlim(0.0, 1.02 * f['max_time_s'])
    axes[0].set_title('all runs that settled (x: ideal actuator, *: fuel-optimal MPC)', fontsize=9)
    axes[1].set_xlim(*zoom)
    axes[1].set_ylim(0.8 * min(f['thrust_limits']['delta_v_m_s']), 25.0)
    axes[1].set_title(f'zoom: {zoom[0]:.0f} to {zoom[1]:.0f} s', fontsize=9)
    axes[1].legend(fontsize=8, loc='upper right')
    title = 'Time-fuel frontier (LP on the CW model) and every LEO run'
    if unsettled:
        title += '; not settled (not shown): ' + ', '.join(unsettled)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def draw_all(out: Path, traj: dict, results: dict, sc: dict) -> dict:
    """Draw every figure; return {figure id: file name}."""
    figs = {}
    figs['fig2'] = _figure(out / 'fig2_uncontrolled_drift.png', 'Uncontrolled drift (Hill frame)',
                           {'uncontrolled': traj['uncontrolled']}, 'x_hill', 'm')
    figs['fig4'] = _figure(out / 'fig4_mpc_position.png', 'MPC (paper Np=10, Nc=4): position error',
                           {'mpc': traj['mpc']}, 'x_hill', 'm')
    figs['fig5'] = _figure(out / 'fig5_mpc_force.png', 'MPC: thrust command (limit 0.2 N)',
                           {'mpc': traj['mpc']}, 'u_hill_N', 'N', step=True)
    horizons = {k: v for k, v in traj.items() if k == 'mpc' or k.startswith('mpc_np')}
    figs['fig6'] = _norm_figure(out / 'fig6_horizon_position.png', 'Horizon sweep: position error norm',
                                horizons, results)
    figs['fig7'] = _figure(out / 'fig7_horizon_force.png', 'Horizon sweep: thrust', horizons,
                           'u_hill_N', 'N', step=True)
    figs['fig8'] = _figure(out / 'fig8_lqr_position.png', 'LQR vs MPC: position error',
                           {k: traj[k] for k in ('mpc', 'lqr', 'lqr_saturated')}, 'x_hill', 'm')
    figs['fig9'] = _figure(out / 'fig9_lqr_force.png', 'LQR (ideal actuator) vs MPC: thrust',
                           {k: traj[k] for k in ('lqr', 'mpc')}, 'u_hill_N', 'N', step=True)
    if 'frontier' in results['bounds']:
        figs['frontier'] = _frontier_figure(out / 'fig_frontier.png', results)
    if 'mpc_fuel' in traj:
        figs['fuel_mpc'] = _figure(out / 'fig_mpc_fuel_force.png', 'Fuel-optimal MPC vs paper MPC: thrust (limit 0.2 N)',
                                   {k: traj[k] for k in ('mpc_fuel', 'mpc')}, 'u_hill_N', 'N', step=True)
        figs['fuel_mpc_position'] = _figure(out / 'fig_mpc_fuel_position.png',
                                            'Fuel-optimal MPC vs paper MPC: position error',
                                            {k: traj[k] for k in ('mpc_fuel', 'mpc')}, 'x_hill', 'm')
    sweep = {k: v for k, v in traj.items() if k.startswith('mpc_dt')}
    if sweep:
        figs['dt_sweep'] = _norm_figure(out / 'fig_dt_sweep.png', 'Np=10, Nc=4 at several sample times',
                                        sweep, results)
    return figs
