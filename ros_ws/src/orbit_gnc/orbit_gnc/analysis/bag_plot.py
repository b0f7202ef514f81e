"""Paper-style figures of a recorded LEO run (position error and forces), per spacecraft.

Figures (PNG and PDF): ``position_error.{png,pdf}`` (dx, dy, dz [m] in the
Hill frame vs time [h]), ``position_norm`` (|r| [m], log scale) and
``thrust.{png,pdf}`` (Fx, Fy, Fz [N] with the scenario's limit if known).
A single-spacecraft bag gets them in the output folder; a bag of several
spacecraft (``/<ns>/orbit/...`` topics) gets one subfolder per spacecraft,
named by its namespace (``chaser`` for the plain topics).
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from orbit_gnc.analysis.series import LeoSeries, extract_all_series, label
from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.errors import BagError

AXES = ('x (radial)', 'y (along-track)', 'z (normal)')


def _style(plt) -> None:
    plt.rcParams.update({'font.family': 'serif', 'font.size': 9, 'axes.grid': True,
                         'grid.alpha': 0.3, 'figure.dpi': 150, 'savefig.bbox': 'tight'})


def plot_bag(bag: Bag, out_dir: str | Path, thrust_max_N=None) -> list[Path]:
    """Draw the figures into ``out_dir``; return the written paths.

    Parameters
    ----------
    thrust_max_N : float, (3,) array_like or mapping, optional
        Thrust limit [N] drawn on the thrust figure: one for every spacecraft,
        or spacecraft name -> limit.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    _style(plt)
    series = extract_all_series(bag)
    out = Path(out_dir)
    written: list[Path] = []
    for name, s in series.items():
        limit = thrust_max_N.get(name) if isinstance(thrust_max_N, Mapping) else thrust_max_N
        folder = out if len(series) == 1 else out / label(name)
        written += _plot_series(plt, s, folder, limit)
    if not written:  # pragma: no cover
        raise BagError('no figure written')
    return written


def _plot_series(plt, s: LeoSeries, out: Path, thrust_max_N) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    t_h = (s.state_t_s - s.state_t_s[0]) / 3600.0
    tu_h = (s.t_s - s.state_t_s[0]) / 3600.0
    written: list[Path] = []

    def save(fig, name):
        for ext in ('png', 'pdf'):
            path = out / f'{name}.{ext}'
            fig.savefig(path)
            written.append(path)
        plt.close(fig)

    fig, axs = plt.subplots(3, 1, figsize=(6.0, 5.0), sharex=True)
    for i, ax in enumerate(axs):
        ax.plot(t_h, s.state_x[:, i], lw=1.0)
        ax.set_ylabel(f'$\\Delta {"xyz"[i]}$ [m]')
        ax.set_title(f'position error, {AXES[i]}', fontsize=8, loc='left')
    axs[-1].set_xlabel('time [h]')
    save(fig, 'position_error')

    fig, ax = plt.subplots(figsize=(6.0, 2.5))
    norm = np.linalg.norm(s.state_x[:, :3], axis=1)
    ax.semilogy(t_h, np.maximum(norm, 1e-6), lw=1.0)
    ax.set_xlabel('time [h]')
    ax.set_ylabel('$|\\Delta r|$ [m]')
    save(fig, 'position_norm')

    fig, axs = plt.subplots(3, 1, figsize=(6.0, 5.0), sharex=True)
    limit = None if thrust_max_N is None else np.broadcast_to(np.asarray(thrust_max_N, float),
                                                              (3,))
    for i, ax in enumerate(axs):
        ax.step(tu_h, s.u_hill_N[:, i], where='post', lw=1.0)
        if limit is not None:
            for sign in (1, -1):
                ax.axhline(sign * limit[i], color='k', ls='--', lw=0.6)
        ax.set_ylabel(f'$F_{"xyz"[i]}$ [N]')
        ax.set_title(f'commanded thrust, {AXES[i]}', fontsize=8, loc='left')
    axs[-1].set_xlabel('time [h]')
    save(fig, 'thrust')
    return written
