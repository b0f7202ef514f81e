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
    sweep = {k: v for k, v in traj.items() if k.startswith('mpc_dt')}
    if sweep:
        figs['dt_sweep'] = _norm_figure(out / 'fig_dt_sweep.png', 'Np=10, Nc=4 at several sample times',
                                        sweep, results)
    return figs
