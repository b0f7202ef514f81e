"""Figures of ``orbit-gnc experiment geo`` (paper 001, figures 1-13)."""
from __future__ import annotations

import numpy as np

from ..geo.layout import R_FORCE, R_OMEGA_BR, R_R_T, R_RHO, R_RHO_DOT, R_V_T
from ..geo.orbit import to_lvlh
from .geo_cases import READING_SUFFIX


def draw_figures(out, batch, detail, unit):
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
